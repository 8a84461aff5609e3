// `roadwork eval-detector` end to end: two small sets rendered by roadwork-sim (one all clear,
// one all dusk), scored with the embedded model. The report's counts must add up (per class,
// per sky, per distance band, against the labels on disk) and bad input must exit 2 with a
// message.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "run_command.h"

namespace roadwork::test {
namespace {

namespace fs = std::filesystem;

const std::string kBin = std::string(ROADWORK_BINARY_DIR) + "/bin/";
// One folder per test process: CTest runs each test in a process of its own, in parallel.
const fs::path kDir = fs::path(ROADWORK_BINARY_DIR) / "tests" / "detector" / ("eval_cli_" + std::to_string(getpid()));

rwtest::CommandRun run(const std::string& args) {
  return rwtest::run_command(kBin + "roadwork " + args, (kDir / "log.txt").string());
}

// Labelled objects per class in a set's YOLO label files.
std::array<long, 4> label_counts(const fs::path& set) {
  std::array<long, 4> n{};
  for (const auto& e : fs::directory_iterator(set / "labels")) {
    std::ifstream f(e.path());
    int c;
    double x, y, w, h;
    while (f >> c >> x >> y >> w >> h) ++n.at(static_cast<std::size_t>(c));
  }
  return n;
}

// Renders the two sets once per process. Done from SetUp, not SetUpTestSuite: a failure there
// would show as skipped tests rather than failed ones.
std::string render_sets() {
  static const std::string error = [] {
    fs::remove_all(kDir);
    fs::create_directories(kDir);
    const std::string scenario = std::string(ROADWORK_SOURCE_DIR) + "/scenarios/urban_lane_closure.yaml";
    for (const auto& [name, weights] : {std::pair<std::string, std::string>{"clear", "1,0,0"}, {"dusk", "0,0,1"}}) {
      const std::string cmd = kBin + "roadwork-sim render-dataset --out " + (kDir / name).string() + " --scenarios " +
                              scenario + " --speeds 50 --every 12 --seed 5 --size 640x352 --sky-weights " + weights +
                              " > " + (kDir / (name + ".log")).string() + " 2>&1";
      if (std::system(cmd.c_str()) != 0) return "failed: " + cmd;
    }
    return std::string();
  }();
  return error;
}

class EvalDetectorCli : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(render_sets(), ""); }
  static void TearDownTestSuite() {
    if (!std::getenv("ROADWORK_KEEP_TEST_OUTPUT")) fs::remove_all(kDir);
  }
};

TEST_F(EvalDetectorCli, CountsAddUpOverallAndPerSky) {
  const fs::path out = kDir / "report";
  const rwtest::CommandRun r = run("eval-detector --model " + std::string(ROADWORK_SOURCE_DIR) + "/models/roadwork_yolo.onnx --data " +
                    (kDir / "clear").string() + " --data " + (kDir / "dusk").string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("by sky"), std::string::npos) << r.output;

  std::ifstream f(out / "eval_detector.json");
  const auto j = nlohmann::json::parse(f);
  const auto clear = label_counts(kDir / "clear"), dusk = label_counts(kDir / "dusk");
  const char* const names[] = {"barrier", "traffic_cone", "panel_pass_left", "panel_pass_right"};
  long barriers = 0;
  for (int c = 0; c < 4; ++c) {
    const auto& all = j["at_class_thresholds"]["classes"][names[c]];
    EXPECT_EQ(j["truths"][names[c]].get<long>(), clear[c] + dusk[c]) << names[c];
    EXPECT_EQ(all["tp"].get<long>() + all["fn"].get<long>(), clear[c] + dusk[c]) << names[c];
    const auto& by = j["at_class_thresholds_by_sky"];
    ASSERT_TRUE(by.contains("clear") && by.contains("dusk")) << by.dump();
    EXPECT_EQ(by.size(), 2u) << "each set holds one sky only";
    const auto& cc = by["clear"]["classes"][names[c]];
    const auto& dc = by["dusk"]["classes"][names[c]];
    EXPECT_EQ(cc["tp"].get<long>() + cc["fn"].get<long>(), clear[c]) << names[c];
    EXPECT_EQ(dc["tp"].get<long>() + dc["fn"].get<long>(), dusk[c]) << names[c];
    EXPECT_EQ(cc["tp"].get<long>() + dc["tp"].get<long>(), all["tp"].get<long>()) << names[c];
    EXPECT_EQ(cc["fp"].get<long>() + dc["fp"].get<long>(), all["fp"].get<long>()) << names[c];
    barriers += clear[c] + dusk[c];
  }
  EXPECT_GT(barriers, 20) << "the drive passes a lane closure: the sets must hold roadwork objects";
  // Every label of a rendered set knows its distance: the bands hold them all.
  for (int c = 0; c < 4; ++c) {
    long in_bands = 0, hits = 0;
    for (const auto& band : j["recall_by_distance"]["classes"][names[c]]) {
      in_bands += band["truths"].get<long>();
      hits += band["hits"].get<long>();
    }
    EXPECT_EQ(in_bands, clear[c] + dusk[c]) << names[c];
    EXPECT_EQ(hits, j["at_class_thresholds"]["classes"][names[c]]["tp"].get<long>()) << names[c];
  }
  long frames = 0;
  for (const auto& [sky, rep] : j["at_class_thresholds_by_sky"].items()) frames += rep["frames"].get<long>();
  EXPECT_EQ(frames, j["frames"].get<long>());
  // The shipped model finds most of the closure's objects in clear weather.
  const auto& cb = j["at_class_thresholds_by_sky"]["clear"]["classes"]["barrier"];
  EXPECT_GE(cb["recall"].get<double>(), 0.5) << cb.dump();
  EXPECT_TRUE(fs::is_regular_file(out / "f1_confidence.png"));
  EXPECT_TRUE(fs::is_regular_file(out / "recall_by_distance.png"));
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left behind: " << e.path();
}

TEST_F(EvalDetectorCli, BadArgumentsExitTwoAndSayWhatIsExpected) {
  const std::string data = " --data " + (kDir / "clear").string() + " --out " + (kDir / "bad").string();
  const std::pair<std::string, std::string> cases[] = {
      {"--iou abc" + data, "--iou expects a number in (0, 1]"},
      {"--iou 1.5" + data, "--iou must be in (0, 1]"},
      {"--limit 0" + data, "--limit expects a whole number of frames >= 1"},
      {"--limit 2.5" + data, "--limit expects a whole number of frames >= 1"},
      {"--limit 1e3" + data, "--limit expects a whole number of frames >= 1"},
      {"--set threshold_barrier=high" + data, "threshold_barrier expects a confidence in [0, 1]"},
      {"--set threshold_cone" + data, "--set expects OPTION=VALUE"},
      {"--data " + (kDir / "missing").string(), "no images/ folder"},
      {"--frobnicate" + data, "unknown argument '--frobnicate'"},
  };
  for (const auto& [args, message] : cases) {
    const rwtest::CommandRun r = run("eval-detector " + args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(kDir / "bad")) << "nothing is written on a usage error";
}

TEST_F(EvalDetectorCli, MalformedTruthRecordIsAnErrorNotACrash) {
  // A copy of the clear set whose first frames.jsonl record has a three-number box.
  const fs::path set = kDir / "malformed";
  fs::remove_all(set);
  fs::copy(kDir / "clear", set, fs::copy_options::recursive);
  std::ifstream in(kDir / "clear" / "frames.jsonl");
  std::ofstream out(set / "frames.jsonl");
  std::string line;
  bool broken = false;
  while (std::getline(in, line)) {
    auto j = nlohmann::json::parse(line);
    if (!broken && !j["truth"].empty()) {
      j["truth"][0]["box"] = {1, 2, 3};
      broken = true;
    }
    out << j.dump() << "\n";
  }
  out.close();
  ASSERT_TRUE(broken);
  const rwtest::CommandRun r = run("eval-detector --data " + set.string() + " --out " + (kDir / "bad").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("frames.jsonl: a record's fields have the wrong type or shape"), std::string::npos) << r.output;
}

// A photographed set in another team's labelling, Roboflow layout: data.yaml beside the split
// folder, its own class ids, images of any size. Cones are graded as traffic_cone, the bicycle
// dropped from the truth, and the report counts the images with a box of a class the set does
// not label.
TEST_F(EvalDetectorCli, AnotherLabellingIsMappedByNameAndItsUngradedClassesAreCounted) {
  const fs::path set = kDir / "photos";
  fs::remove_all(set);
  fs::create_directories(set / "test" / "images");
  fs::create_directories(set / "test" / "labels");
  std::ofstream(set / "data.yaml") << "names: [bicycle, road-cone, plant]\ntest: ../test/images\n";
  const fs::path photo = fs::path(ROADWORK_SOURCE_DIR) / "tests" / "detector" / "data" / "real_cone.jpg";
  fs::copy_file(photo, set / "test" / "images" / "a.jpg");
  fs::copy_file(photo, set / "test" / "images" / "b.jpg");
  std::ofstream(set / "test" / "labels" / "a.txt") << "1 0.5 0.5 0.2 0.3\n0 0.2 0.8 0.1 0.1\n";
  std::ofstream(set / "test" / "labels" / "b.txt") << "2 0.5 0.5 0.2 0.3\n";
  const fs::path out = kDir / "photos_report";
  const rwtest::CommandRun r = run("eval-detector --data " + (set / "test").string() + "/ --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("1 road-cone -> traffic_cone"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0 bicycle -> (not ours)"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(out / "eval_detector.json"));
  EXPECT_EQ(j["truths"]["traffic_cone"].get<long>(), 1);
  EXPECT_EQ(j["truths"]["barrier"].get<long>(), 0);
  const auto& c = j["at_class_thresholds"]["classes"]["traffic_cone"];
  EXPECT_EQ(c["tp"].get<long>() + c["fn"].get<long>(), 1);
  const auto& o = j["classes_the_sets_do_not_label"];
  EXPECT_EQ(o["images"].get<long>(), 2);
  EXPECT_EQ(o["labelled_other_things_dropped"].get<long>(), 2);
  long boxes = 0;
  for (const char* k : {"barrier", "panel_pass_left", "panel_pass_right"}) boxes += o["boxes"][k].get<long>();
  EXPECT_EQ(o["boxes"]["traffic_cone"].get<long>(), 0) << "the set grades cones";
  EXPECT_LE(o["images_with_such_a_box"].get<long>(), std::min<long>(2, boxes));
  EXPECT_NEAR(o["share_without_such_a_box"].get<double>(), 1.0 - o["images_with_such_a_box"].get<double>() / 2, 1e-9);

  // A class id the data.yaml does not name is bad input, with the file and line.
  std::ofstream(set / "test" / "labels" / "b.txt") << "2 0.5 0.5 0.2 0.3\n7 0.5 0.5 0.2 0.3\n";
  const rwtest::CommandRun bad = run("eval-detector --data " + (set / "test").string() + " --out " + (kDir / "bad").string());
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("b.txt:2: class id 7 is not one of the names in"), std::string::npos) << bad.output;
  // Without a data.yaml, ids are the model's own.
  fs::remove(set / "data.yaml");
  const rwtest::CommandRun bare = run("eval-detector --data " + (set / "test").string() + " --out " + (kDir / "bad").string());
  EXPECT_EQ(bare.code, 2) << bare.output;
  EXPECT_NE(bare.output.find("needs a data.yaml naming them"), std::string::npos) << bare.output;
}

}  // namespace
}  // namespace roadwork::test
