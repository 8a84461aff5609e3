// Where an object's LiDAR contour has been seen: the cells of a fine grid (local world frame)
// that its observed contours pass through, points and the segments between them.
//
// The ECU joins echoes closer than ~0.5 m into one object and orders its contour points along the
// surface, so a contour segment is observed surface even where no point lies on it (a straight
// barrier row is two points after the ECU's simplification). At speed the ECU also reports a long
// row in pieces under changing ids; a piece whose contour lies on the cells another object was seen
// on is a part of that object. Averaged points (ObjectPoints) need several frames of support and
// say where the object is; the coverage needs none and says where it has been seen.
#pragma once

#include <cstdint>
#include <unordered_set>

#include <roadwork/messages.h>

namespace roadwork::aggregation {

class Coverage {
 public:
  // `cell`: grid size (m); `max_cells`: memory bound (beyond it nothing new is marked).
  explicit Coverage(double cell = 0.25, size_t max_cells = 65536) : cell_(cell), max_cells_(max_cells) {}

  void add(const Polyline& contour);
  void absorb(const Coverage& other);

  // Share of the contour's samples (its points and, with `segments`, points every half cell along
  // its segments) within `radius` of a covered cell centre; 0 for an empty contour or coverage.
  double share_covered(const Polyline& contour, double radius, bool segments = true) const;
  // Share of this coverage's cells within `radius` of one of `other`'s.
  double share_on(const Coverage& other, double radius) const;

  bool empty() const { return cells_.empty(); }
  size_t size() const { return cells_.size(); }
  // Bounding box of the covered cells (centres); invalid when empty.
  const Box& bounds() const { return bounds_; }
  double cell() const { return cell_; }

 private:
  static std::uint64_t key(std::int64_t ix, std::int64_t iy) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32) | static_cast<std::uint32_t>(iy);
  }
  Vec2 centre(std::uint64_t k) const {
    const auto ix = static_cast<std::int32_t>(static_cast<std::uint32_t>(k >> 32));
    const auto iy = static_cast<std::int32_t>(static_cast<std::uint32_t>(k & 0xffffffffULL));
    return Vec2((ix + 0.5) * cell_, (iy + 0.5) * cell_);
  }
  void mark(const Vec2& p);
  bool near(const Vec2& p, double radius) const;
  template <class F>
  void for_each_sample(const Polyline& contour, bool segments, F&& f) const;

  double cell_;
  size_t max_cells_;
  std::unordered_set<std::uint64_t> cells_;
  Box bounds_{1, 1, 0, 0};
};

}  // namespace roadwork::aggregation
