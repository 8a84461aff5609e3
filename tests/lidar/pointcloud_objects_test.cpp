// Point clouds -> objects: the PCL segmentation on hand-made clouds (ground, two boxes, bad
// points), outlines of a known face, ids across scans, and the whole chain on simulated scans.
#include <gtest/gtest.h>

#include <roadwork/geometry.h>

#include <cmath>
#include <limits>
#include <map>
#include <cstdio>
#include <random>
#include <set>

#include "cloud_objects.h"
#include "roadwork_sim/spinning_lidar.h"
#include "roadwork_sim/trajectory.h"
#include "sim_test_util.h"

namespace roadwork::pointcloud {
namespace {

CloudPoint pt(double x, double y, double z) {
  CloudPoint p;
  p.x = static_cast<float>(x);
  p.y = static_cast<float>(y);
  p.z = static_cast<float>(z);
  return p;
}

// Ground on a 0.2 m grid out to 30 m, and the faces of two boxes standing on it.
std::vector<CloudPoint> two_boxes_on_the_ground() {
  std::vector<CloudPoint> c;
  for (double x = -30; x <= 30; x += 0.2)
    for (double y = -30; y <= 30; y += 0.2) c.push_back(pt(x, y, 0.01 * std::sin(x + y)));
  auto box = [&](double cx, double cy, double lx, double ly, double h) {
    for (double z = 0.05; z <= h; z += 0.05)
      for (double u = -0.5; u <= 0.5; u += 0.02) {
        c.push_back(pt(cx + u * lx, cy - 0.5 * ly, z));
        c.push_back(pt(cx + u * lx, cy + 0.5 * ly, z));
        c.push_back(pt(cx - 0.5 * lx, cy + u * ly, z));
        c.push_back(pt(cx + 0.5 * lx, cy + u * ly, z));
      }
  };
  box(10, -3, 1.0, 0.3, 1.0);
  box(20, 4, 4.5, 1.8, 1.5);
  return c;
}

TEST(CloudSegmentation, TwoBoxesOnTheGroundAreTwoClustersAndBadPointsAreCounted) {
  std::vector<CloudPoint> cloud = two_boxes_on_the_ground();
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  cloud.push_back(pt(nan, 1, 1));
  cloud.push_back(pt(1, inf, 1));
  cloud.push_back(pt(1, 1, -inf));
  SegmentParams p;
  p.sensor = Vec3(0, 0, 1.9);
  Segmentation seg;
  std::size_t dropped = 0;
  segment(cloud, p, &seg, &dropped);
  EXPECT_EQ(dropped, 3u);
  ASSERT_TRUE(seg.ground_found);
  EXPECT_NEAR(seg.ground.z(), 1.0, 1e-3);
  EXPECT_NEAR(seg.ground.w(), 0.0, 0.02);
  ASSERT_EQ(seg.clusters.size(), 2u);
  std::map<int, Vec2> centres;
  for (const auto& c : seg.clusters) {
    Vec2 m(0, 0);
    double top = 0;
    for (const Vec3& q : c) { m += q.head<2>(); top = std::max(top, q.z()); }
    m /= static_cast<double>(c.size());
    centres[m.x() < 15 ? 0 : 1] = m;
    EXPECT_GT(top, 0.9);  // heights above the ground plane
  }
  ASSERT_EQ(centres.size(), 2u) << "both clusters on one side";
  EXPECT_NEAR((centres[0] - Vec2(10, -3)).norm(), 0.0, 0.1);
  EXPECT_NEAR((centres[1] - Vec2(20, 4)).norm(), 0.0, 0.1);
}

TEST(CloudSegmentation, EmptyFlatAndDegenerateCloudsGiveNoObjectsAndNoCrash) {
  SegmentParams p;
  Segmentation seg;
  std::size_t dropped = 0;
  segment({}, p, &seg, &dropped);
  EXPECT_TRUE(seg.clusters.empty());
  std::vector<CloudPoint> flat;
  for (double x = 0; x < 20; x += 0.3)
    for (double y = -5; y < 5; y += 0.3) flat.push_back(pt(x, y, 0.0));
  segment(flat, p, &seg, &dropped);
  EXPECT_TRUE(seg.ground_found);
  EXPECT_TRUE(seg.clusters.empty());
  segment(std::vector<CloudPoint>(500, pt(5, 0, 1)), p, &seg, &dropped);  // one cell: below min_cluster_points
  EXPECT_TRUE(seg.clusters.empty());
  segment(std::vector<CloudPoint>(2, pt(5, 0, 1)), p, &seg, &dropped);    // too few for a plane
  EXPECT_FALSE(seg.ground_found);
  std::vector<CloudPoint> far = {pt(500, 0, 1), pt(501, 0, 1), pt(502, 0, 1)};
  segment(far, p, &seg, &dropped);
  EXPECT_EQ(seg.kept, 0u);
}

TEST(FootprintContour, AWallFaceComesOutStraightWithItsEndsAndTheNoiseAveraged) {
  // A face at x = 10 from y = -2 to 2, sampled every 0.2 degrees by 16 beams with 5 cm noise.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<Vec3> pts;
  const double step = 0.2 * M_PI / 180;
  for (double a = std::atan2(-2.0, 10.0) + step / 2; a < std::atan2(2.0, 10.0); a += step)
    for (int ring = 0; ring < 16; ++ring) {
      const double r = 10.0 / std::cos(a) + noise(rng);
      pts.emplace_back(r * std::cos(a), r * std::sin(a), 0.5 + 0.05 * ring);
    }
  ContourParams p;
  p.sensor = Vec2(0, 0);
  const Polyline c = footprint_contour(pts, p);
  ASSERT_GE(c.size(), 2u);
  EXPECT_LT(c.size(), 10u);  // simplified: a straight face needs few points
  for (const Vec2& v : c) EXPECT_NEAR(v.x(), 10.0, 0.04);
  EXPECT_NEAR(c.front().y(), -2.0, 0.03);
  EXPECT_NEAR(c.back().y(), 2.0, 0.03);
}

TEST(ClusterTracker, IdsFollowObjectsAsTheCarMovesAndALostObjectComesBackNew) {
  ClusterTracker tracker(TrackerParams{0.8, 2});
  const Polyline a_world = {Vec2(30, -3), Vec2(30, -2.7)}, b_world = {Vec2(40, 3), Vec2(44, 3)};
  std::uint32_t id_a = 0, id_b = 0;
  for (int k = 0; k < 10; ++k) {
    Pose2 pose;
    pose.x = 1.4 * k;  // 50 km/h at 10 Hz
    auto local = [&](const Polyline& w) {
      Polyline out;
      for (const Vec2& p : w) out.push_back(pose.to_vehicle(p));
      return out;
    };
    const auto ids = tracker.update({local(a_world), local(b_world)}, pose, 0.1);
    ASSERT_EQ(ids.size(), 2u);
    if (k == 0) { id_a = ids[0].id; id_b = ids[1].id; EXPECT_NE(id_a, id_b); }
    EXPECT_EQ(ids[0].id, id_a);
    EXPECT_EQ(ids[1].id, id_b);
    EXPECT_EQ(ids[0].age, static_cast<std::uint32_t>(k));
    EXPECT_LT(ids[0].velocity.norm(), 1e-9);  // static in the world
  }
  Pose2 pose;
  pose.x = 14;
  for (int k = 0; k < 3; ++k) tracker.update({}, pose, 0.1);  // gone for longer than coasting
  Polyline back;
  for (const Vec2& p : a_world) back.push_back(pose.to_vehicle(p));
  const auto ids = tracker.update({back}, pose, 0.1);
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_NE(ids[0].id, id_a);
  EXPECT_NE(ids[0].id, id_b);
}

// The whole chain on simulated 128-beam scans: a panel's outline spans what the beams hit of it
// (not a voxel less), and the
// parked car keeps its id all the way past it.
TEST(CloudObjects, SimulatedScansGivePanelsTheirWidthAndACarAStableId) {
  using namespace roadwork::sim;
  auto w = testing::world_from_text(testing::straight_road(
      "sites:\n  - name: s\n    objects:\n      - {class: panel_pass_left, s: 45, d: -4.0}\n"
      "distractors:\n  - {class: parked_car, s: 60, d: -6.0}\n"));
  ASSERT_TRUE(w);
  const WorldObject* panel = nullptr;
  const WorldObject* car = nullptr;
  for (const auto& o : w->objects) {
    if (o.kind == ObjectKind::kPanelPassLeft) panel = &o;
    if (o.kind == ObjectKind::kParkedCar) car = &o;
  }
  ASSERT_TRUE(panel && car);
  SpinningLidarParams lp;
  ASSERT_TRUE(SpinningLidarParams::preset("128", &lp));
  SpinningLidar lidar(*w, lp, 5);
  ObjectParams op;
  op.segment.sensor = lp.position;
  CloudObjects objects(op);
  const Trajectory t(w->route);
  std::map<std::uint32_t, int> car_ids;  // scans each id was on the car
  int car_scans = 0, panel_seen = 0;
  for (int k = 0; k < 45; ++k) {
    const Pose2 pose = t.at(0.1 * k).pose;
    const PointCloud cloud = lidar.scan(static_cast<std::uint32_t>(k), pose);
    const LidarObjects out = objects.process(cloud, pose, 0.1);
    std::set<std::uint32_t> car_in_scan;
    // What the beams hit of the panel above the ground threshold: the outline should span it.
    double hit_extent = 0;
    std::vector<Vec2> hits;
    for (size_t i = 0; i < cloud.points.size(); ++i)
      if (lidar.point_objects()[i] == panel->id && cloud.points[i].z > 0.2)
        hits.emplace_back(cloud.points[i].x, cloud.points[i].y);
    for (const Vec2& a : hits)
      for (const Vec2& b : hits) hit_extent = std::max(hit_extent, (a - b).norm());
    for (const LidarObject& o : out.objects) {
      const Vec2 world = pose.to_world(o.reference);
      if ((world - car->center).norm() < car->radius + 0.3 && o.reference.x() > 3.0) car_in_scan.insert(o.id);
      if ((world - panel->pose.position()).norm() < 0.5 && o.reference.x() > 5.0 && o.reference.x() < 40.0) {
        ++panel_seen;
        double extent = 0;
        for (const Vec2& a : o.contour)
          for (const Vec2& b : o.contour) extent = std::max(extent, (a - b).norm());
        // The edges lie, on average, half a step beyond the outermost beams that hit; the hits
        // also span the board's depth, the outline only its face.
        const double step = o.reference.norm() * lp.azimuth_step_deg * M_PI / 180.0;
        EXPECT_GE(extent, hit_extent - 0.06) << "at " << o.reference.x() << " m";
        EXPECT_LE(extent, hit_extent + step + 0.05) << "at " << o.reference.x() << " m";
        EXPECT_GT(extent, 0.2);
        EXPECT_EQ(o.classification, 1);  // unknown small
      }
    }
    if (!car_in_scan.empty()) ++car_scans;
    for (std::uint32_t id : car_in_scan) ++car_ids[id];
  }
  EXPECT_GT(panel_seen, 10);
  // Seen from behind, a car's bumper and cabin can be two clusters (the boot lid between them is
  // below every beam at range), as with an ECU; the main one keeps its id all the way.
  ASSERT_GT(car_scans, 30);
  int longest = 0;
  for (const auto& [id, n] : car_ids) longest = std::max(longest, n);
  EXPECT_GE(longest, car_scans * 9 / 10) << car_ids.size() << " ids on the car";
}

}  // namespace
}  // namespace roadwork::pointcloud
