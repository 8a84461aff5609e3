// roadworks.geojson content: valid RFC 7946 polygons, correct lon/lat for a known origin, UTM
// properties, degenerate outlines, missing origin.
#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <roadwork/geometry.h>

#include "finished_roadworks_file.h"
#include "roadwork_geojson.h"
#include "test_dir.h"

using nlohmann::json;
using roadwork::Polyline;
using roadwork::Vec2;
using roadwork::outputs::FinishedRoadworksFile;
using roadwork::outputs::make_valid_ring;
using outputs_test::slurp;
using outputs_test::TempDir;

namespace {

constexpr double kLat = 52.45, kLon = 13.29;
constexpr double kPi = 3.14159265358979323846;

roadwork::Roadwork sample_roadwork(std::uint64_t id, double x0 = 20.0) {
  roadwork::Roadwork rw;
  rw.id = id;
  rw.has_origin = true;
  rw.origin.latitude = kLat;
  rw.origin.longitude = kLon;
  rw.origin.altitude = 40.0;
  // Recorded clockwise on purpose: the writer must orient it.
  rw.outline_world = {{x0, 3.0}, {x0, 5.0}, {x0 + 10, 5.5}, {x0 + 30, 5.0}, {x0 + 30, 3.0}};
  rw.hull_world = {{x0, 3.0}, {x0 + 30, 3.0}, {x0 + 30, 5.0}, {x0 + 10, 5.5}, {x0, 5.0}};
  rw.length_m = 30.0;
  rw.depth_m = 2.5;
  rw.start_world = {x0, 3.0};
  rw.end_world = {x0 + 30, 3.0};
  rw.far_corner_world = {x0 + 30, 5.0};
  rw.first_seen = roadwork::from_seconds(4.1);
  rw.last_seen = roadwork::from_seconds(13.9);
  rw.class_counts = {1, 0, 5, 2};
  rw.finished = true;
  rw.close_reason = "distance";
  return rw;
}

// WGS84 east/north metres -> degrees at the origin, from the ellipsoid's radii of curvature.
double deg_lon_for_east(double metres) {
  const double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  const double phi = kLat * kPi / 180, n = a / std::sqrt(1 - e2 * std::sin(phi) * std::sin(phi));
  return metres / (n * std::cos(phi)) * 180 / kPi;
}
double deg_lat_for_north(double metres) {
  const double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  const double phi = kLat * kPi / 180, s2 = std::sin(phi) * std::sin(phi);
  const double m = a * (1 - e2) / std::pow(1 - e2 * s2, 1.5);
  return metres / m * 180 / kPi;
}

double ring_signed_area(const json& ring) {
  double a = 0;
  for (size_t i = 0; i + 1 < ring.size(); ++i)
    a += ring[i][0].get<double>() * ring[i + 1][1].get<double>() - ring[i + 1][0].get<double>() * ring[i][1].get<double>();
  return 0.5 * a;
}

void expect_valid_polygon(const json& geometry) {
  ASSERT_EQ(geometry["type"], "Polygon");
  ASSERT_EQ(geometry["coordinates"].size(), 1u);
  const json& ring = geometry["coordinates"][0];
  ASSERT_GE(ring.size(), 4u);
  EXPECT_EQ(ring.front(), ring.back()) << "ring not closed";
  for (const auto& p : ring) {
    ASSERT_EQ(p.size(), 2u);
    EXPECT_GE(p[0].get<double>(), -180.0);
    EXPECT_LE(p[0].get<double>(), 180.0);
    EXPECT_GE(p[1].get<double>(), -90.0);
    EXPECT_LE(p[1].get<double>(), 90.0);
  }
  EXPECT_GT(ring_signed_area(ring), 0.0) << "exterior ring must be counter-clockwise";
}

}  // namespace

TEST(GeoJsonWriter, EmptyDriveStillWritesAValidCollection) {
  TempDir dir;
  FinishedRoadworksFile file(dir.file("roadworks.geojson"), {});
  ASSERT_TRUE(file.open().is_ok());
  const json doc = json::parse(slurp(dir.file("roadworks.geojson")));
  EXPECT_EQ(doc["type"], "FeatureCollection");
  EXPECT_TRUE(doc["features"].is_array());
  EXPECT_TRUE(doc["features"].empty());
  EXPECT_EQ(doc["roadwork"]["kind"], "detected");
  EXPECT_TRUE(doc["roadwork"]["origin"].is_null());
  EXPECT_EQ(dir.listing(), "roadworks.geojson ");
}

TEST(GeoJsonWriter, RoadworkBecomesRawAndHullFeaturesWithAllProperties) {
  TempDir dir;
  FinishedRoadworksFile file(dir.file("roadworks.geojson"), {});
  ASSERT_TRUE(file.open().is_ok());
  ASSERT_TRUE(file.add(sample_roadwork(3)).is_ok());
  const json doc = json::parse(slurp(dir.file("roadworks.geojson")));
  EXPECT_EQ(doc["roadwork"]["utm_zone"], "33N");
  EXPECT_EQ(doc["roadwork"]["epsg"], 32633);
  EXPECT_DOUBLE_EQ(doc["roadwork"]["origin"]["latitude"].get<double>(), kLat);
  ASSERT_EQ(doc["features"].size(), 2u);
  const char* kinds[] = {"raw", "hull"};
  for (int k = 0; k < 2; ++k) {
    const json& f = doc["features"][k];
    SCOPED_TRACE(kinds[k]);
    EXPECT_EQ(f["type"], "Feature");
    expect_valid_polygon(f["geometry"]);
    const json& p = f["properties"];
    EXPECT_EQ(p["roadwork_id"], 3);
    EXPECT_EQ(p["polygon"], kinds[k]);
    EXPECT_EQ(p["utm_zone"], "33N");
    EXPECT_EQ(p["epsg"], 32633);
    EXPECT_EQ(p["coordinates_utm"].size(), f["geometry"]["coordinates"][0].size());
    EXPECT_EQ(p["coordinates_utm"].front(), p["coordinates_utm"].back());
    EXPECT_DOUBLE_EQ(p["length_m"].get<double>(), 30.0);
    EXPECT_DOUBLE_EQ(p["depth_m"].get<double>(), 2.5);
    EXPECT_EQ(p["objects"]["barrier"], 1);
    EXPECT_EQ(p["objects"]["traffic_cone"], 0);
    EXPECT_EQ(p["objects"]["panel_pass_left"], 5);
    EXPECT_EQ(p["objects"]["panel_pass_right"], 2);
    EXPECT_EQ(p["object_count"], 8);
    EXPECT_NEAR(p["first_seen_s"].get<double>(), 4.1, 1e-9);
    EXPECT_NEAR(p["last_seen_s"].get<double>(), 13.9, 1e-9);
    EXPECT_EQ(p["close_reason"], "distance");
    EXPECT_EQ(p["degenerate"], false);
    for (const char* pt : {"start", "end", "far_corner"})
      for (const char* key : {"lon", "lat", "easting", "northing", "x", "y"}) EXPECT_TRUE(p[pt][key].is_number()) << pt << key;
  }
  // The raw outline keeps all 5 recorded points (+ closing one).
  EXPECT_EQ(doc["features"][0]["geometry"]["coordinates"][0].size(), 6u);
}

TEST(GeoJsonWriter, LonLatAndUtmAreRightForAKnownOrigin) {
  TempDir dir;
  roadwork::Roadwork rw = sample_roadwork(1);
  rw.start_world = {0.0, 0.0};    // the origin itself
  rw.end_world = {100.0, 0.0};    // 100 m east
  rw.far_corner_world = {0.0, 100.0};  // 100 m north
  FinishedRoadworksFile file(dir.file("r.geojson"), {});
  ASSERT_TRUE(file.open().is_ok());
  ASSERT_TRUE(file.add(rw).is_ok());
  const json p = json::parse(slurp(dir.file("r.geojson")))["features"][0]["properties"];
  EXPECT_NEAR(p["start"]["lon"].get<double>(), kLon, 1e-12);
  EXPECT_NEAR(p["start"]["lat"].get<double>(), kLat, 1e-12);
  // 1e-8 deg is under a millimetre.
  EXPECT_NEAR(p["end"]["lon"].get<double>() - kLon, deg_lon_for_east(100.0), 1e-8);
  EXPECT_NEAR(p["end"]["lat"].get<double>(), kLat, 1e-8);
  EXPECT_NEAR(p["far_corner"]["lat"].get<double>() - kLat, deg_lat_for_north(100.0), 1e-8);
  EXPECT_NEAR(p["far_corner"]["lon"].get<double>(), kLon, 1e-8);
  // 13.29 E lies in zone 33 (12-18 E), west of its central meridian 15 E: easting < 500 km.
  const double e0 = p["start"]["easting"], n0 = p["start"]["northing"];
  EXPECT_GT(e0, 300000.0);
  EXPECT_LT(e0, 500000.0);
  EXPECT_NEAR(n0, 5.81e6, 2e4);
  // Grid distances differ from ground distances by the UTM scale factor (0.9996 .. 1.0004).
  const double de = p["end"]["easting"].get<double>() - e0, dn = p["end"]["northing"].get<double>() - n0;
  EXPECT_NEAR(std::hypot(de, dn), 100.0, 0.05);
  EXPECT_DOUBLE_EQ(p["end"]["x"].get<double>(), 100.0);
}

TEST(GeoJsonWriter, DegenerateOutlinesBecomeSmallValidPolygons) {
  const auto one = make_valid_ring({{5, 5}, {5, 5}}, 0.05);
  EXPECT_TRUE(one.buffered);
  ASSERT_EQ(one.ring.size(), 4u);
  EXPECT_NEAR(roadwork::geometry::area(one.ring), 0.1 * 0.1, 1e-12);
  EXPECT_GT(roadwork::geometry::signed_area(one.ring), 0.0);

  const auto line = make_valid_ring({{0, 0}, {1, 0}, {2, 0}, {3, 0}}, 0.05);
  EXPECT_TRUE(line.buffered);
  EXPECT_NEAR(roadwork::geometry::area(line.ring), 3.1 * 0.1, 1e-12);
  for (const Vec2& p : {Vec2(0, 0), Vec2(3, 0)}) EXPECT_TRUE(roadwork::geometry::point_in_polygon(p, line.ring));

  const auto tri = make_valid_ring({{0, 0}, {0, 1}, {1, 0}, {0, 0}}, 0.05);  // closed and clockwise
  EXPECT_FALSE(tri.buffered);
  ASSERT_EQ(tri.ring.size(), 3u);
  EXPECT_GT(roadwork::geometry::signed_area(tri.ring), 0.0);

  EXPECT_TRUE(make_valid_ring({}, 0.05).ring.empty());

  // Through the writer: a one-object site still gives valid polygons, marked as buffered.
  TempDir dir;
  roadwork::Roadwork rw = sample_roadwork(9);
  rw.outline_world = {{12.0, 4.0}};
  rw.hull_world = {{12.0, 4.0}};
  FinishedRoadworksFile file(dir.file("r.geojson"), {});
  ASSERT_TRUE(file.open().is_ok());
  ASSERT_TRUE(file.add(rw).is_ok());
  const json doc = json::parse(slurp(dir.file("r.geojson")));
  for (const auto& f : doc["features"]) {
    expect_valid_polygon(f["geometry"]);
    EXPECT_EQ(f["properties"]["degenerate"], true);
    EXPECT_DOUBLE_EQ(f["properties"]["buffer_m"].get<double>(), 0.05);
  }
}

TEST(GeoJsonWriter, MissingOriginIsAClearErrorUnlessLocalIsAllowed) {
  TempDir dir;
  roadwork::Roadwork rw = sample_roadwork(4);
  rw.has_origin = false;
  FinishedRoadworksFile strict(dir.file("a.geojson"), {});
  ASSERT_TRUE(strict.open().is_ok());
  const roadwork::Status st = strict.add(rw);
  EXPECT_FALSE(st.is_ok());
  EXPECT_NE(st.message().find("roadwork #4 has no geo origin"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("allow_local"), std::string::npos);
  EXPECT_EQ(st.port(), "FINISHED");
  // The file still holds what it held: valid and empty.
  EXPECT_TRUE(json::parse(slurp(dir.file("a.geojson")))["features"].empty());

  roadwork::outputs::GeoJsonOptions local;
  local.allow_local = true;
  FinishedRoadworksFile lenient(dir.file("b.geojson"), local);
  ASSERT_TRUE(lenient.open().is_ok());
  ASSERT_TRUE(lenient.add(rw).is_ok());
  const json f = json::parse(slurp(dir.file("b.geojson")))["features"][0];
  EXPECT_EQ(f["properties"]["frame"], "local");
  EXPECT_FALSE(f["properties"].contains("utm_zone"));
  // Local metres, counter-clockwise (the recorded outline was clockwise).
  const json& ring = f["geometry"]["coordinates"][0];
  EXPECT_EQ(ring[0], json::array({50.0, 3.0}));
  EXPECT_EQ(ring[4], json::array({20.0, 3.0}));
  EXPECT_GT(ring_signed_area(ring), 0.0);
}

TEST(GeoJsonWriter, EachFinishedRoadworkIsAppendedAndARepeatReplacesIt) {
  TempDir dir;
  FinishedRoadworksFile file(dir.file("r.geojson"), {});
  ASSERT_TRUE(file.open().is_ok());
  ASSERT_TRUE(file.add(sample_roadwork(1, 0.0)).is_ok());
  EXPECT_EQ(json::parse(slurp(dir.file("r.geojson")))["features"].size(), 2u);
  ASSERT_TRUE(file.add(sample_roadwork(2, 100.0)).is_ok());
  EXPECT_EQ(json::parse(slurp(dir.file("r.geojson")))["features"].size(), 4u);
  roadwork::Roadwork again = sample_roadwork(1, 0.0);
  again.length_m = 31.0;
  again.close_reason = "end_of_drive";
  ASSERT_TRUE(file.add(again).is_ok());
  const json doc = json::parse(slurp(dir.file("r.geojson")));
  ASSERT_EQ(doc["features"].size(), 4u);
  EXPECT_EQ(doc["features"][0]["properties"]["roadwork_id"], 1);
  EXPECT_DOUBLE_EQ(doc["features"][0]["properties"]["length_m"].get<double>(), 31.0);
  EXPECT_EQ(doc["features"][2]["properties"]["roadwork_id"], 2);
  EXPECT_EQ(file.roadwork_count(), 2u);
}
