// The LUX-ECU model: echoes on real surfaces only, contour noise statistics, occlusion, id
// stability and new ids after a loss, cones only near, abutting barriers fused.
#include <gtest/gtest.h>

#include <roadwork/geometry.h>

#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "roadwork_sim/lux_ecu.h"
#include "roadwork_sim/trajectory.h"
#include "roadwork_sim/truth.h"
#include "sim_test_util.h"

namespace roadwork::sim {
namespace {

using testing::straight_road;
using testing::world_from_text;

// Distance from p to the nearest boundary of any solid of object o.
double to_surface(const WorldObject& o, const Vec2& p) {
  double best = 1e18;
  for (const auto& s : o.model.solids) best = std::min(best, geometry::point_polyline_distance(p, [&] {
    Polyline ring = s.footprint;
    ring.push_back(ring.front());
    return ring;
  }()));
  return best;
}

// The reported object covering most of `o`: the largest extent of its clean contour points on
// `o` (index into the scan's objects), or -1. Sparse grazing echoes of a face may form small
// objects of their own.
int object_of(const LuxEcu& ecu, const LidarObjects& scan, const Pose2& pose, const WorldObject& o) {
  int best = -1;
  double best_extent = -1.0;
  for (size_t i = 0; i < scan.objects.size(); ++i) {
    std::vector<Vec2> on;
    for (const auto& p : ecu.clean_contours()[i])
      if (to_surface(o, pose.to_world(p)) < 1e-6) on.push_back(p);
    if (on.empty()) continue;
    double extent = 0.0;
    for (const auto& a : on)
      for (const auto& b : on) extent = std::max(extent, (a - b).norm());
    if (extent > best_extent) { best_extent = extent; best = static_cast<int>(i); }
  }
  return best;
}

TEST(LuxEcu, EchoesLieOnSolidsAboveTheGroundFilter) {
  auto w = world_from_text(straight_road(
      "sites:\n  - name: s\n    objects:\n      - {class: barrier, s: 40, d: -4.5}\n"
      "      - {class: panel_pass_left, s: 60, d: -4.5, light: true}\n      - {class: traffic_cone, s: 25, d: -4.0}\n"
      "distractors:\n  - {class: wall, from: 30, to: 90, d: -8.0}\n  - {class: parked_car, s: 80, d: -5.5}\n"));
  ASSERT_TRUE(w);
  LuxEcu ecu(*w, w->rig.ecu, 1);
  const Trajectory t(w->route);
  for (int n = 0; n < 30; n += 3) {
    const Pose2 pose = t.at(n / 12.5).pose;
    ecu.scan(static_cast<std::uint32_t>(n), pose);
    ASSERT_FALSE(ecu.echoes().empty());
    for (const auto& e : ecu.echoes()) {
      const WorldObject* o = w->object(e.object);
      ASSERT_TRUE(o);
      EXPECT_LT(to_surface(*o, e.world), 1e-6);
      EXPECT_GE(e.z, w->rig.ecu.ground_filter_m);  // ground echoes and feet are filtered
      EXPECT_LE(e.range, w->rig.lidar.range_m);
      EXPECT_NEAR((pose.to_world(e.vehicle) - e.world).norm(), 0.0, 1e-9);
    }
  }
}

TEST(LuxEcu, ContourNoiseHasZeroMeanAndTheConfiguredSd) {
  // Many small objects: every contour point is one noise sample per axis.
  auto w = world_from_text(straight_road(
      "distractors:\n  - {class: post, from: 20, to: 80, d: -5.0, spacing: 2}\n"
      "  - {class: bin, from: 20, to: 80, d: 3.5, spacing: 4}\n"));
  ASSERT_TRUE(w);
  for (double sd : {0.10, 0.05}) {
    EcuParams clean = w->rig.ecu, noisy = w->rig.ecu;
    clean.noise_m = 0.0;
    noisy.noise_m = sd;
    LuxEcu a(*w, clean, 7), b(*w, noisy, 7);
    const Trajectory t(w->route);
    double sum = 0, sum2 = 0;
    int n = 0;
    for (std::uint32_t k = 0; k < 40; ++k) {
      const Pose2 pose = t.at(k / 12.5).pose;
      const LidarObjects ca = a.scan(k, pose), cb = b.scan(k, pose);
      ASSERT_EQ(ca.objects.size(), cb.objects.size());  // noise never changes what is seen
      for (size_t i = 0; i < ca.objects.size(); ++i) {
        ASSERT_EQ(ca.objects[i].id, cb.objects[i].id);
        ASSERT_EQ(ca.objects[i].contour.size(), cb.objects[i].contour.size());
        for (size_t j = 0; j < ca.objects[i].contour.size(); ++j) {
          const Vec2 d = cb.objects[i].contour[j] - ca.objects[i].contour[j];
          for (double x : {d.x(), d.y()}) { sum += x; sum2 += x * x; ++n; }
        }
      }
    }
    ASSERT_GT(n, 3000);
    const double mean = sum / n, var = sum2 / n - mean * mean;
    EXPECT_NEAR(mean, 0.0, 4 * sd / std::sqrt(n)) << sd;
    EXPECT_NEAR(std::sqrt(var), sd, 0.04 * sd) << sd;
  }
}

TEST(LuxEcu, AnObjectBehindAnotherLosesItsHiddenPart) {
  // A parked van between the car's front scanners and a wall: the wall behind it gets no echoes
  // and its contour a gap, the van in front is seen whole. (A 1.45 m car would not do: the top
  // beams of the fan pass over it and reach the wall, as they should.)
  auto w = world_from_text(straight_road(
      "distractors:\n  - {class: wall, from: 20, to: 70, d: -9.0}\n  - {class: parked_car, s: 30, d: -5.0, height: 2.6}\n"));
  ASSERT_TRUE(w);
  const WorldObject* car = nullptr;
  for (const auto& o : w->objects) if (o.kind == ObjectKind::kParkedCar) car = &o;
  ASSERT_TRUE(car);
  LuxEcu ecu(*w, w->rig.ecu, 1);
  const Pose2 pose{0, 0, 0};
  const LidarObjects scan = ecu.scan(0, pose);
  // The car's shadow seen from the front-centre scanner.
  const Vec2 sensor = pose.to_world(w->rig.lidar.sensors[1].position.head<2>());
  double lo = 1e9, hi = -1e9;
  for (const auto& p : car->model.footprint) {
    const double a = std::atan2(p.y() - sensor.y(), p.x() - sensor.x());
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  int wall_in_shadow = 0, wall_outside = 0, car_echoes = 0;
  for (const auto& e : ecu.echoes()) {
    const WorldObject* o = w->object(e.object);
    if (o->kind == ObjectKind::kParkedCar) ++car_echoes;
    if (o->kind != ObjectKind::kWall) continue;
    // Every wall echo has a clear line of sight from its scanner.
    const Vec2 s = pose.to_world(w->rig.lidar.sensors[static_cast<size_t>(e.sensor)].position.head<2>());
    EXPECT_FALSE(segment_crosses_interior(s, e.world, car->model.footprint));
    if (e.sensor != 1) continue;
    const double a = std::atan2(e.world.y() - sensor.y(), e.world.x() - sensor.x());
    if (a > lo + 1e-3 && a < hi - 1e-3) ++wall_in_shadow; else ++wall_outside;
  }
  EXPECT_GT(car_echoes, 20);
  EXPECT_EQ(wall_in_shadow, 0);
  EXPECT_GT(wall_outside, 20);
  // The part of the wall's face that no scanner can see: neither echoes nor contour points there.
  const WorldObject* wall = nullptr;
  double hidden_lo = 1e9, hidden_hi = -1e9;
  for (double x = 20.0; x <= 70.0; x += 0.05) {
    const Vec2 q(x, -9.0 + 1.75 + 0.15 - 1e-3);  // wall face towards the road, in the local frame
    bool seen = false;
    for (const auto& s : w->rig.lidar.sensors)
      seen = seen || !segment_crosses_interior(pose.to_world(s.position.head<2>()), q, car->model.footprint);
    if (!seen) { hidden_lo = std::min(hidden_lo, x); hidden_hi = std::max(hidden_hi, x); }
  }
  ASSERT_GT(hidden_hi - hidden_lo, 2.0);
  for (const auto& e : ecu.echoes()) {
    if (w->object(e.object)->kind == ObjectKind::kWall) {
      EXPECT_FALSE(e.world.x() > hidden_lo + 0.05 && e.world.x() < hidden_hi - 0.05) << e.world.transpose();
    }
  }
  for (size_t i = 0; i < scan.objects.size(); ++i)
    for (const auto& p : ecu.clean_contours()[i]) {
      const Vec2 q = pose.to_world(p);
      if (q.y() < -7.0) {
        EXPECT_FALSE(q.x() > hidden_lo + 0.05 && q.x() < hidden_hi - 0.05) << q.transpose();
      }
    }
  (void)wall;
}

TEST(LuxEcu, IdsStayWhileTrackedAndChangeAfterALoss) {
  // A parked car on the verge (rear face at s = 107.75) behind a wall between it and the road
  // (s 84..105): from far the sight lines pass in front of the wall's start, from near behind its
  // end; in between all three forward scanners lose it (about 30..60 m ahead of the rear axle).
  auto w = world_from_text(straight_road(
      "distractors:\n  - {class: parked_car, s: 110, d: -8.0}\n  - {class: wall, from: 84, to: 105, d: -6.0, height: 2.5}\n",
      220.0));
  ASSERT_TRUE(w);
  const WorldObject* panel = nullptr;
  for (const auto& o : w->objects) if (o.kind == ObjectKind::kParkedCar) panel = &o;
  ASSERT_TRUE(panel);
  LuxEcu ecu(*w, w->rig.ecu, 1);
  const Trajectory t(w->route);
  std::vector<std::pair<double, std::uint32_t>> seen;  // (distance ahead, ECU id); id 0 = not seen
  for (std::uint32_t k = 0; k / 12.5 < t.duration(); ++k) {
    const Pose2 pose = t.at(k / 12.5).pose;
    if (pose.x > 105) break;
    const LidarObjects scan = ecu.scan(k, pose);
    const int i = object_of(ecu, scan, pose, *panel);
    seen.emplace_back(107.75 - pose.x, i >= 0 ? scan.objects[static_cast<size_t>(i)].id : 0);
  }
  // Tracked with one id on the approach, hidden, then back with a new id (once whole again: it
  // reappears in fragments that merge).
  std::set<std::uint32_t> before, after;
  int hidden = 0;
  for (const auto& [dist, id] : seen) {
    if (dist > 74 && dist < 100) { EXPECT_NE(id, 0u) << dist; before.insert(id); }
    if (dist > 34 && dist < 57) { EXPECT_EQ(id, 0u) << dist; ++hidden; }
    if (dist > 5 && dist < 22) { EXPECT_NE(id, 0u) << dist; after.insert(id); }
  }
  EXPECT_EQ(before.size(), 1u);
  EXPECT_EQ(after.size(), 1u);
  EXPECT_GT(hidden, w->rig.ecu.coast_scans + 1);  // lost for longer than the ECU coasts
  EXPECT_NE(*before.begin(), *after.begin());     // so it comes back with a new id
}

TEST(LuxEcu, ConesAreReportedOnlyNearPanelsFar) {
  auto w = world_from_text(straight_road(
      "sites:\n  - name: s\n    objects:\n      - {class: traffic_cone, s: 100, d: -4.3}\n"
      "      - {class: panel_pass_left, s: 100, d: -6.0}\n",
      200.0));
  ASSERT_TRUE(w);
  const WorldObject *cone = nullptr, *panel = nullptr;
  for (const auto& o : w->objects) {
    if (o.kind == ObjectKind::kTrafficCone) cone = &o;
    if (is_panel_kind(o.kind)) panel = &o;
  }
  LuxEcu ecu(*w, w->rig.ecu, 1);
  const Trajectory t(w->route);
  double cone_first = 0, panel_first = 0;
  for (std::uint32_t k = 0; k / 12.5 < t.duration(); ++k) {
    const Pose2 pose = t.at(k / 12.5).pose;
    if (pose.x > 95) break;
    const LidarObjects scan = ecu.scan(k, pose);
    const double d = (cone->center - pose.position()).norm();
    if (cone_first == 0 && object_of(ecu, scan, pose, *cone) >= 0) cone_first = d;
    if (panel_first == 0 && object_of(ecu, scan, pose, *panel) >= 0) panel_first = d;
  }
  EXPECT_GT(cone_first, 5.0);
  EXPECT_LE(cone_first, w->rig.ecu.small_object_range_m + 0.5);
  EXPECT_GT(panel_first, 60.0);
}

TEST(LuxEcu, AbuttingBarriersFuseIntoOneLongContour) {
  auto w = world_from_text(straight_road(
      "sites:\n  - name: s\n    objects: [{class: barrier, from: 40, to: 58.5, d: -8.0}]\n", 200.0));
  // Seen from a place where the front-right scanner covers the whole row densely.
  ASSERT_TRUE(w);
  int barriers = 0;
  for (const auto& o : w->objects) barriers += o.kind == ObjectKind::kBarrier;
  ASSERT_EQ(barriers, 10);
  LuxEcu ecu(*w, w->rig.ecu, 1);
  const Pose2 pose{35, 0, 0};
  const LidarObjects scan = ecu.scan(0, pose);
  int long_objects = 0;
  for (size_t i = 0; i < scan.objects.size(); ++i) {
    const auto& c = ecu.clean_contours()[i];
    if (c.size() >= 2 && (c.front() - c.back()).norm() > 15.0) ++long_objects;
  }
  EXPECT_EQ(long_objects, 1);
  EXPECT_EQ(scan.objects.size(), 1u);
  EXPECT_GT(scan.objects[0].size.x(), 15.0);
  EXPECT_EQ(scan.objects[0].classification, 2);  // unknown big
}

TEST(LuxEcu, SameSeedSameObjects) {
  Diagnostics diag;
  auto w = load_world(testing::source_path("scenarios/urban_lane_closure.yaml"), BuildOptions{}, diag);
  ASSERT_TRUE(w) << diag.to_string();
  LuxEcu a(*w, w->rig.ecu, w->seed), b(*w, w->rig.ecu, w->seed), c(*w, w->rig.ecu, w->seed + 1);
  const Trajectory t(w->route);
  bool differs = false;
  for (std::uint32_t k = 0; k < 60; k += 4) {
    const Pose2 pose = t.at(k / 12.5).pose;
    const auto sa = a.scan(k, pose), sb = b.scan(k, pose), sc = c.scan(k, pose);
    ASSERT_EQ(sa.objects.size(), sb.objects.size());
    for (size_t i = 0; i < sa.objects.size(); ++i) {
      ASSERT_EQ(sa.objects[i].id, sb.objects[i].id);
      ASSERT_EQ(sa.objects[i].contour.size(), sb.objects[i].contour.size());
      for (size_t j = 0; j < sa.objects[i].contour.size(); ++j)
        ASSERT_EQ(std::memcmp(sa.objects[i].contour[j].data(), sb.objects[i].contour[j].data(), 2 * sizeof(double)), 0);
      if (i < sc.objects.size() && sc.objects[i].contour.size() == sa.objects[i].contour.size())
        differs = differs || sc.objects[i].contour[0] != sa.objects[i].contour[0];
    }
  }
  EXPECT_TRUE(differs) << "another seed must draw other noise";
}

}  // namespace
}  // namespace roadwork::sim
