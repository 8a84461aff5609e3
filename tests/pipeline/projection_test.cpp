// Contour projection: pixels against hand-computed values, boundary and near-plane clipping,
// motion compensation, pose history.
#include <gtest/gtest.h>

#include <cmath>

#include "contour_projection.h"
#include "pose_history.h"
#include "level_camera.h"

namespace proj = roadwork::projection;
using roadwork::Vec2;

// The level camera of level_camera.h: u = 910 - 1580 y / (x - 1.5), v = 470 + 1580 (1.4 - z) / (x - 1.5).
using roadwork::test_support::level_camera;

TEST(ContourProjection, PanelContourMatchesHandComputedPixels) {
  proj::ContourProjector p(level_camera(), proj::ProjectionParams{});
  roadwork::ContourBox box;
  p.project({Vec2(21.5, 2.0), Vec2(21.5, 1.7)}, &box);
  ASSERT_TRUE(box.in_image);
  EXPECT_FALSE(box.clipped);
  ASSERT_EQ(box.bottom_px.size(), 2u);
  ASSERT_EQ(box.top_px.size(), 2u);
  EXPECT_NEAR(box.bottom_px[0].x(), 752.0, 1e-9);
  EXPECT_NEAR(box.bottom_px[0].y(), 580.6, 1e-9);
  EXPECT_NEAR(box.bottom_px[1].x(), 775.7, 1e-9);
  EXPECT_NEAR(box.top_px[0].y(), 454.2, 1e-9);  // 1.60 m assumed height
  EXPECT_NEAR(box.box.x0, 752.0, 1e-9);
  EXPECT_NEAR(box.box.x1, 775.7, 1e-9);
  EXPECT_NEAR(box.box.y0, 454.2, 1e-9);
  EXPECT_NEAR(box.box.y1, 580.6, 1e-9);
  EXPECT_NEAR(box.bottom_y, 580.6, 1e-9);
}

TEST(ContourProjection, AssumedHeightMovesOnlyTheTopLine) {
  proj::ProjectionParams params;
  params.assumed_height = 1.0;
  proj::ContourProjector p(level_camera(), params);
  roadwork::ContourBox box;
  p.project({Vec2(21.5, 2.0)}, &box);
  ASSERT_TRUE(box.in_image);
  EXPECT_NEAR(box.box.y0, 470.0 + 1580.0 * 0.4 / 20.0, 1e-9);
  EXPECT_NEAR(box.box.y1, 580.6, 1e-9);
}

TEST(ContourProjection, BarrierLeavingTheViewEndsAtTheImageBoundary) {
  proj::ContourProjector p(level_camera(), proj::ProjectionParams{});
  roadwork::ContourBox box;
  // A barrier row 3 m to the right, from 30 m ahead to 5 m ahead: its near end is out of view.
  p.project({Vec2(30.0, -3.0), Vec2(5.0, -3.0)}, &box);
  ASSERT_TRUE(box.in_image);
  EXPECT_TRUE(box.clipped);
  ASSERT_EQ(box.bottom_px.size(), 2u);
  // The right image edge is x/z = 910/1580; the row crosses it at z = 3 * 1580 / 910.
  const double z = 3.0 * 1580.0 / 910.0;
  EXPECT_NEAR(box.bottom_px[1].x(), 1820.0, 1e-6);
  EXPECT_NEAR(box.bottom_px[1].y(), 470.0 + 1580.0 * 1.4 / z, 1e-6);
  EXPECT_NEAR(box.bottom_px[0].x(), 910.0 + 1580.0 * 3.0 / 28.5, 1e-9);
  EXPECT_NEAR(box.box.x1, 1820.0, 1e-6);
}

TEST(ContourProjection, ContourPassingBesideTheCarIsCutAtTheLeftEdge) {
  proj::ContourProjector p(level_camera(), proj::ProjectionParams{});
  roadwork::ContourBox box;
  // 10 m to the left, from behind the car to 20 m ahead: visible only where x - 1.5 >= 10 * 1580 / 910.
  p.project({Vec2(-5.0, 10.0), Vec2(20.0, 10.0)}, &box);
  ASSERT_TRUE(box.in_image);
  EXPECT_TRUE(box.clipped);
  ASSERT_EQ(box.bottom_px.size(), 2u);
  EXPECT_NEAR(box.bottom_px[0].x(), 0.0, 1e-6);
  EXPECT_NEAR(box.box.x0, 0.0, 1e-6);
  EXPECT_NEAR(box.bottom_px[1].x(), 910.0 - 1580.0 * 10.0 / 18.5, 1e-9);
}

TEST(ContourProjection, ObjectBehindTheCameraIsNotInTheImage) {
  proj::ContourProjector p(level_camera(), proj::ProjectionParams{});
  roadwork::ContourBox box;
  p.project({Vec2(-5.0, 1.0), Vec2(-3.0, 1.0)}, &box);
  EXPECT_FALSE(box.in_image);
  EXPECT_TRUE(box.clipped);
  EXPECT_FALSE(box.box.valid());
}

TEST(ContourProjection, NearPlaneCutsAContourRunningUnderTheCamera) {
  proj::ProjectionParams params;
  params.near_plane = 2.0;
  proj::ContourProjector p(level_camera(), params);
  roadwork::ContourBox box;
  // Straight ahead on the ground from 0.5 m to 3.5 m (camera depth -1 .. 2): the part nearer than
  // the near plane is cut, a point is interpolated at depth 2 (but below the image: also cut).
  p.project({Vec2(0.5, 0.0), Vec2(30.0, 0.0)}, &box);
  ASSERT_TRUE(box.in_image);
  EXPECT_TRUE(box.clipped);
  // The bottom image edge is y/z = 470/1580: the ground line enters the view at z = 1.4 * 1580 / 470.
  EXPECT_NEAR(box.box.y1, 940.0, 1e-6);
}

TEST(ContourProjection, ScanIsMotionCompensatedToTheImageTime) {
  proj::ContourProjector p(level_camera(), proj::ProjectionParams{});
  roadwork::LidarObjects scan;
  roadwork::LidarObject obj;
  obj.id = 7;
  obj.contour = {Vec2(20.5, 2.0)};
  scan.objects.push_back(obj);
  // The car moved 1 m forward between the image and the LiDAR scan.
  const roadwork::Pose2 at_lidar{1.0, 0.0, 0.0}, at_image{0.0, 0.0, 0.0};
  const auto comp = proj::project_scan(scan, at_lidar, at_image, &p, 123);
  ASSERT_EQ(comp.boxes.size(), 1u);
  const auto& b = comp.boxes[0];
  EXPECT_EQ(b.lidar_id, 7u);
  EXPECT_EQ(comp.camera_stamp, 123);
  EXPECT_NEAR(b.contour_world[0].x(), 21.5, 1e-12);
  EXPECT_NEAR(b.distance, std::hypot(20.5, 2.0), 1e-12);
  EXPECT_NEAR(b.bottom_px[0].x(), 752.0, 1e-9);  // as seen from the image-time pose
  const auto raw = proj::project_scan(scan, at_lidar, std::nullopt, &p, 123);
  EXPECT_NEAR(raw.boxes[0].bottom_px[0].x(), 910.0 - 1580.0 * 2.0 / 19.0, 1e-9);
  // Without a camera every object is still listed, out of the image.
  const auto blind = proj::project_scan(scan, at_lidar, std::nullopt, nullptr, 0);
  ASSERT_EQ(blind.boxes.size(), 1u);
  EXPECT_FALSE(blind.boxes[0].in_image);
}

TEST(PoseHistory, InterpolatesAndExtrapolatesWithinLimits) {
  proj::PoseHistory h(2.0, 0.25);
  EXPECT_FALSE(h.pose_at(0).has_value());
  h.add({0, roadwork::Pose2{0, 0, 0}, 10.0, 0.0});
  h.add({roadwork::from_seconds(0.1), roadwork::Pose2{1, 0, 0}, 10.0, 0.0});
  EXPECT_NEAR(h.pose_at(roadwork::from_seconds(0.05))->x, 0.5, 1e-12);
  EXPECT_NEAR(h.pose_at(roadwork::from_seconds(0.15))->x, 1.5, 1e-9);
  EXPECT_FALSE(h.pose_at(roadwork::from_seconds(1.0)).has_value());
  // Older samples leave the history.
  for (int i = 2; i < 100; ++i) h.add({roadwork::from_seconds(0.1 * i), roadwork::Pose2{1.0 * i, 0, 0}, 10.0, 0.0});
  EXPECT_LE(h.size(), 22u);
}

TEST(PoseHistory, YawInterpolationWrapsAroundPi) {
  proj::PoseHistory h;
  h.add({0, roadwork::Pose2{0, 0, 3.1}, 0.0, 0.0});
  h.add({100, roadwork::Pose2{0, 0, -3.1}, 0.0, 0.0});
  const double yaw = h.pose_at(50)->yaw;
  EXPECT_NEAR(std::cos(yaw), -1.0, 1e-6);
}

TEST(PoseHistory, PropagatesAlongAnArc) {
  const roadwork::Pose2 p = proj::propagate(roadwork::Pose2{0, 0, 0}, 1.0, 1.0, M_PI / 2);
  EXPECT_NEAR(p.x, 1.0, 1e-12);
  EXPECT_NEAR(p.y, 1.0, 1e-12);
  EXPECT_NEAR(p.yaw, M_PI / 2, 1e-12);
}
