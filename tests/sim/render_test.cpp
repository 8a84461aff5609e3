// Renderer: same seed gives identical bytes; the truth does not depend on rendering; labels
// match what is drawn; occluded objects report their visible share; dataset labels follow the
// annotator rule (visible share including the image border) at any output size.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "roadwork_sim/dataset.h"
#include "roadwork_sim/renderer.h"
#include "roadwork_sim/trajectory.h"
#include "sim_test_util.h"

namespace roadwork::sim {
namespace {

std::unique_ptr<World> suite_world(const std::string& name, BuildOptions bo = {}) {
  Diagnostics diag;
  auto w = load_world(testing::source_path("scenarios/" + name), bo, diag);
  EXPECT_TRUE(w) << diag.to_string();
  return w;
}

// A fresh temp_dir/<folder> holding the scenario as <folder>/<file>; -> the folder.
std::filesystem::path fresh_dir_with_scenario(const std::string& folder, const std::string& file, const char* text) {
  const auto dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / file) << text;
  return dir;
}

bool same_truth(const TruthBoxes& a, const TruthBoxes& b) {
  if (a.items.size() != b.items.size()) return false;
  for (size_t i = 0; i < a.items.size(); ++i) {
    const auto &p = a.items[i], &q = b.items[i];
    if (p.object_id != q.object_id || p.class_id != q.class_id || p.kind != q.kind || p.distance != q.distance ||
        p.visible_fraction != q.visible_fraction || std::memcmp(&p.box, &q.box, sizeof(Box)) != 0)
      return false;
  }
  return true;
}

TEST(Renderer, SameSeedIdenticalBytesOtherSeedDifferent) {
  auto w1 = suite_world("urban_lane_closure.yaml"), w2 = suite_world("urban_lane_closure.yaml");
  BuildOptions other;
  other.seed = 99;
  auto w3 = suite_world("urban_lane_closure.yaml", other);
  ASSERT_TRUE(w1 && w2 && w3);
  Renderer r1(*w1), r2(*w2), r3(*w3);
  const Trajectory t(w1->route);
  for (std::uint64_t f : {20u, 75u}) {
    const double time = f / 20.0;
    cv::Mat a, b, c;
    TruthBoxes ta, tb, tc;
    r1.render(t.at(time).pose, time, f, &a, &ta);
    r2.render(t.at(time).pose, time, f, &b, &tb);
    r3.render(t.at(time).pose, time, f, &c, &tc);
    ASSERT_EQ(a.total() * a.elemSize(), static_cast<size_t>(1820 * 940 * 3));
    EXPECT_EQ(std::memcmp(a.data, b.data, a.total() * a.elemSize()), 0) << f;
    EXPECT_TRUE(same_truth(ta, tb));
    EXPECT_NE(std::memcmp(a.data, c.data, a.total() * a.elemSize()), 0) << "another seed, another picture";
  }
}

TEST(Renderer, TruthIsTheSameWithoutRendering) {
  auto w = suite_world("excavation_barriers.yaml");
  ASSERT_TRUE(w);
  Renderer with(*w), without(*w);
  const Trajectory t(w->route);
  for (double time : {2.0, 5.5, 7.0}) {
    cv::Mat img;
    TruthBoxes a, b;
    with.render(t.at(time).pose, time, 1, &img, &a);
    without.render(t.at(time).pose, time, 1, nullptr, &b);
    EXPECT_FALSE(a.items.empty());
    EXPECT_TRUE(same_truth(a, b)) << time;
  }
}

// Roadwork objects on a bare street: red pixels come only from them.
const char* kRedOnly = R"(name: red
seed: 9
lighting: {variation: 0.0, noise: 2.0}
scenery: {style: none}
rig: {preset: madeingermany}
roads:
  - {id: main, lanes_right: 2, lanes_left: 0, lane_width: 3.25, sidewalk_right: 3, verge_right: 1, verge_left: 1,
     segments: [{straight: 220}]}
route: {road: main, lane: 2, from: 0, to: 200, speed_kmh: 50}
sites:
  - {name: c, generator: lane_closure, from: 60, length: 50, taper: 10, lights: true, end_row: barrier}
distractors:
  - {class: parked_car, s: 40, d: -8.0, color: grey}
  - {class: bin, s: 130, d: -8.0}
)";

TEST(Renderer, LabelsMatchWhatIsDrawn) {
  auto w = testing::world_from_text(kRedOnly);
  ASSERT_TRUE(w);
  Renderer r(*w);
  const Trajectory t(w->route);
  int checked_boxes = 0, checked_blobs = 0;
  for (double time : {1.0, 3.0, 5.0, 7.0}) {
    cv::Mat img;
    TruthBoxes truth;
    r.render(t.at(time).pose, time, static_cast<std::uint64_t>(time * 20), &img, &truth);
    // Red mask: saturated red of panel stripes and barrier blocks (orange bins have R/G ~ 2.2).
    cv::Mat ch[3];
    cv::split(img, ch);
    cv::Mat red = (ch[2] > 90) & (ch[2] > 3.5 * ch[1]) & (ch[2] > 3.0 * ch[0]);
    // (1) Every clearly visible roadwork object's box holds red pixels.
    for (const auto& b : truth.items) {
      if (b.class_id < 0 || b.visible_fraction < 0.6 || b.box.width() < 6 || b.box.height() < 12) continue;
      const cv::Rect box(static_cast<int>(b.box.x0), static_cast<int>(b.box.y0), static_cast<int>(b.box.width()),
                         static_cast<int>(b.box.height()));
      EXPECT_GT(cv::countNonZero(red(box & cv::Rect(0, 0, img.cols, img.rows))), 3) << b.kind << " at " << b.distance;
      ++checked_boxes;
    }
    // (2) Every red blob lies inside the box of a roadwork object: nothing is drawn unlabelled.
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(red, labels, stats, centroids);
    for (int i = 1; i < n; ++i) {
      if (stats.at<int>(i, cv::CC_STAT_AREA) < 8) continue;
      const double cx = centroids.at<double>(i, 0), cy = centroids.at<double>(i, 1);
      bool inside = false;
      for (const auto& b : truth.items)
        inside = inside || (b.class_id >= 0 && cx >= b.box.x0 - 1 && cx <= b.box.x1 + 1 && cy >= b.box.y0 - 1 && cy <= b.box.y1 + 1);
      EXPECT_TRUE(inside) << "red blob at " << cx << "," << cy << " without a label";
      ++checked_blobs;
    }
  }
  EXPECT_GT(checked_boxes, 10);
  EXPECT_GT(checked_blobs, 10);
}

TEST(Renderer, OccludedObjectsReportTheirVisibleShare) {
  // One bin right behind a parked car as seen from the start (mostly hidden), one in the open.
  Diagnostics diag("t.yaml");
  Scenario sc = parse_scenario_text(testing::straight_road(
      "distractors:\n  - {class: parked_car, s: 30, d: -5.25, color: white}\n  - {class: bin, s: 45, d: -6.0}\n"
      "  - {class: bin, s: 45, d: 3.0}\n"), "t.yaml", diag);
  auto world = build_world(sc, BuildOptions{}, diag);
  ASSERT_TRUE(world) << diag.to_string();
  Renderer r(*world);
  TruthBoxes truth;
  r.render(Pose2{0, 0, 0}, 0.0, 0, nullptr, &truth);
  const TruthBox *car = nullptr, *hidden_bin = nullptr, *free_bin = nullptr;
  for (const auto& b : truth.items) {
    const auto* o = world->object(b.object_id);
    if (o->kind == ObjectKind::kParkedCar) car = &b;
    if (o->kind == ObjectKind::kBin && o->pose.y < 0) hidden_bin = &b;
    if (o->kind == ObjectKind::kBin && o->pose.y > 0) free_bin = &b;
  }
  ASSERT_TRUE(car && free_bin);
  EXPECT_GT(car->visible_fraction, 0.97);
  EXPECT_GT(free_bin->visible_fraction, 0.97);
  if (hidden_bin) {
    EXPECT_LT(hidden_bin->visible_fraction, 0.5);
    // Its box is the visible part only: it does not reach into the car's box centre.
    EXPECT_TRUE(hidden_bin->box.x1 <= car->box.x1 + 1.0);
  }
}

TEST(Renderer, PanelStripesFallTowardsThePassSide) {
  // One panel of each class ahead, 15 m away; the stripes' edges give the slant: stripes falling
  // to the right (pass right) run along (1, 1) in image coordinates (v down), so the red mask's
  // gradients point along (1, -1) and sum(gx * gy) < 0; pass left the other way round.
  auto w = testing::world_from_text(testing::straight_road(
      "sites:\n  - name: s\n    objects:\n      - {class: panel_pass_left, s: 16.6, d: -3.0}\n"
      "      - {class: panel_pass_right, s: 16.6, d: 0.5}\n"));
  ASSERT_TRUE(w);
  Renderer r(*w);
  cv::Mat img;
  TruthBoxes truth;
  r.render(Pose2{0, 0, 0}, 0.0, 0, &img, &truth);
  ASSERT_EQ(truth.items.size(), 2u);
  for (const auto& b : truth.items) {
    const cv::Rect box(static_cast<int>(b.box.x0), static_cast<int>(b.box.y0), static_cast<int>(b.box.width()),
                       static_cast<int>(b.box.height()));
    cv::Mat ch[3];
    cv::split(img(box), ch);
    cv::Mat red;
    cv::Mat((ch[2] > 90) & (ch[2] > 3.5 * ch[1])).convertTo(red, CV_32F, 1.0 / 255);
    cv::Mat gx, gy;
    cv::Sobel(red, gx, CV_32F, 1, 0);
    cv::Sobel(red, gy, CV_32F, 0, 1);
    const double cross = cv::sum(gx.mul(gy))[0], energy = cv::sum(gx.mul(gx) + gy.mul(gy))[0];
    ASSERT_GT(energy, 10.0) << b.kind;
    if (b.class_id == kPanelPassRight) {
      EXPECT_LT(cross / energy, -0.2) << "pass right: stripes fall to the right";
    } else {
      EXPECT_EQ(b.class_id, kPanelPassLeft);
      EXPECT_GT(cross / energy, 0.2) << "pass left: stripes fall to the left";
    }
  }
}

TEST(Dataset, WritesImagesLabelsAndIndex) {
  const auto dir = fresh_dir_with_scenario("roadwork_sim_dataset_test", "red.yaml", kRedOnly);
  const std::string scen = (dir / "red.yaml").string();
  DatasetOptions opt;
  opt.out_dir = (dir / "out").string();
  opt.scenarios = {scen};
  opt.speeds_kmh = {50};
  opt.every = 20;
  opt.background_fraction = 0.3;
  DatasetStats stats;
  std::string error;
  std::ostringstream log;
  ASSERT_TRUE(render_dataset(opt, &stats, &error, log)) << error;
  EXPECT_GT(stats.labelled, 3);
  EXPECT_EQ(stats.frames, stats.labelled + stats.background);
  EXPECT_LE(stats.background, static_cast<int>(std::ceil(0.3 / 0.7 * stats.labelled)) + 1);
  EXPECT_GT(stats.labels[kPanelPassLeft], 0);
  EXPECT_EQ(stats.labels[kPanelPassRight], 0);
  EXPECT_EQ(stats.labels[kTrafficCone], 0);
  int images = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "out" / "images")) {
    ++images;
    const auto label = dir / "out" / "labels" / (e.path().stem().string() + ".txt");
    ASSERT_TRUE(std::filesystem::exists(label));
    std::ifstream in(label);
    int cls;
    double cx, cy, bw, bh;
    while (in >> cls >> cx >> cy >> bw >> bh) {
      EXPECT_TRUE(cls == kBarrier || cls == kPanelPassLeft);
      for (double v : {cx, cy, bw, bh}) { EXPECT_GE(v, 0.0); EXPECT_LE(v, 1.0); }
    }
    const cv::Mat img = cv::imread(e.path().string());
    EXPECT_EQ(img.cols, 640);
    EXPECT_EQ(img.rows, 352);
  }
  EXPECT_EQ(images, stats.frames);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "dataset.yaml"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "frames.jsonl"));
}

std::map<std::string, std::vector<std::string>> read_label_files(const std::filesystem::path& dir) {
  std::map<std::string, std::vector<std::string>> out;
  for (const auto& e : std::filesystem::directory_iterator(dir / "labels")) {
    std::ifstream in(e.path());
    auto& lines = out[e.path().stem().string()];
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  return out;
}

// --sky-weights changes the sky of every drive and nothing else about it: the same frames and
// labels, another sky in the index and in the pixels.
TEST(Dataset, SkyWeightsChangeTheSkyOnly) {
  const auto dir = fresh_dir_with_scenario("roadwork_sim_dataset_sky_test", "red.yaml", kRedOnly);
  const std::string scen = (dir / "red.yaml").string();
  DatasetOptions opt;
  opt.scenarios = {scen};
  opt.speeds_kmh = {50, 80};
  opt.every = 25;
  std::map<std::string, std::map<std::string, int>> skies;  // weights -> sky -> frames
  for (const auto& [name, w] : {std::pair{"dusk", std::array<double, 3>{0, 0, 1}},
                               std::pair{"clear", std::array<double, 3>{2, 0, 0}}}) {
    opt.out_dir = (dir / name).string();
    opt.sky_weights = w;
    DatasetStats stats;
    std::string error;
    std::ostringstream log;
    ASSERT_TRUE(render_dataset(opt, &stats, &error, log)) << error;
    std::ifstream index(dir / name / "frames.jsonl");
    for (std::string line; std::getline(index, line);) ++skies[name][nlohmann::json::parse(line)["sky"].get<std::string>()];
  }
  EXPECT_EQ(skies["dusk"].size(), 1u);
  EXPECT_GT(skies["dusk"]["dusk"], 4);
  EXPECT_EQ(skies["clear"].size(), 1u);
  EXPECT_EQ(skies["clear"]["clear"], skies["dusk"]["dusk"]);
  EXPECT_EQ(read_label_files(dir / "dusk"), read_label_files(dir / "clear"));
  // The top rows are mostly sky: darker at dusk than on a clear day.
  for (const auto& e : std::filesystem::directory_iterator(dir / "dusk" / "images")) {
    const cv::Mat dusk = cv::imread(e.path().string());
    const cv::Mat clear = cv::imread((dir / "clear" / "images" / e.path().filename()).string());
    ASSERT_FALSE(clear.empty()) << e.path().filename();
    const cv::Rect top(0, 0, dusk.cols, 8);
    const cv::Scalar d = cv::mean(dusk(top)), c = cv::mean(clear(top));
    EXPECT_LT(d[0] + d[1] + d[2] + 60, c[0] + c[1] + c[2]) << e.path().filename();
  }
}

// A barrier row right beside the ego lane: near elements run out of the image at its border.
const char* kRowBeside = R"(name: row
seed: 4
lighting: {variation: 0.0, noise: 0.0}
scenery: {style: none}
rig: {preset: madeingermany}
roads:
  - {id: main, lanes_right: 2, lanes_left: 0, lane_width: 3.25, sidewalk_right: 3, verge_right: 1, verge_left: 1,
     segments: [{straight: 200}]}
route: {road: main, lane: 2, from: 0, to: 150, speed_kmh: 50}
sites:
  - {name: r, generator: lane_closure, side: right, from: 50, length: 60, taper: 10, element: barrier, offset: 0.2}
)";


TEST(Dataset, LabelsWhatAnAnnotatorWouldBoxAtAnyOutputSize) {
  const auto dir = fresh_dir_with_scenario("roadwork_sim_dataset_rule_test", "row.yaml", kRowBeside);
  const std::string scen = (dir / "row.yaml").string();
  DatasetOptions opt;
  opt.scenarios = {scen};
  opt.speeds_kmh = {50};
  opt.every = 9;
  DatasetStats small_stats, full_stats;
  std::string error;
  std::ostringstream log;
  opt.out_dir = (dir / "small").string();
  ASSERT_TRUE(render_dataset(opt, &small_stats, &error, log)) << error;
  opt.out_dir = (dir / "full").string();
  opt.width = opt.height = 0;
  ASSERT_TRUE(render_dataset(opt, &full_stats, &error, log)) << error;

  // The same frames get the same labels whether written at 640x352 or at the camera's size.
  const auto small = read_label_files(dir / "small"), full = read_label_files(dir / "full");
  EXPECT_EQ(small, full);
  EXPECT_GT(full_stats.labels[kBarrier], 20);

  // Every label follows the rule, every object that meets it has a label.
  int cut_by_border = 0, cut_but_labelled = 0, inside = 0;
  std::ifstream index(dir / "full" / "frames.jsonl");
  for (std::string line; std::getline(index, line);) {
    const auto rec = nlohmann::json::parse(line);
    const double iw = rec["image_width"], ih = rec["image_height"];
    int expected = 0;
    for (const auto& t : rec["truth"]) {
      if (t["class_id"].get<int>() < 0) continue;
      const double vis = t["visible_fraction"], in_view = t["in_view_fraction"];
      const auto& b = t["box"];
      const double x0 = b[0], y0 = b[1], x1 = b[2], y1 = b[3];
      EXPECT_GE(in_view, 0.0);
      EXPECT_LE(in_view, 1.0);
      // Nothing of an object whose box keeps clear of the border lies outside the image.
      if (x0 > 40 && y0 > 40 && x1 < iw - 40 && y1 < ih - 40) {
        EXPECT_GT(in_view, 0.99) << t.dump();
        ++inside;
      }
      const bool kept = t["distance"].get<double>() <= opt.max_distance_m && vis * in_view >= opt.min_visible &&
                        x1 - x0 >= opt.min_box_px && y1 - y0 >= opt.min_box_px;
      expected += kept;
      if (vis >= opt.min_visible && in_view < opt.min_visible && t["distance"].get<double>() < 20) ++cut_by_border;
      if (kept && in_view < 0.95) ++cut_but_labelled;
    }
    EXPECT_EQ(rec["labels"].get<int>(), expected) << rec["name"];
  }
  EXPECT_GT(inside, 20);
  EXPECT_GT(cut_by_border, 2) << "near elements mostly beyond the border are seen whole on the canvas, not labelled";
  EXPECT_GT(cut_but_labelled, 0) << "an element that keeps most of itself in the image is still labelled";
}

}  // namespace
}  // namespace roadwork::sim
