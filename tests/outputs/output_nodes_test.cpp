// The three output nodes loaded from their plugin libraries and fed through the harness.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <roadwork/messages.h>
#include <roadwork/testing.h>

#include "test_dir.h"
#include "level_camera.h"

using nlohmann::json;
using outputs_test::slurp;
using outputs_test::TempDir;
using roadwork::from_seconds;
using roadwork::Packet;
using roadwork::Roadworks;
using roadwork::testing::NodeRunner;

using roadwork::test_support::level_camera;

namespace {

roadwork::Roadwork site(std::uint64_t id, double x0, double length, bool origin = true) {
  roadwork::Roadwork rw;
  rw.id = id;
  rw.has_origin = origin;
  rw.origin.latitude = 52.45;
  rw.origin.longitude = 13.29;
  rw.outline_world = {{x0, -3}, {x0 + length, -3}, {x0 + length, -1}, {x0, -1}};
  rw.hull_world = rw.outline_world;
  rw.length_m = length;
  rw.depth_m = 2.0;
  rw.class_counts = {0, 0, 3, 0};
  roadwork::RoadworkObject o;
  o.class_id = roadwork::kPanelPassLeft;
  o.points_world = {{x0, -1}};
  rw.objects.push_back(o);
  return rw;
}

Roadworks of(std::vector<roadwork::Roadwork> sites) {
  Roadworks r;
  r.sites = std::move(sites);
  return r;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  size_t p = 0;
  while (p < text.size()) {
    const size_t e = text.find('\n', p);
    out.push_back(text.substr(p, e == std::string::npos ? std::string::npos : e - p));
    if (e == std::string::npos) break;
    p = e + 1;
  }
  return out;
}

}  // namespace

TEST(OutputNodeGeoJson, EmptyDriveGivesAnEmptyCollection) {
  TempDir dir;
  auto r = NodeRunner::from_type("output.geojson");
  r.out_dir(dir.path());
  ASSERT_TRUE(r.run().is_ok());
  const json doc = json::parse(slurp(dir.file("roadworks.geojson")));
  EXPECT_EQ(doc["type"], "FeatureCollection");
  EXPECT_TRUE(doc["features"].empty());
}

TEST(OutputNodeGeoJson, EachFinishedRoadworkIsOnDiskBeforeTheNextArrives) {
  TempDir dir;
  auto r = NodeRunner::from_type("output.geojson", {{"file", "sites.geojson"}});
  r.out_dir(dir.path());
  r.push("FINISHED", from_seconds(10), of({site(1, 10, 20)}));
  ASSERT_TRUE(r.run(/*close=*/false).is_ok());
  // Still running, the first site is already in the file.
  EXPECT_EQ(json::parse(slurp(dir.file("sites.geojson")))["features"].size(), 2u);
  r.push("FINISHED", from_seconds(20), of({site(2, 100, 10), site(3, 200, 5)}));
  ASSERT_TRUE(r.run().is_ok());
  const json doc = json::parse(slurp(dir.file("sites.geojson")));
  ASSERT_EQ(doc["features"].size(), 6u);
  EXPECT_EQ(doc["features"][5]["properties"]["roadwork_id"], 3);
  EXPECT_EQ(doc["features"][5]["properties"]["polygon"], "hull");
  EXPECT_EQ(dir.listing(), "sites.geojson ");
}

TEST(OutputNodeGeoJson, RoadworkWithoutOriginFailsNamingThePort) {
  TempDir dir;
  auto r = NodeRunner::from_type("output.geojson");
  r.out_dir(dir.path());
  r.push("FINISHED", from_seconds(1), of({site(8, 0, 10, /*origin=*/false)}));
  const roadwork::Status st = r.run();
  ASSERT_FALSE(st.is_ok());
  EXPECT_EQ(st.port(), "FINISHED");
  EXPECT_NE(st.message().find("roadwork #8 has no geo origin"), std::string::npos) << st.to_string();

  TempDir dir2;
  auto local = NodeRunner::from_type("output.geojson", {{"allow_local", "true"}});
  local.out_dir(dir2.path());
  local.push("FINISHED", from_seconds(1), of({site(8, 0, 10, false)}));
  ASSERT_TRUE(local.run().is_ok());
  EXPECT_EQ(json::parse(slurp(dir2.file("roadworks.geojson")))["features"][0]["properties"]["frame"], "local");
}

TEST(OutputNodeSummary, LinesPerFrameFinishedBlockAndAtomicName) {
  TempDir dir;
  auto r = NodeRunner::from_type("output.summary");
  r.out_dir(dir.path());
  r.push("ACTIVE", from_seconds(0.1), of({}));
  r.push("ACTIVE", from_seconds(0.2), of({site(1, 10, 12.34)}));
  r.push("ACTIVE", from_seconds(0.3), of({site(1, 10, 12.34)}));
  r.push("FINISHED", from_seconds(0.4), of({site(1, 10, 20.0)}));
  r.push("ACTIVE", from_seconds(0.4), of({}));
  ASSERT_TRUE(r.run(false).is_ok());
  EXPECT_EQ(dir.listing(), "summary.txt.part ");
  ASSERT_TRUE(r.run().is_ok());
  EXPECT_EQ(dir.listing(), "summary.txt ");
  const auto l = lines(slurp(dir.file("summary.txt")));
  ASSERT_EQ(l.size(), 6u) << slurp(dir.file("summary.txt"));
  EXPECT_EQ(l[0], "t=0.100s roadworks=0");
  EXPECT_EQ(l[1], "t=0.200s roadworks=1 [#1 length=12.3m depth=2.0m objects=3]");
  EXPECT_EQ(l[2], "t=0.300s roadworks=1 [#1 length=12.3m depth=2.0m objects=3]");
  EXPECT_EQ(l[3], "t=0.400s roadworks=0");
  EXPECT_EQ(l[4], "== summary: 1 roadwork finished, 4 frames, 2 with roadworks, at most 1 at once");
  EXPECT_EQ(l[5].substr(0, 44), "#1 length=20.0m depth=2.0m objects=3 (barrie");
}

TEST(OutputNodeSummary, OnlyChangesWhenNotEveryFrame) {
  TempDir dir;
  auto r = NodeRunner::from_type("output.summary", {{"every_frame", "false"}});
  r.out_dir(dir.path());
  for (int k = 0; k < 5; ++k) r.push("ACTIVE", from_seconds(0.1 * (k + 1)), of({}));
  for (int k = 5; k < 8; ++k) r.push("ACTIVE", from_seconds(0.1 * (k + 1)), of({site(1, 10, 12.0)}));
  r.push("ACTIVE", from_seconds(0.9), of({site(1, 10, 13.0)}));
  ASSERT_TRUE(r.run().is_ok());
  const auto l = lines(slurp(dir.file("summary.txt")));
  ASSERT_EQ(l.size(), 5u) << slurp(dir.file("summary.txt"));
  EXPECT_EQ(l[0], "t=0.100s roadworks=0");
  EXPECT_EQ(l[1], "t=0.600s roadworks=1 [#1 length=12.0m depth=2.0m objects=3]");
  EXPECT_EQ(l[2], "t=0.900s roadworks=1 [#1 length=13.0m depth=2.0m objects=3]");
  // FINISHED not fed: the block lists what ACTIVE showed.
  EXPECT_EQ(l[3], "== summary: 1 roadwork seen (FINISHED not wired), 9 frames, 4 with roadworks, at most 1 at once");
  EXPECT_EQ(l[4].substr(0, 36), "#1 length=13.0m depth=2.0m objects=3");
}

namespace {

void push_lidar_frame(NodeRunner& r, double t, std::uint64_t site_id) {
  roadwork::Detections d;
  d.image_width = 1820;
  d.image_height = 940;
  roadwork::Detection det;
  det.class_id = roadwork::kPanelPassLeft;
  det.score = 0.8f;
  det.box = {1000, 500, 1040, 620};
  d.items.push_back(det);
  roadwork::ContourBoxes cb;
  cb.image_width = 1820;
  cb.image_height = 940;
  roadwork::ContourBox b;
  b.in_image = true;
  b.bottom_px = {{995, 620}, {1045, 618}};
  b.top_px = {{995, 480}, {1045, 478}};
  cb.boxes.push_back(b);
  r.push("ACTIVE", from_seconds(t), of({site(site_id, 15, 20)}));
  r.push("DETECTIONS", from_seconds(t), d);
  r.push("CONTOURS", from_seconds(t), cb);
}

}  // namespace

TEST(OutputNodeAnnotatedVideo, VideoOpensAndHasAFramePerLidarScan) {
  TempDir dir;
  auto r = NodeRunner::from_type("output.annotated_video", {{"png_dir", "frames"}, {"png_every", "2"}});
  r.out_dir(dir.path());
  r.push("INFO", 0, level_camera());
  roadwork::Odometry odom;
  odom.speed = 13.9;
  r.push("ODOM", 0, odom);
  r.push("IMAGE", from_seconds(0.01), roadwork::Image{1820, 940, "bgr8", 1820 * 3,
                                                       std::vector<std::uint8_t>(1820 * 940 * 3, 90)});
  for (int k = 0; k < 5; ++k) push_lidar_frame(r, 0.08 * (k + 1), 1);
  ASSERT_TRUE(r.run().is_ok());
  EXPECT_EQ(dir.listing(), "annotated.avi frames ");
  cv::VideoCapture cap(dir.file("annotated.avi"));
  ASSERT_TRUE(cap.isOpened());
  int frames = 0;
  cv::Mat f;
  while (cap.read(f)) {
    EXPECT_EQ(f.size(), cv::Size(910, 470));
    ++frames;
  }
  EXPECT_EQ(frames, 5);
  // Frames 0, 2, 4 as PNG.
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.file("frames"))) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 3);
  const cv::Mat png = cv::imread(dir.file("frames/frame_000002.png"));
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.size(), cv::Size(910, 470));
}

TEST(OutputNodeAnnotatedVideo, WithoutCameraImagesDrawsOnABackgroundAtTheCameraSize) {
  TempDir dir;
  auto r = NodeRunner::from_type("output.annotated_video", {{"scale", "0.25"}});
  r.out_dir(dir.path());
  r.push("INFO", 0, level_camera());
  for (int k = 0; k < 3; ++k) push_lidar_frame(r, 0.08 * (k + 1), 2);
  ASSERT_TRUE(r.run().is_ok());
  cv::VideoCapture cap(dir.file("annotated.avi"));
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_COUNT)), 3);
  EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)), 455);
}

TEST(OutputNodeAnnotatedVideo, FramesBeforeTheFirstImageAreSkipped) {
  TempDir dir;
  auto r = NodeRunner::from_type("output.annotated_video");
  r.out_dir(dir.path());
  r.push("INFO", 0, level_camera());
  push_lidar_frame(r, 0.08, 1);
  push_lidar_frame(r, 0.16, 1);
  r.push("IMAGE", from_seconds(0.2), roadwork::Image{1820, 940, "bgr8", 1820 * 3,
                                                      std::vector<std::uint8_t>(1820 * 940 * 3, 90)});
  push_lidar_frame(r, 0.24, 1);
  ASSERT_TRUE(r.run().is_ok());
  cv::VideoCapture cap(dir.file("annotated.avi"));
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_COUNT)), 1);
}

TEST(OutputNodeAnnotatedVideo, BadImageIsAClearError) {
  TempDir dir;
  auto r = NodeRunner::from_type("output.annotated_video");
  r.out_dir(dir.path());
  r.push("INFO", 0, level_camera());
  r.push("IMAGE", from_seconds(0.01), roadwork::Image{1820, 940, "bgr8", 1820 * 3, std::vector<std::uint8_t>(100)});
  push_lidar_frame(r, 0.08, 1);
  const roadwork::Status st = r.run();
  ASSERT_FALSE(st.is_ok());
  EXPECT_EQ(st.port(), "IMAGE");
  EXPECT_NE(st.message().find("shorter"), std::string::npos) << st.to_string();
}

TEST(OutputNodeAnnotatedVideo, NoFileAndNoPngsWritesNothing) {
  TempDir dir;
  auto r = NodeRunner::from_type("output.annotated_video", {{"file", "\"\""}});
  r.out_dir(dir.path());
  r.push("INFO", 0, level_camera());
  push_lidar_frame(r, 0.08, 1);
  ASSERT_TRUE(r.run().is_ok());
  EXPECT_EQ(dir.listing(), "");
}
