// Matching and error figures of roadwork-eval on hand-made files with known errors.
#include <cmath>

#include <gtest/gtest.h>

#include <roadwork/geo.h>

#include "eval_files.h"
#include "eval_input.h"
#include "eval_match.h"
#include "eval_report.h"
#include "finished_roadworks_file.h"

using namespace eval_test;
using roadwork::Vec2;

namespace {

constexpr double E0 = 390000.0, N0 = 5812000.0;
Vec2 at(double x, double y) { return Vec2(E0 + x, N0 + y); }

// Three true sites; detections: site 1 (errors 0.5, 0, 1.0), site 2 (0.1, 0.2, 0.3), nothing for
// site 3, one false site far away and one small duplicate inside site 1.
struct KnownPair {
  TempDir dir;
  std::string truth, detected;
  KnownPair() {
    truth = dir.file("truth.geojson");
    detected = dir.file("roadworks.geojson");
    const Ref t1{at(0, 0), at(20, 0), at(20, 2)}, t2{at(100, 0), at(130, 0), at(130, 3)}, t3{at(300, 0), at(310, 0), at(310, 1)};
    write_text(truth, collection("truth", {truth_site(1, "panels", rect(E0, N0, E0 + 20, N0 + 2), t1),
                                           truth_site(2, "barriers", rect(E0 + 100, N0, E0 + 130, N0 + 3), t2),
                                           truth_site(3, "cones", rect(E0 + 300, N0, E0 + 310, N0 + 1), t3),
                                           truth_object(10, "panel_pass_left", 1, rect(E0, N0, E0 + 0.3, N0 + 0.3)),
                                           truth_object(11, "wall", -1, rect(E0 + 50, N0 + 5, E0 + 60, N0 + 5.3))})
                          .dump());
    const Ref d1{at(0.3, 0.4), at(20, 0), at(20.6, 2.8)};
    const Ref d2{at(100.1, 0), at(130, 0.2), at(130.3, 3)};
    const Ref d3{at(500, 0), at(510, 0), at(510, 1)};
    const Ref d4{at(15, 0), at(18, 0), at(18, 1)};
    write_text(detected,
               collection("detected", {detected_feature(1, "raw", rect(E0 + 0.3, N0 + 0.4, E0 + 20, N0 + 2.1), d1),
                                       detected_feature(1, "hull", rect(E0 + 0.3, N0 + 0.4, E0 + 20, N0 + 2.1), d1),
                                       detected_feature(2, "hull", rect(E0 + 100.1, N0, E0 + 130.3, N0 + 3), d2),
                                       detected_feature(3, "hull", rect(E0 + 500, N0, E0 + 510, N0 + 1), d3),
                                       detected_feature(4, "hull", rect(E0 + 15, N0, E0 + 18, N0 + 1), d4)})
                   .dump());
  }
};

}  // namespace

TEST(EvalMetrics, KnownErrorsGiveExactFigures) {
  KnownPair files;
  const auto truth = roadwork::eval::load_truth(files.truth);
  const auto det = roadwork::eval::load_detected(files.detected);
  ASSERT_EQ(truth.sites.size(), 3u);
  ASSERT_EQ(truth.objects.size(), 2u);
  ASSERT_EQ(det.sites.size(), 4u);
  EXPECT_EQ(truth.utm_zone, "33N");

  const auto ev = roadwork::eval::evaluate(truth, det);
  ASSERT_EQ(ev.matched.size(), 2u);
  EXPECT_EQ(ev.matched[0].truth, 0u);
  EXPECT_EQ(det.sites[ev.matched[0].detected].roadwork_id, 1);
  EXPECT_NEAR(ev.matched[0].errors[0], 0.5, 1e-9);
  EXPECT_NEAR(ev.matched[0].errors[1], 0.0, 1e-9);
  EXPECT_NEAR(ev.matched[0].errors[2], 1.0, 1e-9);
  EXPECT_EQ(det.sites[ev.matched[1].detected].roadwork_id, 2);
  EXPECT_NEAR(ev.matched[1].errors[0], 0.1, 1e-9);
  EXPECT_NEAR(ev.matched[1].errors[1], 0.2, 1e-9);
  EXPECT_NEAR(ev.matched[1].errors[2], 0.3, 1e-9);
  // Site 1: true 20 x 2 = 40 m^2, detected 19.7 x 1.7, shared 19.7 x 1.6.
  EXPECT_NEAR(ev.matched[0].overlap_m2, 31.52, 1e-6);
  EXPECT_NEAR(ev.matched[0].iou, 31.52 / (40.0 + 19.7 * 1.7 - 31.52), 1e-9);

  // Errors 0.5, 0, 1.0, 0.1, 0.2, 0.3: mean 0.35, sample variance 0.655 / 5.
  EXPECT_EQ(ev.overall.points, 6u);
  EXPECT_NEAR(ev.overall.mean, 0.35, 1e-9);
  EXPECT_NEAR(ev.overall.sd, std::sqrt(0.131), 1e-9);
  EXPECT_NEAR(ev.overall.max, 1.0, 1e-9);
  EXPECT_NEAR(ev.by_point[0].mean, 0.3, 1e-9);
  EXPECT_NEAR(ev.by_point[1].mean, 0.1, 1e-9);
  EXPECT_NEAR(ev.by_point[2].mean, 0.65, 1e-9);

  ASSERT_EQ(ev.missed.size(), 1u);
  EXPECT_EQ(truth.sites[ev.missed[0]].site_id, 3);
  ASSERT_EQ(ev.false_sites.size(), 2u);
  EXPECT_EQ(det.sites[ev.false_sites[0].detected].roadwork_id, 3);
  EXPECT_FALSE(ev.false_sites[0].duplicate_of.has_value());
  EXPECT_EQ(det.sites[ev.false_sites[1].detected].roadwork_id, 4);
  ASSERT_TRUE(ev.false_sites[1].duplicate_of.has_value());
  EXPECT_EQ(truth.sites[*ev.false_sites[1].duplicate_of].site_id, 1);
  ASSERT_TRUE(ev.recall && ev.precision);
  EXPECT_NEAR(*ev.recall, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(*ev.precision, 0.5, 1e-12);
}

TEST(EvalMetrics, PairsAreAssignedOneToOneByDecreasingIou) {
  using roadwork::eval::DetectedFile;
  using roadwork::eval::TruthFile;
  TruthFile truth;
  truth.sites.resize(2);
  truth.sites[0].site_id = 1;
  truth.sites[0].outline = rect(E0, N0, E0 + 10, N0 + 1);
  truth.sites[1].site_id = 2;
  truth.sites[1].outline = rect(E0 + 12, N0, E0 + 22, N0 + 1);
  DetectedFile det;
  det.sites.resize(2);
  // A: a merged detection spanning both sites (IoU 6/22 with site 1, 10/22 with site 2).
  det.sites[0].roadwork_id = 1;
  det.sites[0].hull = rect(E0 + 4, N0, E0 + 26, N0 + 1);
  // B: most of site 1 (IoU 0.8).
  det.sites[1].roadwork_id = 2;
  det.sites[1].hull = rect(E0, N0, E0 + 8, N0 + 1);
  const auto ev = roadwork::eval::evaluate(truth, det);
  ASSERT_EQ(ev.matched.size(), 2u);
  EXPECT_EQ(ev.matched[0].truth, 0u);
  EXPECT_EQ(ev.matched[0].detected, 1u);
  EXPECT_NEAR(ev.matched[0].iou, 0.8, 1e-9);
  EXPECT_EQ(ev.matched[1].truth, 1u);
  EXPECT_EQ(ev.matched[1].detected, 0u);
  EXPECT_NEAR(ev.matched[1].iou, 10.0 / 22.0, 1e-9);
  EXPECT_TRUE(ev.false_sites.empty());
  EXPECT_TRUE(ev.missed.empty());
}

TEST(EvalMetrics, OverlapIsExactAtUtmMagnitudes) {
  // Two unit squares offset by half a metre, at a northing of ~5.8e6 m.
  const auto a = rect(E0, N0, E0 + 1, N0 + 1), b = rect(E0 + 0.5, N0 + 0.5, E0 + 1.5, N0 + 1.5);
  EXPECT_NEAR(roadwork::eval::convex_overlap_area(a, b), 0.25, 1e-9);
  EXPECT_EQ(roadwork::eval::convex_overlap_area(a, rect(E0 + 2, N0, E0 + 3, N0 + 1)), 0.0);
  // Clockwise input is accepted too.
  roadwork::Polyline cw(b.rbegin(), b.rend());
  EXPECT_NEAR(roadwork::eval::convex_overlap_area(a, cw), 0.25, 1e-9);
}

TEST(EvalMetrics, NoSitesAndNoDetectionsLeaveRatiosUndefined) {
  const roadwork::eval::TruthFile truth;
  const roadwork::eval::DetectedFile det;
  const auto ev = roadwork::eval::evaluate(truth, det);
  EXPECT_EQ(ev.overall.points, 0u);
  EXPECT_FALSE(ev.recall.has_value());
  EXPECT_FALSE(ev.precision.has_value());
  const auto j = roadwork::eval::json_report(truth, det, ev);
  EXPECT_TRUE(j["mean_error_m"].is_null());
  EXPECT_TRUE(j["recall"].is_null());
  EXPECT_EQ(j["points"], 0);
}

TEST(EvalMetrics, SingleSiteHasZeroSpreadAndSampleSdOtherwise) {
  EXPECT_EQ(roadwork::eval::error_stats({0.4}).sd, 0.0);
  const auto s = roadwork::eval::error_stats({1.0, 3.0});
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.sd, std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(s.max, 3.0);
}

// The file output.geojson writes is what roadwork eval reads: a roadwork placed with known
// offsets from the truth in the local frame comes back with those errors (to the UTM scale
// factor, < 0.1 % here).
TEST(EvalMetrics, ReadsWhatTheGeoJsonWriterWrites) {
  TempDir dir;
  roadwork::GeoOrigin origin;
  origin.latitude = 52.45;
  origin.longitude = 13.29;
  const roadwork::geo::LocalFrame frame(origin);

  roadwork::Roadwork rw;
  rw.id = 7;
  rw.has_origin = true;
  rw.origin = origin;
  rw.outline_world = {{50, 3}, {80, 3}, {80, 6}, {50, 6}};
  rw.hull_world = rw.outline_world;
  rw.start_world = {50.0, 3.3};
  rw.end_world = {80.4, 3.0};
  rw.far_corner_world = {80.0, 6.0};
  rw.length_m = 30.0;
  rw.depth_m = 3.0;
  rw.class_counts = {0, 0, 4, 0};
  roadwork::outputs::FinishedRoadworksFile file(dir.file("roadworks.geojson"), {});
  ASSERT_TRUE(file.open().is_ok());
  ASSERT_TRUE(file.add(rw).is_ok());

  auto utm = [&](double x, double y) {
    const auto u = frame.to_utm(Vec2(x, y));
    return Vec2(u.easting, u.northing);
  };
  roadwork::Polyline outline;
  for (const auto& p : rw.outline_world) outline.push_back(utm(p.x(), p.y()));
  write_text(dir.file("truth.geojson"),
             collection("truth", {truth_site(1, "closure", outline, {utm(50, 3), utm(80, 3), utm(80, 6)})}).dump());

  const auto truth = roadwork::eval::load_truth(dir.file("truth.geojson"));
  const auto det = roadwork::eval::load_detected(dir.file("roadworks.geojson"));
  ASSERT_EQ(det.sites.size(), 1u);
  EXPECT_EQ(det.sites[0].roadwork_id, 7);
  EXPECT_EQ(det.utm_zone, "33N");
  EXPECT_EQ(det.sites[0].object_count, 4);
  const auto ev = roadwork::eval::evaluate(truth, det);
  ASSERT_EQ(ev.matched.size(), 1u);
  EXPECT_NEAR(ev.matched[0].iou, 1.0, 1e-4);  // 0.1 mm rounding on a 30 x 3 m outline
  EXPECT_NEAR(ev.matched[0].errors[0], 0.3, 0.3e-3);
  EXPECT_NEAR(ev.matched[0].errors[1], 0.4, 0.4e-3);
  EXPECT_NEAR(ev.matched[0].errors[2], 0.0, 2e-4);  // the file keeps 0.1 mm
}

// ----------------------------------------------------------------------------- outlines

TEST(EvalOutline, AHullMissingOneLongSideCoversTheRestAndSaysWhere) {
  // True site 40 m x 2 m at UTM magnitudes; the hull covers only the traffic-side half (1 m deep),
  // so the far long side (40 m of the 84 m perimeter) and half of each 2 m end lie beyond 0.5 m.
  const roadwork::Polyline truth = {at(0, 0), at(40, 0), at(40, 2), at(0, 2)};
  const roadwork::Polyline hull = {at(0, 0), at(40, 0), at(40, 1), at(0, 1)};
  const auto r = roadwork::eval::measure_outline(truth, hull, 0.5, 0.01);
  EXPECT_NEAR(r.truth_length_m, 84.0, 1e-6);
  EXPECT_NEAR(r.covered_length_m, 84.0 - 40.0 - 2 * 0.5, 0.05);
  EXPECT_NEAR(r.coverage, 43.0 / 84.0, 1e-3);
  ASSERT_FALSE(r.uncovered.empty());
  // every uncovered piece lies beyond the tolerance, on the far side
  for (const auto& [a, b] : r.uncovered) {
    EXPECT_GT(a.y() - N0, 1.5 - 1e-6);
    EXPECT_GT(b.y() - N0, 1.5 - 1e-6);
  }
  // the hull's boundary: its far side lies 1 m from the outline (less within 1 m of the ends,
  // where the true ends are nearer), the rest on the outline
  EXPECT_NEAR(r.hull_max_m, 1.0, 1e-6);
  EXPECT_NEAR(r.hull_mean_m, (38.0 * 1.0 + 2 * 0.5) / 82.0, 1e-3);
}

TEST(EvalOutline, AHullAtTheOutlineOrAroundItCoversEverything) {
  const roadwork::Polyline truth = {at(0, 0), at(10, 0), at(10, 3), at(0, 3)};
  EXPECT_NEAR(roadwork::eval::measure_outline(truth, truth, 0.5).coverage, 1.0, 1e-9);
  // a hull 0.4 m larger on every side: still within the tolerance, 0.4 m off at worst (corners 0.57)
  const roadwork::Polyline grown = {at(-0.4, -0.4), at(10.4, -0.4), at(10.4, 3.4), at(-0.4, 3.4)};
  const auto r = roadwork::eval::measure_outline(truth, grown, 0.5);
  EXPECT_NEAR(r.coverage, 1.0, 1e-9);
  EXPECT_NEAR(r.hull_max_m, std::sqrt(2 * 0.4 * 0.4), 1e-3);
  EXPECT_EQ(roadwork::eval::measure_outline(truth, {}, 0.5).coverage, 0.0);
  EXPECT_EQ(roadwork::eval::measure_outline({}, truth, 0.5).truth_length_m, 0.0);
}

TEST(EvalOutline, TheReportCarriesCoveragePerSiteAndOverall) {
  roadwork::eval::TruthFile truth;
  truth.utm_zone = "33N";
  roadwork::eval::TruthSite t;
  t.site_id = 1;
  t.outline = {at(0, 0), at(40, 0), at(40, 2), at(0, 2)};
  t.ref = {at(0, 0), at(40, 0), at(40, 2)};
  truth.sites.push_back(t);
  roadwork::eval::DetectedFile det;
  det.utm_zone = "33N";
  roadwork::eval::DetectedSite d;
  d.roadwork_id = 7;
  d.hull = {at(0, 0), at(40, 0), at(40, 1), at(0, 1)};
  d.ref = t.ref;
  det.sites.push_back(d);
  const auto ev = roadwork::eval::evaluate(truth, det, 0.5);
  ASSERT_EQ(ev.matched.size(), 1u);
  ASSERT_TRUE(ev.outline_coverage.has_value());
  EXPECT_NEAR(*ev.outline_coverage, 43.0 / 84.0, 2e-3);
  const auto j = roadwork::eval::json_report(truth, det, ev);
  EXPECT_NEAR(j["sites"][0]["outline"]["coverage"].get<double>(), 43.0 / 84.0, 2e-3);
  EXPECT_NEAR(j["hull_to_truth_max_m"].get<double>(), 1.0, 1e-6);
  EXPECT_EQ(j["outline_tolerance_m"].get<double>(), 0.5);
  const std::string table = roadwork::eval::human_report(truth, det, ev);
  EXPECT_NE(table.find("outline: 0.51"), std::string::npos) << table;
  EXPECT_NE(table.find("of the true outlines within 0.50 m of the hulls"), std::string::npos) << table;
  // a wider tolerance covers the far side too
  EXPECT_NEAR(*roadwork::eval::evaluate(truth, det, 1.0).outline_coverage, 1.0, 1e-6);
}
