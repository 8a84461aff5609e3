#include "eval_outline.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <roadwork/geometry.h>

namespace roadwork::eval {

Polyline shifted(const Polyline& pts, const Vec2& origin) {
  Polyline out;
  out.reserve(pts.size());
  for (const auto& q : pts) out.push_back(q - origin);
  return out;
}

namespace {

// Samples every `step` along the closed ring, each edge's start included.
template <class F>
void along_ring(const Polyline& ring, double step, F&& f) {
  for (size_t i = 0; i < ring.size(); ++i) {
    const Vec2& a = ring[i];
    const Vec2& b = ring[(i + 1) % ring.size()];
    const double len = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int k = 0; k < n; ++k) f(a + (b - a) * (static_cast<double>(k) / n), len / n);
  }
}

}  // namespace

double distance_to_ring(const Vec2& p, const Polyline& ring) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < ring.size(); ++i)
    best = std::min(best, geometry::point_segment_distance(p, ring[i], ring[(i + 1) % ring.size()]));
  return best;
}

double distance_to_convex(const Vec2& p, const Polyline& hull) {
  if (hull.empty()) return std::numeric_limits<double>::infinity();
  if (hull.size() >= 3 && geometry::point_in_polygon(p, hull)) return 0.0;
  return distance_to_ring(p, hull);
}

OutlineResult measure_outline(const Polyline& truth_utm, const Polyline& hull_utm, double tolerance, double step) {
  OutlineResult r;
  if (truth_utm.size() < 2) return r;
  const Vec2 origin = truth_utm.front();
  const Polyline truth = shifted(truth_utm, origin), hull = shifted(hull_utm, origin);
  bool open = false;  // an uncovered piece is being collected
  Vec2 piece_start{0, 0};
  along_ring(truth, step, [&](const Vec2& p, double weight) {
    r.truth_length_m += weight;
    const bool covered = !hull.empty() && distance_to_convex(p, hull) <= tolerance;
    if (covered) r.covered_length_m += weight;
    if (!covered && !open) piece_start = p, open = true;
    if (covered && open) r.uncovered.emplace_back(piece_start + origin, p + origin), open = false;
  });
  if (open) r.uncovered.emplace_back(piece_start + origin, truth.front() + origin);
  r.coverage = r.truth_length_m > 0 ? r.covered_length_m / r.truth_length_m : 0.0;
  if (hull.size() >= 2) {
    double sum = 0.0, total = 0.0;
    along_ring(hull, step, [&](const Vec2& p, double weight) {
      const double d = distance_to_ring(p, truth);
      sum += d * weight;
      total += weight;
      r.hull_max_m = std::max(r.hull_max_m, d);
    });
    r.hull_mean_m = total > 0 ? sum / total : 0.0;
  }
  return r;
}

}  // namespace roadwork::eval
