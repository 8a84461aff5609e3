// Ground truth: outlines, reference points from visible vertices only, and truth.geojson.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <roadwork/geo.h>
#include <roadwork/geometry.h>

#include <filesystem>
#include <fstream>

#include "roadwork_sim/truth.h"
#include "sim_test_util.h"

namespace roadwork::sim {
namespace {

std::unique_ptr<World> suite_world(const std::string& name) {
  Diagnostics diag;
  auto w = load_world(testing::source_path("scenarios/" + name), BuildOptions{}, diag);
  EXPECT_TRUE(w) << diag.to_string();
  return w;
}

bool contains_vertex(const Polyline& pts, const Vec2& p) {
  for (const auto& q : pts)
    if ((q - p).norm() < 1e-12) return true;
  return false;
}

TEST(SegmentCrossesInterior, TouchingIsNotCrossing) {
  const Polyline square{Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};
  EXPECT_TRUE(segment_crosses_interior(Vec2(-1, 0.5), Vec2(2, 0.5), square));
  EXPECT_TRUE(segment_crosses_interior(Vec2(-1, 0.5), Vec2(0.5, 0.5), square));
  EXPECT_FALSE(segment_crosses_interior(Vec2(-1, 0), Vec2(2, 0), square));      // along an edge
  EXPECT_FALSE(segment_crosses_interior(Vec2(-1, -1), Vec2(0, 0), square));     // ends on a corner
  EXPECT_FALSE(segment_crosses_interior(Vec2(-1, 2), Vec2(2, 2), square));
}

TEST(GroundTruth, HiddenFarEndDoesNotCount) {
  auto w = suite_world("hidden_far_end.yaml");
  ASSERT_TRUE(w);
  const GroundTruth gt = compute_ground_truth(*w);
  ASSERT_EQ(gt.sites.size(), 1u);
  const SiteTruth& s = gt.sites[0];
  // The enclosure: s 100..130 on the road, lateral -9.6 .. -3.7. The back row (s = 130) and the
  // outer row (d = -9.6, behind the near row) are hidden from the driven lane.
  const Road& road = w->roads[0];
  int back_or_outer = 0, near_row = 0, front_row = 0;
  for (const auto& v : s.visible_vertices) {
    double st, d;
    road.ref.project(v, &st, &d);
    if (st > 129.8 && d < -4.0) ++back_or_outer;
    if (d < -9.4 && st > 100.5) ++back_or_outer;
    if (d > -3.8 && st > 100.5 && st < 129.5) ++near_row;
    if (st < 100.1 && st > 99.9) ++front_row;
  }
  EXPECT_EQ(back_or_outer, 0);
  EXPECT_GT(near_row, 10);
  EXPECT_GT(front_row, 4);
  // Every footprint vertex of the site is either visible or hidden, and the hull holds them all.
  size_t all = 0;
  for (auto id : s.object_ids) all += w->object(id)->model.footprint.size();
  EXPECT_LT(s.visible_vertices.size(), all);
  for (auto id : s.object_ids)
    EXPECT_TRUE(geometry::polygon_contains(s.hull, w->object(id)->model.footprint));
}

TEST(GroundTruth, ReferencePointsComeFromTheSdkOnVisibleVertices) {
  for (const char* name : {"urban_lane_closure.yaml", "bend_both_sides.yaml", "intersection_blockage.yaml"}) {
    auto w = suite_world(name);
    ASSERT_TRUE(w);
    const GroundTruth gt = compute_ground_truth(*w);
    ASSERT_EQ(gt.sites.size(), w->sites.size());
    for (const auto& s : gt.sites) {
      ASSERT_FALSE(s.visible_vertices.empty()) << name;
      Vec2 point, heading;
      ASSERT_TRUE(geometry::driving_frame(gt.route, s.visible_vertices, &point, &heading));
      const auto r = geometry::reference_points(s.visible_vertices, point, heading);
      EXPECT_EQ(r.start, s.reference.start);
      EXPECT_EQ(r.end, s.reference.end);
      EXPECT_EQ(r.far_corner, s.reference.far_corner);
      EXPECT_TRUE(contains_vertex(s.visible_vertices, s.reference.far_corner));
      EXPECT_GT(s.length_m, 5.0);
    }
  }
}

TEST(GroundTruth, UrbanClosureReferencePointsAreWhereTheSiteIs) {
  auto w = suite_world("urban_lane_closure.yaml");
  ASSERT_TRUE(w);
  const GroundTruth gt = compute_ground_truth(*w);
  const Road& road = w->roads[0];
  double s0, d0, s1, d1;
  road.ref.project(gt.sites[0].reference.start, &s0, &d0);
  road.ref.project(gt.sites[0].reference.end, &s1, &d1);
  // The taper starts at s = 90 near the kerb; the panel line ends at s = 160.
  EXPECT_NEAR(s0, 90.0, 0.5);
  EXPECT_NEAR(s1, 160.0, 0.5);
  EXPECT_NEAR(gt.sites[0].length_m, 70.0, 1.5);
}

TEST(TruthGeoJson, FollowsTheFormat) {
  auto w = suite_world("multi_site_drive.yaml");
  ASSERT_TRUE(w);
  const GroundTruth gt = compute_ground_truth(*w);
  const auto path = std::filesystem::temp_directory_path() / "roadwork_sim_truth_test.geojson";
  std::string error;
  ASSERT_TRUE(write_truth_geojson(*w, gt, path.string(), &error)) << error;
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  nlohmann::json doc;
  std::ifstream(path) >> doc;
  EXPECT_EQ(doc["type"], "FeatureCollection");
  EXPECT_EQ(doc["roadwork"]["kind"], "truth");
  EXPECT_EQ(doc["roadwork"]["format_version"], 1);
  EXPECT_EQ(doc["roadwork"]["utm_zone"], "33N");
  EXPECT_EQ(doc["roadwork"]["epsg"], 32633);
  const geo::LocalFrame frame(w->origin);
  int sites = 0, objects = 0, routes = 0;
  for (const auto& f : doc["features"]) {
    const auto& p = f["properties"];
    const std::string kind = p["kind"];
    if (kind == "site") {
      ++sites;
      const auto& ring = f["geometry"]["coordinates"][0];
      EXPECT_EQ(ring.front(), ring.back());  // closed
      for (const char* key : {"start", "end", "far_corner"}) {
        const auto& pt = p[key];
        const Vec2 local(pt["x"].get<double>(), pt["y"].get<double>());
        const auto ll = frame.to_lonlat(local);
        const auto u = frame.to_utm(local);
        EXPECT_NEAR(pt["lon"].get<double>(), ll.lon, 1e-12);
        EXPECT_NEAR(pt["lat"].get<double>(), ll.lat, 1e-12);
        EXPECT_NEAR(pt["easting"].get<double>(), u.easting, 1e-6);
        EXPECT_NEAR(pt["northing"].get<double>(), u.northing, 1e-6);
      }
      EXPECT_TRUE(p.contains("site_id") && p.contains("site_type") && p.contains("length_m") && p.contains("depth_m"));
      EXPECT_FALSE(p["object_ids"].empty());
    } else if (kind == "object") {
      ++objects;
      const std::string cls = p["class"];
      if (p["class_id"].get<int>() >= 0) {
        EXPECT_FALSE(p["site_id"].is_null()) << cls;
      } else {
        EXPECT_TRUE(p["site_id"].is_null()) << cls;
      }
    } else if (kind == "route") {
      ++routes;
      EXPECT_EQ(f["geometry"]["type"], "LineString");
    }
  }
  int scenario_objects = 0;
  for (const auto& o : w->objects) scenario_objects += !o.scenery();
  EXPECT_EQ(sites, 3);
  EXPECT_EQ(objects, scenario_objects);
  EXPECT_EQ(routes, 1);
}

}  // namespace
}  // namespace roadwork::sim
