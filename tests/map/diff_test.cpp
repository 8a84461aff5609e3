// `roadwork map diff`: official roadwork data against the map.
//
// The map is a street with four sites (a GeoPackage store built here); the simulated official
// data holds the errors the paper found in every site it evaluated: an entry off by half a
// block (60 m), a lane closure the authority does not list, an entry for a site already gone,
// plus one correct entry and one for a site no vehicle saw although one drove past. The same
// entries are written as GeoJSON polygons, a GeoPackage in UTM and one in WGS84, a GML file in
// the latitude-first order of EPSG:4326, a Shapefile of points in Web Mercator and a WZDx 4.2
// feed of lines; every format must give the same classification and offsets. The command's PNG of the WZDx case is kept as tests/artefacts/map_diff.png.
//
// Offsets are asserted to 2 cm: the geometries are built in a tangent plane, written as doubles
// (GeoJSON with 15 significant digits, about 1e-9 m here) and converted by PROJ to and from
// UTM / Web Mercator exactly to well below a millimetre; the diff measures in another tangent
// plane at most 1.6 km away, where the two planes' distances differ by about (1.6 km / 6371
// km)^2, 1e-7 relative. 2 cm is far above all of that and far below the 10 m tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <cpl_conv.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "roadwork_map/diff.h"
#include "roadwork_map/geometry.h"
#include "roadwork_map/store.h"
#include "roadwork_map/wzdx.h"
#include "run_command.h"

#include "map_test_support.h"

namespace {

using namespace roadwork;
using namespace roadwork::map;

constexpr double kOffsetToleranceM = 0.02;  // see the header comment
const LonLat kStreetOrigin{11.575, 48.137};

UtcMicros at(const std::string& text) {
  UtcMicros t = 0;
  EXPECT_TRUE(parse_utc(text, &t)) << text;
  return t;
}

using maptest::TempDir;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A rectangle along the street, x east and y north in metres from the street's origin.
struct Box {
  double x0, y0, x1, y1;
};

const MetricFrame& street() {
  static const MetricFrame frame(kStreetOrigin);
  return frame;
}

Ring ring_of(const Box& b) {
  const auto& f = street();
  return {f.to_lonlat(Vec2(b.x0, b.y0)), f.to_lonlat(Vec2(b.x1, b.y0)), f.to_lonlat(Vec2(b.x1, b.y1)),
          f.to_lonlat(Vec2(b.x0, b.y1))};
}

Box shifted(const Box& b, double dx, double dy = 0) { return {b.x0 + dx, b.y0 + dy, b.x1 + dx, b.y1 + dy}; }

// ---------------------------------------------------------------------------------------------
// The scenario

// Lane closures on the right lane (y 0..3.5 m), a few hundred metres apart.
const Box kCorrectSite{0, 0, 40, 3.5};
const Box kOffsetSite{400, 0, 440, 3.5};
const Box kGoneSite{800, 0, 840, 3.5};
const Box kUnlistedSite{1200, 0, 1230, 3.5};
const Box kPhantom{1600, 0, 1640, 3.5};  // listed, but no vehicle saw anything there

const char* kNow = "2026-03-25T12:00:00Z";

Site site_at(const Box& b, SiteState state, const char* first, const char* last) {
  Site s;
  s.state = state;
  s.outline = ring_of(b);
  const auto& f = street();
  s.start = f.to_lonlat(Vec2(b.x0, b.y0));
  s.end = f.to_lonlat(Vec2(b.x1, b.y0));
  s.far_corner = f.to_lonlat(Vec2(b.x1, b.y1));
  s.length_m = b.x1 - b.x0;
  s.depth_m = b.y1 - b.y0;
  s.objects = {{6, 4, 1, 0}};
  s.first_seen = at(first);
  s.last_seen = at(last);
  s.observation_count = state == SiteState::kNew ? 1 : 3;
  s.drive_count = s.observation_count;
  s.last_vehicle = "car-1";
  return s;
}

struct OfficialSpec {
  std::string id;
  Box box;
  std::string start, end;
};

// What the authority publishes: the correct entry, the entry half a block (60 m) east of its
// site, the entry for the site gone since 10 March, and the phantom. No entry for the unlisted
// lane closure.
std::vector<OfficialSpec> official_specs() {
  return {{"RW-1", kCorrectSite, "2026-02-28", "2026-04-30"},
          {"RW-2", shifted(kOffsetSite, 60), "2026-03-01", "2026-04-30"},
          {"RW-3", kGoneSite, "2026-02-01", "2026-06-30"},
          {"RW-4", kPhantom, "2026-03-01", "2026-04-30"}};
}

struct Scenario {
  std::vector<Site> sites;  // with the ids the store gave them
  std::vector<Pass> passes;
  std::vector<Track> tracks;
  std::int64_t correct = 0, offset = 0, gone = 0, unlisted = 0;
};

// A drive along the whole street on 15 March, one point every 10 m.
Track street_drive() {
  Track t;
  t.vehicle = "car-1";
  t.drive = "2026-03-15T09:00:00Z";
  for (int i = 0; i <= 180; ++i) {
    t.points.push_back(street().to_lonlat(Vec2(-100 + 10.0 * i, 5.0)));
    t.times.push_back(at("2026-03-15T09:00:00Z") + static_cast<UtcMicros>(i) * kMicrosPerSecond);
  }
  return t;
}

// The map, in a GeoPackage store built through the store interface.
Scenario build_store(const std::string& path) {
  Scenario sc;
  auto store = open_geopackage(path, true);
  std::vector<LonLat> everything;
  for (const Box& b : {kCorrectSite, kOffsetSite, kGoneSite, kUnlistedSite, kPhantom})
    for (const auto& p : ring_of(b)) everything.push_back(p);
  WriteTransaction txn(*store, expand(bbox_of(everything), 50));
  Site gone = site_at(kGoneSite, SiteState::kGone, "2026-02-10T08:00:00Z", "2026-02-20T16:30:00Z");
  gone.gone_since = at("2026-03-10T07:45:00Z");
  sc.correct = store->insert_site(site_at(kCorrectSite, SiteState::kConfirmed, "2026-03-02T08:00:00Z", "2026-03-20T17:00:00Z"));
  sc.offset = store->insert_site(site_at(kOffsetSite, SiteState::kConfirmed, "2026-03-05T08:00:00Z", "2026-03-21T10:00:00Z"));
  sc.gone = store->insert_site(gone);
  sc.unlisted = store->insert_site(site_at(kUnlistedSite, SiteState::kNew, "2026-03-18T11:00:00Z", "2026-03-18T11:00:00Z"));
  Pass pass;
  pass.site_id = sc.gone;
  pass.vehicle = "van-3";
  pass.drive = "2026-03-10T07:30:00Z";
  pass.time = *gone.gone_since;
  store->insert_pass(pass);
  store->put_track(street_drive());
  txn.commit();
  sc.sites = store->all_sites();
  sc.passes = store->passes(sc.gone);
  sc.tracks = store->tracks();
  return sc;
}

// The same map, in memory, for the tests of the rules alone.
MapSnapshot snapshot_of_sites(std::vector<Site> sites, std::vector<Pass> passes = {}, std::vector<Track> tracks = {}) {
  MapSnapshot m;
  for (size_t i = 0; i < sites.size(); ++i)
    if (sites[i].id == 0) sites[i].id = static_cast<std::int64_t>(i + 1);
  m.sites = std::move(sites);
  m.tracks = std::move(tracks);
  m.passes = [passes](std::int64_t id) {
    std::vector<Pass> out;
    for (const auto& p : passes)
      if (p.site_id == id) out.push_back(p);
    return out;
  };
  return m;
}

// ---------------------------------------------------------------------------------------------
// Writing official files with GDAL

enum class Shape { kPolygon, kLine, kPoint };

std::unique_ptr<OGRGeometry> geometry_of(const Box& b, Shape shape) {
  const auto& f = street();
  if (shape == Shape::kPolygon) {
    auto lr = std::make_unique<OGRLinearRing>();
    for (const auto& p : ring_of(b)) lr->addPoint(p.lon, p.lat);
    lr->closeRings();
    auto poly = std::make_unique<OGRPolygon>();
    poly->addRingDirectly(lr.release());
    return poly;
  }
  const double mid = 0.5 * (b.y0 + b.y1);
  if (shape == Shape::kLine) {
    auto line = std::make_unique<OGRLineString>();
    for (double x : {b.x0, 0.5 * (b.x0 + b.x1), b.x1}) {
      const LonLat p = f.to_lonlat(Vec2(x, mid));
      line->addPoint(p.lon, p.lat);
    }
    return line;
  }
  const LonLat c = f.to_lonlat(Vec2(0.5 * (b.x0 + b.x1), mid));
  return std::make_unique<OGRPoint>(c.lon, c.lat);
}

struct FileLayout {
  const char* driver = "GeoJSON";
  int epsg = 4326;  // 0: no CRS at all
  Shape shape = Shape::kPolygon;
  std::string id_field = "id", start_field = "start_date", end_field = "end_date";
  OGRFieldType date_type = OFTString;
  std::string layer = "roadworks";
};

void write_official(const std::string& path, const std::vector<OfficialSpec>& specs, const FileLayout& layout) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName(layout.driver);
  ASSERT_NE(driver, nullptr) << layout.driver;
  GDALDatasetUniquePtr ds(driver->Create(path.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
  ASSERT_NE(ds, nullptr) << path;
  std::unique_ptr<OGRSpatialReference> srs;
  std::unique_ptr<OGRCoordinateTransformation> from_wgs84;
  if (layout.epsg) {
    srs = std::make_unique<OGRSpatialReference>();
    ASSERT_EQ(srs->importFromEPSG(layout.epsg), OGRERR_NONE);
    srs->SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    OGRSpatialReference wgs84;
    wgs84.importFromEPSG(4326);
    wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    from_wgs84.reset(OGRCreateCoordinateTransformation(&wgs84, srs.get()));
    ASSERT_NE(from_wgs84, nullptr);
  }
  const OGRwkbGeometryType type = layout.shape == Shape::kPolygon ? wkbPolygon
                                  : layout.shape == Shape::kLine  ? wkbLineString
                                                                  : wkbPoint;
  OGRLayer* layer = ds->CreateLayer(layout.layer.c_str(), srs.get(), type, nullptr);
  ASSERT_NE(layer, nullptr);
  OGRFieldDefn id(layout.id_field.c_str(), OFTString), start(layout.start_field.c_str(), layout.date_type),
      end(layout.end_field.c_str(), layout.date_type);
  ASSERT_EQ(layer->CreateField(&id), OGRERR_NONE);
  ASSERT_EQ(layer->CreateField(&start), OGRERR_NONE);
  ASSERT_EQ(layer->CreateField(&end), OGRERR_NONE);
  for (const auto& s : specs) {
    OGRFeature f(layer->GetLayerDefn());
    f.SetField(layout.id_field.c_str(), s.id.c_str());
    for (const auto& [name, value] : {std::pair{layout.start_field, s.start}, std::pair{layout.end_field, s.end}}) {
      if (layout.date_type == OFTString) {
        f.SetField(name.c_str(), value.c_str());
      } else {
        int y = 0, m = 0, d = 0;
        ASSERT_EQ(std::sscanf(value.c_str(), "%d-%d-%d", &y, &m, &d), 3);
        f.SetField(f.GetFieldIndex(name.c_str()), y, m, d, 0, 0, 0.0f, 100);
      }
    }
    auto g = geometry_of(s.box, layout.shape);
    if (from_wgs84) {
      ASSERT_EQ(g->transform(from_wgs84.get()), OGRERR_NONE);
    }
    f.SetGeometry(g.get());
    ASSERT_EQ(layer->CreateFeature(&f), OGRERR_NONE);
  }
}

// A WZDx 4.2 Work Zone Feed of the entries: feed_info, one RoadEventFeature per entry with
// core_details, the dates as RFC 3339 and a LineString along the closed lane.
void write_wzdx(const std::string& path, const std::vector<OfficialSpec>& specs) {
  nlohmann::json feed;
  feed["feed_info"] = {{"update_date", "2026-03-24T06:00:00Z"},
                       {"publisher", "City Roadworks Office"},
                       {"version", "4.2"},
                       {"data_sources", {{{"data_source_id", "city"}, {"organization_name", "City Roadworks Office"}}}}};
  feed["type"] = "FeatureCollection";
  feed["features"] = nlohmann::json::array();
  for (const auto& s : specs) {
    auto line = geometry_of(s.box, Shape::kLine);
    nlohmann::json coords = nlohmann::json::array();
    for (const auto& p : *line->toLineString()) coords.push_back({p.getX(), p.getY()});
    feed["features"].push_back(
        {{"id", s.id},
         {"type", "Feature"},
         {"properties",
          {{"core_details",
            {{"data_source_id", "city"},
             {"event_type", "work-zone"},
             {"road_names", {"Main Street"}},
             {"direction", "eastbound"},
             {"update_date", "2026-03-24T06:00:00Z"}}},
           {"start_date", s.start + "T06:00:00Z"},
           {"end_date", s.end + "T18:00:00Z"},
           {"is_start_date_verified", false},
           {"is_end_date_verified", false},
           {"is_start_position_verified", false},
           {"is_end_position_verified", false},
           {"location_method", "channel-device-method"},
           {"vehicle_impact", "some-lanes-closed"}}},
         {"geometry", {{"type", "LineString"}, {"coordinates", coords}}}});
  }
  std::ofstream(path) << feed.dump(2);
}

const DiffRow* row_for(const DiffResult& r, const std::string& official_id) {
  for (const auto& row : r.rows)
    if (row.entry && row.official_id == official_id) return &row;
  return nullptr;
}

const DiffRow* unlisted_row(const DiffResult& r, std::int64_t site_id) {
  for (const auto& row : r.rows)
    if (!row.entry && row.site_id == site_id) return &row;
  return nullptr;
}

bool has(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

DiffOptions options_now() {
  DiffOptions o;
  o.now = at(kNow);
  return o;
}

// The classification every format of the scenario's official data must give.
void expect_scenario_result(const DiffResult& r, const Scenario& sc, const std::string& format) {
  SCOPED_TRACE(format);
  ASSERT_EQ(r.rows.size(), 5u);
  const DiffRow* correct = row_for(r, "RW-1");
  const DiffRow* off = row_for(r, "RW-2");
  const DiffRow* gone = row_for(r, "RW-3");
  const DiffRow* phantom = row_for(r, "RW-4");
  const DiffRow* unlisted = unlisted_row(r, sc.unlisted);
  ASSERT_TRUE(correct && off && gone && phantom && unlisted);

  EXPECT_EQ(correct->status, DiffStatus::kOk);
  EXPECT_EQ(correct->site_id, sc.correct);
  EXPECT_NEAR(*correct->offset_m, 0.0, kOffsetToleranceM);
  EXPECT_NEAR(*correct->gap_m, 0.0, kOffsetToleranceM);
  // The entry covers its site: identical polygons, or a line / point inside it.
  EXPECT_GT(*correct->overlap, 0.99);
  EXPECT_TRUE(correct->findings.empty()) << correct->note;

  EXPECT_EQ(off->status, DiffStatus::kOffset);
  EXPECT_EQ(off->site_id, sc.offset);
  EXPECT_NEAR(*off->offset_m, 60.0, kOffsetToleranceM);
  EXPECT_EQ(off->findings, std::vector<std::string>{"offset"});
  EXPECT_DOUBLE_EQ(*off->overlap, 0.0);  // 60 m off a 40 m site: nothing in common

  EXPECT_EQ(gone->status, DiffStatus::kStale);
  EXPECT_EQ(gone->site_id, sc.gone);
  EXPECT_NEAR(*gone->offset_m, 0.0, kOffsetToleranceM);
  EXPECT_TRUE(has(gone->findings, "gone_but_listed")) << gone->note;
  EXPECT_EQ(gone->site_gone_since, at("2026-03-10T07:45:00Z"));
  EXPECT_NE(gone->note.find("van-3"), std::string::npos) << gone->note;

  EXPECT_EQ(phantom->status, DiffStatus::kMissingInMap);
  EXPECT_FALSE(phantom->site_id);
  EXPECT_EQ(phantom->findings, std::vector<std::string>{"not_there"}) << phantom->note;

  EXPECT_EQ(unlisted->status, DiffStatus::kMissingInOfficial);
  EXPECT_EQ(r.count(DiffStatus::kOk), 1);
  EXPECT_EQ(r.count(DiffStatus::kMissingInOfficial), 1);
}

class DiffScenario : public ::testing::Test {
 protected:
  void SetUp() override {
    store_path_ = dir_.file("map.gpkg");
    sc_ = build_store(store_path_);
    ASSERT_EQ(sc_.sites.size(), 4u);
  }
  DiffResult diff_file(const std::string& path, const OfficialReadOptions& ro = {}) {
    const OfficialData official = read_official(path, ro);
    auto store = open_geopackage(store_path_, false);
    return diff_official(official, snapshot_of(*store), options_now());
  }

  TempDir dir_;
  std::string store_path_;
  Scenario sc_;
};

TEST_F(DiffScenario, GeoJsonPolygons) {
  const std::string path = dir_.file("official.geojson");
  write_official(path, official_specs(), FileLayout{});
  const OfficialData official = read_official(path);
  ASSERT_EQ(official.entries.size(), 4u);
  EXPECT_EQ(official.entries[0].id, "RW-1");
  EXPECT_EQ(official.entries[0].start, at("2026-02-28"));
  EXPECT_EQ(official.entries[0].end, at("2026-04-30"));
  EXPECT_EQ(official.entries[0].geometry.polygons.size(), 1u);
  expect_scenario_result(diff_file(path), sc_, "GeoJSON");
}

TEST_F(DiffScenario, GeoPackageInUtm) {
  // An authority's GeoPackage in UTM 32N, dates as Date fields named start / end.
  const std::string path = dir_.file("official.gpkg");
  FileLayout layout;
  layout.driver = "GPKG";
  layout.epsg = 32632;
  layout.start_field = "start";
  layout.end_field = "end";
  layout.date_type = OFTDate;
  write_official(path, official_specs(), layout);
  const OfficialData official = read_official(path);
  ASSERT_EQ(official.entries.size(), 4u);
  EXPECT_EQ(official.entries[1].end, at("2026-04-30"));
  expect_scenario_result(diff_file(path), sc_, "GeoPackage EPSG:32632");
}

TEST_F(DiffScenario, ShapefileOfPointsInWebMercator) {
  // Points in EPSG:3857 with German field names, chosen by option.
  const std::string path = dir_.file("baustellen.shp");
  FileLayout layout;
  layout.driver = "ESRI Shapefile";
  layout.epsg = 3857;
  layout.shape = Shape::kPoint;
  layout.id_field = "nr";
  layout.start_field = "von";
  layout.end_field = "bis";
  layout.date_type = OFTDate;
  write_official(path, official_specs(), layout);
  OfficialReadOptions ro;
  ro.id_field = "nr";
  ro.start_field = "von";
  ro.end_field = "bis";
  const DiffResult r = diff_file(path, ro);
  expect_scenario_result(r, sc_, "Shapefile EPSG:3857 points");
  EXPECT_EQ(row_for(r, "RW-1")->overlap_kind, "point_share");
  EXPECT_EQ(row_for(r, "RW-3")->official_end, at("2026-06-30"));
}

TEST_F(DiffScenario, WzdxFeedOfLines) {
  const std::string path = dir_.file("wzdx.geojson");
  write_wzdx(path, official_specs());
  const OfficialData official = read_official(path);
  ASSERT_EQ(official.entries.size(), 4u);
  EXPECT_EQ(official.entries[2].id, "RW-3");
  EXPECT_EQ(official.entries[2].geometry_type, "LineString");
  EXPECT_EQ(official.entries[2].start, at("2026-02-01T06:00:00Z"));
  EXPECT_EQ(official.entries[2].end, at("2026-06-30T18:00:00Z"));
  const DiffResult r = diff_file(path);
  expect_scenario_result(r, sc_, "WZDx LineString");
  EXPECT_EQ(row_for(r, "RW-1")->overlap_kind, "line_share");
}

TEST_F(DiffScenario, GeoPackageInWgs84) {
  const std::string path = dir_.file("official_wgs84.gpkg");
  FileLayout layout;
  layout.driver = "GPKG";
  layout.epsg = 4326;
  write_official(path, official_specs(), layout);
  const OfficialData official = read_official(path);
  ASSERT_EQ(official.entries.size(), 4u);
  const BBox read = bbox_of(official.entries[0].geometry.polygons[0][0]), written = bbox_of(ring_of(kCorrectSite));
  EXPECT_NEAR(read.min_lon, written.min_lon, 1e-9);
  EXPECT_NEAR(read.min_lat, written.min_lat, 1e-9);
  expect_scenario_result(diff_file(path), sc_, "GeoPackage EPSG:4326");
}

// Sets a GDAL configuration option for one scope.
class ConfigOption {
 public:
  ConfigOption(const char* key, const char* value) : key_(key) {
    const char* old = CPLGetConfigOption(key, nullptr);
    if (old) old_ = old;
    had_ = old != nullptr;
    CPLSetConfigOption(key, value);
  }
  ~ConfigOption() { CPLSetConfigOption(key_.c_str(), had_ ? old_.c_str() : nullptr); }

 private:
  std::string key_, old_;
  bool had_ = false;
};

// The scenario's entries as GML 3.2 polygons in EPSG:4326 as the EPSG defines it: latitude
// first.
void write_gml_lat_lon(const std::string& path, const std::vector<OfficialSpec>& specs) {
  std::ofstream out(path);
  out << "<?xml version=\"1.0\" encoding=\"utf-8\" ?>\n"
      << "<ogr:FeatureCollection xmlns:gml=\"http://www.opengis.net/gml/3.2\" xmlns:ogr=\"http://ogr.maptools.org/\">\n";
  out.precision(15);
  for (size_t i = 0; i < specs.size(); ++i) {
    Ring r = ring_of(specs[i].box);
    r.push_back(r.front());
    out << "<ogr:featureMember><ogr:roadworks gml:id=\"roadworks." << i << "\">"
        << "<ogr:geometryProperty><gml:Polygon gml:id=\"p" << i << "\" srsName=\"urn:ogc:def:crs:EPSG::4326\">"
        << "<gml:exterior><gml:LinearRing><gml:posList>";
    for (const auto& p : r) out << p.lat << " " << p.lon << " ";
    out << "</gml:posList></gml:LinearRing></gml:exterior></gml:Polygon></ogr:geometryProperty>"
        << "<ogr:id>" << specs[i].id << "</ogr:id><ogr:start_date>" << specs[i].start << "</ogr:start_date>"
        << "<ogr:end_date>" << specs[i].end << "</ogr:end_date></ogr:roadworks></ogr:featureMember>\n";
  }
  out << "</ogr:FeatureCollection>\n";
}

TEST_F(DiffScenario, GmlInLatitudeFirstOrder) {
  // GDAL's GML driver swaps EPSG:4326's latitude-first coordinates to x = lon by default; told
  // not to, it hands over lat/lon with a layer CRS that maps the data's axes as the EPSG
  // defines them. Both must give the same entries: the reader follows the layer's mapping.
  const std::string path = dir_.file("official.gml");
  write_gml_lat_lon(path, official_specs());
  const BBox written = bbox_of(ring_of(kCorrectSite));
  for (const char* swap : {"YES", "NO"}) {
    SCOPED_TRACE(std::string("GML_INVERT_AXIS_ORDER_IF_LAT_LONG=") + swap);
    const ConfigOption option("GML_INVERT_AXIS_ORDER_IF_LAT_LONG", swap);
    std::filesystem::remove(dir_.file("official.gfs"));  // the schema GDAL keeps beside the file
    {
      // What the driver exposes: without swapping, the first data axis is the CRS's first
      // (latitude), so the test covers the case it is meant to.
      GDALAllRegister();
      GDALDatasetUniquePtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY));
      ASSERT_NE(ds, nullptr);
      const OGRSpatialReference* srs = ds->GetLayer(0)->GetSpatialRef();
      ASSERT_NE(srs, nullptr);
      EXPECT_EQ(srs->GetDataAxisToSRSAxisMapping(),
                (std::string(swap) == "NO" ? std::vector<int>{1, 2} : std::vector<int>{2, 1}));
    }
    const OfficialData official = read_official(path);
    ASSERT_EQ(official.entries.size(), 4u);
    EXPECT_EQ(official.entries[0].id, "RW-1");
    EXPECT_EQ(official.entries[0].start, at("2026-02-28"));
    const BBox read = bbox_of(official.entries[0].geometry.polygons[0][0]);
    EXPECT_NEAR(read.min_lon, written.min_lon, 1e-9);
    EXPECT_NEAR(read.min_lat, written.min_lat, 1e-9);
    EXPECT_NEAR(read.max_lon, written.max_lon, 1e-9);
    EXPECT_NEAR(read.max_lat, written.max_lat, 1e-9);
    expect_scenario_result(diff_file(path), sc_, std::string("GML EPSG:4326, swap ") + swap);
  }
}

TEST_F(DiffScenario, TheMapsOwnWzdxFeedAgreesWithTheMap) {
  // The feed `roadwork map wzdx` publishes of this map, read back as official data: every
  // current site listed where it is, with dates from its observations.
  const std::string path = dir_.file("own_feed.geojson");
  WzdxOptions wo;
  wo.update_date = at(kNow);
  std::ofstream(path) << wzdx_feed(sc_.sites, wo).dump(2);
  const DiffResult r = diff_file(path);
  ASSERT_EQ(r.rows.size(), 3u);
  for (const auto& row : r.rows) {
    EXPECT_EQ(row.status, DiffStatus::kOk) << row.official_id << ": " << row.note;
    ASSERT_TRUE(row.site_id);
    EXPECT_EQ(row.official_id, wzdx_event_id(wo.data_source_id, *row.site_id));
    // The feed's line runs from the start to the end reference point, along the outline's
    // edge at the road: half the 3.5 m depth from the outline's centroid.
    EXPECT_NEAR(*row.offset_m, 1.75, kOffsetToleranceM);
  }
  EXPECT_EQ(r.gone_sites_unlisted, 1);  // the gone site is not in the feed, rightly
}

TEST_F(DiffScenario, StoreAndMemoryGiveTheSameDiff) {
  const std::string path = dir_.file("official.geojson");
  write_official(path, official_specs(), FileLayout{});
  const DiffResult from_store = diff_file(path);
  const DiffResult in_memory =
      diff_official(read_official(path), snapshot_of_sites(sc_.sites, sc_.passes, sc_.tracks), options_now());
  ASSERT_EQ(from_store.rows.size(), in_memory.rows.size());
  for (size_t i = 0; i < from_store.rows.size(); ++i) {
    EXPECT_EQ(from_store.rows[i].status, in_memory.rows[i].status);
    EXPECT_EQ(from_store.rows[i].site_id, in_memory.rows[i].site_id);
    EXPECT_EQ(from_store.rows[i].note, in_memory.rows[i].note);
  }
}

// ---------------------------------------------------------------------------------------------
// The rules, on in-memory maps

OfficialData official_of(std::vector<OfficialSpec> specs, Shape shape = Shape::kPolygon) {
  OfficialData d;
  d.path = "memory";
  for (size_t i = 0; i < specs.size(); ++i) {
    OfficialEntry e;
    e.id = specs[i].id;
    e.layer = "memory";
    e.fid = static_cast<std::int64_t>(i);
    if (shape == Shape::kPolygon) e.geometry.polygons.push_back({ring_of(specs[i].box)});
    if (shape == Shape::kLine) {
      const Box& b = specs[i].box;
      const double mid = 0.5 * (b.y0 + b.y1);
      e.geometry.lines.push_back({street().to_lonlat(Vec2(b.x0, mid)), street().to_lonlat(Vec2(b.x1, mid))});
    }
    if (!specs[i].start.empty()) e.start = at(specs[i].start);
    if (!specs[i].end.empty()) e.end = at(specs[i].end);
    d.entries.push_back(e);
  }
  return d;
}

TEST(DiffRules, HalfABlockOffTakesItsOwnSiteNotTheNeighbour) {
  // Two sites a block (100 m) apart; the entry for the second is 60 m off towards the first.
  // Nearest-first would give it the first site; one site per entry gives each its own.
  const Box first{0, 0, 40, 3.5}, second{100, 0, 140, 3.5};
  const auto map = snapshot_of_sites({site_at(first, SiteState::kConfirmed, "2026-03-01", "2026-03-20"),
                                      site_at(second, SiteState::kConfirmed, "2026-03-01", "2026-03-20")});
  const auto r = diff_official(
      official_of({{"A", first, "2026-03-01", "2026-04-01"}, {"B", shifted(second, -60), "2026-03-01", "2026-04-01"}}),
      map, options_now());
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0].status, DiffStatus::kOk);
  EXPECT_EQ(r.rows[0].site_id, 1);
  EXPECT_EQ(r.rows[1].status, DiffStatus::kOffset);
  EXPECT_EQ(r.rows[1].site_id, 2);
  EXPECT_NEAR(*r.rows[1].offset_m, 60.0, kOffsetToleranceM);
}

TEST(DiffRules, OffsetToleranceAndMatchRadius) {
  const Box b{0, 0, 40, 3.5};
  const auto map = snapshot_of_sites({site_at(b, SiteState::kConfirmed, "2026-03-01", "2026-03-20")});
  DiffOptions o = options_now();
  // 9 m: within the 10 m tolerance.
  auto r = diff_official(official_of({{"A", shifted(b, 0, 9), "", ""}}), map, o);
  EXPECT_EQ(r.rows[0].status, DiffStatus::kOk);
  EXPECT_NEAR(*r.rows[0].offset_m, 9.0, kOffsetToleranceM);
  // 11 m: beyond it.
  r = diff_official(official_of({{"A", shifted(b, 0, 11), "", ""}}), map, o);
  EXPECT_EQ(r.rows[0].status, DiffStatus::kOffset);
  // 200 m along the street: the gap (160 m) exceeds the 150 m match radius.
  // The site is then also outside the official data's extent (the entry grown by 150 m), so
  // it is counted there rather than reported as unlisted.
  r = diff_official(official_of({{"A", shifted(b, 200), "", ""}}), map, o);
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_EQ(r.rows[0].status, DiffStatus::kMissingInMap);
  EXPECT_EQ(r.sites_outside_extent, 1);
  o.match_m = 170;
  r = diff_official(official_of({{"A", shifted(b, 200), "", ""}}), map, o);
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_EQ(r.rows[0].status, DiffStatus::kOffset);
  EXPECT_NEAR(*r.rows[0].gap_m, 160.0, kOffsetToleranceM);
  EXPECT_NEAR(*r.rows[0].offset_m, 200.0, kOffsetToleranceM);
}

TEST(DiffRules, EndedButStillObserved) {
  const Box b{0, 0, 40, 3.5};
  const auto map = snapshot_of_sites({site_at(b, SiteState::kConfirmed, "2026-03-01", "2026-03-20T15:00:00Z")});
  auto r = diff_official(official_of({{"A", b, "2026-03-01", "2026-03-10"}}), map, options_now());
  EXPECT_EQ(r.rows[0].status, DiffStatus::kStale);
  EXPECT_EQ(r.rows[0].findings, std::vector<std::string>{"ended_but_observed"});
  // Seen on its last official day: within the day's slack, consistent.
  r = diff_official(official_of({{"A", b, "2026-03-01", "2026-03-20"}}), map, options_now());
  EXPECT_EQ(r.rows[0].status, DiffStatus::kOk) << r.rows[0].note;
  // The end has not come yet at --now: nothing to contradict.
  DiffOptions early = options_now();
  early.now = at("2026-03-09");
  r = diff_official(official_of({{"A", b, "2026-03-01", "2026-03-10"}}), map, early);
  EXPECT_EQ(r.rows[0].status, DiffStatus::kOk) << r.rows[0].note;
}

TEST(DiffRules, SeenBeforeTheOfficialStart) {
  const Box b{0, 0, 40, 3.5};
  const auto map = snapshot_of_sites({site_at(b, SiteState::kConfirmed, "2026-03-02T09:00:00Z", "2026-03-20")});
  auto r = diff_official(official_of({{"A", b, "2026-03-15", "2026-04-30"}}), map, options_now());
  EXPECT_EQ(r.rows[0].status, DiffStatus::kStale);
  EXPECT_EQ(r.rows[0].findings, std::vector<std::string>{"observed_before_start"});
  r = diff_official(official_of({{"A", b, "2026-03-03", "2026-04-30"}}), map, options_now());
  EXPECT_EQ(r.rows[0].status, DiffStatus::kOk) << r.rows[0].note;  // 15 h early: within the slack
}

TEST(DiffRules, GoneSites) {
  const Box b{0, 0, 40, 3.5};
  Site s = site_at(b, SiteState::kGone, "2026-02-01", "2026-02-20");
  s.gone_since = at("2026-03-01T10:00:00Z");
  const auto map = snapshot_of_sites({s});
  // Listed without an end: stale.
  auto r = diff_official(official_of({{"A", b, "2026-02-01", ""}}), map, options_now());
  EXPECT_EQ(r.rows[0].status, DiffStatus::kStale);
  EXPECT_EQ(r.rows[0].findings, std::vector<std::string>{"gone_but_listed"});
  // Officially ended before the map found it gone: consistent.
  r = diff_official(official_of({{"A", b, "2026-02-01", "2026-02-25"}}), map, options_now());
  EXPECT_EQ(r.rows[0].status, DiffStatus::kOk) << r.rows[0].note;
  // Stale wins over offset; the offset stays in the findings.
  r = diff_official(official_of({{"A", shifted(b, 30), "2026-02-01", "2026-05-01"}}), map, options_now());
  EXPECT_EQ(r.rows[0].status, DiffStatus::kStale);
  EXPECT_EQ(r.rows[0].findings, (std::vector<std::string>{"offset", "gone_but_listed"}));
  // Unlisted and gone: consistent, not reported.
  r = diff_official(official_of({}), map, options_now());
  EXPECT_TRUE(r.rows.empty());
  EXPECT_EQ(r.gone_sites_unlisted, 1);
}

TEST(DiffRules, GoneStateWithoutTimeUsesTheFirstPassAfterTheLastSighting) {
  const Box b{0, 0, 40, 3.5};
  Site s = site_at(b, SiteState::kGone, "2026-02-01", "2026-02-20");
  Pass early{1, "car-1", "d1", at("2026-02-10")}, later{1, "car-2", "d2", at("2026-03-03")}, last{1, "car-3", "d3", at("2026-03-08")};
  const auto map = snapshot_of_sites({s}, {early, later, last});
  const auto r = diff_official(official_of({{"A", b, "2026-02-01", "2026-04-01"}}), map, options_now());
  EXPECT_EQ(r.rows[0].status, DiffStatus::kStale);
  EXPECT_EQ(r.rows[0].site_gone_since, at("2026-03-03"));
  EXPECT_NE(r.rows[0].note.find("car-2"), std::string::npos) << r.rows[0].note;
}

TEST(DiffRules, MissingInMapSaysWhetherAnyoneDroveThere) {
  const Box b{0, 0, 40, 3.5};
  const auto spec = official_of({{"A", b, "2026-03-01", "2026-04-30"}});
  // Nobody drove there.
  auto r = diff_official(spec, snapshot_of_sites({}), options_now());
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_EQ(r.rows[0].findings, std::vector<std::string>{"never_driven"});
  // Driven in January only, before the entry started.
  Track january = street_drive();
  for (auto& t : january.times) t -= at("2026-03-15") - at("2026-01-15");
  r = diff_official(spec, snapshot_of_sites({}, {}, {january}), options_now());
  EXPECT_EQ(r.rows[0].findings, std::vector<std::string>{"driven_outside_dates"});
  // Driven while listed, and nothing seen.
  r = diff_official(spec, snapshot_of_sites({}, {}, {street_drive()}), options_now());
  EXPECT_EQ(r.rows[0].findings, std::vector<std::string>{"not_there"});
  EXPECT_NE(r.rows[0].note.find("car-1"), std::string::npos);
  // A track 50 m away (beyond the 30 m sensor range) does not count.
  Track far = street_drive();
  for (auto& p : far.points) p = street().to_lonlat(street().to_metres(p) + Vec2(0, 50));
  r = diff_official(spec, snapshot_of_sites({}, {}, {far}), options_now());
  EXPECT_EQ(r.rows[0].findings, std::vector<std::string>{"never_driven"});
}

TEST(DiffRules, TwoEntriesOneSite) {
  // One entry per direction: both get the site, the second marked as sharing it.
  const Box b{0, 0, 40, 3.5};
  const auto map = snapshot_of_sites({site_at(b, SiteState::kConfirmed, "2026-03-01", "2026-03-20")});
  const auto r = diff_official(
      official_of({{"east", b, "", ""}, {"west", shifted(b, 0, 4), "", ""}}, Shape::kLine), map, options_now());
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0].site_id, 1);
  EXPECT_FALSE(r.rows[0].shared_site);
  EXPECT_EQ(r.rows[1].site_id, 1);
  EXPECT_TRUE(r.rows[1].shared_site);
  EXPECT_EQ(r.rows[1].status, DiffStatus::kOk);
  EXPECT_NEAR(*r.rows[1].offset_m, 4.0, kOffsetToleranceM);
}

TEST(DiffRules, UnlistedSitesOnlyInsideTheOfficialExtent) {
  const Box here{0, 0, 40, 3.5}, elsewhere{5000, 0, 5040, 3.5};
  const auto map = snapshot_of_sites({site_at(here, SiteState::kConfirmed, "2026-03-01", "2026-03-20"),
                                      site_at(shifted(here, 500), SiteState::kNew, "2026-03-01", "2026-03-20"),
                                      site_at(elsewhere, SiteState::kNew, "2026-03-01", "2026-03-20")});
  // The official data covers 0..600 m: the site at 500 m is unlisted, the one 5 km away is
  // outside the authority's area.
  const auto official = official_of({{"A", here, "", ""}, {"B", shifted(here, 560), "", ""}});
  DiffOptions o = options_now();
  o.match_m = 10;
  auto r = diff_official(official, map, o);
  EXPECT_EQ(r.count(DiffStatus::kMissingInOfficial), 1);
  EXPECT_EQ(r.sites_outside_extent, 1);
  o.all_sites = true;
  r = diff_official(official, map, o);
  EXPECT_EQ(r.count(DiffStatus::kMissingInOfficial), 2);
  EXPECT_EQ(r.sites_outside_extent, 0);
}

TEST(DiffRules, OfficialDataWithoutEntriesHasNoExtent) {
  const Box b{0, 0, 40, 3.5};
  Site gone = site_at(shifted(b, 300), SiteState::kGone, "2026-02-01", "2026-02-20");
  gone.gone_since = at("2026-03-01");
  const auto map = snapshot_of_sites({site_at(b, SiteState::kConfirmed, "2026-03-01", "2026-03-20"),
                                      site_at(shifted(b, 100), SiteState::kNew, "2026-03-01", "2026-03-20"), gone});
  DiffOptions o = options_now();
  auto r = diff_official(official_of({}), map, o);
  EXPECT_TRUE(r.rows.empty());
  EXPECT_EQ(r.sites_outside_extent, 2);
  EXPECT_EQ(r.gone_sites_unlisted, 1);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("has no entries, so no extent: 2 site(s)"), std::string::npos) << r.warnings[0];
  o.all_sites = true;
  r = diff_official(official_of({}), map, o);
  EXPECT_EQ(r.count(DiffStatus::kMissingInOfficial), 2);
  EXPECT_EQ(r.sites_outside_extent, 0);
  EXPECT_TRUE(r.warnings.empty());
}

TEST(DiffRules, BadInputIsToldApartFromAFailingStore) {
  const Box b{0, 0, 40, 3.5};
  OfficialData no_geometry = official_of({{"A", b, "", ""}});
  no_geometry.entries[0].geometry = OfficialGeometry{};
  const auto map = snapshot_of_sites({site_at(b, SiteState::kConfirmed, "2026-03-01", "2026-03-20")});
  EXPECT_THROW(diff_official(no_geometry, map, options_now()), DiffInputError);
  // A store that fails while its passes are read is no bad input.
  Site s = site_at(b, SiteState::kGone, "2026-02-01", "2026-02-20");
  MapSnapshot failing = snapshot_of_sites({s});
  failing.passes = [](std::int64_t) -> std::vector<Pass> { throw MapError("map store: connection lost"); };
  try {
    diff_official(official_of({{"A", b, "", ""}}), failing, options_now());
    ADD_FAILURE() << "no error";
  } catch (const DiffInputError& e) {
    ADD_FAILURE() << "a store failure taken for bad input: " << e.what();
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("connection lost"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Reading official files

TEST(ReadOfficial, TheWzdxExamplesOfTheStandard) {
  const std::string shared = std::string(ROADWORK_SOURCE_DIR) + "/../shared/wzdx";
  const std::string path = shared + "/examples/scenario1_simple_linestring_example.geojson";
  ASSERT_TRUE(std::filesystem::exists(path)) << "the WZDx 4.2 examples were expected in " << shared
                                             << "/examples (the standard's repository beside this one)";
  const OfficialData d = read_official(path);
  ASSERT_EQ(d.entries.size(), 5u);
  EXPECT_EQ(d.entries[0].id, "af2e3f51-611f-4ce0-9282-2f28ca68e62f");
  EXPECT_EQ(d.entries[0].start, at("2010-01-01T01:00:00Z"));
  EXPECT_EQ(d.entries[0].end, at("2010-01-02T01:00:00Z"));
  ASSERT_EQ(d.entries[0].geometry.lines.size(), 1u);
  EXPECT_NEAR(d.entries[0].geometry.lines[0][0].lon, -93.776684051, 1e-9);  // lon first
  EXPECT_NEAR(d.entries[0].geometry.lines[0][0].lat, 41.617961698, 1e-9);
}

TEST(ReadOfficial, DatesNestedInAnObjectAndUsualVariations) {
  TempDir dir;
  const std::string path = dir.file("nested.geojson");
  std::ofstream(path) << R"({"type":"FeatureCollection","features":[
    {"type":"Feature","properties":{"road_event_id":"old-1","core_details":{"start_date":"2026-03-01T07:00:00+01:00","end_date":"2026-03-31"}},
     "geometry":{"type":"Point","coordinates":[11.575,48.137]}},
    {"type":"Feature","properties":{"road_event_id":"old-2","core_details":{"start_date":"2026/03/02","end_date":"soon"}},
     "geometry":{"type":"MultiPoint","coordinates":[[11.575,48.137],[11.576,48.137]]}},
    {"type":"Feature","properties":{"road_event_id":"no-geometry"},"geometry":null}]})";
  const OfficialData d = read_official(path);
  ASSERT_EQ(d.entries.size(), 2u);
  EXPECT_EQ(d.entries[0].id, "old-1");
  EXPECT_EQ(d.entries[0].start, at("2026-03-01T06:00:00Z"));
  EXPECT_EQ(d.entries[0].end, at("2026-03-31"));
  EXPECT_EQ(d.entries[1].start, at("2026-03-02"));
  EXPECT_FALSE(d.entries[1].end);
  EXPECT_EQ(d.entries[1].geometry.points.size(), 2u);
  std::string warnings;
  for (const auto& w : d.warnings) warnings += w + "\n";
  EXPECT_NE(warnings.find("'soon' is not a date"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("no geometry; skipped"), std::string::npos) << warnings;
}

TEST(ReadOfficial, ShapefileWithoutCrsButLonLatIsReadWithAWarning) {
  TempDir dir;
  const std::string path = dir.file("plain.shp");
  FileLayout layout;
  layout.driver = "ESRI Shapefile";
  layout.epsg = 0;
  layout.start_field = "start";
  layout.end_field = "end";
  write_official(path, official_specs(), layout);
  const OfficialData d = read_official(path);
  ASSERT_EQ(d.entries.size(), 4u);
  EXPECT_EQ(d.entries[0].start, at("2026-02-28"));
  ASSERT_FALSE(d.warnings.empty());
  EXPECT_NE(d.warnings[0].find("has no CRS"), std::string::npos) << d.warnings[0];
  // The same rectangle (a Shapefile stores rings clockwise, so compare corners, not order).
  const BBox read = bbox_of(d.entries[0].geometry.polygons[0][0]), written = bbox_of(ring_of(kCorrectSite));
  EXPECT_NEAR(read.min_lon, written.min_lon, 1e-9);
  EXPECT_NEAR(read.min_lat, written.min_lat, 1e-9);
  EXPECT_NEAR(read.max_lon, written.max_lon, 1e-9);
  EXPECT_NEAR(read.max_lat, written.max_lat, 1e-9);
}

void expect_map_error(const std::string& path, const OfficialReadOptions& ro, const std::string& needle) {
  try {
    read_official(path, ro);
    ADD_FAILURE() << "no error for " << path;
  } catch (const MapError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

// The bad official files of the tests below and of the CLI's.
struct BadFiles {
  explicit BadFiles(const TempDir& dir) {
    garbage = dir.file("garbage.geojson");
    std::ofstream(garbage, std::ios::binary) << std::string("\x89\x01\x02 not a vector file \xff\xfe", 24);

    bad_prj = dir.file("bad_prj.shp");
    FileLayout layout;
    layout.driver = "ESRI Shapefile";
    layout.epsg = 0;
    write_official(bad_prj, official_specs(), layout);
    std::ofstream(dir.file("bad_prj.prj")) << "PROJCS[this is not a CRS at all";

    utm_without_crs = dir.file("utm_no_crs.shp");
    layout.epsg = 32632;
    write_official(utm_without_crs, official_specs(), layout);
    std::filesystem::remove(dir.file("utm_no_crs.prj"));

    unknown_crs = dir.file("unknown_crs.geojson");
    std::ofstream(unknown_crs) << R"({"type":"FeatureCollection",
      "crs":{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::999999"}},
      "features":[{"type":"Feature","properties":{"id":"x"},"geometry":{"type":"Point","coordinates":[691000,5334000]}}]})";

    local_crs = dir.file("local_crs.gpkg");
    {
      GDALAllRegister();
      GDALDatasetUniquePtr ds(
          GetGDALDriverManager()->GetDriverByName("GPKG")->Create(local_crs.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
      OGRSpatialReference engineering;
      engineering.SetFromUserInput(R"(LOCAL_CS["site plan",UNIT["metre",1]])");
      OGRLayer* l = ds->CreateLayer("plan", &engineering, wkbPoint, nullptr);
      OGRFeature f(l->GetLayerDefn());
      OGRPoint p(12, 30);
      f.SetGeometry(&p);
      EXPECT_EQ(l->CreateFeature(&f), OGRERR_NONE);
    }

    good = dir.file("good.geojson");
    write_official(good, official_specs(), FileLayout{});
  }
  std::string garbage, bad_prj, utm_without_crs, unknown_crs, local_crs, good;
};

TEST(ReadOfficial, BadFilesAreErrorsNamingTheFile) {
  TempDir dir;
  const BadFiles bad(dir);
  expect_map_error(bad.garbage, {}, "GDAL cannot read it");
  expect_map_error(dir.file("absent.geojson"), {}, "no such file");
  expect_map_error(bad.bad_prj, {}, "bad_prj.prj cannot be read");
  expect_map_error(bad.utm_without_crs, {}, "has no CRS");
  expect_map_error(bad.utm_without_crs, {}, "feature 0 (id RW-1)");
  expect_map_error(bad.unknown_crs, {}, "CRS cannot be read");
  expect_map_error(bad.local_crs, {}, "cannot be converted to WGS84");
  OfficialReadOptions layer;
  layer.layer = "nope";
  expect_map_error(bad.good, layer, "no layer 'nope' (its layers: roadworks)");
  OfficialReadOptions field;
  field.start_field = "beginning";
  expect_map_error(bad.good, field, "no field 'beginning' (--start-field)");
  // The right layer by name reads.
  layer.layer = "roadworks";
  EXPECT_EQ(read_official(bad.good, layer).entries.size(), 4u);
}

// ---------------------------------------------------------------------------------------------
// The command

const std::string kCli = std::string(ROADWORK_BINARY_DIR) + "/bin/roadwork-map";

TEST_F(DiffScenario, CommandWritesTableJsonAndPng) {
  const std::string official = dir_.file("wzdx.geojson");
  write_wzdx(official, official_specs());
  const std::string json = dir_.file("diff.json"), png = dir_.file("diff.png");
  const auto run = rwtest::run_command(kCli + " diff --official " + official + " --map " + store_path_ + " --json " +
                                           json + " --png " + png + " --now " + kNow,
                                       dir_.file("log.txt"));
  ASSERT_EQ(run.code, 0) << run.output;
  for (const char* expected : {"RW-1", "RW-2", "RW-3", "RW-4", "offset", "stale", "missing_in_map", "missing_in_official"})
    EXPECT_NE(run.output.find(expected), std::string::npos) << expected << "\n" << run.output;

  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["summary"]["entries"], 4);
  EXPECT_EQ(j["summary"]["ok"], 1);
  EXPECT_EQ(j["summary"]["offset"], 1);
  EXPECT_EQ(j["summary"]["stale"], 1);
  EXPECT_EQ(j["summary"]["missing_in_map"], 1);
  EXPECT_EQ(j["summary"]["missing_in_official"], 1);
  EXPECT_EQ(j["now"], kNow);
  std::map<std::string, nlohmann::json> by_id;
  for (const auto& row : j["rows"])
    by_id[row["official"].is_null() ? "site " + std::to_string(row["site"]["id"].get<int>())
                                    : row["official"]["id"].get<std::string>()] = row;
  EXPECT_EQ(by_id["RW-2"]["status"], "offset");
  EXPECT_NEAR(by_id["RW-2"]["offset_m"].get<double>(), 60.0, kOffsetToleranceM);
  EXPECT_EQ(by_id["RW-2"]["site"]["id"], sc_.offset);
  EXPECT_EQ(by_id["RW-3"]["findings"], nlohmann::json::array({"gone_but_listed"}));
  EXPECT_EQ(by_id["RW-4"]["findings"], nlohmann::json::array({"not_there"}));
  EXPECT_EQ(by_id["site " + std::to_string(sc_.unlisted)]["status"], "missing_in_official");

  const cv::Mat img = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << png;
  EXPECT_EQ(img.cols, 1400);
  EXPECT_GT(img.rows, 500);
  // Not a blank canvas: the drawing uses many colours.
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  EXPECT_GT(sd[0], 10.0);
  // Kept for a look: tests/artefacts/map_diff.png in the build tree.
  const std::string artefacts = std::string(ROADWORK_BINARY_DIR) + "/tests/artefacts";
  std::error_code ec;
  std::filesystem::create_directories(artefacts, ec);
  std::filesystem::copy_file(png, artefacts + "/map_diff.png", std::filesystem::copy_options::overwrite_existing, ec);
}

TEST_F(DiffScenario, CommandRejectsBadInputNamingTheFile) {
  const BadFiles bad(dir_);
  const std::string base = kCli + " diff --map " + store_path_ + " --now " + kNow + " --official ";
  struct Case {
    std::string args, needle;
  };
  const std::vector<Case> cases = {{bad.garbage, bad.garbage},
                                   {bad.bad_prj, "bad_prj.prj"},
                                   {bad.utm_without_crs, bad.utm_without_crs},
                                   {bad.unknown_crs, bad.unknown_crs},
                                   {bad.local_crs, bad.local_crs},
                                   {bad.good + " --layer nope", "no layer 'nope'"},
                                   {dir_.file("absent.geojson"), dir_.file("absent.geojson")}};
  for (const auto& c : cases) {
    const auto run = rwtest::run_command(base + c.args, dir_.file("log.txt"));
    EXPECT_EQ(run.code, 2) << c.args << "\n" << run.output;
    EXPECT_NE(run.output.find(c.needle), std::string::npos) << c.args << "\n" << run.output;
  }
  // Usage errors.
  for (const std::string& args :
       {"diff --official " + bad.good, "diff --map " + store_path_,
        "diff --official " + bad.good + " --map " + store_path_ + " --now yesterday",
        "diff --official " + bad.good + " --map " + store_path_ + " --match-m -3",
        "diff --official " + bad.good + " --map " + store_path_ + " --colour red",
        "diff --official " + bad.good + " --map " + dir_.file("absent.gpkg")}) {
    const auto run = rwtest::run_command(kCli + " " + args, dir_.file("log.txt"));
    EXPECT_EQ(run.code, 2) << args << "\n" << run.output;
  }
  // An output that cannot be written is a runtime failure; nothing half-written is left.
  const auto run = rwtest::run_command(base + bad.good + " --json " + dir_.file("no/such/folder/diff.json"),
                                       dir_.file("log.txt"));
  EXPECT_EQ(run.code, 1) << run.output;
  EXPECT_NE(run.output.find("no/such/folder/diff.json"), std::string::npos) << run.output;
  // A name the file system refuses to look at (longer than a file name may be): bad input,
  // told, not an abort.
  const std::string too_long = dir_.file(std::string(300, 'a') + ".geojson");
  const auto long_run = rwtest::run_command(base + too_long, dir_.file("log.txt"));
  EXPECT_EQ(long_run.code, 2) << long_run.output;
  EXPECT_NE(long_run.output.find(too_long), std::string::npos) << long_run.output;
  EXPECT_NE(long_run.output.find("cannot be looked at"), std::string::npos) << long_run.output;
}

TEST_F(DiffScenario, CommandWithAnEmptyOfficialFileReportsNoSiteUnlessAllSites) {
  const std::string official = dir_.file("empty.geojson");
  std::ofstream(official) << R"({"type":"FeatureCollection","features":[]})";
  const std::string json = dir_.file("diff.json");
  const std::string command =
      kCli + " diff --official " + official + " --map " + store_path_ + " --json " + json + " --now " + kNow;
  auto run = rwtest::run_command(command, dir_.file("log.txt"));
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("no extent"), std::string::npos) << run.output;
  auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["summary"]["entries"], 0);
  EXPECT_EQ(j["summary"]["missing_in_official"], 0);
  EXPECT_EQ(j["summary"]["sites_outside_extent"], 3);  // all but the gone site
  EXPECT_EQ(j["summary"]["gone_sites_unlisted"], 1);
  run = rwtest::run_command(command + " --all-sites", dir_.file("log.txt"));
  ASSERT_EQ(run.code, 0) << run.output;
  j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["summary"]["missing_in_official"], 3);
  EXPECT_EQ(j["summary"]["sites_outside_extent"], 0);
}

TEST_F(DiffScenario, CommandWritesIdsThatAreNotUtf8) {
  // A CSV file (as often a DBF) in some 8-bit encoding: the id's byte 0xff is no UTF-8. The
  // JSON still comes out, valid, with U+FFFD in its place.
  const std::string official = dir_.file("latin1.csv");
  {
    std::ofstream out(official, std::ios::binary);
    out.precision(15);
    out << "id,start_date,end_date,WKT\n";
    Ring r = ring_of(kCorrectSite);
    r.push_back(r.front());
    out << "RW-\xff" "1,2026-02-28,2026-04-30,\"POLYGON ((";
    for (size_t i = 0; i < r.size(); ++i) out << (i ? "," : "") << r[i].lon << " " << r[i].lat;
    out << "))\"\n";
  }
  const std::string json = dir_.file("diff.json");
  const auto run = rwtest::run_command(
      kCli + " diff --official " + official + " --map " + store_path_ + " --json " + json + " --now " + kNow,
      dir_.file("log.txt"));
  ASSERT_EQ(run.code, 0) << run.output;
  const auto j = nlohmann::json::parse(slurp(json));
  ASSERT_EQ(j["summary"]["entries"], 1);
  EXPECT_EQ(j["rows"][0]["official"]["id"], "RW-\xef\xbf\xbd" "1");
  EXPECT_EQ(j["rows"][0]["status"], "ok");
  EXPECT_EQ(j["rows"][0]["site"]["id"], sc_.correct);
}

}  // namespace
