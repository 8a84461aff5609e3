// Aggregation rules on hand-built drives: class-pair gaps, lateral gap, insertion order, first
// object trimming, split-merge, containment removal, 50 m close, end-of-drive flush, duplicate
// ids, averaging of noisy contours, ghosts, length and depth, flat memory, and the bend where the
// paper's rule merges across the road and the curve-aware rule does not.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <roadwork/geometry.h>

#include "roadwork_aggregator.h"
#include "synthetic_drive.h"

namespace agg = roadwork::aggregation;
using roadwork::Roadwork;
using roadwork::Roadworks;
using roadwork::Vec2;
using roadwork::testdrive::SyntheticDrive;
using roadwork::testdrive::WorldObject;

namespace {

struct Run {
  Roadworks active;                 // of the last firing
  std::vector<Roadwork> finished;   // everything finished so far
};

// The paper's outline rule, one point per later object (the tests of that rule use it; the
// default keeps every point).
agg::AggregatorParams last_points() {
  agg::AggregatorParams p;
  p.later_points = agg::LaterPoints::kLast;
  return p;
}

class Driver {
 public:
  explicit Driver(std::unique_ptr<agg::GroupingRule> rule, agg::AggregatorParams p = agg::AggregatorParams())
      : engine(p, std::move(rule)) {}
  static Driver paper(agg::AggregatorParams p = agg::AggregatorParams()) {
    return Driver(agg::make_paper_rule(p.gaps), p);
  }
  static Driver curve_aware(agg::AggregatorParams p = agg::AggregatorParams()) {
    return Driver(agg::make_curve_aware_rule(p.gaps, agg::CurveParams()), p);
  }

  // Drives from the current position to route position `to` at `speed` (10 Hz frames).
  Run& drive(SyntheticDrive& d, double to, double speed = 10.0, const roadwork::GeoOrigin* origin = nullptr) {
    const double step = speed * 0.1;
    while (s + step <= to + 1e-9) {
      const double prev_yaw = d.pose(s).yaw;
      s += step;
      t += roadwork::from_seconds(0.1);
      roadwork::Odometry odom;
      odom.pose = d.pose(s);
      odom.speed = speed;
      odom.yaw_rate = (odom.pose.yaw - prev_yaw) / 0.1;
      Roadworks active, finished;
      engine.update(t, d.frame(s, speed, odom.yaw_rate), &odom, origin, &active, &finished);
      run.active = std::move(active);
      for (auto& r : finished.sites) run.finished.push_back(std::move(r));
    }
    return run;
  }
  void end() {
    Roadworks finished;
    engine.finish_all(&finished);
    for (auto& r : finished.sites) run.finished.push_back(std::move(r));
  }

  agg::RoadworkAggregator engine;
  Run run;
  double s = 0.0;
  roadwork::Timestamp t = 0;
};

WorldObject panel(std::uint32_t id, double x, double y, double confirm_range = 40.0) {
  WorldObject o;
  o.id = id;
  o.class_id = roadwork::kPanelPassLeft;
  o.contour = SyntheticDrive::board(x, y);
  o.confirm_range = confirm_range;
  return o;
}

WorldObject barrier(std::uint32_t id, double x0, double x1, double y) {
  WorldObject o;
  o.id = id;
  o.class_id = roadwork::kBarrier;
  o.contour = SyntheticDrive::row(x0, x1, y);
  return o;
}

std::vector<std::uint32_t> ids(const Roadwork& r) {
  std::vector<std::uint32_t> v;
  for (const auto& o : r.objects)
    if (!o.ghost) v.push_back(o.lidar_id);
  return v;
}

size_t sites_after(SyntheticDrive& d, double to = 300.0) {
  Driver drv = Driver::paper();
  drv.drive(d, to);
  drv.end();
  return drv.run.finished.size();
}

}  // namespace

TEST(Aggregator, PanelsTenMetresApartFormOneSite) {
  SyntheticDrive d;
  for (int i = 0; i < 6; ++i) d.add(panel(10 + i, 100.0 + 10.0 * i, -3.0));
  Driver drv = Driver::paper();
  drv.drive(d, 120.0);
  ASSERT_EQ(drv.run.active.sites.size(), 1u);
  drv.drive(d, 300.0);
  ASSERT_EQ(drv.run.finished.size(), 1u);
  const Roadwork& r = drv.run.finished[0];
  EXPECT_EQ(ids(r), (std::vector<std::uint32_t>{10, 11, 12, 13, 14, 15}));
  EXPECT_EQ(r.class_counts[roadwork::kPanelPassLeft], 6);
  EXPECT_TRUE(r.finished);
  EXPECT_EQ(r.close_reason, "distance");
  EXPECT_TRUE(drv.run.active.sites.empty());
}

TEST(Aggregator, LongitudinalGapsDependOnTheClassPair) {
  {  // panel-panel: 12 m
    SyntheticDrive ok, split;
    ok.add(panel(1, 100, -3));
    ok.add(panel(2, 111.9, -3));
    split.add(panel(1, 100, -3));
    split.add(panel(2, 112.1, -3));
    EXPECT_EQ(sites_after(ok), 1u);
    EXPECT_EQ(sites_after(split), 2u);
  }
  {  // barrier-barrier: 2 m
    SyntheticDrive ok, split;
    ok.add(barrier(1, 100, 101.8, -3));
    ok.add(barrier(2, 103.7, 105.5, -3));
    split.add(barrier(1, 100, 101.8, -3));
    split.add(barrier(2, 103.9, 105.7, -3));
    EXPECT_EQ(sites_after(ok), 1u);
    EXPECT_EQ(sites_after(split), 2u);
  }
  {  // barrier-other: 6 m
    SyntheticDrive ok, split;
    ok.add(barrier(1, 100, 101.8, -3));
    ok.add(panel(2, 107.7, -3));
    split.add(barrier(1, 100, 101.8, -3));
    split.add(panel(2, 107.9, -3));
    EXPECT_EQ(sites_after(ok), 1u);
    EXPECT_EQ(sites_after(split), 2u);
  }
}

TEST(Aggregator, LateralGapIsOneAndAHalfMetres) {
  SyntheticDrive ok, split;
  // Boards are 0.3 m wide: centres 1.7 m apart laterally leave a 1.4 m gap.
  ok.add(panel(1, 100, -3));
  ok.add(panel(2, 105, -4.7));
  split.add(panel(1, 100, -3));
  split.add(panel(2, 105, -5.0));
  EXPECT_EQ(sites_after(ok), 1u);
  EXPECT_EQ(sites_after(split), 2u);
}

TEST(Aggregator, InsertsObjectsAtTheirPositionAlongTheDrive) {
  SyntheticDrive d;
  d.add(panel(3, 120, -3, 60.0));  // confirmed first
  d.add(panel(1, 100, -3, 15.0));  // confirmed last
  d.add(panel(2, 110, -3, 40.0));
  Driver drv = Driver::paper();
  drv.drive(d, 75.0);
  ASSERT_EQ(drv.run.active.sites.size(), 1u);
  EXPECT_EQ(ids(drv.run.active.sites[0]), (std::vector<std::uint32_t>{2, 3}));
  drv.drive(d, 90.0);
  ASSERT_EQ(drv.run.active.sites.size(), 1u);
  EXPECT_EQ(ids(drv.run.active.sites[0]), (std::vector<std::uint32_t>{1, 2, 3}));
}

TEST(Aggregator, NewFirstObjectKeepsItsFullContourAndTheOldFirstIsTrimmed) {
  SyntheticDrive d;
  d.add(panel(7, 110, -3, 50.0));
  d.add(panel(6, 100, -3, 10.0));
  Driver drv = Driver::paper(last_points());
  drv.drive(d, 80.0);
  ASSERT_EQ(drv.run.active.sites.size(), 1u);
  const auto& before = drv.run.active.sites[0].objects;
  ASSERT_EQ(before.size(), 1u);
  EXPECT_EQ(before[0].points_world.size(), 2u);  // the whole board
  drv.drive(d, 95.0);
  const auto& after = drv.run.active.sites[0].objects;
  ASSERT_GE(after.size(), 2u);
  EXPECT_EQ(after[0].lidar_id, 6u);
  EXPECT_EQ(after[0].points_world.size(), 2u);
  EXPECT_EQ(after[1].lidar_id, 7u);
  ASSERT_EQ(after[1].points_world.size(), 1u);
  // Its last point in driving order, on the traffic side.
  EXPECT_NEAR(after[1].points_world[0].y(), -2.85, 1e-9);
  // The outline is the first object's contour plus the later objects' points.
  EXPECT_EQ(drv.run.active.sites[0].outline_world.size(), 3u);
}

TEST(Aggregator, ASiteSplitInTwoIsMergedWhenTheObjectBetweenArrives) {
  SyntheticDrive d;
  d.add(panel(1, 100, -3, 60.0));
  d.add(panel(3, 120, -3, 60.0));
  d.add(panel(2, 110, -3, 5.0));  // confirmed only when the car is at 105
  Driver drv = Driver::paper();
  drv.drive(d, 90.0);
  ASSERT_EQ(drv.run.active.sites.size(), 2u);
  const std::uint64_t first_id = drv.run.active.sites[0].id;
  drv.drive(d, 106.0);
  ASSERT_EQ(drv.run.active.sites.size(), 1u);
  EXPECT_EQ(drv.run.active.sites[0].id, first_id);
  EXPECT_EQ(ids(drv.run.active.sites[0]), (std::vector<std::uint32_t>{1, 2, 3}));
  drv.drive(d, 300.0);
  EXPECT_EQ(drv.run.finished.size(), 1u);
}

TEST(Aggregator, ASiteInsideALargerOneIsRemoved) {
  SyntheticDrive d;
  std::uint32_t id = 1;
  // A barrier enclosure 30 m x 8 m of 2 m elements, and a cone in its middle, 4 m from the long
  // sides and 15 m from the short ones: too far from every barrier to join the site.
  for (double y = -2; y > -10; y -= 2) d.add([&] { auto b = barrier(id++, 0, 0, 0); b.contour = {Vec2(100, y), Vec2(100, y - 2)}; return b; }());
  for (double y = -2; y > -10; y -= 2) d.add([&] { auto b = barrier(id++, 0, 0, 0); b.contour = {Vec2(130, y), Vec2(130, y - 2)}; return b; }());
  for (double x = 100; x < 130; x += 2) {
    d.add(barrier(id++, x, x + 2, -2));
    d.add(barrier(id++, x, x + 2, -10));
  }
  WorldObject cone;
  cone.id = 999;
  cone.class_id = roadwork::kTrafficCone;
  cone.contour = {Vec2(115, -6.1), Vec2(115, -5.9)};
  cone.confirm_range = 5.0;
  d.add(cone);
  Driver drv = Driver::paper();
  drv.drive(d, 105.0);
  ASSERT_EQ(drv.run.active.sites.size(), 1u);
  drv.drive(d, 112.0);
  ASSERT_EQ(drv.run.active.sites.size(), 1u);  // the cone's site was created and removed
  for (const auto& o : drv.run.active.sites[0].objects) EXPECT_NE(o.lidar_id, 999u);
  drv.drive(d, 260.0);
  ASSERT_EQ(drv.run.finished.size(), 1u);
  EXPECT_EQ(drv.run.finished[0].class_counts[roadwork::kTrafficCone], 0);
  EXPECT_EQ(drv.run.finished[0].class_counts[roadwork::kBarrier], static_cast<int>(id - 1));
  // Without the rule the cone's site survives.
  agg::AggregatorParams keep;
  keep.remove_contained = false;
  Driver kept = Driver::paper(keep);
  kept.drive(d, 260.0);
  EXPECT_EQ(kept.run.finished.size(), 2u);
}

TEST(Aggregator, FinishesFiftyMetresAfterTheLastDetectedObject) {
  SyntheticDrive d;
  d.add(panel(1, 100, -3));
  d.add(panel(2, 110, -3));
  roadwork::GeoOrigin origin;
  origin.latitude = 52.5;
  origin.longitude = 13.3;
  Driver drv = Driver::paper();
  // The last panel is detected while more than 2 m ahead, the last time with the car at 107:
  // the site is finished 50 m later.
  drv.drive(d, 156.0, 10.0, &origin);
  EXPECT_TRUE(drv.run.finished.empty());
  EXPECT_EQ(drv.run.active.sites.size(), 1u);
  drv.drive(d, 157.0, 10.0, &origin);
  ASSERT_EQ(drv.run.finished.size(), 1u);
  EXPECT_TRUE(drv.run.active.sites.empty());
  const Roadwork& r = drv.run.finished[0];
  EXPECT_EQ(r.close_reason, "distance");
  EXPECT_TRUE(r.finished);
  EXPECT_TRUE(r.has_origin);
  EXPECT_DOUBLE_EQ(r.origin.latitude, 52.5);
  EXPECT_GT(r.first_seen, 0);
  EXPECT_GE(r.last_seen, r.first_seen);
}

TEST(Aggregator, EndOfDriveFlushesEveryOpenSite) {
  SyntheticDrive d;
  d.add(panel(1, 100, -3));
  d.add(panel(2, 140, -3));
  Driver drv = Driver::paper();
  drv.drive(d, 130.0);
  ASSERT_EQ(drv.run.active.sites.size(), 2u);
  EXPECT_TRUE(drv.run.finished.empty());
  drv.end();
  ASSERT_EQ(drv.run.finished.size(), 2u);
  for (const auto& r : drv.run.finished) {
    EXPECT_EQ(r.close_reason, "end_of_drive");
    EXPECT_TRUE(r.finished);
  }
}

TEST(Aggregator, AReappearingObjectWithANewIdIsNotCountedTwice) {
  SyntheticDrive d;
  WorldObject p = panel(5, 100, -3);
  p.id_after = 50;      // the ECU loses it and picks it up again under id 50 ...
  p.id_switch_s = 80.0; // ... when the car is 20 m away
  p.lidar_behind = 100.0;  // and keeps tracking it long after the site is finished
  d.add(p);
  d.add(panel(6, 110, -3));
  d.objects().back().lidar_behind = 100.0;
  Driver drv = Driver::paper();
  drv.drive(d, 95.0);
  ASSERT_EQ(drv.run.active.sites.size(), 1u);
  EXPECT_EQ(drv.run.active.sites[0].objects.size(), 2u);
  EXPECT_EQ(drv.run.active.sites[0].class_counts[roadwork::kPanelPassLeft], 2);
  drv.drive(d, 400.0);
  // Finished once; the ids the LiDAR still reports afterwards start nothing new.
  ASSERT_EQ(drv.run.finished.size(), 1u);
  EXPECT_EQ(drv.run.finished[0].class_counts[roadwork::kPanelPassLeft], 2);
}

TEST(Coverage, MarksTheCellsAContourPassesThrough) {
  agg::Coverage c(0.25);
  EXPECT_TRUE(c.empty());
  EXPECT_EQ(c.share_covered({Vec2(0, 0)}, 0.3), 0.0);
  // Two points 10 m apart: the segment between them is seen surface too.
  c.add({Vec2(0, 0), Vec2(10, 0)});
  EXPECT_GE(c.size(), 40u);
  EXPECT_DOUBLE_EQ(c.share_covered({Vec2(2, 0.1), Vec2(8, -0.1)}, 0.3), 1.0);
  EXPECT_DOUBLE_EQ(c.share_covered({Vec2(2, 2), Vec2(8, 2)}, 0.3), 0.0) << "2 m beside it";
  // Half of this contour lies on the seen cells.
  EXPECT_NEAR(c.share_covered({Vec2(5, 0), Vec2(15, 0)}, 0.3), 0.5, 0.06);
  agg::Coverage other(0.25);
  other.add({Vec2(5, 0), Vec2(15, 0)});
  EXPECT_NEAR(other.share_on(c, 0.3), 0.5, 0.06);
  other.absorb(c);
  EXPECT_DOUBLE_EQ(other.share_covered({Vec2(0, 0), Vec2(15, 0)}, 0.3), 1.0);
  // Memory bound: nothing new is marked beyond max_cells.
  agg::Coverage small(0.25, 10);
  small.add({Vec2(0, 0), Vec2(100, 0)});
  EXPECT_EQ(small.size(), 10u);
}

TEST(Aggregator, PiecesOfOneRowUnderSeveralIdsAreOneObject) {
  // The ECU reports a 50 m barrier row as two overlapping pieces under ids 1 and 2 (at speed its
  // ids come and go). Fused, they are one 50 m object of one roadwork; without fusion each piece
  // makes a 40 m roadwork of its own, lying on the other (the fragments seen at 100 km/h).
  {
    SyntheticDrive d;
    d.add(barrier(1, 100, 140, -3));
    d.add(barrier(2, 110, 150, -3));
    Driver drv = Driver::paper();
    drv.drive(d, 300.0);
    drv.end();
    ASSERT_EQ(drv.run.finished.size(), 1u);
    EXPECT_EQ(drv.run.finished[0].objects.size(), 1u);
    EXPECT_NEAR(drv.run.finished[0].length_m, 50.0, 0.1);
    EXPECT_EQ(drv.engine.stats().fused, 1u);
  }
  {
    SyntheticDrive d;
    d.add(barrier(1, 100, 140, -3));
    d.add(barrier(2, 110, 150, -3));
    agg::AggregatorParams p;
    p.fuse_pieces = false;
    Driver drv = Driver::paper(p);
    drv.drive(d, 300.0);
    drv.end();
    ASSERT_EQ(drv.run.finished.size(), 2u);
    for (const Roadwork& r : drv.run.finished) EXPECT_NEAR(r.length_m, 40.0, 0.1);
    EXPECT_EQ(drv.engine.stats().fused, 0u);
  }
}

TEST(Aggregator, PiecesOfDifferentClassesOrPlacesStayApart) {
  // A panel standing on a barrier row's cells is not a piece of it; nor is a row 2 m beside it.
  SyntheticDrive d;
  d.add(barrier(1, 100, 140, -3));
  d.add(panel(2, 125, -3));
  d.add(barrier(3, 100, 140, -5));
  Driver drv = Driver::paper();
  drv.drive(d, 300.0);
  drv.end();
  EXPECT_EQ(drv.engine.stats().fused, 0u);
  size_t objects = 0;
  for (const Roadwork& r : drv.run.finished) objects += ids(r).size();
  EXPECT_EQ(objects, 3u);
}

TEST(Aggregator, RepeatedObservationsAverageOutContourNoise) {
  SyntheticDrive d(roadwork::testdrive::straight_route, 0.10, 7);
  d.add(panel(1, 100, -3));
  d.add(panel(2, 110, -3));
  d.add(panel(3, 120, -3));
  Driver drv = Driver::paper();
  drv.drive(d, 300.0);
  ASSERT_EQ(drv.run.finished.size(), 1u);
  const Roadwork& r = drv.run.finished[0];
  // True start: board 1's traffic-side end; end: board 3's traffic-side end.
  EXPECT_LT((r.start_world - Vec2(100, -2.85)).norm(), 0.06);
  EXPECT_LT((r.end_world - Vec2(120, -2.85)).norm(), 0.06);
  EXPECT_NEAR(r.length_m, 20.0, 0.1);
}

TEST(Aggregator, LengthAndDepthFollowTheOutline) {
  SyntheticDrive d;
  for (int i = 0; i < 3; ++i) d.add(panel(1 + i, 100.0 + 10.0 * i, -3));
  Driver drv = Driver::paper(last_points());
  drv.drive(d, 300.0);
  ASSERT_EQ(drv.run.finished.size(), 1u);
  const Roadwork& r = drv.run.finished[0];
  // Outline: (100, -2.85), (100, -3.15), (110, -2.85), (120, -2.85).
  ASSERT_EQ(r.outline_world.size(), 4u);
  EXPECT_NEAR(r.length_m, 20.0, 1e-9);
  EXPECT_NEAR(r.depth_m, 0.3, 1e-9);
  const auto m = roadwork::geometry::measure_site(r.outline_world);
  EXPECT_DOUBLE_EQ(m.length, r.length_m);
  EXPECT_NEAR((r.start_world - Vec2(100, -2.85)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((r.end_world - Vec2(120, -2.85)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((r.far_corner_world - Vec2(100, -3.15)).norm(), 0.0, 1e-9);
  EXPECT_EQ(r.hull_world.size(), 3u);  // (110, -2.85) lies on the hull's edge
}

TEST(Aggregator, GhostsContinueASiteOutOfViewAndAreNeverMeasured) {
  SyntheticDrive d;
  for (int i = 0; i < 5; ++i) d.add(panel(1 + i, 100.0 + 10.0 * i, -3));
  Driver drv = Driver::paper(last_points());
  drv.drive(d, 130.0);
  ASSERT_EQ(drv.run.active.sites.size(), 1u);
  for (const auto& o : drv.run.active.sites[0].objects) EXPECT_FALSE(o.ghost);
  drv.drive(d, 139.0);  // the last panel (140) is 1 m ahead, 3 m to the side: out of view
  ASSERT_EQ(drv.run.active.sites.size(), 1u);
  const Roadwork& r = drv.run.active.sites[0];
  ASSERT_EQ(r.objects.size(), 6u);
  const auto& g = r.objects.back();
  EXPECT_TRUE(g.ghost);
  ASSERT_EQ(g.points_world.size(), 1u);
  EXPECT_GT(g.points_world[0].x(), 140.0);
  EXPECT_NEAR(g.points_world[0].y(), -2.85, 1e-6);  // the site's lateral offset
  EXPECT_EQ(r.class_counts[roadwork::kPanelPassLeft], 5);
  for (const Vec2& p : r.outline_world) EXPECT_LE(p.x(), 140.0 + 1e-9);
  drv.drive(d, 149.0);  // more than 12 m past the last object: no ghost any more
  ASSERT_EQ(drv.run.active.sites.size(), 1u);
  for (const auto& o : drv.run.active.sites[0].objects) EXPECT_FALSE(o.ghost);
}

TEST(Aggregator, MemoryStaysFlatOverALongDrive) {
  SyntheticDrive d;
  std::uint32_t id = 1;
  for (int site = 0; site < 120; ++site)
    for (int i = 0; i < 6; ++i) d.add(panel(id++, 100.0 + 400.0 * site + 10.0 * i, -3));
  Driver drv = Driver::paper();
  agg::AggregatorStats early, late;
  drv.drive(d, 100.0 + 400.0 * 10);
  early = drv.engine.stats();
  drv.drive(d, 100.0 + 400.0 * 115);
  late = drv.engine.stats();
  EXPECT_EQ(drv.run.finished.size(), 115u);
  EXPECT_LE(late.objects, early.objects + 6);
  EXPECT_LE(late.aliases, early.aliases + 6);
  EXPECT_LE(late.retired, early.retired + 12);
  EXPECT_LE(late.trail_points, early.trail_points + 400);
  EXPECT_LE(late.sites, 2u);
}

TEST(Aggregator, SameInputGivesTheSameOutput) {
  auto once = [] {
    SyntheticDrive d(roadwork::testdrive::straight_route, 0.1, 3);
    for (int i = 0; i < 8; ++i) d.add(panel(1 + i, 100.0 + 9.0 * i, -3.0 - 0.2 * i));
    Driver drv = Driver::paper();
    drv.drive(d, 300.0);
    return drv.run.finished;
  };
  const auto a = once(), b = once();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].outline_world.size(), b[i].outline_world.size());
    for (size_t k = 0; k < a[i].outline_world.size(); ++k) EXPECT_EQ(a[i].outline_world[k], b[i].outline_world[k]);
    EXPECT_EQ(a[i].length_m, b[i].length_m);
  }
}

namespace {

// A left bend of radius 50 m after 100 m of straight road: pass-left panels along the right edge
// (3 m right of the driven line), pass-right panels along the left edge (4 m left), staggered by
// 5 m. Seen along the vehicle's heading in the bend, a right-edge panel further on lines up with
// a left-edge panel nearer by: the paper's failure case.
SyntheticDrive bend_both_sides() {
  auto route = roadwork::testdrive::bend_route(100.0, 50.0);
  SyntheticDrive d(route);
  auto board_at = [&](double s, double offset) {
    const roadwork::Pose2 p = route(s);
    const Vec2 n(-std::sin(p.yaw), std::cos(p.yaw));
    const Vec2 c = p.position() + offset * n;
    return roadwork::Polyline{c + 0.15 * n, c - 0.15 * n};
  };
  for (int i = 0; i < 7; ++i) {
    WorldObject r, l;
    r.id = 1 + i;
    r.class_id = roadwork::kPanelPassLeft;
    r.contour = board_at(110.0 + 10.0 * i, -3.0);
    l.id = 101 + i;
    l.class_id = roadwork::kPanelPassRight;
    l.contour = board_at(115.0 + 10.0 * i, 4.0);
    d.add(r);
    d.add(l);
  }
  return d;
}

}  // namespace

bool mixes_sides(const Roadwork& r) {
  return r.class_counts[roadwork::kPanelPassLeft] > 0 && r.class_counts[roadwork::kPanelPassRight] > 0;
}

TEST(Aggregator, InABendThePaperRuleMergesAcrossTheRoadTheCurveAwareRuleDoesNot) {
  {
    SyntheticDrive d = bend_both_sides();
    Driver drv = Driver::paper();
    drv.drive(d, 300.0);
    drv.end();
    // Gaps taken along the vehicle's heading: panels across the road line up in the bend.
    size_t mixed = 0;
    for (const auto& r : drv.run.finished) mixed += mixes_sides(r);
    EXPECT_GE(mixed, 1u);
  }
  {
    SyntheticDrive d = bend_both_sides();
    Driver drv = Driver::curve_aware();
    drv.drive(d, 300.0);
    drv.end();
    ASSERT_EQ(drv.run.finished.size(), 2u);  // one site per side of the road
    for (const auto& r : drv.run.finished) {
      EXPECT_FALSE(mixes_sides(r));
      EXPECT_EQ(r.class_counts[roadwork::kPanelPassLeft] + r.class_counts[roadwork::kPanelPassRight], 7);
    }
  }
  {
    // The road frame alone (curvature from the yaw rate) already keeps the sides apart here.
    SyntheticDrive d = bend_both_sides();
    agg::CurveParams c;
    c.panel_direction = false;
    Driver drv(agg::make_curve_aware_rule(agg::GapParams(), c));
    drv.drive(d, 300.0);
    drv.end();
    EXPECT_EQ(drv.run.finished.size(), 2u);
    for (const auto& r : drv.run.finished) EXPECT_FALSE(mixes_sides(r));
  }
}

// The default outline keeps every averaged point of every object: both ends of a board that the
// paper's rule would reduce to its last point.
TEST(Aggregator, ByDefaultEveryObjectKeepsAllItsPoints) {
  SyntheticDrive d;
  for (int i = 0; i < 3; ++i) d.add(panel(1 + i, 100.0 + 10.0 * i, -3));
  Driver drv = Driver::paper();
  drv.drive(d, 300.0);
  ASSERT_EQ(drv.run.finished.size(), 1u);
  const Roadwork& r = drv.run.finished[0];
  ASSERT_EQ(r.objects.size(), 3u);
  for (const auto& o : r.objects) EXPECT_EQ(o.points_world.size(), 2u);
  EXPECT_EQ(r.outline_world.size(), 6u);
  EXPECT_NEAR(r.depth_m, 0.3, 1e-3);  // measured against the axis from the first to the farthest point
}

namespace {

// The site's hull, kept in a settled and a live part, must be the hull of its outline in every
// firing: as objects settle, are seen again after settling, and as two sites merge.
TEST(Aggregator, TheKeptHullIsTheHullOfTheOutlineInEveryFiring) {
  SyntheticDrive d(roadwork::testdrive::straight_route, 0.10, 13);
  std::uint32_t id = 1;
  for (double x = 100; x <= 180; x += 10) d.add(panel(id++, x, -3));
  d.add(barrier(id++, 185, 200, -3.5));
  for (double x = 230; x <= 260; x += 10) d.add(panel(id++, x, -3));  // merges once 210-220 fill in
  d.add(panel(id++, 210, -3));
  d.add(panel(id++, 220, -3));
  Driver drv = Driver::paper();
  size_t checked = 0;
  for (double to = 60; to <= 400; to += 1.0) {
    drv.drive(d, to);
    for (const Roadwork& r : drv.run.active.sites) {
      const roadwork::Polyline want = roadwork::geometry::convex_hull(r.outline_world);
      ASSERT_EQ(r.hull_world.size(), want.size()) << "site " << r.id << " at s = " << to;
      for (size_t i = 0; i < want.size(); ++i) EXPECT_LT((r.hull_world[i] - want[i]).norm(), 1e-9);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100u);
}

}  // namespace
