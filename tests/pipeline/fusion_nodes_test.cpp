// The fusion nodes as the runtime loads them from their plugin libraries, fed through the
// harness: ports, firing, stamps, options, errors, and the end-of-drive flush.
#include <gtest/gtest.h>

#include <roadwork/messages.h>
#include <roadwork/testing.h>
#include "level_camera.h"

using roadwork::ContourBox;
using roadwork::ContourBoxes;
using roadwork::from_seconds;
using roadwork::Packet;
using roadwork::Vec2;
using roadwork::testing::NodeRunner;

using roadwork::test_support::level_camera;

namespace {

roadwork::Odometry odom(double x, double speed) {
  roadwork::Odometry o;
  o.pose = roadwork::Pose2{x, 0.0, 0.0};
  o.speed = speed;
  return o;
}

roadwork::LidarObjects scan(std::initializer_list<std::pair<std::uint32_t, Vec2>> objects) {
  roadwork::LidarObjects s;
  for (const auto& [id, p] : objects) {
    roadwork::LidarObject o;
    o.id = id;
    o.contour = {p + Vec2(0, 0.15), p - Vec2(0, 0.15)};
    s.objects.push_back(o);
  }
  return s;
}

}  // namespace

TEST(ProjectorNode, OnePacketPerScanStampedWithTheLidarTimeAndMotionCompensated) {
  auto r = NodeRunner::from_type("projector.contour");
  // 10 m/s: odometry at 50 Hz, the image at 0.10 s, the scan at 0.16 s (the car moved 0.6 m).
  for (int i = 0; i <= 8; ++i) r.push("ODOM", from_seconds(0.02 * i), odom(0.2 * i, 10.0));
  r.push("INFO", from_seconds(0.10), level_camera());
  r.push("OBJECTS", from_seconds(0.16), scan({{4, Vec2(20.0, 2.0)}, {5, Vec2(-10.0, 2.0)}}));
  ASSERT_TRUE(r.run().is_ok());
  const auto out = r.outputs_as<ContourBoxes>("CONTOURS");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(r.outputs("CONTOURS")[0].timestamp(), from_seconds(0.16));
  const ContourBoxes& c = *out[0];
  EXPECT_EQ(c.camera_stamp, from_seconds(0.10));
  EXPECT_NEAR(c.vehicle_pose.x, 1.6, 1e-9);
  ASSERT_EQ(c.boxes.size(), 2u);  // every object, in view or not
  EXPECT_TRUE(c.boxes[0].in_image);
  EXPECT_FALSE(c.boxes[1].in_image);
  EXPECT_NEAR(c.boxes[0].contour_world[0].x(), 21.6, 1e-9);
  // Seen from the image-time pose (x = 1.0), the board's left end (21.6, 2.15) is 19.1 m in front
  // of the camera.
  EXPECT_NEAR(c.boxes[0].bottom_px[0].x(), 910.0 - 1580.0 * 2.15 / (21.6 - 1.0 - 1.5), 1e-6);
}

TEST(ProjectorNode, WithoutMotionCompensationProjectsTheScanAsMeasured) {
  auto r = NodeRunner::from_type("projector.contour", {{"compensate_motion", "false"}, {"assumed_height", "1.0"}});
  for (int i = 0; i <= 8; ++i) r.push("ODOM", from_seconds(0.02 * i), odom(0.2 * i, 10.0));
  r.push("INFO", from_seconds(0.10), level_camera());
  r.push("OBJECTS", from_seconds(0.16), scan({{4, Vec2(20.0, 2.0)}}));
  ASSERT_TRUE(r.run().is_ok());
  const auto out = r.outputs_as<ContourBoxes>("CONTOURS");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0]->boxes[0].bottom_px[0].x(), 910.0 - 1580.0 * 2.15 / 18.5, 1e-6);
  EXPECT_NEAR(out[0]->boxes[0].box.y0, 470.0 + 1580.0 * 0.4 / 18.5, 1e-6);
}

TEST(ProjectorNode, RejectsACameraWithoutFocalLength) {
  auto r = NodeRunner::from_type("projector.contour");
  roadwork::CameraInfo bad = level_camera();
  bad.fx = 0;
  r.push("INFO", from_seconds(0.1), bad);
  r.push("OBJECTS", from_seconds(0.2), scan({{1, Vec2(10, 0)}}));
  const auto st = r.run();
  EXPECT_FALSE(st.is_ok());
  EXPECT_NE(st.to_string().find("INFO"), std::string::npos) << st.to_string();
}

TEST(MatcherNodes, PaperAndHungarianEmitOnePacketPerFrame) {
  roadwork::Detections dets;
  roadwork::Detection d;
  d.class_id = roadwork::kPanelPassLeft;
  d.box = roadwork::Box{100, 100, 200, 300};
  dets.items = {d, d};
  ContourBoxes contours;
  ContourBox b;
  b.lidar_id = 3;
  b.in_image = true;
  b.distance = 20;
  b.box = roadwork::Box{100, 100, 200, 320};
  b.bottom_y = 320;
  contours.boxes = {b};
  for (const char* type : {"matcher.paper", "matcher.hungarian"}) {
    auto r = NodeRunner::from_type(type);
    r.push("DETECTIONS", from_seconds(1), dets);
    r.push("CONTOURS", from_seconds(1), contours);
    r.push("DETECTIONS", from_seconds(2), roadwork::Detections{});
    r.push("CONTOURS", from_seconds(2), contours);
    ASSERT_TRUE(r.run().is_ok()) << type;
    const auto out = r.outputs_as<roadwork::Matches>("MATCHES");
    ASSERT_EQ(out.size(), 2u) << type;  // an empty frame still gives a packet
    EXPECT_EQ(out[0]->items.size(), std::string(type) == "matcher.paper" ? 2u : 1u) << type;
    EXPECT_TRUE(out[1]->items.empty());
    // The matched packets travel with the matches: a consumer needs MATCHES alone.
    const roadwork::Match& m = out[0]->items[0];
    ASSERT_NE(out[0]->contour_of(m), nullptr) << type;
    EXPECT_EQ(out[0]->contour_of(m)->lidar_id, 3u) << type;
    ASSERT_NE(out[0]->detection_of(m), nullptr) << type;
    EXPECT_EQ(out[0]->detection_of(m)->class_id, roadwork::kPanelPassLeft) << type;
  }
}

TEST(MatcherNodes, IouKindOptionIsValidated) {
  auto r = NodeRunner::from_type("matcher.paper", {{"iou_kind", "diagonal"}});
  r.push("DETECTIONS", from_seconds(1), roadwork::Detections{});
  r.push("CONTOURS", from_seconds(1), ContourBoxes{});
  EXPECT_FALSE(r.run().is_ok());
}

TEST(TrackerNode, UsesTheOdometrySpeedForTheThreshold) {
  auto r = NodeRunner::from_type("tracker.speed_adaptive");
  ContourBoxes c;
  ContourBox b;
  b.lidar_id = 9;
  b.distance = 20;
  b.contour_world = {Vec2(20, 0)};
  c.boxes = {b};
  roadwork::Matches m;
  roadwork::Match x;
  x.lidar_id = 9;
  x.class_id = roadwork::kBarrier;
  x.box_index = 0;
  m.items = {x};
  r.push("ODOM", from_seconds(0.0), odom(0, 100 / 3.6));
  for (int i = 1; i <= 3; ++i) {
    r.push("MATCHES", from_seconds(0.1 * i), m);
    r.push("CONTOURS", from_seconds(0.1 * i), c);
  }
  ASSERT_TRUE(r.run().is_ok());
  const auto out = r.outputs_as<roadwork::TrackedObjects>("TRACKED");
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0]->threshold, 2);  // 100 km/h
  EXPECT_FALSE(out[0]->objects[0].confirmed);
  EXPECT_TRUE(out[1]->objects[0].confirmed);
}

TEST(AggregatorNodes, CloseFlushesOpenSitesAsEndOfDrive) {
  for (const char* type : {"aggregator.paper", "aggregator.curve_aware"}) {
    auto r = NodeRunner::from_type(type);
    roadwork::GeoOrigin origin;
    origin.latitude = 52.5;
    origin.longitude = 13.4;
    r.push("ORIGIN", 0, origin);
    for (int i = 1; i <= 20; ++i) {
      roadwork::TrackedObjects t;
      t.vehicle_pose = roadwork::Pose2{1.0 * i, 0, 0};
      for (std::uint32_t id : {1u, 2u}) {
        roadwork::TrackedObject o;
        o.lidar_id = id;
        o.class_id = roadwork::kPanelPassLeft;
        o.confirmed = true;
        o.detected_now = true;
        o.contour_world = {Vec2(30.0 + 10.0 * id, -3.0), Vec2(30.0 + 10.0 * id, -3.3)};
        t.objects.push_back(o);
      }
      r.push("TRACKED", from_seconds(0.1 * i), t);
    }
    ASSERT_TRUE(r.run(/*close=*/false).is_ok()) << type;
    EXPECT_EQ(r.outputs("ACTIVE").size(), 20u) << type;
    EXPECT_TRUE(r.outputs("FINISHED").empty()) << type;
    ASSERT_TRUE(r.run(/*close=*/true).is_ok()) << type;
    const auto fin = r.outputs_as<roadwork::Roadworks>("FINISHED");
    ASSERT_EQ(fin.size(), 1u) << type;
    ASSERT_EQ(fin[0]->sites.size(), 1u);
    const auto& site = fin[0]->sites[0];
    EXPECT_TRUE(site.finished);
    EXPECT_EQ(site.close_reason, "end_of_drive");
    EXPECT_TRUE(site.has_origin);
    EXPECT_EQ(site.objects.size(), 2u);
    EXPECT_EQ(r.outputs("FINISHED")[0].timestamp(), from_seconds(2.0));
  }
}
