// Graph-level test with the embedded model: simulator -> detector.yolo_opencv with
// models/roadwork_yolo.onnx -> the paper's fusion -> GeoJSON, on three scenarios (two of them
// never rendered for training): every site found, no site on the trap, localization mean <= 0.2 m.
//
// Runs graphs/sim_demo.yaml when it exists; until then the same graph as graphs/sim_oracle.yaml
// with the oracle replaced by the real detector.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <roadwork/testing.h>

#include "eval_input.h"
#include "eval_match.h"

namespace roadwork::test {
namespace {

namespace fs = std::filesystem;

std::string src(const std::string& p) { return std::string(ROADWORK_SOURCE_DIR) + "/" + p; }

std::string graph_file() {
  if (fs::exists(src("graphs/sim_demo.yaml"))) return src("graphs/sim_demo.yaml");
  std::ifstream in(src("graphs/sim_oracle.yaml"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string g = ss.str();
  const std::regex oracle(R"(type: detector\.oracle\n(\s*)options: \{[^}]*\}\n\s*inputs: \{TRUTH: camera/truth, TRIGGER: lidar/objects\})");
  g = std::regex_replace(g, oracle, "type: detector.yolo_opencv\n$1options: {model: " + src("models/roadwork_yolo.onnx") +
                                        "}\n$1inputs: {IMAGE: camera/image, TRIGGER: lidar/objects}");
  g = std::regex_replace(g, std::regex("subgraph: subgraphs/"), "subgraph: " + src("graphs/subgraphs/"));
  g = std::regex_replace(g, std::regex(R"(\.\./scenarios/)"), src("scenarios/"));
  const std::string path = std::string(ROADWORK_BINARY_DIR) + "/tests/detector/sim_real_model.yaml";
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << g;
  return path;
}

struct Outcome {
  eval::Evaluation evaluation;
  std::string report;
};

Outcome run_scenario(const std::string& scenario) {
  testing::GraphRunner g(graph_file());
  g.set("scenario", src("scenarios/" + scenario)).set("video", "");
  const Status s = g.run();
  EXPECT_TRUE(s.is_ok()) << g.errors();
  const fs::path out(g.out_dir());
  Outcome o;
  o.evaluation = eval::evaluate(eval::load_truth((out / "truth.geojson").string()),
                                eval::load_detected((out / "roadworks.geojson").string()));
  o.report = g.report();
  return o;
}

void expect_sites_found(const std::string& scenario) {
  const Outcome o = run_scenario(scenario);
  const auto& e = o.evaluation;
  EXPECT_TRUE(e.missed.empty()) << scenario << ": " << e.missed.size() << " of " << e.sites_truth << " sites missed";
  EXPECT_TRUE(e.false_sites.empty()) << scenario << ": " << e.false_sites.size() << " false sites";
  ASSERT_GT(e.overall.points, 0u);
  EXPECT_LE(e.overall.mean, 0.2) << scenario << ": reference-point error mean " << e.overall.mean << " m, max "
                                 << e.overall.max << " m";
  std::cout << scenario << ": " << e.matched.size() << "/" << e.sites_truth << " sites, error mean " << e.overall.mean
            << " m (sd " << e.overall.sd << ", max " << e.overall.max << ")\n";
}

TEST(RealModelGraph, UrbanLaneClosure) { expect_sites_found("urban_lane_closure.yaml"); }

TEST(RealModelGraph, LeftLaneClosureNeverSeenInTraining) { expect_sites_found("left_lane_closure.yaml"); }

TEST(RealModelGraph, NoSiteOnTheRedWhitePostTrap) {
  const Outcome o = run_scenario("trap_red_white_posts.yaml");
  EXPECT_EQ(o.evaluation.sites_truth, 0u);
  EXPECT_EQ(o.evaluation.sites_detected, 0u) << "a roadwork was reported on a drive without any";
}

}  // namespace
}  // namespace roadwork::test
