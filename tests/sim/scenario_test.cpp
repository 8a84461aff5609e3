// Scenario validation: every problem reported with file:line and what was expected; the whole
// suite validates and drives at the study speeds.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "roadwork_sim/trajectory.h"
#include "run_command.h"
#include "sim_test_util.h"

namespace roadwork::sim {
namespace {

using testing::diagnose;
using testing::straight_road;

// 1-based line of the first occurrence of `marker` in `text`.
int line_of(const std::string& text, const std::string& marker) {
  const size_t pos = text.find(marker);
  EXPECT_NE(pos, std::string::npos) << marker;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

// The diagnostic on `line` whose message contains `needle`, or "".
std::string find(const Diagnostics& d, int line, const std::string& needle) {
  for (const auto& item : d.items())
    if (item.line == line && item.message.find(needle) != std::string::npos) return item.to_string();
  return {};
}

std::string all(const Diagnostics& d) { return d.to_string(); }

TEST(ScenarioValidation, ValidScenarioHasNoDiagnostics) {
  const auto d = diagnose(straight_road("distractors:\n  - {class: post, s: 50, d: -4.5}\n"));
  EXPECT_TRUE(d.empty()) << all(d);
}

TEST(ScenarioValidation, UnknownClassSuggestsTheClosest) {
  const std::string y = straight_road("distractors:\n  - {class: barier, s: 50, d: -4.5}\n");
  const auto d = diagnose(y);
  const std::string m = find(d, line_of(y, "barier"), "unknown class 'barier'");
  ASSERT_FALSE(m.empty()) << all(d);
  EXPECT_NE(m.find("did you mean 'barrier'"), std::string::npos) << m;
  EXPECT_NE(m.find("bad.yaml:" + std::to_string(line_of(y, "barier")) + ":"), std::string::npos) << m;
}

TEST(ScenarioValidation, UnknownKeysSuggestTheClosest) {
  const std::string y = straight_road("distractors:\n  - {class: post, s: 50, dd: -4.5}\nsite: []\n");
  const auto d = diagnose(y);
  EXPECT_NE(find(d, line_of(y, "dd:"), "unknown key 'dd'").find("did you mean 'd'"), std::string::npos) << all(d);
  EXPECT_NE(find(d, line_of(y, "site:"), "unknown key 'site'").find("did you mean 'sites'"), std::string::npos) << all(d);
}

TEST(ScenarioValidation, ObjectOffTheRoadSurface) {
  const std::string y = straight_road("distractors:\n  - {class: bin, s: 60, d: -20}\n");
  const auto d = diagnose(y);
  EXPECT_FALSE(find(d, line_of(y, "class: bin"), "off the road surface").empty()) << all(d);
}

TEST(ScenarioValidation, OverlappingObjects) {
  const std::string y =
      straight_road("distractors:\n  - {class: bin, s: 60, d: -5}\n  - {class: post, s: 60.1, d: -5.1}\n");
  const auto d = diagnose(y);
  const std::string m = find(d, line_of(y, "class: bin"), "overlaps");
  ASSERT_FALSE(m.empty()) << all(d);
  EXPECT_NE(m.find("line " + std::to_string(line_of(y, "class: post"))), std::string::npos) << m;
}

TEST(ScenarioValidation, NegativeAndAbsurdSpeeds) {
  std::string y = straight_road("");
  y.replace(y.find("speed_kmh: 50"), 13, "speed_kmh: -30");
  auto d = diagnose(y);
  EXPECT_FALSE(find(d, line_of(y, "speed_kmh"), "speed must be positive").empty()) << all(d);
  y.replace(y.find("speed_kmh: -30"), 14, "speed_kmh: [[0, 50], [100, 400]]");
  d = diagnose(y);
  EXPECT_FALSE(find(d, line_of(y, "speed_kmh"), "400 km/h is not a plausible").empty()) << all(d);
}

TEST(ScenarioValidation, RouteLeavingTheRoad) {
  std::string y = straight_road("");
  y.replace(y.find("to: 180"), 7, "to: 500");
  const auto d = diagnose(y);
  EXPECT_FALSE(find(d, line_of(y, "route:"), "route leaves the road").empty()) << all(d);
}

TEST(ScenarioValidation, RouteLaneMustExist) {
  std::string y = straight_road("");
  y.replace(y.find("lane: 1"), 7, "lane: 3");
  const auto d = diagnose(y);
  EXPECT_FALSE(find(d, line_of(y, "route:"), "has 1 lane(s)").empty()) << all(d);
}

TEST(ScenarioValidation, RouteThroughAnObject) {
  const std::string y = straight_road("distractors:\n  - {class: bin, s: 60, d: -1.75}\n");
  const auto d = diagnose(y);
  EXPECT_FALSE(find(d, line_of(y, "class: bin"), "passes through bin").empty()) << all(d);
}

TEST(ScenarioValidation, MissingRigParameters) {
  std::string y = straight_road("");
  y.replace(y.find("rig: {preset: madeingermany}"), 28, "rig:\n  camera: {width: 1820, height: 940}\n  preset: none");
  const auto d = diagnose(y);
  const int cam = line_of(y, "camera:");
  EXPECT_FALSE(find(d, cam, "rig.camera: missing 'fx'").empty()) << all(d);
  EXPECT_FALSE(find(d, cam, "rig.camera: missing 'position'").empty()) << all(d);
  EXPECT_FALSE(find(d, line_of(y, "rig:") + 1, "missing").empty()) << all(d);
  EXPECT_NE(all(d).find("rig: missing 'lux'"), std::string::npos) << all(d);
  EXPECT_NE(all(d).find("rig: missing 'ecu'"), std::string::npos) << all(d);
}

TEST(ScenarioValidation, NoRigAtAll) {
  std::string y = straight_road("");
  y.replace(y.find("rig: {preset: madeingermany}\n"), 29, "");
  const auto d = diagnose(y);
  EXPECT_NE(all(d).find("missing 'rig'"), std::string::npos) << all(d);
}

TEST(ScenarioValidation, YamlSyntaxErrorHasLineAndColumn) {
  const std::string y = "name: x\nroads: [\n  {id: a\n";
  const auto d = diagnose(y);
  ASSERT_EQ(d.size(), 1u) << all(d);
  EXPECT_GT(d.items()[0].line, 0);
  EXPECT_NE(d.items()[0].message.find("YAML syntax error"), std::string::npos);
}

TEST(ScenarioValidation, EveryProblemIsReportedAtOnce) {
  std::string y = straight_road(
      "distractors:\n  - {class: barier, s: 50, d: -4.5}\n  - {class: post, s: 60, d: -4.5, colour: red}\n"
      "sites:\n  - {name: a, generator: lane_closure, from: 10, length: 30, lanes: 2}\n");
  y.replace(y.find("speed_kmh: 50"), 13, "speed_kmh: 0");
  const auto d = diagnose(y);
  EXPECT_GE(d.size(), 3u) << all(d);
  EXPECT_FALSE(find(d, line_of(y, "barier"), "unknown class").empty()) << all(d);
  EXPECT_FALSE(find(d, line_of(y, "colour"), "unknown key 'colour'").empty()) << all(d);
  EXPECT_FALSE(find(d, line_of(y, "speed_kmh"), "speed must be positive").empty()) << all(d);
}

TEST(ScenarioValidation, SiteGeneratorRules) {
  // Cones only for short temporary sites; a closure cannot close more lanes than the road has.
  const std::string y = straight_road(
      "sites:\n  - {name: long_cones, generator: cone_closure, from: 40, length: 80, lanes: 1}\n"
      "  - {name: too_many, generator: lane_closure, from: 40, length: 30, lanes: 2}\n",
      200.0, 1);
  const auto d = diagnose(y);
  EXPECT_FALSE(find(d, line_of(y, "long_cones"), "cones only mark short temporary sites").empty()) << all(d);
  EXPECT_FALSE(find(d, line_of(y, "too_many"), "closes 2 lane(s)").empty()) << all(d);
}

TEST(ScenarioValidation, BarrierElementLength) {
  const std::string y = straight_road("sites:\n  - {name: a, objects: [{class: barrier, s: 60, d: -5, length: 3.0}]}\n");
  const auto d = diagnose(y);
  EXPECT_FALSE(find(d, line_of(y, "length: 3.0"), "barrier elements are 1.6 .. 2.0 m long").empty()) << all(d);
}

TEST(ScenarioValidation, ValuesOutOfRangeNameTheRange) {
  std::string y = straight_road("");
  y.replace(y.find("lane_width: 3.5"), 15, "lane_width: 9");
  const auto d = diagnose(y);
  EXPECT_FALSE(find(d, line_of(y, "lane_width"), "expected 2 .. 5").empty()) << all(d);
}

std::vector<std::string> suite_files() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(testing::source_path("scenarios")))
    if (e.path().extension() == ".yaml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ScenarioSuite, EveryFileValidates) {
  const auto files = suite_files();
  ASSERT_GE(files.size(), 15u);
  int sites = 0, traps = 0;
  for (const auto& f : files) {
    Diagnostics diag(f);
    auto w = load_world(f, BuildOptions{}, diag);
    ASSERT_TRUE(w) << diag.to_string();
    EXPECT_FALSE(w->name.empty()) << f;
    if (w->sites.empty()) ++traps; else sites += static_cast<int>(w->sites.size());
  }
  EXPECT_GE(sites, 11);  // at least the eleven kinds of site of the paper's evaluation
  EXPECT_GE(traps, 3);
}

TEST(ScenarioSuite, DrivableAtStudySpeeds) {
  for (const auto& f : suite_files()) {
    if (f.find("long") != std::string::npos) continue;
    for (double v : {30.0, 50.0, 80.0, 100.0}) {
      BuildOptions bo;
      bo.speed_kmh = v;
      Diagnostics diag(f);
      auto w = load_world(f, bo, diag);
      ASSERT_TRUE(w) << diag.to_string();
      const Trajectory t(w->route);
      EXPECT_NEAR(t.duration(), w->route.distance / (v / 3.6), 1e-6) << f << " at " << v;
      EXPECT_NEAR(t.at(t.duration() / 2).speed, v / 3.6, 1e-9);
      // Short drives: the suite must stay fast to run.
      EXPECT_LT(w->route.distance, 800.0) << f;
    }
  }
}

TEST(ScenarioSuite, LongLoopLastsTwoHours) {
  Diagnostics diag;
  auto w = load_world(testing::source_path("scenarios/long_loop_2h.yaml"), BuildOptions{}, diag);
  ASSERT_TRUE(w) << diag.to_string();
  EXPECT_TRUE(w->route.loop);
  EXPECT_GE(Trajectory(w->route).duration(), 2 * 3600.0);
}

std::filesystem::path sim_tool_dir() {
  const auto dir = std::filesystem::temp_directory_path() / "roadwork_sim_validate_test";
  std::filesystem::create_directories(dir);
  return dir;
}

// roadwork-sim run with `args`, its output kept in `log_name` of that folder.
rwtest::CommandRun run_sim_tool(const std::string& args, const std::string& log_name) {
  return rwtest::run_command(std::string(ROADWORK_BINARY_DIR) + "/bin/roadwork-sim " + args,
                             (sim_tool_dir() / log_name).string());
}

TEST(ToolValidate, ExitsTwoWithFileAndLine) {
  const std::string y = straight_road("distractors:\n  - {class: barier, s: 50, d: -4.5}\n");
  const std::string bad = (sim_tool_dir() / "bad.yaml").string();
  std::ofstream(bad) << y;
  const rwtest::CommandRun r = run_sim_tool("validate " + bad, "log.txt");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find(bad + ":" + std::to_string(line_of(y, "barier")) + ":"), std::string::npos) << r.output;
  EXPECT_EQ(run_sim_tool("validate " + testing::source_path("scenarios/cone_temporary.yaml"), "log.txt").code, 0);
}

TEST(ToolRenderDataset, BadSkyWeightsExitTwoAndSayWhatIsExpected) {
  const std::string out = (sim_tool_dir() / "sky_out").string();
  for (const std::string w : {"1,2", "0,0,0", "1,-1,1", "a,b,c", "1,1,1,1"}) {
    const rwtest::CommandRun r = run_sim_tool("render-dataset --out " + out + " --all --sky-weights " + w, "sky.txt");
    EXPECT_EQ(r.code, 2) << w;
    EXPECT_NE(r.output.find("--sky-weights needs three weights >= 0 for clear,overcast,dusk"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(out)) << "nothing is rendered on a usage error";
}

TEST(ToolRenderDataset, SpeedsThatAreNoNumberExitTwo) {
  // "nan" passed every range check before the strict parse: nan <= 0 and nan > 250 are false.
  const std::string out = (sim_tool_dir() / "speed_out").string();
  for (const std::string v : {"nan", "50,nan", "inf", "50x", "0"}) {
    const rwtest::CommandRun r = run_sim_tool("render-dataset --out " + out + " --all --speeds " + v, "speed.txt");
    EXPECT_EQ(r.code, 2) << v;
    EXPECT_NE(r.output.find("render-dataset: bad speed"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace roadwork::sim
