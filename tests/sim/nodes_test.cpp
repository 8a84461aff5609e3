// The sim.* nodes through the harness: rates, timestamps, what each port carries, files written
// at open, bad options; and all sources together in a graph, twice, with identical results.
#include <gtest/gtest.h>

#include <roadwork/geo.h>
#include <roadwork/testing.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "roadwork_sim/nodes.h"
#include "sim_test_util.h"

namespace roadwork::sim {
namespace {

using roadwork::testing::GraphRunner;
using roadwork::testing::NodeRunner;

// A 25 m drive at 100 km/h: 0.9 s of sensor time.
std::string short_scenario() {
  static const std::string path = [] {
    const auto p = std::filesystem::temp_directory_path() / "roadwork_sim_nodes_test.yaml";
    std::ofstream(p) << R"(name: short
seed: 4
origin: {latitude: 52.5, longitude: 13.4, altitude: 30}
rig: {preset: madeingermany}
roads: [{id: r, lanes_right: 1, lanes_left: 0, verge_right: 4, segments: [{straight: 120}]}]
route: {road: r, lane: 1, from: 0, to: 25, speed_kmh: 100}
sites:
  - {name: s, objects: [{class: panel_pass_left, from: 30, to: 60, d: -4.5, spacing: 10}]}
)";
    return p.string();
  }();
  return path;
}

constexpr double kDuration = 25.0 / (100.0 / 3.6);

TEST(SimNodes, CameraWithoutRenderingEmitsInfoAndTruth) {
  auto r = NodeRunner::of<CameraNode>("sim.camera", {{"scenario", short_scenario()}, {"render", "false"}});
  ASSERT_TRUE(r.run().is_ok());
  const auto info = r.outputs_as<CameraInfo>("INFO");
  const auto truth = r.outputs_as<TruthBoxes>("TRUTH");
  EXPECT_TRUE(r.outputs("IMAGE").empty());
  const size_t frames = static_cast<size_t>(std::floor(kDuration * 20.0)) + 1;
  ASSERT_EQ(info.size(), frames);
  ASSERT_EQ(truth.size(), frames);
  for (size_t i = 0; i < frames; ++i) {
    EXPECT_EQ(r.outputs("INFO")[i].timestamp(), from_seconds(i / 20.0));
    EXPECT_EQ(r.outputs("TRUTH")[i].timestamp(), r.outputs("INFO")[i].timestamp());
  }
  EXPECT_EQ(info[0]->width, 1820);
  EXPECT_EQ(info[0]->height, 940);
  EXPECT_DOUBLE_EQ(info[0]->fx, 1580.0);
  EXPECT_NE(info[0]->distortion[0], 0.0);
  int panels = 0;
  for (const auto& b : truth[0]->items) panels += is_panel(b.class_id);
  EXPECT_EQ(panels, 4);
}

TEST(SimNodes, CameraRendersFramesOfTheRigSize) {
  auto r = NodeRunner::of<CameraNode>("sim.camera", {{"scenario", short_scenario()}, {"distortion", "false"}});
  ASSERT_TRUE(r.run().is_ok());
  const auto images = r.outputs_as<Image>("IMAGE");
  ASSERT_EQ(images.size(), r.outputs("INFO").size());
  EXPECT_EQ(images[0]->width, 1820);
  EXPECT_EQ(images[0]->height, 940);
  EXPECT_EQ(images[0]->encoding, "bgr8");
  EXPECT_EQ(images[0]->data.size(), 1820u * 940u * 3u);
  EXPECT_EQ(images[3]->sequence, 3u);
  EXPECT_EQ(r.outputs_as<CameraInfo>("INFO")[0]->distortion[0], 0.0);
}

TEST(SimNodes, LuxEcuAtTwelveAndAHalfHertz) {
  auto r = NodeRunner::of<LuxEcuNode>("sim.lux_ecu", {{"scenario", short_scenario()}, {"noise_m", "0.05"}});
  ASSERT_TRUE(r.run().is_ok());
  const auto& out = r.outputs("OBJECTS");
  ASSERT_EQ(out.size(), static_cast<size_t>(std::floor(kDuration * 12.5)) + 1);
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].timestamp(), from_seconds(i * 0.08));
    EXPECT_EQ(out[i].get<LidarObjects>()->scan_number, i);
  }
  const auto first = out.front().get<LidarObjects>();
  EXPECT_EQ(first->frame_id, "vehicle");
  EXPECT_GE(first->objects.size(), 3u);  // the panels ahead
  for (const auto& o : first->objects) {
    EXPECT_GT(o.id, 0u);
    EXPECT_FALSE(o.contour.empty());
    EXPECT_GT(o.reference.x(), 0.0);  // ahead of the car
  }
}

TEST(SimNodes, OdometryAndOrigin) {
  auto r = NodeRunner::of<OdometryNode>("sim.odometry", {{"scenario", short_scenario()}, {"speed_kmh", "72"}});
  ASSERT_TRUE(r.run().is_ok());
  const auto origin = r.outputs_as<GeoOrigin>("ORIGIN");
  ASSERT_EQ(origin.size(), 1u);
  EXPECT_EQ(r.outputs("ORIGIN")[0].timestamp(), 0);
  EXPECT_DOUBLE_EQ(origin[0]->latitude, 52.5);
  EXPECT_DOUBLE_EQ(origin[0]->longitude, 13.4);
  const auto odom = r.outputs_as<Odometry>("ODOM");
  const double duration = 25.0 / 20.0;  // 72 km/h overrides the scenario's 100
  ASSERT_EQ(odom.size(), static_cast<size_t>(std::floor(duration * 50.0 + 1e-9)) + 1);
  EXPECT_EQ(r.outputs("ODOM")[1].timestamp(), from_seconds(0.02));
  EXPECT_DOUBLE_EQ(odom[0]->pose.x, 0.0);
  EXPECT_DOUBLE_EQ(odom[0]->pose.y, 0.0);
  EXPECT_DOUBLE_EQ(odom[0]->speed, 20.0);
  EXPECT_NEAR(odom[10]->pose.x, 20.0 * 0.2, 1e-9);
  EXPECT_DOUBLE_EQ(odom[10]->yaw_rate, 0.0);
}

TEST(SimNodes, GnssFixesWithNoise) {
  auto r = NodeRunner::of<GnssNode>("sim.gnss", {{"scenario", short_scenario()}, {"noise_m", "0.5"}});
  ASSERT_TRUE(r.run().is_ok());
  const auto fixes = r.outputs_as<GnssFix>("FIX");
  ASSERT_EQ(fixes.size(), static_cast<size_t>(std::floor(kDuration * 10.0)) + 1);
  const geo::LocalFrame frame(GeoOrigin{52.5, 13.4, 30});
  double worst = 0, moved = 0;
  for (size_t i = 0; i < fixes.size(); ++i) {
    const Vec2 p = frame.from_lonlat(geo::LonLat{fixes[i]->longitude, fixes[i]->latitude});
    const Vec2 truth(100.0 / 3.6 * i * 0.1, 0.0);
    worst = std::max(worst, (p - truth).norm());
    moved += (p - truth).norm();
    EXPECT_DOUBLE_EQ(fixes[i]->horizontal_sigma, 0.5);
  }
  EXPECT_LT(worst, 5 * 0.5 * std::sqrt(2.0));
  EXPECT_GT(moved, 0.0);  // there is noise
}

TEST(SimNodes, GroundTruthWritesItsFilesAtOpen) {
  auto r = NodeRunner::of<GroundTruthNode>("sim.ground_truth",
                                           {{"scenario", short_scenario()}, {"topdown_png", "top.png"}});
  ASSERT_TRUE(r.run().is_ok());
  const std::filesystem::path out(r.out_dir());
  ASSERT_TRUE(std::filesystem::exists(out / "truth.geojson"));
  EXPECT_TRUE(std::filesystem::exists(out / "top.png"));
  EXPECT_GT(std::filesystem::file_size(out / "truth.geojson"), 1000u);
}

TEST(SimNodes, BadScenariosAreReportedWithFileAndLine) {
  const auto p = std::filesystem::temp_directory_path() / "roadwork_sim_nodes_bad.yaml";
  std::ofstream(p) << "name: bad\nrig: {preset: madeingermany}\nroads: [{id: r, segments: [{straight: 100}]}]\n"
                      "route: {road: r, lane: 1, speed_kmh: 50}\ndistractors:\n  - {class: cone_bin, s: 10, d: -3}\n";
  auto r = NodeRunner::of<OdometryNode>("sim.odometry", {{"scenario", p.string()}});
  const Status st = r.run();
  ASSERT_FALSE(st.is_ok());
  EXPECT_NE(st.message().find(p.string() + ":6:"), std::string::npos) << st.to_string();
  EXPECT_NE(st.message().find("unknown class 'cone_bin'"), std::string::npos) << st.to_string();
  auto missing = NodeRunner::of<OdometryNode>("sim.odometry", {{"scenario", "/nonexistent/drive.yaml"}});
  EXPECT_FALSE(missing.run().is_ok());
}

TEST(SimGraph, AllSourcesTogetherAreDeterministic) {
  auto run = [] {
    GraphRunner g(testing::source_path("tests/sim/data/sim_sources.yaml"));
    g.set("scenario", short_scenario());
    for (const char* s : {"camera/info", "camera/truth", "lidar/objects", "odom", "geo/origin", "gnss/fix"}) g.collect(s);
    EXPECT_TRUE(g.run().is_ok()) << g.errors();
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(g.out_dir()) / "truth.geojson"));
    return g;
  };
  GraphRunner a = run(), b = run();
  EXPECT_EQ(a.packets("odom").size(), static_cast<size_t>(std::floor(kDuration * 50.0)) + 1);
  EXPECT_EQ(a.packets("geo/origin").size(), 1u);
  EXPECT_EQ(a.packets("camera/info").size(), a.packets("camera/truth").size());
  const auto la = a.packets_as<LidarObjects>("lidar/objects"), lb = b.packets_as<LidarObjects>("lidar/objects");
  ASSERT_EQ(la.size(), lb.size());
  ASSERT_GT(la.size(), 5u);
  for (size_t i = 0; i < la.size(); ++i) {
    ASSERT_EQ(la[i]->objects.size(), lb[i]->objects.size());
    for (size_t j = 0; j < la[i]->objects.size(); ++j) {
      const auto &p = la[i]->objects[j], &q = lb[i]->objects[j];
      EXPECT_EQ(p.id, q.id);
      ASSERT_EQ(p.contour.size(), q.contour.size());
      EXPECT_EQ(std::memcmp(p.contour.data(), q.contour.data(), p.contour.size() * sizeof(Vec2)), 0);
    }
  }
}

}  // namespace
}  // namespace roadwork::sim
