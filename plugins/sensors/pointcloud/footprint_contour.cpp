#include "footprint_contour.h"

#include <algorithm>
#include <cmath>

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
  struct Sample { long bin; double range; double bearing; };
  std::vector<Sample> samples;
  samples.reserve(cluster.size());
  for (const Vec3& q : cluster) {
    const Vec2 d = q.head<2>() - p.sensor;
    const double r = d.norm();
    if (!(r > 0)) continue;
    const double a = std::remainder(std::atan2(d.y(), d.x()) - ref, 2 * M_PI);
    samples.push_back(Sample{static_cast<long>(std::floor(a / bin)), r, a});
  }
  if (samples.empty()) return {};
  // Bins in bearing order, each bin's samples by range.
  std::sort(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) {
    return a.bin != b.bin ? a.bin < b.bin : a.range < b.range;
  });
  auto at = [&](double bearing, double r) -> Vec2 {
    return p.sensor + r * Vec2(std::cos(bearing + ref), std::sin(bearing + ref));
  };
  Polyline chain;
  double first_bearing = 0, last_bearing = 0, first_range = 0, last_range = 0;
  for (std::size_t i = 0; i < samples.size();) {
    std::size_t j = i;
    while (j < samples.size() && samples[j].bin == samples[i].bin) ++j;
    // The front face: samples within front_depth_m of the bin's nearest (the first).
    std::size_t face_end = i;
    double lo = samples[i].bearing, hi = samples[i].bearing, bearing = 0;
    while (face_end < j && samples[face_end].range <= samples[i].range + p.front_depth_m) {
      const double b = samples[face_end].bearing;
      bearing += b;
      lo = std::min(lo, b);
      hi = std::max(hi, b);
      ++face_end;
    }
    const std::size_t n = face_end - i;
    const double r = samples[i + n / 2].range;  // median range of the face
    bearing /= static_cast<double>(n);
    if (chain.empty()) { first_bearing = lo; first_range = r; }
    last_bearing = hi;
    last_range = r;
    chain.push_back(at(bearing, r));
    i = j;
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
