#include "footprint_contour.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "cloud_segmentation.h"

namespace roadwork::pointcloud {

Polyline footprint_contour(const std::vector<Vec3>& cluster, const ContourParams& p) {
  if (cluster.empty()) return {};
  // Bearings unwrapped around the cluster's mean direction, so an object straight behind the
  // sensor does not split at +-180 degrees.
  Vec2 mean(0, 0);
  for (const Vec3& q : cluster) {
    const Vec2 d = q.head<2>() - p.sensor;
    if (d.squaredNorm() > 0) mean += d.normalized();
  }
  const double ref = std::atan2(mean.y(), mean.x());
  const double bin = p.bin_deg * M_PI / 180.0;
  struct Sample { double range; double bearing; };
  std::map<long, std::vector<Sample>> bins;  // ordered by bearing
  for (const Vec3& q : cluster) {
    const Vec2 d = q.head<2>() - p.sensor;
    const double r = d.norm();
    if (!(r > 0)) continue;
    const double a = std::remainder(std::atan2(d.y(), d.x()) - ref, 2 * M_PI);
    bins[static_cast<long>(std::floor(a / bin))].push_back(Sample{r, a});
  }
  auto at = [&](double bearing, double r) -> Vec2 {
    return p.sensor + r * Vec2(std::cos(bearing + ref), std::sin(bearing + ref));
  };
  Polyline chain;
  double first_bearing = 0, last_bearing = 0, first_range = 0, last_range = 0;
  for (auto& [key, s] : bins) {
    (void)key;
    const double nearest = std::min_element(s.begin(), s.end(), [](const Sample& a, const Sample& b) {
                             return a.range < b.range;
                           })->range;
    std::vector<Sample> face;
    for (const Sample& x : s)
      if (x.range <= nearest + p.front_depth_m) face.push_back(x);
    std::nth_element(face.begin(), face.begin() + static_cast<long>(face.size() / 2), face.end(),
                     [](const Sample& a, const Sample& b) { return a.range < b.range; });
    const double r = face[face.size() / 2].range;
    double bearing = 0, lo = face.front().bearing, hi = face.front().bearing;
    for (const Sample& x : face) {
      bearing += x.bearing;
      lo = std::min(lo, x.bearing);
      hi = std::max(hi, x.bearing);
    }
    bearing /= static_cast<double>(face.size());
    if (chain.empty()) { first_bearing = lo; first_range = r; }
    last_bearing = hi;
    last_range = r;
    chain.push_back(at(bearing, r));
  }
  const double widen = 0.5 * p.azimuth_step_deg * M_PI / 180.0;
  chain.insert(chain.begin(), at(first_bearing - widen, first_range));
  chain.push_back(at(last_bearing + widen, last_range));
  if (chain.size() <= 2) return chain;
  double tol = std::max(p.tolerance_m, 1e-4);
  for (;;) {
    Polyline out = simplify_polyline(chain, tol);
    if (static_cast<int>(out.size()) <= p.max_points || p.max_points < 2) return out;
    tol *= 1.5;
  }
}

}  // namespace roadwork::pointcloud
