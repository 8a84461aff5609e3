// Road geometry, ego motion, and the camera projection against hand-computed pixels.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>

#include "roadwork_sim/renderer.h"
#include "roadwork_sim/trajectory.h"
#include "sim_test_util.h"

namespace roadwork::sim {
namespace {

TEST(Path, StraightAndArcPoses) {
  // 100 m east, then a quarter circle of radius 50 to the left: ends heading north.
  const Path p(Pose2{0, 0, 0}, {{100.0, 0.0}, {M_PI / 2 * 50.0, 1.0 / 50.0}});
  EXPECT_NEAR(p.length(), 100 + 25 * M_PI, 1e-9);
  const Pose2 end = p.pose(p.length());
  EXPECT_NEAR(end.x, 150.0, 1e-9);
  EXPECT_NEAR(end.y, 50.0, 1e-9);
  EXPECT_NEAR(end.yaw, M_PI / 2, 1e-12);
  // Left offset of 2 m: the point on the arc's inside, 48 m from the centre (100, 50).
  const Vec2 q = p.point(100 + 25 * M_PI / 2, 2.0);
  EXPECT_NEAR((q - Vec2(100, 50)).norm(), 48.0, 1e-9);
}

TEST(Path, OffsetPathsAndProjection) {
  const Path p(Pose2{0, 0, 0}, {{50.0, 0.0}, {40.0, -1.0 / 30.0}, {20.0, 0.0}});
  const Path inner = p.offset(-3.0);  // right of a right turn: the inside
  EXPECT_NEAR(inner.length(), 50 + 40 * (1 - 3.0 / 30.0) + 20, 1e-9);
  for (double s : {10.0, 60.0, 85.0, 105.0}) {
    const double u = p.offset_station(s, -3.0);
    EXPECT_NEAR((inner.point(u) - p.point(s, -3.0)).norm(), 0.0, 1e-9) << s;
    double ps, pd;
    p.project(p.point(s, -3.0), &ps, &pd);
    EXPECT_NEAR(ps, s, 1e-9);
    EXPECT_NEAR(pd, -3.0, 1e-9);
  }
}

TEST(Path, ClosedLoop) {
  std::vector<PathPiece> ring;
  for (int i = 0; i < 4; ++i) {
    ring.push_back({100.0, 0.0});
    ring.push_back({M_PI / 2 * 40.0, 1.0 / 40.0});
  }
  EXPECT_TRUE(Path(Pose2{3, 4, 0.5}, ring).closed());
  ring.pop_back();
  EXPECT_FALSE(Path(Pose2{3, 4, 0.5}, ring).closed());
}

TEST(Trajectory, SpeedProfileIntegratesExactly) {
  auto w = testing::world_from_text(
      "name: t\nrig: {preset: madeingermany}\nroads: [{id: r, lanes_right: 1, lanes_left: 0, segments: [{straight: 300}]}]\n"
      "route: {road: r, lane: 1, from: 0, to: 200, speed_kmh: [[0, 36], [100, 72]]}\n");
  ASSERT_TRUE(w);
  const Trajectory t(w->route);
  // v = 10 m/s at 0 rising linearly in distance to 20 m/s at 100 m, then constant.
  const double t100 = 100.0 * std::log(2.0) / 10.0;
  EXPECT_NEAR(t.time_at(100.0), t100, 1e-9);
  EXPECT_NEAR(t.duration(), t100 + 100.0 / 20.0, 1e-9);
  EXPECT_NEAR(t.at(t100).speed, 20.0, 1e-9);
  EXPECT_NEAR(t.at(t100).pose.x, 100.0, 1e-6);
  EXPECT_NEAR(t.at(0.0).pose.x, 0.0, 1e-12);  // the drive starts at the local origin
  EXPECT_NEAR(t.at(0.0).pose.y, 0.0, 1e-12);
}

TEST(Trajectory, YawRateInBends) {
  auto w = testing::world_from_text(
      "name: t\nrig: {preset: madeingermany}\nroads: [{id: r, lanes_right: 1, lanes_left: 0, lane_width: 4, "
      "segments: [{straight: 50}, {arc: {radius: 100, angle_deg: 90, turn: left}}]}]\n"
      "route: {road: r, lane: 1, from: 0, speed_kmh: 54}\n");
  ASSERT_TRUE(w);
  const Trajectory t(w->route);
  // Lane centre 2 m right of the reference line: radius 102 m at 15 m/s.
  const EgoState s = t.at(t.time_at(100.0));
  EXPECT_NEAR(s.yaw_rate, 15.0 / 102.0, 1e-9);
  EXPECT_NEAR(t.at(1.0).yaw_rate, 0.0, 1e-12);
}

// Hand computation for the default rig: camera at (1.60, 0, 1.40) in the vehicle frame, optical
// axis pitched 2 deg down, fx = fy = 1580, (cx, cy) = (910, 470). A point (X, Y, Z) relative to
// the camera (x forward, y left, z up) lands at
//   x_c = -Y,  y_c = -X sin p - Z cos p,  z_c = X cos p - Z sin p,
//   u = cx + fx x_c / z_c,  v = cy + fy y_c / z_c.
Vec2 hand_pixel(const Vec3& vehicle_point) {
  const double p = 2.0 * M_PI / 180.0;
  const Vec3 d = vehicle_point - Vec3(1.60, 0.0, 1.40);
  const double xc = -d.y(), yc = -d.x() * std::sin(p) - d.z() * std::cos(p), zc = d.x() * std::cos(p) - d.z() * std::sin(p);
  return Vec2(910.0 + 1580.0 * xc / zc, 470.0 + 1580.0 * yc / zc);
}

TEST(Projection, KnownPointsMatchHandComputedPixels) {
  const CameraModel cam(camera_info(default_rig(), false));
  // 20 m ahead at camera height: on the centre column, 1580 tan(2 deg) = 55.17 px above cy.
  const auto a = cam.project(Vec3(21.6, 0.0, 1.4));
  ASSERT_TRUE(a);
  EXPECT_NEAR(a->x(), 910.0, 1e-9);
  EXPECT_NEAR(a->y(), 414.826, 1e-3);
  // 3 m to the right at the same range: u = 910 + 1580 * 3 / (20 cos 2 deg) = 1147.14.
  const auto b = cam.project(Vec3(21.6, -3.0, 1.4));
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->x(), 1147.144, 1e-3);
  // The ground 20 m ahead of the camera.
  const auto c = cam.project(Vec3(21.6, 0.0, 0.0));
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->y(), 525.290, 1e-3);  // 470 + 1580 * 0.701157 / 20.036675
  for (const Vec3& p : {Vec3(12.0, 2.5, 0.3), Vec3(45.0, -6.0, 1.2), Vec3(8.0, 1.0, 2.5)}) {
    const auto q = cam.project(p);
    ASSERT_TRUE(q);
    EXPECT_NEAR((*q - hand_pixel(p)).norm(), 0.0, 1e-9);
  }
}

TEST(Projection, RendererDrawsAnObjectWhereTheCameraModelPutsIt) {
  // A bollard 20 m ahead of the camera and 3 m right; the ego stands at the origin, yaw 0.
  auto w = testing::world_from_text(testing::straight_road("distractors:\n  - {class: post, s: 21.6, d: -4.75}\n"));
  ASSERT_TRUE(w);
  const auto& post = w->objects.front();
  ASSERT_EQ(post.kind, ObjectKind::kPost);
  ASSERT_NEAR(post.pose.x, 21.6, 1e-9);
  ASSERT_NEAR(post.pose.y, -3.0, 1e-9);
  for (bool distortion : {false, true}) {
    RenderOptions ro;
    ro.distortion = distortion;
    Renderer r(*w, ro);
    cv::Mat img;
    TruthBoxes truth;
    r.render(Pose2{0, 0, 0}, 0.0, 0, &img, &truth);
    ASSERT_EQ(truth.items.size(), 1u);
    // Expected box: the 8 corners of the 0.12 x 0.12 x 1.0 m bollard through the camera model.
    Box expect{1e9, 1e9, -1e9, -1e9};
    for (double dx : {-0.06, 0.06})
      for (double dy : {-0.06, 0.06})
        for (double z : {0.0, 1.0}) {
          const Vec2 q = *r.model().project(Vec3(21.6 + dx, -3.0 + dy, z));
          if (!distortion) {
            EXPECT_NEAR((q - hand_pixel(Vec3(21.6 + dx, -3.0 + dy, z))).norm(), 0.0, 1e-9);
          }
          expect.x0 = std::min(expect.x0, q.x());
          expect.y0 = std::min(expect.y0, q.y());
          expect.x1 = std::max(expect.x1, q.x());
          expect.y1 = std::max(expect.y1, q.y());
        }
    const Box& got = truth.items[0].box;
    const double tol = distortion ? 0.5 : 1e-6;
    EXPECT_NEAR(got.x0, expect.x0, tol) << distortion;
    EXPECT_NEAR(got.y0, expect.y0, tol);
    EXPECT_NEAR(got.x1, expect.x1, tol);
    EXPECT_NEAR(got.y1, expect.y1, tol);
    EXPECT_NEAR(truth.items[0].visible_fraction, 1.0, 0.02);
    // Closest point: the front face corner at the top (1.0 m), the camera at 1.4 m.
    EXPECT_NEAR(truth.items[0].distance, std::sqrt(19.94 * 19.94 + 2.94 * 2.94 + 0.4 * 0.4), 1e-6);
    // Pixels: the bollard's lower red band at its centre; sky well above it.
    const Vec2 band = *r.model().project(Vec3(21.54, -3.0, 0.1));
    const cv::Vec3b c = img.at<cv::Vec3b>(static_cast<int>(band.y()), static_cast<int>(band.x()));
    EXPECT_GT(c[2], 90);
    EXPECT_GT(c[2], 2 * c[1]) << "expected red at the bollard's foot band";
    const cv::Vec3b sky = img.at<cv::Vec3b>(20, static_cast<int>(band.x()));
    EXPECT_GT(sky[0], sky[2]) << "expected blue sky at the top";
  }
}

}  // namespace
}  // namespace roadwork::sim
