#include "roadwork_sim/spinning_lidar.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "roadwork_sim/random.h"
#include "roadwork_sim/raycast.h"

namespace roadwork::sim {

bool SpinningLidarParams::preset(const std::string& name, SpinningLidarParams* out) {
  SpinningLidarParams p;
  p.elevations_deg.clear();
  if (name == "64") {
    for (int i = 0; i < 64; ++i) p.elevations_deg.push_back(-24.8 + i * (26.8 / 63.0));
    p.azimuth_step_deg = 0.2;
    p.range_m = 120.0;
  } else if (name == "128") {
    // 40 beams from -25 to -4.1 degrees, 64 beams at 0.1 degrees from -4 to +2.3, 24 beams up
    // to +15 degrees: fine where objects at range sit, coarse at the ground and the sky.
    for (int i = 0; i < 40; ++i) p.elevations_deg.push_back(-25.0 + i * (20.9 / 39.0));
    for (int i = 0; i < 64; ++i) p.elevations_deg.push_back(-4.0 + i * 0.1);
    for (int i = 1; i <= 24; ++i) p.elevations_deg.push_back(2.3 + i * (12.7 / 24.0));
    p.azimuth_step_deg = 0.2;
    p.range_m = 245.0;
  } else {
    return false;
  }
  *out = p;
  return true;
}

SpinningLidar::SpinningLidar(const World& world, SpinningLidarParams params, std::uint64_t seed)
    : world_(world), p_(std::move(params)), seed_(seed) {
  std::sort(p_.elevations_deg.begin(), p_.elevations_deg.end());
  for (double e : p_.elevations_deg) tan_el_.push_back(std::tan(e * kDegToRad));
}

PointCloud SpinningLidar::scan(std::uint32_t n, const Pose2& pose) {
  const double step = p_.azimuth_step_deg * kDegToRad;
  const int columns = std::max(1, static_cast<int>(std::lround(360.0 / p_.azimuth_step_deg)));
  const double mount_yaw = p_.yaw_deg * kDegToRad;
  const Vec2 o = pose.to_world(p_.position.head<2>());
  const double h = p_.position.z();
  const double axis = pose.yaw + mount_yaw;
  // Horizontal reach: the longest ground distance any beam can have within the slant range.
  const double reach = p_.range_m;

  columns_.resize(static_cast<size_t>(columns));
  for (auto& c : columns_) c.clear();
  world_.objects_near(o, reach, &near_);
  for (int oi : near_) {
    const WorldObject& obj = world_.objects[static_cast<size_t>(oi)];
    if ((obj.center - o).norm() - obj.radius > reach) continue;
    for (const auto& solid : obj.model.solids) {
      if (geometry::point_in_polygon(o, solid.footprint)) continue;
      double lo, hi;
      bearing_span(o, axis, solid.footprint, &lo, &hi);
      // Column j looks along axis + j * step, j in [0, columns): bearings wrap once around.
      for (double shift : {0.0, 2 * M_PI}) {
        const int j0 = std::max(0, static_cast<int>(std::ceil((lo + shift) / step - 1e-9)));
        const int j1 = std::min(columns - 1, static_cast<int>(std::floor((hi + shift) / step + 1e-9)));
        for (int j = j0; j <= j1; ++j) {
          const double phi = axis + j * step;
          const Vec2 dir(std::cos(phi), std::sin(phi));
          double t_in, t_out;
          if (ray_polygon(o, dir, solid.footprint, &t_in, &t_out) && t_in <= reach)
            columns_[static_cast<size_t>(j)].push_back(Hit{t_in, t_out, solid.z0, solid.z1, obj.id});
        }
      }
    }
  }

  PointCloud cloud;
  cloud.scan_number = n;
  cloud.rings = static_cast<std::uint16_t>(tan_el_.size());
  objects_.clear();
  Rng rng(seed_, Stream::kPointCloud, n);
  const double period = 1.0 / p_.rate_hz;
  for (int j = 0; j < columns; ++j) {
    auto& hits = columns_[static_cast<size_t>(j)];
    std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.t_in < b.t_in; });
    const double alpha = mount_yaw + j * step;  // azimuth in the vehicle frame
    const double ca = std::cos(alpha), sa = std::sin(alpha);
    for (size_t ring = 0; ring < tan_el_.size(); ++ring) {
      const double te = tan_el_[ring];
      // The ground first (a beam below the horizon meets it), then the nearest solid face or top.
      double best = te < 0 ? -h / te : std::numeric_limits<double>::infinity();
      std::uint32_t best_obj = 0;
      for (const Hit& hit : hits) {
        if (hit.t_in >= best) break;
        double lo = hit.t_in, hi = std::min(hit.t_out, best);
        // z0 <= h + t te <= z1 over t in [lo, hi].
        if (std::abs(te) < 1e-12) {
          if (h < hit.z0 || h > hit.z1) continue;
        } else {
          const double ta = (hit.z0 - h) / te, tb = (hit.z1 - h) / te;
          lo = std::max(lo, std::min(ta, tb));
          hi = std::min(hi, std::max(ta, tb));
        }
        if (lo > hi) continue;
        best = lo;
        best_obj = hit.object;
      }
      if (!std::isfinite(best)) continue;
      const double slant = best * std::sqrt(1.0 + te * te);
      if (slant > p_.range_m) continue;
      const double r = std::max(0.0, slant + rng.normal(0.0, p_.range_noise_m));
      const double cos_e = 1.0 / std::sqrt(1.0 + te * te), sin_e = te * cos_e;
      CloudPoint pt;
      pt.x = static_cast<float>(p_.position.x() + r * cos_e * ca);
      pt.y = static_cast<float>(p_.position.y() + r * cos_e * sa);
      pt.z = static_cast<float>(h + r * sin_e);
      pt.intensity = best_obj ? 0.5f : 0.1f;
      pt.ring = static_cast<std::uint16_t>(ring);
      pt.time = static_cast<float>(period * j / columns);
      cloud.points.push_back(pt);
      objects_.push_back(best_obj);
    }
  }
  return cloud;
}

}  // namespace roadwork::sim
