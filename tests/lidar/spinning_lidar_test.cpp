// The simulated spinning LiDAR: its presets, returns that lie on the world's solids or the ground,
// range noise with the configured spread, occlusion, and the per-point ring and time fields.
#include <gtest/gtest.h>

#include <roadwork/geometry.h>

#include <cmath>
#include <set>
#include <string>

#include "roadwork_sim/spinning_lidar.h"
#include "roadwork_sim/trajectory.h"
#include "sim_test_util.h"

namespace roadwork::sim {
namespace {

using testing::straight_road;
using testing::world_from_text;

const char* kSite =
    "sites:\n  - name: s\n    objects:\n      - {class: barrier, s: 40, d: -4.5}\n"
    "      - {class: panel_pass_left, s: 60, d: -4.5}\n      - {class: traffic_cone, s: 25, d: -4.0}\n"
    "distractors:\n  - {class: wall, from: 70, to: 120, d: -7.0}\n  - {class: parked_car, s: 95, d: -8.5}\n";

SpinningLidarParams preset(const char* name, double noise) {
  SpinningLidarParams p;
  EXPECT_TRUE(SpinningLidarParams::preset(name, &p));
  p.range_noise_m = noise;
  return p;
}

TEST(SpinningLidar, PresetsHaveTheirBeamsAndUnknownNamesAreRefused) {
  SpinningLidarParams p;
  ASSERT_TRUE(SpinningLidarParams::preset("64", &p));
  ASSERT_EQ(p.elevations_deg.size(), 64u);
  EXPECT_NEAR(p.elevations_deg.front(), -24.8, 1e-9);
  EXPECT_NEAR(p.elevations_deg.back(), 2.0, 1e-9);
  ASSERT_TRUE(SpinningLidarParams::preset("128", &p));
  ASSERT_EQ(p.elevations_deg.size(), 128u);
  EXPECT_NEAR(p.elevations_deg.front(), -25.0, 1e-9);
  EXPECT_NEAR(p.elevations_deg.back(), 15.0, 1e-9);
  int fine = 0;  // the 0.1-degree band around the horizon
  for (size_t i = 1; i < p.elevations_deg.size(); ++i) {
    EXPECT_GT(p.elevations_deg[i], p.elevations_deg[i - 1]);
    if (std::abs(p.elevations_deg[i] - p.elevations_deg[i - 1] - 0.1) < 1e-9) ++fine;
  }
  EXPECT_GE(fine, 63);
  EXPECT_DOUBLE_EQ(p.azimuth_step_deg, 0.2);
  EXPECT_FALSE(SpinningLidarParams::preset("32", &p));
}

TEST(SpinningLidar, ReturnsLieOnSolidsOrTheGroundWithinRange) {
  auto w = world_from_text(straight_road(kSite));
  ASSERT_TRUE(w);
  SpinningLidar lidar(*w, preset("64", 0.0), 3);
  const Trajectory t(w->route);
  const Pose2 pose = t.at(1.0).pose;
  const PointCloud cloud = lidar.scan(0, pose);
  ASSERT_EQ(cloud.points.size(), lidar.point_objects().size());
  EXPECT_EQ(cloud.rings, 64);
  int on_objects = 0, on_ground = 0;
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const CloudPoint& q = cloud.points[i];
    const Vec3 rel(q.x - 1.2, q.y, q.z - 1.9);
    EXPECT_LE(rel.norm(), 120.0 + 1e-3);
    const std::uint32_t id = lidar.point_objects()[i];
    if (id == 0) {
      EXPECT_NEAR(q.z, 0.0, 1e-4);
      ++on_ground;
      continue;
    }
    const WorldObject* o = w->object(id);
    ASSERT_TRUE(o);
    // On (or inside the top of) one of the object's solids, between its bottom and top.
    const Vec2 world = pose.to_world(Vec2(q.x, q.y));
    bool on = false;
    for (const auto& s : o->model.solids) {
      Polyline ring = s.footprint;
      ring.push_back(ring.front());
      const bool inside = geometry::point_in_polygon(world, s.footprint) ||
                          geometry::point_polyline_distance(world, ring) < 1e-3;
      if (inside && q.z >= s.z0 - 1e-3 && q.z <= s.z1 + 1e-3) on = true;
    }
    EXPECT_TRUE(on) << "point " << i << " of object " << id << " at " << world.transpose() << " z " << q.z;
    ++on_objects;
  }
  EXPECT_GT(on_objects, 100);
  EXPECT_GT(on_ground, 10000);
}

TEST(SpinningLidar, RangeNoiseHasTheConfiguredSpreadAndTheFieldsTheirRanges) {
  auto w = world_from_text(straight_road(kSite));
  ASSERT_TRUE(w);
  const Trajectory t(w->route);
  const Pose2 pose = t.at(2.0).pose;
  SpinningLidar clean(*w, preset("64", 0.0), 3), noisy(*w, preset("64", 0.05), 3);
  const PointCloud a = clean.scan(4, pose), b = noisy.scan(4, pose);
  ASSERT_EQ(a.points.size(), b.points.size());  // noise moves returns along their beams only
  double sum = 0, sum2 = 0;
  for (size_t i = 0; i < a.points.size(); ++i) {
    const CloudPoint& p = a.points[i];
    const CloudPoint& q = b.points[i];
    ASSERT_EQ(p.ring, q.ring);
    EXPECT_LT(p.ring, 64);
    EXPECT_GE(p.time, 0.0f);
    EXPECT_LT(p.time, 0.1f);
    const double rp = Vec3(p.x - 1.2, p.y, p.z - 1.9).norm(), rq = Vec3(q.x - 1.2, q.y, q.z - 1.9).norm();
    sum += rq - rp;
    sum2 += (rq - rp) * (rq - rp);
  }
  const double n = static_cast<double>(a.points.size());
  EXPECT_NEAR(sum / n, 0.0, 0.005);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.05, 0.005);
}

TEST(SpinningLidar, AWallHidesTheCarBehindIt) {
  auto w = world_from_text(straight_road(kSite));
  ASSERT_TRUE(w);
  std::uint32_t car = 0, wall = 0;
  for (const auto& o : w->objects) {
    if (o.kind == ObjectKind::kParkedCar) car = o.id;
    if (o.kind == ObjectKind::kWall) wall = o.id;
  }
  ASSERT_TRUE(car && wall);
  SpinningLidar lidar(*w, preset("128", 0.0), 3);
  const Trajectory t(w->route);
  const PointCloud cloud = lidar.scan(0, t.at(3.0).pose);
  std::set<std::uint32_t> seen(lidar.point_objects().begin(), lidar.point_objects().end());
  EXPECT_TRUE(seen.count(wall));
  EXPECT_FALSE(seen.count(car));  // 1.5 m behind a 2.2 m wall, below every beam that clears it
  // The control: without the wall the same scan sees the car.
  std::string open_site = kSite;
  open_site.replace(open_site.find("  - {class: wall, from: 70, to: 120, d: -7.0}\n"),
                    std::string("  - {class: wall, from: 70, to: 120, d: -7.0}\n").size(), "");
  auto open = world_from_text(straight_road(open_site));
  ASSERT_TRUE(open);
  std::uint32_t open_car = 0;
  for (const auto& o : open->objects)
    if (o.kind == ObjectKind::kParkedCar) open_car = o.id;
  SpinningLidar control(*open, preset("128", 0.0), 3);
  control.scan(0, Trajectory(open->route).at(3.0).pose);
  const std::set<std::uint32_t> seen_open(control.point_objects().begin(), control.point_objects().end());
  EXPECT_TRUE(seen_open.count(open_car));
}

}  // namespace
}  // namespace roadwork::sim
