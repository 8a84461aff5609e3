// roadwork-eval as a command: JSON fields and types, the table, the map, and exit status 2 with
// a clear message for missing or malformed input.
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "eval_files.h"

using namespace eval_test;

namespace {

constexpr double E0 = 390000.0, N0 = 5812000.0;

// One true site with one object and a route; one detection 0.3 m off at each point.
struct SimplePair {
  TempDir dir;
  std::string truth = dir.file("truth.geojson"), detected = dir.file("roadworks.geojson");
  SimplePair() {
    Json route = {{"type", "Feature"},
                  {"geometry", {{"type", "LineString"}, {"coordinates", {{13.36, 52.45}, {13.3615, 52.4501}}}}},
                  {"properties", {{"kind", "route"}, {"length_m", 100.0}}}};
    const Ref t{{E0, N0}, {E0 + 20, N0}, {E0 + 20, N0 + 2}};
    const Ref d{{E0 + 0.3, N0}, {E0 + 20.3, N0}, {E0 + 20.3, N0 + 2}};
    write_text(truth, collection("truth", {truth_site(1, "panels", rect(E0, N0, E0 + 20, N0 + 2), t),
                                           truth_object(5, "panel_pass_left", 1, rect(E0, N0, E0 + 0.3, N0 + 0.3)), route})
                          .dump(2));
    write_text(detected, collection("detected", {detected_feature(3, "hull", rect(E0 + 0.3, N0, E0 + 20.3, N0 + 2), d)}).dump(2));
  }
};

}  // namespace

TEST(EvalCli, JsonHasTheDocumentedFieldsWithTypes) {
  SimplePair f;
  const auto r = run_eval("--truth " + f.truth + " --detected " + f.detected + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = Json::parse(r.out);
  for (const char* k : {"mean_error_m", "sd_error_m", "max_error_m", "recall", "precision"})
    EXPECT_TRUE(j.at(k).is_number_float()) << k;
  for (const char* k : {"points", "sites_truth", "sites_found", "sites_false", "sites_missed", "sites_detected"})
    EXPECT_TRUE(j.at(k).is_number_unsigned()) << k;
  EXPECT_NEAR(j["mean_error_m"].get<double>(), 0.3, 1e-9);
  EXPECT_NEAR(j["sd_error_m"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j["max_error_m"].get<double>(), 0.3, 1e-9);
  EXPECT_EQ(j["points"], 3);
  EXPECT_EQ(j["sites_truth"], 1);
  EXPECT_EQ(j["sites_found"], 1);
  EXPECT_EQ(j["sites_false"], 0);
  ASSERT_TRUE(j["sites"].is_array());
  ASSERT_EQ(j["sites"].size(), 1u);
  const Json& s = j["sites"][0];
  EXPECT_EQ(s["site_id"], 1);
  EXPECT_EQ(s["roadwork_id"], 3);
  EXPECT_TRUE(s["errors_m"]["start"].is_number());
  EXPECT_TRUE(s["errors_m"]["end"].is_number());
  EXPECT_TRUE(s["errors_m"]["far_corner"].is_number());
  EXPECT_TRUE(j["missed_sites"].is_array());
  EXPECT_TRUE(j["false_sites"].is_array());
  EXPECT_TRUE(j["by_point"]["far_corner"]["mean_error_m"].is_number());
}

TEST(EvalCli, TableNamesSitesAndFigures) {
  SimplePair f;
  const auto r = run_eval("--truth " + f.truth + " --detected " + f.detected);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 'panels'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("#3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("error over 3 points: mean 0.300 m, SD 0.000 m, max 0.300 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 true, 1 found, 0 missed, 0 false; recall 1.00, precision 1.00"), std::string::npos) << r.out;
}

TEST(EvalCli, MapIsAReadablePng) {
  SimplePair f;
  const std::string png = f.dir.file("map.png");
  const auto r = run_eval("--truth " + f.truth + " --detected " + f.detected + " --map " + png);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat img = cv::imread(png);
  ASSERT_FALSE(img.empty());
  // Overview + one site panel side by side.
  EXPECT_EQ(img.cols, 2 * 520);
  EXPECT_EQ(img.rows, 520 + 30);
}

TEST(EvalCli, MissingFileIsExit2NamingIt) {
  SimplePair f;
  const auto r = run_eval("--truth " + f.dir.file("nope.geojson") + " --detected " + f.detected);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("truth file '" + f.dir.file("nope.geojson") + "'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(EvalCli, SyntaxErrorGivesLineAndColumn) {
  SimplePair f;
  write_text(f.detected, "{\"type\": \"FeatureCollection\",\n  \"features\": [\n    {\"type\": \"Feature\",, }\n]}\n");
  const auto r = run_eval("--truth " + f.truth + " --detected " + f.detected);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("detected file '" + f.detected + "': not valid JSON"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 3, column"), std::string::npos) << r.err;
}

TEST(EvalCli, EmptyFileIsMalformed) {
  SimplePair f;
  write_text(f.truth, "");
  const auto r = run_eval("--truth " + f.truth + " --detected " + f.detected);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not valid JSON"), std::string::npos) << r.err;
}

TEST(EvalCli, WrongContentNamesTheJsonPosition) {
  SimplePair f;
  std::ifstream in(f.truth);
  Json doc = Json::parse(in);
  in.close();
  doc["features"][0]["properties"]["start"].erase("northing");
  write_text(f.truth, doc.dump());
  const auto r = run_eval("--truth " + f.truth + " --detected " + f.detected + " --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/features/0/properties/start"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());

  Json det = collection("detected", {});
  det["features"] = Json::array({{{"type", "Feature"}, {"properties", {{"roadwork_id", "seven"}}}}});
  write_text(f.detected, det.dump());
  write_text(f.truth, collection("truth", {}).dump());
  const auto r2 = run_eval("--truth " + f.truth + " --detected " + f.detected);
  EXPECT_EQ(r2.exit_code, 2);
  EXPECT_NE(r2.err.find("/features/0/properties/roadwork_id: expected an integer, found string"), std::string::npos) << r2.err;
}

TEST(EvalCli, SwappedFilesAreCaught) {
  SimplePair f;
  const auto r = run_eval("--truth " + f.detected + " --detected " + f.truth);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("swapped"), std::string::npos) << r.err;
}

TEST(EvalCli, BadUsageIsExit2) {
  EXPECT_EQ(run_eval("--truth").exit_code, 2);
  EXPECT_EQ(run_eval("--detected x.geojson").exit_code, 2);
  const auto r = run_eval("--truth a --detected b --bogus");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown argument '--bogus'"), std::string::npos);
  EXPECT_EQ(run_eval("--help").exit_code, 0);
}
