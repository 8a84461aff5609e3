// Graph-level tests: the simulator's scenario suite through the fusion graphs with the oracle
// detector at 10 cm LiDAR noise, rendering off. Finished roadworks are compared with the
// simulator's truth.geojson: every site found, none false, none on traps, start/end/far-corner
// errors; same output on a repeated run; the bend where the paper's grouping merges across the
// road and the curve-aware one does not; cones and the IoU kind.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <roadwork/geo.h>
#include <roadwork/geometry.h>
#include <roadwork/messages.h>
#include <roadwork/testing.h>

#include "eval_outline.h"
#include "suite_drive.h"

using roadwork::Roadwork;
using roadwork::Roadworks;
using roadwork::Vec2;

namespace {

using namespace roadwork::suite;
const std::string kPaper = kRoot + "/graphs/sim_oracle.yaml";
const std::string kCurveAware = kRoot + "/graphs/sim_oracle_curve_aware.yaml";

bool mixes_road_sides(const Roadwork& r) {
  return r.class_counts[roadwork::kPanelPassLeft] > 0 && r.class_counts[roadwork::kPanelPassRight] > 0;
}

}  // namespace

// Every site of the suite found, no roadwork away from the true sites, localized to the paper's
// target and better: mean start/end/far-corner error <= 0.15 m, max <= 0.5 m. Fragments (a part
// of a true site the grouping rules cannot attach, e.g. an enclosure's far row seen through a
// gap while the rows joining it stay hidden) are counted and printed, not failed on. Three
// groups, so that CTest can run them side by side.
class GraphSuiteGroup : public ::testing::TestWithParam<std::vector<std::string>> {};

TEST_P(GraphSuiteGroup, EverySiteFoundAndLocalizedWithTheOracleDetector) {
  std::vector<PointError> all;
  std::ostringstream table;
  for (const std::string& sc : GetParam()) {
    const Score s = score(sc, drive(kCurveAware, sc));
    EXPECT_EQ(s.found, s.truth) << sc << ": a site was missed";
    EXPECT_EQ(s.false_sites, 0) << sc << ": roadworks away from every true site";
    for (const auto& [site, share] : s.coverage)
      EXPECT_GE(share, 0.95) << sc << " " << site << ": share of the true outline within 0.5 m of the hull";
    double mean = 0.0, max = 0.0;
    for (const auto& e : s.errors) {
      mean += e.error / static_cast<double>(s.errors.size());
      max = std::max(max, e.error);
    }
    char line[160];
    std::snprintf(line, sizeof line, "%-28s sites %d/%d fragments %d false %d mean %.3f max %.3f\n", sc.c_str(),
                  s.found, s.truth, s.fragments, s.false_sites, mean, max);
    table << line;
    all.insert(all.end(), s.errors.begin(), s.errors.end());
  }
  ASSERT_FALSE(all.empty());
  double mean = 0.0;
  for (const auto& e : all) {
    mean += e.error / static_cast<double>(all.size());
    EXPECT_LE(e.error, 0.5) << e.scenario << " " << e.site << " " << e.point;
  }
  std::printf("%sall: %zu points, mean %.3f m\n", table.str().c_str(), all.size(), mean);
  EXPECT_LE(mean, 0.15);
}

INSTANTIATE_TEST_SUITE_P(
    Scenarios, GraphSuiteGroup,
    ::testing::ValuesIn(kSuiteGroups));

TEST(GraphSuite, NoRoadworkOnTrapScenarios) {
  for (const char* sc : {"trap_red_white_posts", "trap_orange_bins", "trap_walls_parked_cars"}) {
    const Drive d = drive(kPaper, sc);
    EXPECT_TRUE(d.finished.empty()) << sc << ": " << d.finished.size() << " roadworks";
  }
}

// At 100 km/h T(v) = 2: two detections in a row confirm an object, so the detector's false
// positives on look-alike distractors are what decides. With the paper's false-positive rate
// (the oracle's defaults) the traps stay empty.
TEST(GraphSuite, NoRoadworkOnTrapScenariosAt100KmH) {
  for (const char* sc : {"trap_red_white_posts", "trap_orange_bins"}) {
    const Drive d = drive(kCurveAware, sc, {{"speed_kmh", "100"}});
    EXPECT_TRUE(d.finished.empty()) << sc << ": " << d.finished.size() << " roadworks";
  }
}

// The cases that failed away from the scenarios' own speeds, each for its own reason: the far
// corner of a smooth arc (30 km/h), a first panel matched too rarely for T(v) = 3 within the hit
// window (80 km/h), a sidewalk row the ECU reports in pieces under changing ids (100 km/h), a
// cone taper's corner (100 km/h).
TEST(GraphSuite, HardCasesAtOtherSpeedsAreFoundWholeAndLocalized) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"curve_barrier_closure", "30"}, {"excavation_barriers", "80"}, {"sidewalk_excavation", "100"},
      {"cone_temporary", "100"}};
  for (const auto& [sc, kmh] : cases) {
    const Score s = score(sc, drive(kCurveAware, sc, {{"speed_kmh", kmh}}));
    EXPECT_EQ(s.found, s.truth) << sc << " at " << kmh << " km/h";
    EXPECT_EQ(s.false_sites, 0) << sc << " at " << kmh << " km/h";
    EXPECT_EQ(s.fragments, 0) << sc << " at " << kmh << " km/h";
    for (const auto& e : s.errors) EXPECT_LE(e.error, 0.5) << sc << " at " << kmh << " km/h: " << e.site << " " << e.point;
  }
}

// Where a barrier row closes the lane, its kerb-side end is a corner of the site that an outline
// of one point per later object (the paper's rule, `later_points: last`, and the former default
// `extended`) leaves out; every point of every object keeps it, at the speeds of the study.
TEST(GraphSuite, OutlinesKeepTheKerbSideEndOfABarrierRowAcrossTheLane) {
  for (const std::string sc : {"urban_panels_barrier_end", "motorway_lane_closure"}) {
    for (const char* kmh : {"30", "100"}) {
      const Score s = score(sc, drive(kCurveAware, sc, {{"speed_kmh", kmh}}));
      ASSERT_EQ(s.found, s.truth) << sc << " at " << kmh << " km/h";
      for (const auto& [site, share] : s.coverage) EXPECT_GE(share, 0.95) << sc << " " << site << " at " << kmh << " km/h";
    }
    const Score paper = score(sc, drive(kCurveAware, sc, {{"fusion/aggregator.later_points", "last"}}));
    ASSERT_EQ(paper.coverage.size(), 1u) << sc;
    EXPECT_LT(paper.coverage[0].second, 0.8) << sc << ": the paper's rule should miss the row's far end";
  }
}

// A 1 km barrier row, which the ECU reports in pieces that the aggregator fuses into one object:
// one site, localized at both ends and at the taper's corner as a 100 m row is. (With every
// point of the row matched against each frame and at most 256 of them, the row was thinned to
// 4 m spacing, its taper lost and its start 4.2 m off; its coverage cells ran out at 900 m and
// split off the rest.)
TEST(GraphSuite, AOneKilometreBarrierRowIsOneSiteLocalizedAtBothEnds) {
  const std::string sc = "../bench/fusion/scenarios/barrier_row_1km";
  const Score s = score(sc, drive(kCurveAware, sc));
  EXPECT_EQ(s.found, 1);
  EXPECT_EQ(s.false_sites, 0);
  EXPECT_EQ(s.fragments, 0);
  for (const auto& e : s.errors) EXPECT_LE(e.error, 0.5) << e.point;
  for (const auto& [site, share] : s.coverage) EXPECT_GE(share, 0.95) << site;
}

TEST(GraphSuite, ARepeatedRunGivesTheSameOutput) {
  const Drive a = drive(kPaper, "excavation_barriers");
  const Drive b = drive(kPaper, "excavation_barriers");
  ASSERT_FALSE(a.finished.empty());
  ASSERT_EQ(a.finished.size(), b.finished.size());
  for (size_t i = 0; i < a.finished.size(); ++i) {
    const Roadwork &x = a.finished[i], &y = b.finished[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.class_counts, y.class_counts);
    EXPECT_EQ(x.first_seen, y.first_seen);
    EXPECT_EQ(x.last_seen, y.last_seen);
    ASSERT_EQ(x.outline_world.size(), y.outline_world.size());
    for (size_t k = 0; k < x.outline_world.size(); ++k) EXPECT_EQ(x.outline_world[k], y.outline_world[k]);  // bit for bit
    EXPECT_EQ(x.length_m, y.length_m);
    EXPECT_EQ(x.depth_m, y.depth_m);
  }
}

// The paper's named limitation: in a bend, panels on opposite sides of the road line up along
// the vehicle's heading and are merged into one site. The curve-aware rule keeps the two.
TEST(GraphSuite, InTheBendThePaperRuleMergesAcrossTheRoadTheCurveAwareRuleDoesNot) {
  const Drive paper = drive(kPaper, "bend_both_sides");
  int mixed = 0;
  for (const Roadwork& r : paper.finished) mixed += mixes_road_sides(r);
  EXPECT_GE(mixed, 1) << "the paper's rule kept the two sides apart";

  const Drive curve = drive(kCurveAware, "bend_both_sides");
  for (const Roadwork& r : curve.finished) EXPECT_FALSE(mixes_road_sides(r)) << "site " << r.id;
  const Score s = score("bend_both_sides", curve);
  EXPECT_EQ(s.truth, 2);
  EXPECT_EQ(s.found, 2);
  EXPECT_EQ(s.false_sites + s.fragments, 0);
}

// DESIGN §4.4: against contour boxes at the assumed 1.60 m, the paper's full IoU can never
// match a 0.75 m cone; width-only IoU does, and the cone site is found.
TEST(GraphSuite, ConeSitesNeedWidthOnlyIou) {
  const Drive full = drive(kPaper, "cone_temporary", {{"iou_kind", "full"}});
  EXPECT_TRUE(full.finished.empty());
  const Drive width = drive(kPaper, "cone_temporary", {{"iou_kind", "width"}});
  const Score s = score("cone_temporary", width);
  EXPECT_EQ(s.found, 1);
  EXPECT_EQ(s.false_sites, 0);
}
