// The GeoPackage map store, through GDAL's GPKG driver: one file that QGIS opens.
//
// Layers: `sites` and `observations` (Polygon, EPSG:4326), `tracks` (LineString), `passes` and
// `map_meta` (attribute tables). Times are kept twice: as DateTime fields for GIS users and as
// exact microseconds (`*_us`), which is what the store reads back.
//
// Writers: SQLite allows one writer at a time, but a read-then-write transaction that starts
// deferred can fail to upgrade its lock while another process writes. So a writer first takes an
// exclusive flock() on `<file>.lock` (held until commit or rollback), then opens the transaction;
// readers wait on SQLite's busy timeout instead.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <memory>
#include <set>
#include <thread>

#include <gdal_priv.h>
#include <nlohmann/json.hpp>
#include <ogrsf_frmts.h>

#include "gdal_util.h"
#include "roadwork_map/store.h"

namespace roadwork::map {
namespace {

constexpr int kFormatVersion = 1;
constexpr int kBusyTimeoutMs = 30000;
constexpr double kLockWaitS = 120.0;

const char* const kClassFields[kNumClasses] = {"barrier", "traffic_cone", "panel_pass_left", "panel_pass_right"};

struct FieldSpec {
  const char* name;
  OGRFieldType type;
};

void add_fields(OGRLayer* layer, const std::vector<FieldSpec>& fields, const std::string& where) {
  for (const auto& f : fields) {
    OGRFieldDefn def(f.name, f.type);
    if (layer->CreateField(&def) != OGRERR_NONE)
      throw MapError(where + ": cannot create field " + f.name + ": " + gdal_error());
  }
}

std::vector<FieldSpec> time_fields(const char* name) {
  static std::set<std::string> names;  // OGR keeps the char*; give them static storage
  const auto a = names.insert(name).first;
  const auto b = names.insert(std::string(name) + "_us").first;
  return {{a->c_str(), OFTDateTime}, {b->c_str(), OFTInteger64}};
}

std::vector<FieldSpec> point_fields() {
  return {{"start_lon", OFTReal}, {"start_lat", OFTReal}, {"end_lon", OFTReal},
          {"end_lat", OFTReal},   {"far_lon", OFTReal},   {"far_lat", OFTReal}};
}

std::vector<FieldSpec> measure_fields() {
  std::vector<FieldSpec> f = {{"length_m", OFTReal}, {"depth_m", OFTReal}};
  for (const char* c : kClassFields) f.push_back({c, OFTInteger});
  return f;
}

std::vector<FieldSpec> concat(std::initializer_list<std::vector<FieldSpec>> parts) {
  std::vector<FieldSpec> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

void set_time(OGRFeature& f, const char* name, UtcMicros t) {
  const std::int64_t secs = t >= 0 ? t / kMicrosPerSecond : (t - kMicrosPerSecond + 1) / kMicrosPerSecond;
  // Whole milliseconds, which the DateTime field keeps, rounded down so that 59.9996 s never
  // becomes an invalid 60.000.
  const double frac = static_cast<double>((t - secs * kMicrosPerSecond) / 1000) / 1000.0;
  struct tm tmv;
  const time_t tt = static_cast<time_t>(secs);
  gmtime_r(&tt, &tmv);
  f.SetField(name, tmv.tm_year + 1900, tmv.tm_mon + 1, tmv.tm_mday, tmv.tm_hour, tmv.tm_min,
             static_cast<float>(tmv.tm_sec + frac), 100);
  f.SetField((std::string(name) + "_us").c_str(), static_cast<GIntBig>(t));
}

UtcMicros get_time(const OGRFeature& f, const char* name) {
  return static_cast<UtcMicros>(f.GetFieldAsInteger64((std::string(name) + "_us").c_str()));
}

void set_points(OGRFeature& f, const LonLat& s, const LonLat& e, const LonLat& far) {
  f.SetField("start_lon", s.lon);
  f.SetField("start_lat", s.lat);
  f.SetField("end_lon", e.lon);
  f.SetField("end_lat", e.lat);
  f.SetField("far_lon", far.lon);
  f.SetField("far_lat", far.lat);
}

void get_points(const OGRFeature& f, LonLat* s, LonLat* e, LonLat* far) {
  *s = {f.GetFieldAsDouble("start_lon"), f.GetFieldAsDouble("start_lat")};
  *e = {f.GetFieldAsDouble("end_lon"), f.GetFieldAsDouble("end_lat")};
  *far = {f.GetFieldAsDouble("far_lon"), f.GetFieldAsDouble("far_lat")};
}

void set_measures(OGRFeature& f, double length, double depth, const ObjectCounts& c) {
  f.SetField("length_m", length);
  f.SetField("depth_m", depth);
  for (int i = 0; i < kNumClasses; ++i) f.SetField(kClassFields[i], c[i]);
}

void get_measures(const OGRFeature& f, double* length, double* depth, ObjectCounts* c) {
  *length = f.GetFieldAsDouble("length_m");
  *depth = f.GetFieldAsDouble("depth_m");
  for (int i = 0; i < kNumClasses; ++i) (*c)[i] = f.GetFieldAsInteger(kClassFields[i]);
}

OGRPolygon* polygon_of(const Ring& r) {
  auto* lr = new OGRLinearRing();
  for (const auto& p : r) lr->addPoint(p.lon, p.lat);
  if (!r.empty()) lr->addPoint(r.front().lon, r.front().lat);
  auto* poly = new OGRPolygon();
  poly->addRingDirectly(lr);
  return poly;
}

Ring ring_of(const OGRGeometry* g) {
  Ring r;
  if (!g || wkbFlatten(g->getGeometryType()) != wkbPolygon) return r;
  const OGRLinearRing* lr = g->toPolygon()->getExteriorRing();
  if (!lr) return r;
  for (int i = 0; i < lr->getNumPoints(); ++i) r.push_back({lr->getX(i), lr->getY(i)});
  if (r.size() > 1 && r.front().lon == r.back().lon && r.front().lat == r.back().lat) r.pop_back();
  return r;
}

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += '\'';
    out += c;
  }
  return out + "'";
}

class GeoPackageStore : public Store {
 public:
  GeoPackageStore(std::string path, bool create, bool read_only) : path_(std::move(path)), read_only_(read_only) {
    ensure_gdal();
    std::error_code ec;
    const bool exists = std::filesystem::exists(path_, ec);
    if (ec) throw MapError("map store " + path_ + ": " + ec.message());
    if (!exists && (!create || read_only_))
      throw MapError("map store " + path_ + ": no such file (create it with `roadwork map ingest`)");
    // A file this user cannot write is opened read-only and never written.
    if (exists && ::access(path_.c_str(), W_OK) != 0) read_only_ = true;
    // Creating and opening for writing may write (GDAL fixes up gpkg_contents and its
    // triggers): like any write, under the writer lock, or it can deadlock with a writer's
    // transaction in SQLite. Opening read-only writes nothing and takes no lock.
    if (!read_only_) lock();
    try {
      if (!exists) create_file();
      open_file();
    } catch (...) {
      ds_.reset();
      unlock();
      throw;
    }
    unlock();
  }

  ~GeoPackageStore() override {
    if (in_txn_) {
      ds_->RollbackTransaction();
      in_txn_ = false;
    }
    // Closing writes what GDAL deferred (feature counts, last_change): a write like any other.
    try {
      if (lock_fd_ < 0 && !read_only_) lock();
    } catch (const MapError&) {
    }
    ds_.reset();
    unlock();
  }

  std::string describe() const override { return "GeoPackage " + path_; }

  void begin_write(const BBox&) override {
    if (in_txn_) throw MapError(describe() + ": a write transaction is already open");
    if (read_only_) throw MapError(describe() + ": opened read-only (for reading, or no write permission on the file)");
    lock();
    if (ds_->StartTransaction(FALSE) != OGRERR_NONE) {
      unlock();
      throw MapError(describe() + ": cannot start a transaction: " + gdal_error());
    }
    in_txn_ = true;
  }

  void commit() override {
    if (!in_txn_) throw MapError(describe() + ": commit without a transaction");
    in_txn_ = false;
    const OGRErr err = ds_->CommitTransaction();
    std::string why;
    if (err != OGRERR_NONE) {
      why = gdal_error();
      // A COMMIT that failed (a busy file) leaves SQLite's transaction open, while GDAL already
      // counts it as ended: end it in SQLite itself.
      if (OGRLayer* rs = ds_->ExecuteSQL("ROLLBACK", nullptr, nullptr)) ds_->ReleaseResultSet(rs);
    }
    unlock();
    if (err != OGRERR_NONE) throw MapError(describe() + ": commit failed, nothing of it was written: " + why);
  }

  void rollback() override {
    if (!in_txn_) return;
    in_txn_ = false;
    ds_->RollbackTransaction();
    unlock();
  }

  std::vector<Site> sites_in(const BBox& b) override {
    OGRLayer* l = layer("sites");
    l->SetSpatialFilter(nullptr);
    // The R-tree's boxes (single precision, rounded outwards) give the candidates; OGR's spatial
    // filter would also drop sites whose polygon misses the area although their box meets it.
    char filter[400];
    std::snprintf(filter, sizeof filter,
                  "fid IN (SELECT id FROM rtree_sites_geom WHERE minx <= %.17g AND maxx >= %.17g AND miny <= %.17g AND maxy >= %.17g)",
                  b.max_lon, b.min_lon, b.max_lat, b.min_lat);
    if (l->SetAttributeFilter(filter) != OGRERR_NONE) throw MapError(describe() + ": sites query failed: " + gdal_error());
    auto out = read_sites(l);
    done_reading(l);
    out.erase(std::remove_if(out.begin(), out.end(), [&](const Site& s) { return !bbox_of(s.outline).intersects(b); }), out.end());
    return out;
  }

  std::vector<Site> all_sites() override {
    OGRLayer* l = layer("sites");
    l->SetAttributeFilter(nullptr);
    l->SetSpatialFilter(nullptr);
    return read_sites(l);
  }

  std::size_t site_count() override { return count("sites"); }

  std::int64_t insert_site(const Site& s) override {
    require_txn("insert_site");
    OGRLayer* l = layer("sites");
    OGRFeature f(l->GetLayerDefn());
    fill_site(f, s);
    if (l->CreateFeature(&f) != OGRERR_NONE) throw MapError(describe() + ": cannot add a site: " + gdal_error());
    return f.GetFID();
  }

  void update_site(const Site& s) override {
    require_txn("update_site");
    OGRLayer* l = layer("sites");
    OGRFeature f(l->GetLayerDefn());
    f.SetFID(s.id);
    fill_site(f, s);
    const OGRErr err = l->SetFeature(&f);
    if (err == OGRERR_NON_EXISTING_FEATURE) throw MapError(describe() + ": no site " + std::to_string(s.id));
    if (err != OGRERR_NONE) throw MapError(describe() + ": cannot update site " + std::to_string(s.id) + ": " + gdal_error());
  }

  bool has_observation(const std::string& vehicle, const std::string& drive, std::int64_t roadwork_id) override {
    OGRLayer* l = layer("observations");
    l->SetSpatialFilter(nullptr);
    const std::string filter = "vehicle = " + quoted(vehicle) + " AND drive = " + quoted(drive) +
                               " AND roadwork_id = " + std::to_string(roadwork_id);
    if (l->SetAttributeFilter(filter.c_str()) != OGRERR_NONE)
      throw MapError(describe() + ": observations query failed: " + gdal_error());
    l->ResetReading();
    std::unique_ptr<OGRFeature> f(l->GetNextFeature());
    done_reading(l);
    return f != nullptr;
  }

  std::int64_t insert_observation(std::int64_t site_id, const Report& r) override {
    require_txn("insert_observation");
    OGRLayer* l = layer("observations");
    OGRFeature f(l->GetLayerDefn());
    f.SetField("site_id", static_cast<GIntBig>(site_id));
    f.SetField("vehicle", r.vehicle.c_str());
    f.SetField("drive", r.drive.c_str());
    f.SetField("roadwork_id", static_cast<GIntBig>(r.roadwork_id));
    set_time(f, "first_seen", r.first_seen);
    set_time(f, "last_seen", r.last_seen);
    set_points(f, r.start, r.end, r.far_corner);
    set_measures(f, r.length_m, r.depth_m, r.objects);
    f.SetField("source", r.source.c_str());
    f.SetGeometryDirectly(polygon_of(r.outline));
    if (l->CreateFeature(&f) != OGRERR_NONE)
      throw MapError(describe() + ": cannot add an observation (" + r.source + "): " + gdal_error());
    return f.GetFID();
  }

  std::vector<Observation> observations(std::int64_t site_id) override {
    OGRLayer* l = layer("observations");
    l->SetSpatialFilter(nullptr);
    l->SetAttributeFilter(("site_id = " + std::to_string(site_id)).c_str());
    l->ResetReading();
    std::vector<Observation> out;
    for (auto& f : *l) {
      Observation o;
      o.id = f->GetFID();
      o.site_id = f->GetFieldAsInteger64("site_id");
      Report& r = o.report;
      r.vehicle = f->GetFieldAsString("vehicle");
      r.drive = f->GetFieldAsString("drive");
      r.roadwork_id = f->GetFieldAsInteger64("roadwork_id");
      r.first_seen = get_time(*f, "first_seen");
      r.last_seen = get_time(*f, "last_seen");
      get_points(*f, &r.start, &r.end, &r.far_corner);
      get_measures(*f, &r.length_m, &r.depth_m, &r.objects);
      r.source = f->GetFieldAsString("source");
      r.outline = ring_of(f->GetGeometryRef());
      out.push_back(std::move(o));
    }
    done_reading(l);
    std::sort(out.begin(), out.end(), [](const Observation& a, const Observation& b) {
      return a.report.first_seen != b.report.first_seen ? a.report.first_seen < b.report.first_seen : a.id < b.id;
    });
    return out;
  }

  std::size_t observation_count() override { return count("observations"); }

  void insert_pass(const Pass& p) override {
    require_txn("insert_pass");
    OGRLayer* l = layer("passes");
    OGRFeature f(l->GetLayerDefn());
    f.SetField("site_id", static_cast<GIntBig>(p.site_id));
    f.SetField("vehicle", p.vehicle.c_str());
    f.SetField("drive", p.drive.c_str());
    set_time(f, "time", p.time);
    if (l->CreateFeature(&f) != OGRERR_NONE) throw MapError(describe() + ": cannot add a pass: " + gdal_error());
  }

  std::vector<Pass> passes(std::int64_t site_id) override {
    OGRLayer* l = layer("passes");
    l->SetAttributeFilter(("site_id = " + std::to_string(site_id)).c_str());
    l->ResetReading();
    std::vector<Pass> out;
    for (auto& f : *l) {
      Pass p;
      p.site_id = f->GetFieldAsInteger64("site_id");
      p.vehicle = f->GetFieldAsString("vehicle");
      p.drive = f->GetFieldAsString("drive");
      p.time = get_time(*f, "time");
      out.push_back(std::move(p));
    }
    done_reading(l);
    std::sort(out.begin(), out.end(), [](const Pass& a, const Pass& b) { return a.time < b.time; });
    return out;
  }

  void put_track(const Track& t) override {
    require_txn("put_track");
    if (t.points.size() != t.times.size())
      throw MapError(describe() + ": track of " + t.vehicle + " " + t.drive + " has " + std::to_string(t.points.size()) +
                     " points but " + std::to_string(t.times.size()) + " times");
    OGRLayer* l = layer("tracks");
    l->SetSpatialFilter(nullptr);
    l->SetAttributeFilter(("vehicle = " + quoted(t.vehicle) + " AND drive = " + quoted(t.drive)).c_str());
    l->ResetReading();
    std::vector<GIntBig> old;
    for (auto& f : *l) old.push_back(f->GetFID());
    done_reading(l);
    for (GIntBig fid : old)
      if (l->DeleteFeature(fid) != OGRERR_NONE) throw MapError(describe() + ": cannot replace a track: " + gdal_error());
    OGRFeature f(l->GetLayerDefn());
    f.SetField("vehicle", t.vehicle.c_str());
    f.SetField("drive", t.drive.c_str());
    if (!t.times.empty()) {
      set_time(f, "start", t.times.front());
      set_time(f, "end", t.times.back());
    }
    f.SetField("times_us", nlohmann::json(t.times).dump().c_str());
    auto* line = new OGRLineString();
    for (const auto& p : t.points) line->addPoint(p.lon, p.lat);
    f.SetGeometryDirectly(line);
    if (l->CreateFeature(&f) != OGRERR_NONE) throw MapError(describe() + ": cannot add a track: " + gdal_error());
  }

  std::vector<Track> tracks() override {
    OGRLayer* l = layer("tracks");
    l->SetAttributeFilter(nullptr);
    l->SetSpatialFilter(nullptr);
    l->ResetReading();
    std::vector<Track> out;
    for (auto& f : *l) {
      Track t;
      t.vehicle = f->GetFieldAsString("vehicle");
      t.drive = f->GetFieldAsString("drive");
      const OGRGeometry* g = f->GetGeometryRef();
      if (g && wkbFlatten(g->getGeometryType()) == wkbLineString) {
        const OGRLineString* ls = g->toLineString();
        for (int i = 0; i < ls->getNumPoints(); ++i) t.points.push_back({ls->getX(i), ls->getY(i)});
      }
      try {
        t.times = nlohmann::json::parse(f->GetFieldAsString("times_us")).get<std::vector<UtcMicros>>();
      } catch (const std::exception& e) {
        throw MapError(describe() + ": track feature " + std::to_string(f->GetFID()) + " has unreadable times: " + e.what());
      }
      out.push_back(std::move(t));
    }
    done_reading(l);
    return out;
  }

 private:
  void create_file() {
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GPKG");
    if (!drv) throw MapError("map store " + path_ + ": GDAL has no GPKG driver");
    std::unique_ptr<GDALDataset> ds(drv->Create(path_.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
    if (!ds) throw MapError("map store " + path_ + ": cannot create the GeoPackage: " + gdal_error());
    OGRSpatialReference wgs84;
    wgs84.importFromEPSG(4326);
    wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    const std::string where = "map store " + path_;
    auto make = [&](const char* name, OGRwkbGeometryType type, const std::vector<FieldSpec>& fields) {
      OGRLayer* l = ds->CreateLayer(name, type == wkbNone ? nullptr : &wgs84, type, nullptr);
      if (!l) throw MapError(where + ": cannot create layer " + name + ": " + gdal_error());
      add_fields(l, fields, where + " layer " + name);
      return l;
    };
    make("sites", wkbPolygon,
         concat({{{"state", OFTString}},
                 point_fields(),
                 measure_fields(),
                 time_fields("first_seen"),
                 time_fields("last_seen"),
                 time_fields("gone_since"),
                 {{"observation_count", OFTInteger}, {"drive_count", OFTInteger}, {"last_vehicle", OFTString}}}));
    make("observations", wkbPolygon,
         concat({{{"site_id", OFTInteger64}, {"vehicle", OFTString}, {"drive", OFTString}, {"roadwork_id", OFTInteger64}},
                 time_fields("first_seen"),
                 time_fields("last_seen"),
                 point_fields(),
                 measure_fields(),
                 {{"source", OFTString}}}));
    make("passes", wkbNone,
         concat({{{"site_id", OFTInteger64}, {"vehicle", OFTString}, {"drive", OFTString}}, time_fields("time")}));
    make("tracks", wkbLineString,
         concat({{{"vehicle", OFTString}, {"drive", OFTString}},
                 time_fields("start"),
                 time_fields("end"),
                 {{"times_us", OFTString}}}));
    OGRLayer* meta = make("map_meta", wkbNone, {{"format_version", OFTInteger}});
    OGRFeature f(meta->GetLayerDefn());
    f.SetField("format_version", kFormatVersion);
    if (meta->CreateFeature(&f) != OGRERR_NONE) throw MapError(where + ": cannot write map_meta: " + gdal_error());
    // Indexes the queries use; the R-tree of each geometry layer comes with the driver.
    for (const char* sql : {"CREATE INDEX observations_site ON observations(site_id)",
                            "CREATE UNIQUE INDEX observations_report ON observations(vehicle, drive, roadwork_id)",
                            "CREATE INDEX passes_site ON passes(site_id)",
                            "CREATE INDEX tracks_drive ON tracks(vehicle, drive)"}) {
      CPLErrorReset();
      ds->ExecuteSQL(sql, nullptr, nullptr);
      if (CPLGetLastErrorType() >= CE_Failure) throw MapError(where + ": " + sql + ": " + gdal_error());
    }
    // Closing writes the deferred R-trees, so other processes open a complete file.
    CPLErrorReset();
    ds.reset();
    if (CPLGetLastErrorType() >= CE_Failure) throw MapError(where + ": cannot finish the new GeoPackage: " + gdal_error());
  }

  void open_file() {
    const char* drivers[] = {"GPKG", nullptr};
    CPLErrorReset();
    ds_.reset(GDALDataset::Open(path_.c_str(), GDAL_OF_VECTOR | (read_only_ ? 0 : GDAL_OF_UPDATE), drivers, nullptr,
                                nullptr));
    if (!ds_) {
      const std::string why = CPLGetLastErrorType() >= CE_Failure ? gdal_error() : "GDAL does not read it as one";
      throw MapError("map store " + path_ + ": not a readable GeoPackage (" + why + ")");
    }
    for (const char* name : {"sites", "observations", "passes", "tracks", "map_meta"})
      if (!ds_->GetLayerByName(name))
        throw MapError("map store " + path_ + ": this GeoPackage has no layer '" + name + "' (not a roadwork map)");
    if (OGRLayer* rs = ds_->ExecuteSQL(("PRAGMA busy_timeout = " + std::to_string(kBusyTimeoutMs)).c_str(), nullptr, nullptr))
      ds_->ReleaseResultSet(rs);
    OGRLayer* meta = ds_->GetLayerByName("map_meta");
    meta->ResetReading();
    std::unique_ptr<OGRFeature> f(meta->GetNextFeature());
    done_reading(meta);
    if (!f || f->GetFieldAsInteger("format_version") != kFormatVersion)
      throw MapError("map store " + path_ + ": map format version " +
                     (f ? std::to_string(f->GetFieldAsInteger("format_version")) : std::string("missing")) +
                     ", this build reads " + std::to_string(kFormatVersion));
  }

  OGRLayer* layer(const char* name) {
    OGRLayer* l = ds_->GetLayerByName(name);
    if (!l) throw MapError(describe() + ": no layer " + name);
    return l;
  }

  std::size_t count(const char* name) {
    OGRLayer* l = layer(name);
    l->SetAttributeFilter(nullptr);
    l->SetSpatialFilter(nullptr);
    done_reading(l);
    // Not GetFeatureCount: it keeps a count cached across commits of other connections and
    // writes it to gpkg_ogr_contents, which waits out the busy timeout behind an open write.
    GIntBig n = -1;
    if (OGRLayer* rs = ds_->ExecuteSQL((std::string("SELECT COUNT(*) FROM \"") + name + "\"").c_str(), nullptr, nullptr)) {
      std::unique_ptr<OGRFeature> f(rs->GetNextFeature());
      if (f) n = f->GetFieldAsInteger64(0);
      ds_->ReleaseResultSet(rs);
    }
    if (n < 0) throw MapError(describe() + ": cannot count " + name + ": " + gdal_error());
    return static_cast<std::size_t>(n);
  }

  // Filters off and the layer's statement finalized: an idle reader must hold no SQLite lock,
  // or another connection's COMMIT waits for it until the busy timeout.
  static void done_reading(OGRLayer* l) {
    l->SetAttributeFilter(nullptr);
    l->ResetReading();
  }

  void require_txn(const char* what) const {
    if (!in_txn_) throw MapError(describe() + ": " + what + " outside a write transaction");
  }

  void fill_site(OGRFeature& f, const Site& s) {
    f.SetField("state", state_name(s.state));
    set_points(f, s.start, s.end, s.far_corner);
    set_measures(f, s.length_m, s.depth_m, s.objects);
    set_time(f, "first_seen", s.first_seen);
    set_time(f, "last_seen", s.last_seen);
    if (s.gone_since) {
      set_time(f, "gone_since", *s.gone_since);
    } else {
      f.SetFieldNull(f.GetFieldIndex("gone_since"));
      f.SetFieldNull(f.GetFieldIndex("gone_since_us"));
    }
    f.SetField("observation_count", s.observation_count);
    f.SetField("drive_count", s.drive_count);
    f.SetField("last_vehicle", s.last_vehicle.c_str());
    f.SetGeometryDirectly(polygon_of(s.outline));
  }

  std::vector<Site> read_sites(OGRLayer* l) {
    l->ResetReading();
    std::vector<Site> out;
    for (auto& f : *l) {
      Site s;
      s.id = f->GetFID();
      if (!parse_state(f->GetFieldAsString("state"), &s.state))
        throw MapError(describe() + ": site " + std::to_string(s.id) + " has an unknown state '" +
                       f->GetFieldAsString("state") + "'");
      get_points(*f, &s.start, &s.end, &s.far_corner);
      get_measures(*f, &s.length_m, &s.depth_m, &s.objects);
      s.first_seen = get_time(*f, "first_seen");
      s.last_seen = get_time(*f, "last_seen");
      if (!f->IsFieldSetAndNotNull(f->GetFieldIndex("gone_since_us")))
        s.gone_since.reset();
      else
        s.gone_since = get_time(*f, "gone_since");
      s.observation_count = f->GetFieldAsInteger("observation_count");
      s.drive_count = f->GetFieldAsInteger("drive_count");
      s.last_vehicle = f->GetFieldAsString("last_vehicle");
      s.outline = ring_of(f->GetGeometryRef());
      out.push_back(std::move(s));
    }
    done_reading(l);
    std::sort(out.begin(), out.end(), [](const Site& a, const Site& b) { return a.id < b.id; });
    return out;
  }

  void lock() {
    const std::string lock_path = path_ + ".lock";
    lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock_fd_ < 0) throw MapError(describe() + ": cannot open the writer lock " + lock_path + ": " + std::strerror(errno));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(kLockWaitS);
    while (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      if (errno != EWOULDBLOCK && errno != EINTR) {
        const std::string err = std::strerror(errno);
        unlock();
        throw MapError(describe() + ": cannot lock " + lock_path + ": " + err);
      }
      if (std::chrono::steady_clock::now() > deadline) {
        unlock();
        throw MapError(describe() + ": another writer has held " + lock_path + " for over " +
                       std::to_string(static_cast<int>(kLockWaitS)) + " s");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  void unlock() {
    if (lock_fd_ >= 0) {
      ::flock(lock_fd_, LOCK_UN);
      ::close(lock_fd_);
      lock_fd_ = -1;
    }
  }

  std::string path_;
  std::unique_ptr<GDALDataset> ds_;
  bool in_txn_ = false;
  bool read_only_ = false;
  int lock_fd_ = -1;
};

}  // namespace

std::unique_ptr<Store> open_geopackage(const std::string& path, bool create, bool read_only) {
  return std::make_unique<GeoPackageStore>(path, create, read_only);
}

}  // namespace roadwork::map
