#include "coverage.h"

#include <algorithm>
#include <cmath>

namespace roadwork::aggregation {

template <class F>
void Coverage::for_each_sample(const Polyline& contour, bool segments, F&& f) const {
  const double step = 0.5 * cell_;
  for (size_t i = 0; i < contour.size(); ++i) {
    f(contour[i]);
    if (!segments || i + 1 == contour.size()) continue;
    const Vec2 d = contour[i + 1] - contour[i];
    const int n = static_cast<int>(std::ceil(d.norm() / step));
    for (int k = 1; k < n; ++k) f(contour[i] + d * (static_cast<double>(k) / n));
  }
}

void Coverage::mark(const Vec2& p) {
  if (cells_.size() >= max_cells_) return;
  const std::int64_t ix = static_cast<std::int64_t>(std::floor(p.x() / cell_));
  const std::int64_t iy = static_cast<std::int64_t>(std::floor(p.y() / cell_));
  if (!cells_.insert(key(ix, iy)).second) return;
  const double cx = (static_cast<double>(ix) + 0.5) * cell_, cy = (static_cast<double>(iy) + 0.5) * cell_;
  if (!bounds_.valid() && cells_.size() == 1) {
    bounds_ = Box{cx, cy, cx, cy};
  } else {
    bounds_.x0 = std::min(bounds_.x0, cx);
    bounds_.y0 = std::min(bounds_.y0, cy);
    bounds_.x1 = std::max(bounds_.x1, cx);
    bounds_.y1 = std::max(bounds_.y1, cy);
  }
}

void Coverage::add(const Polyline& contour) {
  for_each_sample(contour, true, [&](const Vec2& p) { mark(p); });
}

void Coverage::absorb(const Coverage& other) {
  for (std::uint64_t k : other.cells_) {
    if (cells_.size() >= max_cells_) break;
    mark(other.centre(k));
  }
}

bool Coverage::near(const Vec2& p, double radius) const {
  const double r2 = radius * radius;
  const std::int64_t ix0 = static_cast<std::int64_t>(std::floor((p.x() - radius) / cell_));
  const std::int64_t ix1 = static_cast<std::int64_t>(std::floor((p.x() + radius) / cell_));
  const std::int64_t iy0 = static_cast<std::int64_t>(std::floor((p.y() - radius) / cell_));
  const std::int64_t iy1 = static_cast<std::int64_t>(std::floor((p.y() + radius) / cell_));
  for (std::int64_t ix = ix0; ix <= ix1; ++ix)
    for (std::int64_t iy = iy0; iy <= iy1; ++iy) {
      if (!cells_.count(key(ix, iy))) continue;
      const double dx = (static_cast<double>(ix) + 0.5) * cell_ - p.x();
      const double dy = (static_cast<double>(iy) + 0.5) * cell_ - p.y();
      if (dx * dx + dy * dy <= r2) return true;
    }
  return false;
}

double Coverage::share_covered(const Polyline& contour, double radius, bool segments) const {
  if (cells_.empty() || contour.empty()) return 0.0;
  int total = 0, covered = 0;
  for_each_sample(contour, segments, [&](const Vec2& p) {
    ++total;
    const bool inside = p.x() >= bounds_.x0 - radius && p.x() <= bounds_.x1 + radius &&
                        p.y() >= bounds_.y0 - radius && p.y() <= bounds_.y1 + radius;
    if (inside && near(p, radius)) ++covered;
  });
  return total > 0 ? static_cast<double>(covered) / total : 0.0;
}

double Coverage::share_on(const Coverage& other, double radius) const {
  if (cells_.empty() || other.cells_.empty()) return 0.0;
  size_t covered = 0;
  for (std::uint64_t k : cells_)
    if (other.near(centre(k), radius)) ++covered;
  return static_cast<double>(covered) / static_cast<double>(cells_.size());
}

}  // namespace roadwork::aggregation
