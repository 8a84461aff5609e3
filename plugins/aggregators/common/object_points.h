// The contour of one static roadwork object, accumulated and averaged over its LiDAR
// observations.
//
// The ECU's contour points carry ~10 cm noise per frame, and it reports only the part of an
// object it sees at the moment: for a long barrier row that is the stretch beside the car,
// sliding along the row as the car drives. So the object keeps a persistent set of averaged
// points in the local world frame. Each observed point joins the nearest averaged point within
// `merge_radius` (nearest pairs first, one observed point per averaged point and frame, so the
// two ends of a small board stay two points) and moves its running mean; a point away from every
// averaged point starts a new one, so parts seen earlier stay when the sensor sees others. Points
// seen in too few frames (spurious returns) are left out. Every point returned is a mean of
// observed points: no geometry is made up.
//
// A compact object (a board, a cone: all its points within `compact_extent`) shows the same few
// physical points every frame; those are averaged point by point over its last `window` frames
// instead, which keeps the two ends of a 0.3 m board apart under 10 cm noise. Each point of a
// frame is matched, once, when the frame arrives, to one of the object's slots (the assignment of
// least total squared distance), and a frame leaving the window takes its points out of the slot
// sums again: a frame costs the points it brings times the slots near them, never a rescan of the
// window. The object's points are its best-supported slots.
//
// An extended object's averaged point that no observation has matched for `settle_frames` is
// settled: the car has passed that part of the row. It leaves the matched set (a stray one is
// dropped), so matching a frame costs what the part of the row in view costs, not what the row
// has grown to; an observed point where a settled one is adds nothing. The hull of the settled
// points is kept as they settle, for the site's hull.
#pragma once

#include <cstdint>
#include <deque>
#include <unordered_map>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::aggregation {

struct PointParams {
  double merge_radius = 0.35;      // m
  int max_weight = 64;             // running-mean window of an averaged point (observations)
  int min_support = 3;             // frames an averaged point must be seen in ...
  double min_support_share = 0.03; // ... and this share of the object's best-seen point's frames
  int max_points = 256;            // averaged points per object still matched (memory bound)
  double compact_extent = 1.0;     // m: objects no larger are averaged frame by frame ...
  int window = 32;                 // ... over this many recent frames
  int settle_frames = 32;          // observations without a match before a point settles
};

class ObjectPoints {
 public:
  explicit ObjectPoints(const PointParams& p = PointParams()) : params_(p) {}

  // One observation of the object's contour.
  void add(const Polyline& contour);
  // Averaged points with enough support; until some have it, the latest observation.
  const Polyline& points() const;
  Vec2 centroid() const;
  int observations() const { return observations_; }
  // Changes whenever the points may have: a key for caches of what is derived from them.
  unsigned version() const { return version_; }
  bool empty() const { return clusters_.empty() && settled_.empty(); }
  // Averaged points still matched and settled points kept (memory, tests).
  size_t size() const { return clusters_.size(); }
  size_t settled_size() const { return settled_.size(); }
  // The first settled_size() of points() are settled; settled_hull() is their convex hull, kept
  // as they settle: the hull of points() is the hull of settled_hull() and the rest.
  const Polyline& settled_hull() const { return settled_hull_; }
  // Takes over another object's points (the same physical object seen under two ids).
  void absorb(const ObjectPoints& other);

 private:
  struct Cluster {
    Vec2 mean{0, 0};
    double weight = 0.0;
    int hits = 0;
    int last = 0;  // observations_ when it was last matched
  };
  struct Pair {
    double d2;
    int point;
    int cluster;
  };
  static bool nearest_first(const Pair& a, const Pair& b);
  // A point of a compact object: the sum and count of the points matched to it in the frames of
  // the window (at most one per frame).
  struct Slot {
    Vec2 sum{0, 0};
    int frames = 0;
    Vec2 mean() const { return sum / static_cast<double>(frames); }
  };
  struct Frame {
    Polyline points;
    std::vector<int> slot;  // per point: its slot while the object is compact, or kDropped
  };
  void add_cluster(const Vec2& p, double weight, int hits);
  void settle_unmatched();
  void settle(const Cluster& c);
  bool near_settled(const Vec2& p) const;
  static std::uint64_t cell_key(const Vec2& p, double cell);
  void enforce_bound();
  void cluster_points(Polyline* out) const;
  bool supported_compact() const;
  double support_needed() const;
  void match_slots(Frame& f);
  void assign_rows(size_t n, size_t cols);
  void release_slots(const Frame& f);
  void rebuild_slots();
  void slot_points(Polyline* out) const;

  PointParams params_;
  std::vector<Cluster> clusters_;  // in creation order: neighbours along a sliding contour
  std::vector<Cluster> settled_;  // in the order they settled
  Polyline settled_hull_;
  std::unordered_map<std::uint64_t, std::vector<int>> settled_cells_;  // cell -> settled_ index
  Polyline latest_;
  int observations_ = 0;
  int best_hits_ = 0;     // most frames any averaged point was seen in
  unsigned version_ = 0;  // see version()
  std::vector<Pair> pairs_;
  std::vector<char> point_state_, taken_;
  std::deque<Frame> history_;  // the last `window` frames
  std::vector<Slot> slots_;    // valid while compact_; a slot with frames == 0 is free
  std::vector<int> free_slots_;
  static constexpr int kDropped = -2;
  static constexpr size_t kExactPoints = 16;  // frames up to this size are matched exactly
  // Scratch of match_slots and assign_rows.
  std::vector<int> candidates_, row_of_col_, way_;
  std::vector<double> dist_, pot_row_, pot_col_, min_;
  std::vector<char> used_;
  mutable std::vector<int> ranked_;  // scratch of slot_points
  bool compact_ = false;       // the supported points fit within compact_extent
  mutable Polyline cache_;
  mutable bool dirty_ = true;
};

}  // namespace roadwork::aggregation
