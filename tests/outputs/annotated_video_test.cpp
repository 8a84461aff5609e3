// Annotated output: ground projection and clipping, drawing of the layers, the AVI file.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include "annotate.h"
#include "annotated_video_file.h"
#include "ground_projection.h"
#include "test_dir.h"
#include "level_camera.h"

using outputs_test::TempDir;
using roadwork::Vec2;
using namespace roadwork::outputs;

using roadwork::test_support::level_camera;

namespace {

roadwork::Roadworks one_site(bool with_ghost) {
  roadwork::Roadworks r;
  roadwork::Roadwork rw;
  rw.id = 1;
  rw.hull_world = {{15, -2}, {25, -2}, {25, 2}, {15, 2}};
  rw.outline_world = rw.hull_world;
  rw.length_m = 10;
  rw.depth_m = 4;
  roadwork::RoadworkObject a;
  a.class_id = roadwork::kPanelPassLeft;
  a.points_world = {{15, 2}};
  rw.objects.push_back(a);
  if (with_ghost) {
    roadwork::RoadworkObject g;
    g.ghost = true;
    g.points_world = {{30, 2}};
    rw.objects.push_back(g);
  }
  r.sites.push_back(rw);
  return r;
}

}  // namespace

TEST(GroundProjection, GroundPointLandsOnTheHandComputedPixel) {
  const roadwork::CameraModel cam(level_camera());
  const GroundProjector proj(cam, roadwork::Pose2{});
  Vec2 px;
  // 20 m ahead on the ground: 18.5 m in front of the camera, 1.4 m below it.
  ASSERT_TRUE(proj.point({20, 0}, &px));
  EXPECT_NEAR(px.x(), 910.0, 1e-9);
  EXPECT_NEAR(px.y(), 470.0 + 1580.0 * 1.4 / 18.5, 1e-9);
  // The pose moves the world: with the car at (10, 0) heading north, (10, 20) is straight ahead.
  const GroundProjector turned(cam, roadwork::Pose2{10.0, 0.0, M_PI / 2});
  ASSERT_TRUE(turned.point({10, 20}, &px));
  EXPECT_NEAR(px.x(), 910.0, 1e-6);
  EXPECT_FALSE(proj.point({-5, 0}, &px));  // behind the car
}

TEST(GroundProjection, PolygonsAreClippedAtTheNearPlane) {
  const roadwork::CameraModel cam(level_camera());
  const GroundProjector proj(cam, roadwork::Pose2{}, 0.5);
  // From 10 m behind to 30 m ahead: only the part in view survives, with finite pixels.
  const auto px = proj.polygon({{-10, -3}, {30, -3}, {30, 3}, {-10, 3}});
  ASSERT_GE(px.size(), 3u);
  for (const auto& p : px) {
    EXPECT_TRUE(std::isfinite(p.x()) && std::isfinite(p.y()));
    EXPECT_GE(p.y(), 470.0);  // ground below the horizon
  }
  EXPECT_TRUE(proj.polygon({{-30, -3}, {-10, -3}, {-10, 3}, {-30, 3}}).empty());
  // An open line crossing the near plane keeps its front piece only.
  const auto pieces = proj.polyline({{-10, 1}, {30, 1}});
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_NEAR(pieces[0].back().y(), 470.0 + 1580.0 * 1.4 / 28.5, 1e-6);
}

TEST(Annotate, RoadworkAreaIsFilledWhereItProjects) {
  const roadwork::CameraInfo info = level_camera();
  cv::Mat canvas(470, 910, CV_8UC3, cv::Scalar(60, 60, 60));  // scale 0.5
  const roadwork::Roadworks rws = one_site(false);
  roadwork::Odometry odom;
  odom.speed = 10.0;
  FrameLayers layers;
  layers.time = roadwork::from_seconds(2.0);
  layers.active = &rws;
  layers.camera = &info;
  layers.odometry = &odom;
  AnnotateOptions o;
  o.status_bar = false;
  annotate(canvas, layers, o);
  // Centre of the site, (20, 0) on the ground: pixel (910, 589.6) at full size.
  const cv::Vec3b c = canvas.at<cv::Vec3b>(cvRound(589.57 * 0.5), 455);
  EXPECT_GT(c[2], 100) << "orange fill expected";  // red channel raised
  EXPECT_LT(c[0], 60 + 1);                          // blue not raised
  // Far from the site nothing is drawn.
  EXPECT_EQ(canvas.at<cv::Vec3b>(100, 100), cv::Vec3b(60, 60, 60));
}

TEST(Annotate, GhostsAreDrawnDifferently) {
  const roadwork::CameraInfo info = level_camera();
  cv::Mat plain(470, 910, CV_8UC3, cv::Scalar(60, 60, 60)), ghost = plain.clone();
  const roadwork::Roadworks without = one_site(false), with = one_site(true);
  FrameLayers layers;
  layers.camera = &info;
  AnnotateOptions o;
  o.status_bar = false;
  layers.active = &without;
  annotate(plain, layers, o);
  layers.active = &with;
  annotate(ghost, layers, o);
  // The ghost at (30, 2): only pale grey pixels are added around it (dashed ring).
  const roadwork::CameraModel cam(info);
  Vec2 px;
  ASSERT_TRUE(GroundProjector(cam, roadwork::Pose2{}).point({30, 2}, &px));
  const cv::Rect roi(cvRound(px.x() * 0.5) - 10, cvRound(px.y() * 0.5) - 10, 20, 20);
  cv::Mat diff;
  cv::absdiff(plain(roi), ghost(roi), diff);
  EXPECT_GT(cv::countNonZero(diff.reshape(1)), 10);
}

TEST(Annotate, DetectionBoxesAndStatusBar) {
  cv::Mat canvas(470, 910, CV_8UC3, cv::Scalar(60, 60, 60));
  roadwork::Detections d;
  d.image_width = 1820;
  d.image_height = 940;
  roadwork::Detection det;
  det.class_id = roadwork::kBarrier;
  det.score = 0.91f;
  det.box = {400, 400, 600, 500};
  d.items.push_back(det);
  roadwork::Roadworks rws = one_site(false);
  roadwork::Odometry odom;
  odom.speed = 10.0;
  FrameLayers layers;
  layers.time = roadwork::from_seconds(3.25);
  layers.detections = &d;
  layers.active = &rws;
  layers.odometry = &odom;
  annotate(canvas, layers, AnnotateOptions{});
  // Left edge of the box at x = 200 (half size), halfway down it.
  const cv::Vec3b edge = canvas.at<cv::Vec3b>(225, 200);
  EXPECT_EQ(cv::Scalar(edge[0], edge[1], edge[2]), class_color(roadwork::kBarrier));
  const std::string s = status_text(layers);
  EXPECT_NE(s.find("t=3.25s"), std::string::npos) << s;
  EXPECT_NE(s.find("v=36.0 km/h"), std::string::npos) << s;
  EXPECT_NE(s.find("roadworks=1"), std::string::npos) << s;
  EXPECT_NE(s.find("#1 L=10.0m D=4.0m"), std::string::npos) << s;
}

TEST(AnnotatedVideo, FileOpensWithVideoCaptureAndHasEveryFrame) {
  TempDir dir;
  const std::string path = dir.file("annotated.avi");
  {
    AnnotatedVideoFile video(path, 12.5, 85);
    for (int i = 0; i < 7; ++i) {
      cv::Mat frame(240, 320, CV_8UC3, cv::Scalar(20 * i, 100, 200 - 20 * i));
      ASSERT_TRUE(video.write(frame).is_ok());
    }
    cv::Mat other(100, 100, CV_8UC3, cv::Scalar(0, 0, 0));  // resized to the video's size
    ASSERT_TRUE(video.write(other).is_ok());
    EXPECT_EQ(dir.listing(), "annotated.part.avi ");  // the final name only for a finished file
    ASSERT_TRUE(video.close().is_ok());
  }
  EXPECT_EQ(dir.listing(), "annotated.avi ");
  cv::VideoCapture cap(path);
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_COUNT)), 8);
  int frames = 0;
  cv::Mat f;
  while (cap.read(f)) {
    EXPECT_EQ(f.size(), cv::Size(320, 240));
    ++frames;
  }
  EXPECT_EQ(frames, 8);
}

TEST(AnnotatedVideo, DestructionWithoutCloseStillFinishesTheFile) {
  TempDir dir;
  {
    AnnotatedVideoFile video(dir.file("v.avi"), 10, 80);
    ASSERT_TRUE(video.write(cv::Mat(64, 64, CV_8UC3, cv::Scalar(1, 2, 3))).is_ok());
  }
  cv::VideoCapture cap(dir.file("v.avi"));
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_COUNT)), 1);
}

TEST(AnnotatedVideo, NoFramesNoFile) {
  TempDir dir;
  AnnotatedVideoFile video(dir.file("v.avi"), 10, 80);
  EXPECT_TRUE(video.close().is_ok());
  EXPECT_EQ(dir.listing(), "");
}

TEST(Annotate, BoxesWithoutImageSizeAreTakenAsCameraPixels) {
  const roadwork::CameraInfo info = level_camera();
  cv::Mat canvas(470, 910, CV_8UC3, cv::Scalar(60, 60, 60));
  roadwork::Detections d;  // image_width left 0
  roadwork::Detection det;
  det.class_id = roadwork::kTrafficCone;
  det.box = {400, 400, 600, 500};
  d.items.push_back(det);
  FrameLayers layers;
  layers.detections = &d;
  layers.camera = &info;
  AnnotateOptions o;
  o.status_bar = false;
  annotate(canvas, layers, o);
  const cv::Vec3b edge = canvas.at<cv::Vec3b>(225, 200);  // left edge at half size
  EXPECT_EQ(cv::Scalar(edge[0], edge[1], edge[2]), class_color(roadwork::kTrafficCone));
}
