// The map against official roadwork data: reading the official file through GDAL/OGR, matching
// its entries to the map's sites, and the table, JSON and PNG of the result. The rules are in
// diff.h.
#include "roadwork_map/diff.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_geometry.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <roadwork/output_file.h>

#include "gdal_util.h"
#include "roadwork_map/geometry.h"

namespace roadwork::map {
namespace {

// ---------------------------------------------------------------------------------------------
// Reading the official file

// GDAL's messages while one file is read, for this thread only: CRS failures become errors,
// the rest warnings.
class GdalMessages {
 public:
  GdalMessages() { CPLPushErrorHandlerEx(&GdalMessages::handle, this); }
  ~GdalMessages() { CPLPopErrorHandler(); }
  GdalMessages(const GdalMessages&) = delete;
  GdalMessages& operator=(const GdalMessages&) = delete;

  struct Message {
    CPLErr level;
    std::string text;
  };
  std::vector<Message> take() {
    std::vector<Message> out;
    out.swap(messages_);
    return out;
  }

 private:
  static void CPL_STDCALL handle(CPLErr level, CPLErrorNum, const char* text) {
    auto* self = static_cast<GdalMessages*>(CPLGetErrorHandlerUserData());
    if (self && level != CE_Debug) self->messages_.push_back({level, text ? text : ""});
  }
  std::vector<Message> messages_;
};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool mentions_crs(const std::string& text) {
  const std::string t = lower(text);
  for (const char* word : {"crs", "srs", "proj", "spatial reference", "coordinate system"})
    if (t.find(word) != std::string::npos) return true;
  return false;
}

// Failures about the CRS are fatal (GDAL falls back to a default CRS and the coordinates would
// be read wrong); everything else GDAL says goes to the warnings.
void sort_messages(GdalMessages& messages, const std::string& where, std::vector<std::string>* warnings) {
  for (const auto& m : messages.take()) {
    if (m.level >= CE_Failure && mentions_crs(m.text))
      throw MapError(where + ": its CRS cannot be read (GDAL: " + m.text + ")");
    warnings->push_back(where + ": GDAL: " + m.text);
  }
}

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string crs_name(const OGRSpatialReference* srs) {
  if (!srs) return "none";
  const char* name = srs->GetName();
  return name && *name ? name : "unnamed CRS";
}

// Where one file is being read, for messages.
struct ReadContext {
  std::string path;
  std::string layer;
  bool many_layers = false;
  std::vector<std::string>* warnings = nullptr;
  std::set<std::string> warned;  // warnings given once per layer and kind

  std::string at_layer() const { return "official file " + path + ", layer '" + layer + "'"; }
  void warn_once(const std::string& key, const std::string& text) {
    if (warned.insert(key).second) warnings->push_back(text);
  }
};

// A date and time written as text: RFC 3339 and bare dates (parse_utc), and the usual
// variations of official data: "2026/03/01", "2026-03-01 08:00[:00]" without offset (UTC).
std::optional<UtcMicros> parse_official_time(const std::string& raw, ReadContext& ctx, const std::string& field,
                                             const std::string& where) {
  std::string s = trim(raw);
  if (s.empty()) return std::nullopt;
  UtcMicros t = 0;
  if (parse_utc(s, &t)) return t;
  if (s.size() >= 10 && (s[4] == '/' || s[4] == '.') && s[7] == s[4]) {
    s[4] = '-';
    s[7] = '-';
    if (parse_utc(s, &t)) return t;
  }
  if (s.size() == 16 && (s[10] == ' ' || s[10] == 'T') && s[13] == ':') s += ":00";
  if (s.size() == 19 && (s[10] == ' ' || s[10] == 'T') && parse_utc(s + "Z", &t)) {
    ctx.warn_once("zone:" + field, ctx.at_layer() + ": times of field '" + field +
                                       "' have no UTC offset; they are read as UTC");
    return t;
  }
  ctx.warnings->push_back("official file " + ctx.path + ": " + where + ": " + field + " '" + raw +
                          "' is not a date; ignored");
  return std::nullopt;
}

std::optional<UtcMicros> field_time(OGRFeature& f, int index, ReadContext& ctx, const std::string& where) {
  if (index < 0 || !f.IsFieldSetAndNotNull(index)) return std::nullopt;
  const OGRFieldDefn* def = f.GetFieldDefnRef(index);
  const std::string field = def->GetNameRef();
  const OGRFieldType type = def->GetType();
  if (type == OFTDate || type == OFTDateTime) {
    int y = 0, mo = 0, d = 0, h = 0, mi = 0, tz = 0;
    float sec = 0;
    if (!f.GetFieldAsDateTime(index, &y, &mo, &d, &h, &mi, &sec, &tz)) return std::nullopt;
    char buf[64];
    if (type == OFTDate) {
      std::snprintf(buf, sizeof buf, "%04d-%02d-%02d", y, mo, d);
    } else {
      const int whole = static_cast<int>(sec);
      const int micros = static_cast<int>(std::lround((sec - whole) * 1e6));
      std::string zone = "Z";
      // GDAL's zone flag: 0 unknown, 1 local time, 100 UTC, 100 + n for n quarter hours east.
      if (tz > 100 || (tz > 1 && tz < 100)) {
        const int minutes = (tz - 100) * 15;
        char z[16];
        std::snprintf(z, sizeof z, "%c%02d:%02d", minutes < 0 ? '-' : '+', std::abs(minutes) / 60, std::abs(minutes) % 60);
        zone = z;
      } else if (tz == 0 || tz == 1) {
        ctx.warn_once("zone:" + field, ctx.at_layer() + ": times of field '" + field +
                                           "' have no UTC offset; they are read as UTC");
      }
      std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%06d%s", y, mo, d, h, mi, whole, micros,
                    zone.c_str());
    }
    UtcMicros t = 0;
    if (parse_utc(buf, &t)) return t;
    ctx.warnings->push_back("official file " + ctx.path + ": " + where + ": " + field + " '" +
                            f.GetFieldAsString(index) + "' is not a date; ignored");
    return std::nullopt;
  }
  if (type == OFTString) return parse_official_time(f.GetFieldAsString(index), ctx, field, where);
  ctx.warnings->push_back("official file " + ctx.path + ": " + where + ": field '" + field + "' (" +
                          OGRFieldDefn::GetFieldTypeName(type) + ") is not a date; ignored");
  return std::nullopt;
}

// A date nested in a JSON object field (WZDx feeds read by GDAL's GeoJSON driver: objects
// become JSON strings).
std::optional<UtcMicros> nested_time(OGRFeature& f, const std::vector<int>& json_fields, const char* key,
                                     ReadContext& ctx, const std::string& where) {
  for (int index : json_fields) {
    if (!f.IsFieldSetAndNotNull(index)) continue;
    const auto j = nlohmann::json::parse(f.GetFieldAsString(index), nullptr, false);
    if (!j.is_object()) continue;
    const auto it = j.find(key);
    if (it == j.end() || !it->is_string()) continue;
    return parse_official_time(it->get<std::string>(), ctx,
                               std::string(f.GetFieldDefnRef(index)->GetNameRef()) + "." + key, where);
  }
  return std::nullopt;
}

bool valid_lonlat(double lon, double lat) {
  return std::isfinite(lon) && std::isfinite(lat) && std::abs(lon) <= 180.0 && std::abs(lat) <= 90.0;
}

std::vector<LonLat> points_of(const OGRSimpleCurve& c) {
  std::vector<LonLat> out;
  out.reserve(static_cast<size_t>(c.getNumPoints()));
  for (int i = 0; i < c.getNumPoints(); ++i) out.push_back(LonLat{c.getX(i), c.getY(i)});
  return out;
}

double signed_area(const Ring& r) {
  double a = 0;
  for (size_t i = 0; i < r.size(); ++i) {
    const LonLat& p = r[i];
    const LonLat& q = r[(i + 1) % r.size()];
    a += p.lon * q.lat - q.lon * p.lat;
  }
  return 0.5 * a;
}

Ring ring_of(const OGRLinearRing& lr, bool outer) {
  Ring r = points_of(lr);
  if (r.size() > 1 && r.front().lon == r.back().lon && r.front().lat == r.back().lat) r.pop_back();
  // Outer rings counter-clockwise as everywhere in the map; holes the other way.
  if ((signed_area(r) < 0) == outer) std::reverse(r.begin(), r.end());
  return r;
}

// Adds the parts of `g` (already linear, in lon/lat) to `out`.
void collect_parts(const OGRGeometry& g, OfficialGeometry* out, const std::string& where) {
  switch (wkbFlatten(g.getGeometryType())) {
    case wkbPoint: {
      const auto* p = g.toPoint();
      if (!p->IsEmpty()) out->points.push_back(LonLat{p->getX(), p->getY()});
      return;
    }
    case wkbLineString: {
      auto pts = points_of(*g.toLineString());
      if (pts.size() == 1) out->points.push_back(pts.front());
      else if (pts.size() > 1) out->lines.push_back(std::move(pts));
      return;
    }
    case wkbPolygon: {
      const auto* poly = g.toPolygon();
      if (poly->IsEmpty()) return;
      std::vector<Ring> rings;
      rings.push_back(ring_of(*poly->getExteriorRing(), true));
      for (int i = 0; i < poly->getNumInteriorRings(); ++i) rings.push_back(ring_of(*poly->getInteriorRing(i), false));
      if (rings.front().size() < 3) throw MapError(where + ": a polygon with fewer than 3 points");
      out->polygons.push_back(std::move(rings));
      return;
    }
    case wkbMultiPoint:
    case wkbMultiLineString:
    case wkbMultiPolygon:
    case wkbGeometryCollection:
      for (const OGRGeometry* part : *g.toGeometryCollection()) collect_parts(*part, out, where);
      return;
    default:
      throw MapError(where + ": geometry type " + OGRGeometryTypeToName(g.getGeometryType()) +
                     " is none the diff can use (points, lines, polygons)");
  }
}

// The geometry's kind as GeoJSON and WKT spell it ("MultiLineString"), with Z/M when present.
std::string type_name(const OGRGeometry& g) {
  std::string name;
  switch (wkbFlatten(g.getGeometryType())) {
    case wkbPoint: name = "Point"; break;
    case wkbLineString: name = "LineString"; break;
    case wkbPolygon: name = "Polygon"; break;
    case wkbMultiPoint: name = "MultiPoint"; break;
    case wkbMultiLineString: name = "MultiLineString"; break;
    case wkbMultiPolygon: name = "MultiPolygon"; break;
    case wkbGeometryCollection: name = "GeometryCollection"; break;
    default: return g.getGeometryName();
  }
  if (g.Is3D()) name += " Z";
  if (g.IsMeasured()) name += g.Is3D() ? "M" : " M";
  return name;
}

int field_index(OGRFeatureDefn* defn, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    const int i = defn->GetFieldIndex(n);  // case-insensitive
    if (i >= 0) return i;
  }
  return -1;
}

std::string field_list(OGRFeatureDefn* defn) {
  std::string out;
  for (int i = 0; i < defn->GetFieldCount(); ++i) out += (i ? ", " : "") + std::string(defn->GetFieldDefn(i)->GetNameRef());
  return out.empty() ? "none" : out;
}

int named_field(OGRFeatureDefn* defn, const std::string& name, const char* option, const ReadContext& ctx) {
  const int i = defn->GetFieldIndex(name.c_str());
  if (i < 0)
    throw MapError(ctx.at_layer() + ": no field '" + name + "' (" + option + "); its fields: " + field_list(defn));
  return i;
}

void read_layer(OGRLayer* layer, GDALDataset* ds, const OfficialReadOptions& options, GdalMessages& messages,
                ReadContext& ctx, OfficialData* out) {
  ctx.layer = layer->GetName();
  ctx.warned.clear();
  const OGRSpatialReference* srs = layer->GetSpatialRef();
  sort_messages(messages, ctx.at_layer(), &out->warnings);

  std::unique_ptr<OGRCoordinateTransformation> to_wgs84;
  if (srs) {
    // The source keeps the driver's own mapping of the data's axes to the CRS's: most drivers
    // give x = lon, but some (GML read without swapping, WFS) hand over lat/lon as the CRS
    // defines it. Only the target is fixed to lon/lat, the order the map uses.
    OGRSpatialReference source(*srs);
    source.SetDataAxisToSRSAxisMapping(srs->GetDataAxisToSRSAxisMapping());
    OGRSpatialReference wgs84;
    if (wgs84.importFromEPSG(4326) != OGRERR_NONE)
      throw MapError("cannot set up WGS84 (EPSG:4326): is PROJ's database installed? " + gdal_error());
    wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    CPLErrorReset();
    to_wgs84.reset(OGRCreateCoordinateTransformation(&source, &wgs84));
    if (!to_wgs84)
      throw MapError(ctx.at_layer() + ": its CRS '" + crs_name(srs) + "' cannot be converted to WGS84 lon/lat (" +
                     gdal_error() + ")");
    messages.take();  // what PROJ said while it searched for a transformation
  } else {
    // A CRS file GDAL could not parse leaves the layer without CRS (and out of the dataset's
    // file list); name it instead of reading the coordinates as something they are not.
    char** files = ds->GetFileList();
    std::string prj;
    for (char** f = files; f && *f && prj.empty(); ++f) {
      std::filesystem::path p(*f);
      // In a folder of Shapefiles, only this layer's own files.
      if (ds->GetLayerCount() > 1 && lower(p.stem().string()) != lower(ctx.layer)) continue;
      if (lower(p.extension().string()) == ".prj") prj = p.string();
      for (const char* ext : {".prj", ".PRJ"}) {
        std::error_code ec;
        if (prj.empty() && std::filesystem::exists(std::filesystem::path(p).replace_extension(ext), ec))
          prj = std::filesystem::path(p).replace_extension(ext).string();
      }
    }
    CSLDestroy(files);
    if (!prj.empty())
      throw MapError("official file " + ctx.path + ": the CRS in " + prj + " cannot be read (layer '" + ctx.layer + "')");
  }

  OGRFeatureDefn* defn = layer->GetLayerDefn();
  const int id_field = options.id_field.empty() ? field_index(defn, {"id", "road_event_id", "event_id"})
                                                : named_field(defn, options.id_field, "--id-field", ctx);
  const int start_field =
      options.start_field.empty()
          ? field_index(defn, {"start_date", "startdate", "start_time", "start", "begin_date", "begin", "beginn",
                               "date_start", "valid_from", "from"})
          : named_field(defn, options.start_field, "--start-field", ctx);
  const int end_field = options.end_field.empty()
                            ? field_index(defn, {"end_date", "enddate", "end_time", "end", "ende", "date_end",
                                                 "valid_to", "until", "to"})
                            : named_field(defn, options.end_field, "--end-field", ctx);
  std::vector<int> json_fields;
  for (int i = 0; i < defn->GetFieldCount(); ++i)
    if (defn->GetFieldDefn(i)->GetSubType() == OFSTJSON) json_fields.push_back(i);
  if (start_field < 0 && end_field < 0 && json_fields.empty())
    out->warnings.push_back(ctx.at_layer() + ": no start or end date field (fields: " + field_list(defn) +
                            "); dates are not compared");

  layer->ResetReading();
  int features = 0;
  for (auto& feature : *layer) {
    ++features;
    OfficialEntry e;
    e.layer = ctx.layer;
    e.fid = feature->GetFID();
    if (id_field >= 0 && feature->IsFieldSetAndNotNull(id_field)) e.id = trim(feature->GetFieldAsString(id_field));
    if (e.id.empty()) e.id = (ctx.many_layers ? ctx.layer + ":" : std::string()) + std::to_string(e.fid);
    const std::string where = e.where();
    const std::string in_file = "official file " + ctx.path + ": " + where;

    const OGRGeometry* geometry = feature->GetGeometryRef();
    if (!geometry || geometry->IsEmpty()) {
      out->warnings.push_back(in_file + ": no geometry; skipped");
      continue;
    }
    e.geometry_type = type_name(*geometry);
    std::unique_ptr<OGRGeometry> g(geometry->hasCurveGeometry(TRUE) ? geometry->getLinearGeometry() : geometry->clone());
    if (to_wgs84) {
      CPLErrorReset();
      if (g->transform(to_wgs84.get()) != OGRERR_NONE)
        throw MapError(in_file + ": its coordinates cannot be converted from '" + crs_name(srs) + "' to WGS84 (" +
                       gdal_error() + ")");
    }
    collect_parts(*g, &e.geometry, in_file);
    for (const auto& p : e.geometry.all_points()) {
      if (valid_lonlat(p.lon, p.lat)) continue;
      if (!srs)
        throw MapError(ctx.at_layer() + " has no CRS, and " + where + " has the coordinate (" + fixed(p.lon, 3) + ", " +
                       fixed(p.lat, 3) + "), which is no lon/lat: give the file its CRS (for a Shapefile, a .prj)");
      throw MapError(in_file + ": the coordinate (" + fixed(p.lon, 3) + ", " + fixed(p.lat, 3) +
                     ") is no lon/lat after conversion from '" + crs_name(srs) + "': is the layer's CRS right?");
    }
    if (!srs)
      ctx.warn_once("no-crs", ctx.at_layer() + " has no CRS; its coordinates are plausible lon/lat and are read as WGS84");

    e.start = start_field >= 0 ? field_time(*feature, start_field, ctx, where)
                               : nested_time(*feature, json_fields, "start_date", ctx, where);
    e.end = end_field >= 0 ? field_time(*feature, end_field, ctx, where)
                           : nested_time(*feature, json_fields, "end_date", ctx, where);
    if (e.start && e.end && *e.end < *e.start)
      out->warnings.push_back(in_file + ": ends (" + format_utc(*e.end) + ") before it starts (" + format_utc(*e.start) +
                              ")");
    out->entries.push_back(std::move(e));
  }
  for (const auto& m : messages.take()) {
    // A read that stops early (a truncated or corrupt file) reports a failure here.
    if (m.level >= CE_Failure)
      throw MapError(ctx.at_layer() + ": reading stopped after " + std::to_string(features) + " features: " + m.text);
    out->warnings.push_back(ctx.at_layer() + ": GDAL: " + m.text);
  }
}

// ---------------------------------------------------------------------------------------------
// Geometry in metres

using GeometryPtr = std::unique_ptr<OGRGeometry>;

// Outer ring and holes in metres (ogr_polygon makes one ring; the holes are taken from more).
GeometryPtr polygon_in(const MetricFrame& frame, const std::vector<Ring>& rings) {
  if (rings.empty()) return std::make_unique<OGRPolygon>();
  std::unique_ptr<OGRPolygon> poly = ogr_polygon(frame.to_metres(rings.front()));
  for (size_t i = 1; i < rings.size(); ++i) poly->addRingDirectly(ogr_polygon(frame.to_metres(rings[i]))->stealExteriorRing());
  return poly;
}

GeometryPtr line_in(const MetricFrame& frame, const std::vector<LonLat>& pts) {
  auto line = std::make_unique<OGRLineString>();
  for (const auto& p : pts) {
    const Vec2 m = frame.to_metres(p);
    line->addPoint(m.x(), m.y());
  }
  return line;
}

// A polygon GEOS can work with: invalid ones (self-intersecting official outlines) repaired.
GeometryPtr valid(GeometryPtr g, const std::string& what, std::vector<std::string>* warnings) {
  if (!g || g->IsValid()) return g;
  GeometryPtr fixed_geometry(g->MakeValid());
  if (!fixed_geometry || fixed_geometry->IsEmpty())
    throw DiffInputError(what + ": its polygon is invalid and cannot be repaired");
  if (warnings) warnings->push_back(what + ": its polygon is invalid (self-intersecting?); repaired for the diff");
  return fixed_geometry;
}

double length_of(const OGRGeometry* g) {
  if (!g || g->IsEmpty()) return 0.0;
  switch (wkbFlatten(g->getGeometryType())) {
    case wkbLineString: return g->toLineString()->get_Length();
    case wkbMultiLineString:
    case wkbGeometryCollection: {
      double sum = 0;
      for (const OGRGeometry* part : *g->toGeometryCollection()) sum += length_of(part);
      return sum;
    }
    default: return 0.0;
  }
}

Vec2 centroid_of(const OGRGeometry& g) {
  OGRPoint c;
  if (g.Centroid(&c) != OGRERR_NONE || c.IsEmpty()) return Vec2(0, 0);
  return Vec2(c.getX(), c.getY());
}

BBox bbox_of_geometry(const OfficialGeometry& g) { return bbox_of(g.all_points()); }

LonLat bbox_centre(const BBox& b) { return LonLat{0.5 * (b.min_lon + b.max_lon), 0.5 * (b.min_lat + b.max_lat)}; }

// One official entry in a tangent plane at its centre.
struct EntryShape {
  explicit EntryShape(const OfficialEntry& e, const std::string& what, std::vector<std::string>* warnings)
      : bbox(bbox_of_geometry(e.geometry)), frame(bbox_centre(bbox)) {
    auto all_parts = std::make_unique<OGRGeometryCollection>();
    if (!e.geometry.polygons.empty()) {
      auto polys = std::make_unique<OGRMultiPolygon>();
      for (const auto& rings : e.geometry.polygons) polys->addGeometryDirectly(polygon_in(frame, rings).release());
      areas = valid(std::move(polys), what, warnings);
      all_parts->addGeometry(areas.get());
    }
    if (!e.geometry.lines.empty()) {
      auto ls = std::make_unique<OGRMultiLineString>();
      for (const auto& l : e.geometry.lines) ls->addGeometryDirectly(line_in(frame, l).release());
      all_parts->addGeometry(ls.get());
      lines = std::move(ls);
    }
    if (!e.geometry.points.empty()) {
      auto ps = std::make_unique<OGRMultiPoint>();
      for (const auto& p : e.geometry.points) {
        const Vec2 m = frame.to_metres(p);
        ps->addGeometryDirectly(new OGRPoint(m.x(), m.y()));
      }
      all_parts->addGeometry(ps.get());
      points = std::move(ps);
    }
    // The centroid of the highest dimension present: an area's for polygons, a line's for
    // lines, the mean of points.
    centre = centroid_of(areas ? *areas : lines ? *lines : *points);
    ref = frame.to_lonlat(centre);
    all = std::move(all_parts);
  }

  BBox bbox;
  MetricFrame frame;
  GeometryPtr all, areas, lines, points;
  Vec2 centre{0, 0};
  LonLat ref;
};

// The sites' bounding boxes on a grid of 0.01° cells (about 1 km), so that an entry looks only
// at the sites near it.
class SiteGrid {
 public:
  static constexpr double kCell = 0.01;
  void add(size_t site, const BBox& b) {
    for (long long x = cell(b.min_lon); x <= cell(b.max_lon); ++x)
      for (long long y = cell(b.min_lat); y <= cell(b.max_lat); ++y) cells_[{x, y}].push_back(site);
  }
  // Sites whose boxes may intersect `b`, each once, in ascending order.
  std::vector<size_t> near(const BBox& b) const {
    std::vector<size_t> out;
    for (long long x = cell(b.min_lon); x <= cell(b.max_lon); ++x)
      for (long long y = cell(b.min_lat); y <= cell(b.max_lat); ++y) {
        const auto it = cells_.find({x, y});
        if (it != cells_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
      }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

 private:
  static long long cell(double degrees) { return static_cast<long long>(std::floor(degrees / kCell)); }
  std::map<std::pair<long long, long long>, std::vector<size_t>> cells_;
};

struct Candidate {
  size_t entry = 0;
  size_t site = 0;
  double gap_m = 0;
  double offset_m = 0;
};

struct Measured {
  double gap_m = 0;
  double offset_m = 0;
  double overlap = 0;
  std::string overlap_kind;
};

Measured measure(const EntryShape& e, const Site& s, const DiffOptions& o) {
  Measured m;
  GeometryPtr site = valid(polygon_in(e.frame, {s.outline}), "site #" + std::to_string(s.id), nullptr);
  m.gap_m = e.all->Distance(site.get());
  m.offset_m = (centroid_of(*site) - e.centre).norm();
  GeometryPtr grown_site(site->Buffer(o.overlap_buffer_m, 8));
  if (!grown_site) return m;
  if (e.areas) {
    GeometryPtr grown(e.areas->Buffer(o.overlap_buffer_m, 8));
    m.overlap_kind = "iou";
    if (grown && grown->Intersects(grown_site.get())) {
      GeometryPtr inter(grown->Intersection(grown_site.get()));
      const double ai = ogr_area(inter.get());
      const double uni = ogr_area(grown.get()) + ogr_area(grown_site.get()) - ai;
      m.overlap = uni > 0 ? ai / uni : 0.0;
    }
  } else if (e.lines) {
    m.overlap_kind = "line_share";
    const double total = length_of(e.lines.get());
    if (total > 0 && e.lines->Intersects(grown_site.get())) {
      GeometryPtr inter(e.lines->Intersection(grown_site.get()));
      m.overlap = std::min(1.0, length_of(inter.get()) / total);
    }
  } else if (e.points) {
    m.overlap_kind = "point_share";
    const auto* ps = e.points->toMultiPoint();
    int inside = 0;
    for (const OGRPoint* p : *ps) inside += grown_site->Intersects(p) ? 1 : 0;
    m.overlap = ps->getNumGeometries() > 0 ? static_cast<double>(inside) / ps->getNumGeometries() : 0.0;
  }
  return m;
}

std::string day_or_time(UtcMicros t) {
  std::string s = format_utc(t);
  const std::string midnight = "T00:00:00Z";
  if (s.size() > midnight.size() && s.compare(s.size() - midnight.size(), midnight.size(), midnight) == 0)
    return s.substr(0, s.size() - midnight.size());
  return s;
}

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (const auto& p : parts) {
    if (p.empty()) continue;
    out += (out.empty() ? "" : sep) + p;
  }
  return out;
}

bool has_finding(const DiffRow& r, const char* finding) {
  return std::find(r.findings.begin(), r.findings.end(), finding) != r.findings.end();
}

// When the map found the site gone: the time of the pass that found it, from the site or, for a
// store that kept only the state, the first pass after its last sighting.
std::optional<UtcMicros> gone_time(const Site& s, const std::vector<Pass>& passes, std::string* by_vehicle) {
  if (s.state != SiteState::kGone) return std::nullopt;
  std::optional<UtcMicros> t = s.gone_since;
  if (!t) {
    for (const auto& p : passes)
      if (p.time > s.last_seen && (!t || p.time < *t)) t = p.time;
    if (!t) t = s.last_seen;
  }
  for (const auto& p : passes)
    if (p.time == *t) *by_vehicle = p.vehicle;
  return t;
}

// The date rules of diff.h for one matched pair; findings and their notes.
void compare_dates(const OfficialEntry& e, const Site& s, const std::vector<Pass>& passes, const DiffOptions& o,
                   DiffRow* row, std::vector<std::string>* notes) {
  const UtcMicros slack = static_cast<UtcMicros>(o.date_slack_hours * 3600.0 * kMicrosPerSecond);
  std::string vehicle;
  const auto gone = gone_time(s, passes, &vehicle);
  row->site_gone_since = gone;
  if (gone && (!e.end || *e.end > *gone + slack)) {
    row->findings.push_back("gone_but_listed");
    notes->push_back("site #" + std::to_string(s.id) + " gone since " + day_or_time(*gone) +
                     (vehicle.empty() ? "" : " (" + vehicle + " passed it and saw nothing)") + ", " +
                     (e.end ? "official end " + day_or_time(*e.end) : "official entry has no end"));
  }
  if (e.end && *e.end + slack < o.now && !gone && s.last_seen > *e.end + slack) {
    row->findings.push_back("ended_but_observed");
    notes->push_back("official end " + day_or_time(*e.end) + " has passed, site still seen " +
                     day_or_time(s.last_seen));
  }
  if (e.start && s.first_seen + slack < *e.start) {
    row->findings.push_back("observed_before_start");
    notes->push_back("site seen from " + day_or_time(s.first_seen) + ", before the official start " +
                     day_or_time(*e.start));
  }
}

// Whether vehicles drove near an entry no site matched: while it was listed, only at other
// times, or never.
void track_coverage(const EntryShape& shape, const OfficialEntry& e, const std::vector<Track>& tracks,
                    const DiffOptions& o, DiffRow* row, std::vector<std::string>* notes) {
  const UtcMicros slack = static_cast<UtcMicros>(o.date_slack_hours * 3600.0 * kMicrosPerSecond);
  const UtcMicros from = e.start ? *e.start - slack : std::numeric_limits<UtcMicros>::min();
  const UtcMicros to = (e.end ? std::min(*e.end, o.now) : o.now) + slack;
  const BBox near = expand(shape.bbox, o.pass_range_m);
  std::optional<UtcMicros> during, outside;  // the latest time near it, inside / outside the dates
  bool driven_while_listed = false;
  std::string during_vehicle;
  for (const auto& t : tracks) {
    const bool timed = t.times.size() == t.points.size();
    for (size_t i = 0; i < t.points.size(); ++i) {
      const LonLat& a = t.points[i];
      const LonLat& b = t.points[i + 1 < t.points.size() ? i + 1 : i];
      if (!near.intersects(bbox_of({a, b}))) continue;
      OGRLineString seg;
      const Vec2 ma = shape.frame.to_metres(a), mb = shape.frame.to_metres(b);
      seg.addPoint(ma.x(), ma.y());
      seg.addPoint(mb.x(), mb.y());
      if (shape.all->Distance(&seg) > o.pass_range_m) continue;
      if (!timed) {
        // No times: the vehicle was there, when is unknown; count it as seen while listed.
        if (!driven_while_listed) during_vehicle = t.vehicle;
        driven_while_listed = true;
        continue;
      }
      const UtcMicros when = t.times[i];
      if (when >= from && when <= to) {
        if (!during || when > *during) {
          during = when;
          during_vehicle = t.vehicle;
        }
        driven_while_listed = true;
      } else if (!outside || when > *outside) {
        outside = when;
      }
    }
  }
  const std::string range = fixed(o.pass_range_m, 0) + " m";
  if (driven_while_listed) {
    row->findings.push_back("not_there");
    notes->push_back(during_vehicle + " drove within " + range + (during ? " on " + day_or_time(*during) : "") +
                     " and saw no roadwork");
  } else if (outside) {
    row->findings.push_back("driven_outside_dates");
    notes->push_back("driven within " + range + " only outside the official dates (last " + day_or_time(*outside) + ")");
  } else {
    row->findings.push_back("never_driven");
    notes->push_back("no vehicle drove within " + range);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::vector<LonLat> OfficialGeometry::all_points() const {
  std::vector<LonLat> out(points);
  for (const auto& l : lines) out.insert(out.end(), l.begin(), l.end());
  for (const auto& rings : polygons)
    for (const auto& r : rings) out.insert(out.end(), r.begin(), r.end());
  return out;
}

std::string OfficialEntry::where() const {
  std::string s = "feature " + std::to_string(fid);
  if (!id.empty() && id != std::to_string(fid)) s += " (id " + id + ")";
  return s + " of layer '" + layer + "'";
}

OfficialData read_official(const std::string& path, const OfficialReadOptions& options) {
  ensure_gdal();
  OfficialData out;
  out.path = path;
  const std::string file = "official file " + path;
  std::error_code ec;
  if (path.rfind("/vsi", 0) != 0 && !std::filesystem::exists(path, ec)) {
    if (ec) throw MapError(file + ": cannot be looked at (" + ec.message() + ")");
    throw MapError(file + ": no such file");
  }
  GdalMessages messages;
  CPLErrorReset();
  GDALDatasetUniquePtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY | GDAL_OF_VERBOSE_ERROR));
  if (!ds) {
    std::string why;
    for (const auto& m : messages.take())
      if (m.level >= CE_Failure) why = m.text;
    throw MapError(file + ": GDAL cannot read it as vector data" + (why.empty() ? "" : " (" + why + ")"));
  }
  sort_messages(messages, file, &out.warnings);

  std::vector<OGRLayer*> layers;
  if (!options.layer.empty()) {
    OGRLayer* l = ds->GetLayerByName(options.layer.c_str());
    if (!l) {
      std::string names;
      for (OGRLayer* each : ds->GetLayers()) names += (names.empty() ? "" : ", ") + std::string(each->GetName());
      throw MapError(file + ": no layer '" + options.layer + "' (its layers: " + (names.empty() ? "none" : names) + ")");
    }
    if (l->GetLayerDefn()->GetGeomFieldCount() == 0)
      throw MapError(file + ": layer '" + options.layer + "' has no geometries");
    layers.push_back(l);
  } else {
    for (OGRLayer* l : ds->GetLayers()) {
      if (l->GetLayerDefn()->GetGeomFieldCount() > 0) layers.push_back(l);
      else out.warnings.push_back(file + ": layer '" + l->GetName() + "' has no geometries; skipped");
    }
    if (layers.empty()) throw MapError(file + ": no layer with geometries");
  }

  ReadContext ctx;
  ctx.path = path;
  ctx.many_layers = layers.size() > 1;
  ctx.warnings = &out.warnings;
  for (OGRLayer* l : layers) {
    out.layers.push_back(l->GetName());
    read_layer(l, ds.get(), options, messages, ctx, &out);
  }
  if (out.entries.empty()) out.warnings.push_back(file + ": no entries with a geometry");
  return out;
}

const char* status_name(DiffStatus s) {
  switch (s) {
    case DiffStatus::kOk: return "ok";
    case DiffStatus::kOffset: return "offset";
    case DiffStatus::kStale: return "stale";
    case DiffStatus::kMissingInMap: return "missing_in_map";
    case DiffStatus::kMissingInOfficial: return "missing_in_official";
  }
  return "ok";
}

int DiffResult::count(DiffStatus s) const {
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), [s](const DiffRow& r) { return r.status == s; }));
}

MapSnapshot snapshot_of(Store& store) {
  MapSnapshot m;
  m.sites = store.all_sites();
  m.tracks = store.tracks();
  m.passes = [&store](std::int64_t site_id) { return store.passes(site_id); };
  return m;
}

DiffResult diff_official(const OfficialData& official, const MapSnapshot& map, const DiffOptions& o) {
  DiffResult result;
  const std::string file = "official file " + official.path;

  std::vector<size_t> usable_sites;
  std::vector<BBox> site_boxes(map.sites.size());
  SiteGrid grid;
  for (size_t s = 0; s < map.sites.size(); ++s) {
    const Site& site = map.sites[s];
    if (site.outline.size() < 3) {
      result.warnings.push_back("site #" + std::to_string(site.id) + " has no outline; left out of the diff");
      continue;
    }
    site_boxes[s] = bbox_of(site.outline);
    grid.add(s, site_boxes[s]);
    usable_sites.push_back(s);
  }

  std::vector<std::unique_ptr<EntryShape>> shapes;
  std::vector<Candidate> candidates;
  for (size_t i = 0; i < official.entries.size(); ++i) {
    const OfficialEntry& e = official.entries[i];
    if (e.geometry.empty()) throw DiffInputError(file + ": " + e.where() + ": no geometry");
    shapes.push_back(std::make_unique<EntryShape>(e, file + ": " + e.where(), &result.warnings));
    const BBox reach = expand(shapes.back()->bbox, o.match_m);
    for (size_t s : grid.near(reach)) {
      if (!reach.intersects(site_boxes[s])) continue;
      const Measured m = measure(*shapes.back(), map.sites[s], o);
      if (m.gap_m <= o.match_m) candidates.push_back({i, s, m.gap_m, m.offset_m});
    }
  }

  // One site per entry, nearest pairs first; see diff.h.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.gap_m != b.gap_m) return a.gap_m < b.gap_m;
    if (a.offset_m != b.offset_m) return a.offset_m < b.offset_m;
    return a.entry != b.entry ? a.entry < b.entry : a.site < b.site;
  });
  std::vector<std::optional<size_t>> site_of(official.entries.size());
  std::vector<std::optional<size_t>> entry_of(map.sites.size());
  for (const auto& c : candidates) {
    if (site_of[c.entry] || entry_of[c.site]) continue;
    site_of[c.entry] = c.site;
    entry_of[c.site] = c.entry;
  }
  std::vector<bool> shared(official.entries.size(), false);
  for (const auto& c : candidates) {
    if (site_of[c.entry]) continue;
    site_of[c.entry] = c.site;
    shared[c.entry] = true;
  }

  for (size_t i = 0; i < official.entries.size(); ++i) {
    const OfficialEntry& e = official.entries[i];
    const EntryShape& shape = *shapes[i];
    DiffRow row;
    row.entry = i;
    row.official_id = e.id;
    row.official_start = e.start;
    row.official_end = e.end;
    row.official_ref = shape.ref;
    std::vector<std::string> notes;
    if (!site_of[i]) {
      row.status = DiffStatus::kMissingInMap;
      notes.push_back("no site within " + fixed(o.match_m, 0) + " m");
      track_coverage(shape, e, map.tracks, o, &row, &notes);
    } else {
      const Site& s = map.sites[*site_of[i]];
      const Measured m = measure(shape, s, o);
      row.site_id = s.id;
      row.site_state = s.state;
      row.site_first_seen = s.first_seen;
      row.site_last_seen = s.last_seen;
      row.site_ref = shape.frame.to_lonlat(
          centroid_of(*valid(polygon_in(shape.frame, {s.outline}), "site #" + std::to_string(s.id), nullptr)));
      row.offset_m = m.offset_m;
      row.gap_m = m.gap_m;
      row.overlap = m.overlap;
      row.overlap_kind = m.overlap_kind;
      row.shared_site = shared[i];
      if (shared[i]) {
        const size_t first = *entry_of[*site_of[i]];
        notes.push_back("shares site #" + std::to_string(s.id) + " with entry " + official.entries[first].id);
      }
      const std::vector<Pass> passes =
          map.passes && s.state == SiteState::kGone ? map.passes(s.id) : std::vector<Pass>{};
      compare_dates(e, s, passes, o, &row, &notes);
      const bool stale = !row.findings.empty();
      if (m.offset_m > o.offset_tolerance_m) {
        row.findings.insert(row.findings.begin(), "offset");
        notes.insert(notes.begin(), fixed(m.offset_m, 1) + " m from site #" + std::to_string(s.id) + " (tolerance " +
                                        fixed(o.offset_tolerance_m, 0) + " m)");
      }
      row.status = stale ? DiffStatus::kStale : m.offset_m > o.offset_tolerance_m ? DiffStatus::kOffset : DiffStatus::kOk;
    }
    row.note = join(notes, "; ");
    result.rows.push_back(std::move(row));
  }

  // Sites no entry matched.
  std::optional<BBox> extent;
  for (const auto& shape : shapes) {
    if (!extent) extent = shape->bbox;
    extent->min_lon = std::min(extent->min_lon, shape->bbox.min_lon);
    extent->min_lat = std::min(extent->min_lat, shape->bbox.min_lat);
    extent->max_lon = std::max(extent->max_lon, shape->bbox.max_lon);
    extent->max_lat = std::max(extent->max_lat, shape->bbox.max_lat);
  }
  if (extent) extent = expand(*extent, o.match_m);
  // Without entries there is no extent: no site lies inside it (see diff.h).
  std::vector<size_t> unlisted;
  for (size_t s : usable_sites) {
    if (entry_of[s]) continue;
    const Site& site = map.sites[s];
    if (site.state == SiteState::kGone) {
      ++result.gone_sites_unlisted;
      continue;
    }
    if (!o.all_sites && (!extent || !extent->intersects(site_boxes[s]))) {
      ++result.sites_outside_extent;
      continue;
    }
    unlisted.push_back(s);
  }
  if (!extent && result.sites_outside_extent > 0)
    result.warnings.push_back(file + " has no entries, so no extent: " + std::to_string(result.sites_outside_extent) +
                              " site(s) of the map not reported as missing in it (--all-sites reports them)");
  std::sort(unlisted.begin(), unlisted.end(), [&](size_t a, size_t b) { return map.sites[a].id < map.sites[b].id; });
  for (size_t s : unlisted) {
    const Site& site = map.sites[s];
    DiffRow row;
    row.status = DiffStatus::kMissingInOfficial;
    row.site_id = site.id;
    row.site_state = site.state;
    row.site_first_seen = site.first_seen;
    row.site_last_seen = site.last_seen;
    const MetricFrame frame(centroid(site.outline));
    row.site_ref =
        frame.to_lonlat(centroid_of(*valid(polygon_in(frame, {site.outline}), "site #" + std::to_string(site.id), nullptr)));
    row.findings.push_back("unlisted");
    row.note = std::string(state_name(site.state)) + " site, " + std::to_string(site.drive_count) +
               " drive(s), seen " + day_or_time(site.first_seen) + " .. " + day_or_time(site.last_seen) +
               ", not in the official data";
    result.rows.push_back(std::move(row));
  }
  return result;
}

// ---------------------------------------------------------------------------------------------
// Table and JSON

namespace {

using Json = nlohmann::ordered_json;

std::string dates_text(const std::optional<UtcMicros>& a, const std::optional<UtcMicros>& b) {
  if (!a && !b) return "-";
  return (a ? day_or_time(*a) : std::string("?")) + " .. " + (b ? day_or_time(*b) : std::string("?"));
}

Json time_json(const std::optional<UtcMicros>& t) { return t ? Json(format_utc(*t)) : Json(); }

Json number_json(const std::optional<double>& v, int decimals) {
  if (!v) return Json();
  const double scale = std::pow(10.0, decimals);
  return std::round(*v * scale) / scale;
}

Json lonlat_json(const LonLat& p) {
  return Json::array({std::round(p.lon * 1e9) / 1e9, std::round(p.lat * 1e9) / 1e9});
}

}  // namespace

std::string diff_table(const OfficialData& official, const DiffResult& result) {
  const std::vector<std::string> header = {"entry", "status", "site", "offset_m", "gap_m", "overlap",
                                           "official dates", "map dates", "note"};
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : result.rows) {
    std::vector<std::string> cells;
    cells.push_back(r.entry ? r.official_id : "-");
    cells.push_back(status_name(r.status));
    cells.push_back(r.site_id ? "#" + std::to_string(*r.site_id) + " " + state_name(*r.site_state) : "-");
    cells.push_back(r.offset_m ? fixed(*r.offset_m, 1) : "-");
    cells.push_back(r.gap_m ? fixed(*r.gap_m, 1) : "-");
    cells.push_back(r.overlap ? fixed(*r.overlap, 2) + (r.overlap_kind == "iou" ? " iou" : " share") : "-");
    cells.push_back(r.entry ? dates_text(r.official_start, r.official_end) : "-");
    cells.push_back(r.site_id ? dates_text(r.site_first_seen, r.site_gone_since ? r.site_gone_since : r.site_last_seen) +
                                    (r.site_gone_since ? " (gone)" : "")
                              : "-");
    cells.push_back(r.note);
    rows.push_back(std::move(cells));
  }
  std::vector<size_t> width(header.size());
  for (size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& cells : rows)
    for (size_t c = 0; c + 1 < cells.size(); ++c) width[c] = std::max(width[c], cells[c].size());
  std::ostringstream out;
  auto line = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (size_t c = 0; c < cells.size(); ++c) {
      text += cells[c];
      if (c + 1 < cells.size()) text += std::string(width[c] - cells[c].size() + 2, ' ');
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out << text << "\n";
  };
  line(header);
  for (const auto& cells : rows) line(cells);
  out << "\n" << official.entries.size() << " official entries: " << result.count(DiffStatus::kOk) << " ok, "
      << result.count(DiffStatus::kOffset) << " offset, " << result.count(DiffStatus::kStale) << " stale, "
      << result.count(DiffStatus::kMissingInMap) << " missing in the map; "
      << result.count(DiffStatus::kMissingInOfficial) << " site(s) missing in the official data";
  if (result.sites_outside_extent) out << " (" << result.sites_outside_extent << " more outside its extent)";
  out << "\n";
  return out.str();
}

Json diff_json(const OfficialData& official, const DiffResult& result, const DiffOptions& o,
               const std::string& map_description) {
  Json j;
  j["official"] = official.path;
  if (!map_description.empty()) j["map"] = map_description;
  j["layers"] = official.layers;
  j["now"] = format_utc(o.now);
  j["options"] = {{"match_m", o.match_m},
                  {"offset_tolerance_m", o.offset_tolerance_m},
                  {"overlap_buffer_m", o.overlap_buffer_m},
                  {"date_slack_hours", o.date_slack_hours},
                  {"pass_range_m", o.pass_range_m},
                  {"all_sites", o.all_sites}};
  Json summary = {{"entries", official.entries.size()}};
  for (DiffStatus s : {DiffStatus::kOk, DiffStatus::kOffset, DiffStatus::kStale, DiffStatus::kMissingInMap,
                       DiffStatus::kMissingInOfficial})
    summary[status_name(s)] = result.count(s);
  summary["sites_outside_extent"] = result.sites_outside_extent;
  summary["gone_sites_unlisted"] = result.gone_sites_unlisted;
  j["summary"] = summary;
  Json warnings = Json::array();
  for (const auto& w : official.warnings) warnings.push_back(w);
  for (const auto& w : result.warnings) warnings.push_back(w);
  j["warnings"] = warnings;
  Json rows = Json::array();
  for (const auto& r : result.rows) {
    Json row;
    row["status"] = status_name(r.status);
    if (r.entry) {
      const OfficialEntry& e = official.entries[*r.entry];
      row["official"] = {{"id", e.id},           {"layer", e.layer},          {"fid", e.fid},
                         {"geometry_type", e.geometry_type}, {"start", time_json(e.start)}, {"end", time_json(e.end)},
                         {"ref", lonlat_json(r.official_ref)}};
    } else {
      row["official"] = nullptr;
    }
    if (r.site_id) {
      row["site"] = {{"id", *r.site_id},
                     {"state", state_name(*r.site_state)},
                     {"first_seen", time_json(r.site_first_seen)},
                     {"last_seen", time_json(r.site_last_seen)},
                     {"gone_since", time_json(r.site_gone_since)},
                     {"ref", lonlat_json(r.site_ref)}};
    } else {
      row["site"] = nullptr;
    }
    row["offset_m"] = number_json(r.offset_m, 3);
    row["gap_m"] = number_json(r.gap_m, 3);
    row["overlap"] = number_json(r.overlap, 4);
    row["overlap_kind"] = r.overlap_kind.empty() ? Json() : Json(r.overlap_kind);
    row["shared_site"] = r.shared_site;
    row["findings"] = r.findings;
    row["note"] = r.note;
    rows.push_back(row);
  }
  j["rows"] = rows;
  return j;
}

// ---------------------------------------------------------------------------------------------
// PNG: an overview of everything, then one close-up panel per row.

namespace {

constexpr int kWidth = 1400;
constexpr int kTitle = 36;   // the image's title strip (px)
constexpr int kPanelColumns = 4;
constexpr int kPanel = kWidth / kPanelColumns;  // close-up panels, square (px)
constexpr int kPanelTitle = 26;
constexpr int kMaxPanels = 16;
constexpr int kLegendWidth = 250, kLegendHeight = 262;
constexpr int kOverviewWidth = kWidth - kLegendWidth - 24;
constexpr int kShift = 3;  // sub-pixel bits for OpenCV's drawing

const cv::Scalar kBackground(246, 246, 242);
const cv::Scalar kTrack(205, 205, 205);
const cv::Scalar kOfficial(200, 90, 20);  // blue
const cv::Scalar kText(30, 30, 30);
const cv::Scalar kFrame(190, 190, 190);

cv::Scalar state_color(SiteState s) {
  switch (s) {
    case SiteState::kNew: return cv::Scalar(40, 170, 230);      // amber
    case SiteState::kConfirmed: return cv::Scalar(50, 140, 50);  // green
    case SiteState::kChanged: return cv::Scalar(170, 70, 170);   // purple
    case SiteState::kGone: return cv::Scalar(140, 140, 140);     // grey
  }
  return kText;
}

cv::Scalar status_color(DiffStatus s) {
  switch (s) {
    case DiffStatus::kOk: return cv::Scalar(30, 130, 30);
    case DiffStatus::kOffset: return cv::Scalar(0, 120, 240);
    case DiffStatus::kStale: return cv::Scalar(30, 30, 210);
    case DiffStatus::kMissingInMap: return cv::Scalar(180, 0, 180);
    case DiffStatus::kMissingInOfficial: return cv::Scalar(20, 80, 150);
  }
  return kText;
}

// Metres in one tangent plane -> pixels of one panel, north up, square pixels.
class View {
 public:
  View(const BBox& area, double min_side_m, double margin_fraction, int width, int height)
      : frame_(bbox_centre(area)), width_(width), height_(height) {
    const Vec2 lo = frame_.to_metres(LonLat{area.min_lon, area.min_lat});
    const Vec2 hi = frame_.to_metres(LonLat{area.max_lon, area.max_lat});
    const double w = std::max(hi.x() - lo.x(), 1.0), h = std::max(hi.y() - lo.y(), 1.0);
    const double margin = margin_fraction * std::max(w, h);
    m_per_px_ = std::max({(w + 2 * margin) / width, (h + 2 * margin) / height, min_side_m / std::min(width, height)});
    cx_ = 0.5 * (lo.x() + hi.x());
    cy_ = 0.5 * (lo.y() + hi.y());
  }
  cv::Point2d px(const LonLat& p) const {
    const Vec2 m = frame_.to_metres(p);
    return {(m.x() - cx_) / m_per_px_ + width_ / 2.0, height_ / 2.0 - (m.y() - cy_) / m_per_px_};
  }
  double m_per_px() const { return m_per_px_; }
  int width() const { return width_; }
  // The lon/lat box of what the view shows, grown by `margin_px` on every side (for line widths
  // and the labels beside things). The edges' middles are taken too: over kilometres a
  // straight edge of the tangent plane bulges past its corners' latitude.
  BBox area(double margin_px) const {
    const double hw = (width_ / 2.0 + margin_px) * m_per_px_, hh = (height_ / 2.0 + margin_px) * m_per_px_;
    std::vector<LonLat> edge;
    for (double sx : {-1.0, 0.0, 1.0})
      for (double sy : {-1.0, 0.0, 1.0}) edge.push_back(frame_.to_lonlat(Vec2(cx_ + sx * hw, cy_ + sy * hh)));
    return bbox_of(edge);
  }

 private:
  MetricFrame frame_;
  int width_, height_;
  double cx_ = 0, cy_ = 0, m_per_px_ = 1;
};

cv::Point fixed_point(const cv::Point2d& p) { return {cvRound(p.x * (1 << kShift)), cvRound(p.y * (1 << kShift))}; }

std::vector<cv::Point> pixels(const std::vector<LonLat>& pts, const View& v) {
  std::vector<cv::Point> out;
  for (const auto& p : pts) out.push_back(fixed_point(v.px(p)));
  return out;
}

// A label at `at` (its baseline's left end), with a white halo so that it reads over outlines
// and tracks.
void text(cv::Mat& img, const std::string& s, cv::Point at, const cv::Scalar& c, double scale = 0.45) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

int text_width(const std::string& s, double scale = 0.45) {
  int baseline = 0;
  return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
}

// A label for something at `anchor`: only when that is inside the panel, and then moved left
// or right where the text would leave it.
void label(cv::Mat& img, const std::string& s, const cv::Point2d& anchor, cv::Point at, const cv::Scalar& c,
           double scale = 0.45) {
  if (anchor.x < 0 || anchor.y < 0 || anchor.x >= img.cols || anchor.y >= img.rows) return;
  at.x = std::max(2, std::min(at.x, img.cols - text_width(s, scale) - 4));
  text(img, s, at, c, scale);
}

void cross(cv::Mat& img, const cv::Point2d& p, const cv::Scalar& c, double r) {
  cv::line(img, fixed_point(p + cv::Point2d(-r, -r)), fixed_point(p + cv::Point2d(r, r)), c, 2, cv::LINE_AA, kShift);
  cv::line(img, fixed_point(p + cv::Point2d(-r, r)), fixed_point(p + cv::Point2d(r, -r)), c, 2, cv::LINE_AA, kShift);
}

void scale_bar(cv::Mat& img, const View& v) {
  const double target = v.width() / 5.0 * v.m_per_px();
  double len = 1;
  for (double s : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0, 10000.0, 20000.0, 50000.0})
    if (s <= target) len = s;
  const int px = cvRound(len / v.m_per_px());
  const cv::Point a(14, img.rows - 16), b(14 + px, img.rows - 16);
  cv::line(img, a, b, kText, 2);
  cv::line(img, a + cv::Point(0, -5), a + cv::Point(0, 5), kText, 1);
  cv::line(img, b + cv::Point(0, -5), b + cv::Point(0, 5), kText, 1);
  text(img, len >= 1000 ? fixed(len / 1000, 0) + " km" : fixed(len, 0) + " m", cv::Point(20 + px, img.rows - 11), kText);
}

void legend(cv::Mat& img) {
  const int w = kLegendWidth, h = kLegendHeight, x = img.cols - w - 12, y = 12;
  cv::rectangle(img, cv::Rect(x, y, w, h), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, cv::Rect(x, y, w, h), kFrame, 1);
  int row = y + 20;
  text(img, "map sites", {x + 10, row}, kText);
  for (SiteState s : {SiteState::kNew, SiteState::kConfirmed, SiteState::kChanged, SiteState::kGone}) {
    row += 20;
    cv::rectangle(img, cv::Rect(x + 12, row - 10, 22, 12), state_color(s), 2);
    text(img, state_name(s), {x + 44, row}, kText);
  }
  row += 24;
  cv::line(img, {x + 12, row - 4}, {x + 34, row - 4}, kOfficial, 3, cv::LINE_AA);
  text(img, "official entry", {x + 44, row}, kText);
  row += 20;
  cv::line(img, {x + 12, row - 4}, {x + 34, row - 4}, kText, 1, cv::LINE_AA);
  text(img, "entry to its site (offset)", {x + 44, row}, kText);
  row += 24;
  text(img, "status", {x + 10, row}, kText);
  for (DiffStatus s : {DiffStatus::kOk, DiffStatus::kOffset, DiffStatus::kStale, DiffStatus::kMissingInMap,
                       DiffStatus::kMissingInOfficial}) {
    row += 18;
    cv::circle(img, {x + 23, row - 4}, 5, status_color(s), cv::FILLED, cv::LINE_AA);
    text(img, status_name(s), {x + 44, row}, status_color(s), 0.42);
  }
}

std::string row_label(const DiffRow& r) {
  if (!r.entry) return "#" + std::to_string(*r.site_id) + ": " + status_name(r.status);
  std::string label = r.official_id + ": " + status_name(r.status);
  if (r.offset_m && has_finding(r, "offset")) label += " " + fixed(*r.offset_m, 1) + " m";
  return label;
}

// What every view needs of the data, worked out once for all of them: each thing's box (so
// that a view draws only what falls inside it) and each site's centroid.
struct Scene {
  Scene(const OfficialData& o, const MapSnapshot& m, const DiffResult& r) : official(o), map(m), result(r) {
    for (const auto& s : map.sites) {
      const bool drawable = s.outline.size() >= 3;
      site_boxes.push_back(drawable ? bbox_of(s.outline) : BBox{});
      site_centres.push_back(drawable ? centroid(s.outline) : LonLat{});
    }
    for (const auto& t : map.tracks) track_boxes.push_back(t.points.empty() ? BBox{} : bbox_of(t.points));
    for (const auto& e : official.entries) {
      const auto pts = e.geometry.all_points();
      entry_boxes.push_back(pts.empty() ? BBox{} : bbox_of(pts));
    }
    for (const auto& row : result.rows) {
      if (!row.entry) unlisted.insert(*row.site_id);
      std::vector<LonLat> marks;
      if (row.entry) marks.push_back(row.official_ref);
      if (row.site_id) marks.push_back(row.site_ref);
      row_boxes.push_back(bbox_of(marks));
    }
  }

  const OfficialData& official;
  const MapSnapshot& map;
  const DiffResult& result;
  std::vector<BBox> site_boxes, track_boxes, entry_boxes, row_boxes;
  std::vector<LonLat> site_centres;
  std::set<std::int64_t> unlisted;
};

// Beyond this many labelled things in one view their labels are a blot: they are left out.
constexpr size_t kMaxLabels = 150;
// How far outside a view something may lie and still show in it: line widths, marks, labels.
constexpr double kReachPx = 24.0;

// Everything in one view that falls inside it: tracks, sites, official geometries, and per
// row its marks.
void draw_scene(cv::Mat& img, const View& v, const Scene& scene) {
  const OfficialData& official = scene.official;
  const MapSnapshot& map = scene.map;
  const BBox shown = v.area(kReachPx);

  for (size_t i = 0; i < map.tracks.size(); ++i) {
    const Track& t = map.tracks[i];
    if (t.points.size() > 1 && shown.intersects(scene.track_boxes[i]))
      cv::polylines(img, pixels(t.points, v), false, kTrack, std::max(2, cvRound(3.5 / v.m_per_px())), cv::LINE_AA,
                    kShift);
  }

  std::vector<size_t> sites;
  for (size_t i = 0; i < map.sites.size(); ++i)
    if (map.sites[i].outline.size() >= 3 && shown.intersects(scene.site_boxes[i])) sites.push_back(i);
  std::vector<std::vector<cv::Point>> outlines;
  outlines.reserve(sites.size());
  for (size_t i : sites) outlines.push_back(pixels(map.sites[i].outline, v));
  // The sites' fills, translucent: all of them on one copy of the view, blended once.
  if (!sites.empty()) {
    cv::Mat overlay = img.clone();
    for (size_t k = 0; k < sites.size(); ++k)
      cv::fillPoly(overlay, std::vector<std::vector<cv::Point>>{outlines[k]}, state_color(map.sites[sites[k]].state),
                   cv::LINE_AA, kShift);
    cv::addWeighted(overlay, 0.25, img, 0.75, 0, img);
  }
  for (size_t k = 0; k < sites.size(); ++k) {
    const cv::Scalar colour = state_color(map.sites[sites[k]].state);
    cv::polylines(img, outlines[k], true, colour, 2, cv::LINE_AA, kShift);
    // A dot at the centre keeps a site visible when the view spans kilometres.
    cv::circle(img, fixed_point(v.px(scene.site_centres[sites[k]])), 3 << kShift, colour, cv::FILLED, cv::LINE_AA,
               kShift);
  }

  for (size_t i = 0; i < official.entries.size(); ++i) {
    if (!shown.intersects(scene.entry_boxes[i])) continue;
    const OfficialEntry& e = official.entries[i];
    for (const auto& rings : e.geometry.polygons)
      for (const auto& r : rings) cv::polylines(img, pixels(r, v), true, kOfficial, 2, cv::LINE_AA, kShift);
    for (const auto& l : e.geometry.lines) cv::polylines(img, pixels(l, v), false, kOfficial, 3, cv::LINE_AA, kShift);
    for (const auto& p : e.geometry.points)
      cv::circle(img, fixed_point(v.px(p)), 5 << kShift, kOfficial, 2, cv::LINE_AA, kShift);
  }

  std::vector<const DiffRow*> rows;
  for (size_t i = 0; i < scene.result.rows.size(); ++i)
    if (scene.result.rows[i].entry && shown.intersects(scene.row_boxes[i])) rows.push_back(&scene.result.rows[i]);
  const bool labelled = rows.size() + sites.size() <= kMaxLabels;
  for (const DiffRow* r : rows) {
    const cv::Point2d a = v.px(r->official_ref);
    if (r->site_id) {
      const cv::Point2d b = v.px(r->site_ref);
      cv::line(img, fixed_point(a), fixed_point(b), kText, 1, cv::LINE_AA, kShift);
      cv::circle(img, fixed_point(b), 3 << kShift, kText, cv::FILLED, cv::LINE_AA, kShift);
      // The offset below the line's middle, where the line is long enough to carry it.
      const cv::Point2d middle = 0.5 * (a + b);
      if (labelled && r->offset_m && std::hypot(b.x - a.x, b.y - a.y) > 24)
        label(img, fixed(*r->offset_m, 1) + " m", middle, cv::Point(cvRound(middle.x) + 4, cvRound(middle.y) + 18),
              kText, 0.42);
    } else {
      cross(img, a, status_color(r->status), 7);
    }
    cv::circle(img, fixed_point(a), 4 << kShift, status_color(r->status), cv::FILLED, cv::LINE_AA, kShift);
    if (labelled) label(img, row_label(*r), a, cv::Point(cvRound(a.x) + 8, cvRound(a.y) - 12), status_color(r->status));
  }
  if (!labelled) {
    const std::string why = "labels left out: " + std::to_string(rows.size()) + " entries and " +
                            std::to_string(sites.size()) + " sites in view";
    text(img, why, cv::Point(img.cols - text_width(why, 0.42) - 10, img.rows - 11), kText, 0.42);
    return;
  }
  // Site names left of and below each site, clear of the entries' labels above.
  for (size_t i : sites) {
    const Site& s = map.sites[i];
    const BBox& b = scene.site_boxes[i];
    const cv::Point2d corner = v.px(LonLat{b.min_lon, b.min_lat});
    const bool not_listed = scene.unlisted.count(s.id) > 0;
    const std::string name = "#" + std::to_string(s.id) + (not_listed ? " not listed" : "");
    label(img, name, corner, cv::Point(cvRound(corner.x) - text_width(name) - 4, cvRound(corner.y) + 18),
          not_listed ? status_color(DiffStatus::kMissingInOfficial) : state_color(s.state));
  }
}

// `s` in lines no wider than `width` pixels, broken between words.
std::vector<std::string> wrapped(const std::string& s, int width, double scale) {
  std::vector<std::string> lines;
  std::istringstream words(s);
  std::string word, line;
  while (words >> word) {
    const std::string longer = line.empty() ? word : line + " " + word;
    if (!line.empty() && text_width(longer, scale) > width) {
      lines.push_back(line);
      line = word;
    } else {
      line = longer;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

void add_points(std::vector<LonLat>* pts, const std::vector<LonLat>& more) { pts->insert(pts->end(), more.begin(), more.end()); }

}  // namespace

bool write_diff_png(const std::string& path, const OfficialData& official, const MapSnapshot& map,
                    const DiffResult& result, std::string* error) {
  std::map<std::int64_t, const Site*> site_by_id;
  for (const auto& s : map.sites) site_by_id[s.id] = &s;
  // What each row is about: its entry and its site.
  std::vector<std::vector<LonLat>> row_points;
  std::vector<LonLat> all;
  for (const auto& r : result.rows) {
    std::vector<LonLat> pts;
    if (r.entry) add_points(&pts, official.entries[*r.entry].geometry.all_points());
    if (r.site_id && site_by_id.count(*r.site_id)) add_points(&pts, site_by_id[*r.site_id]->outline);
    add_points(&all, pts);
    row_points.push_back(std::move(pts));
  }

  // Overview as high as the area's shape asks, within limits; close-ups below it.
  int overview_height = 480;
  std::optional<View> overview;
  if (!all.empty()) {
    const BBox box = bbox_of(all);
    const MetricFrame f(bbox_centre(box));
    const Vec2 lo = f.to_metres(LonLat{box.min_lon, box.min_lat}), hi = f.to_metres(LonLat{box.max_lon, box.max_lat});
    const double aspect = std::max(hi.y() - lo.y(), 1.0) / std::max(hi.x() - lo.x(), 1.0);
    overview_height = std::clamp(static_cast<int>(kOverviewWidth * aspect) + 120, kLegendHeight + 40, 1000);
    overview.emplace(box, 60.0, 0.05, kOverviewWidth, overview_height);
  }
  const Scene scene(official, map, result);
  const int panels = std::min<int>(kMaxPanels, static_cast<int>(result.rows.size()));
  const int panel_rows = (panels + kPanelColumns - 1) / kPanelColumns;
  cv::Mat img(kTitle + overview_height + panel_rows * (kPanel + kPanelTitle), kWidth, CV_8UC3,
              cv::Scalar(255, 255, 255));

  std::ostringstream title;
  title << std::filesystem::path(official.path).filename().string() << " against the map: "
        << result.count(DiffStatus::kOk) << " ok, " << result.count(DiffStatus::kOffset) << " offset, "
        << result.count(DiffStatus::kStale) << " stale, " << result.count(DiffStatus::kMissingInMap)
        << " missing in map, " << result.count(DiffStatus::kMissingInOfficial) << " missing in official";
  if (static_cast<int>(result.rows.size()) > panels)
    title << " (close-ups of the first " << panels << " rows)";
  text(img, title.str(), cv::Point(12, 24), kText, 0.6);

  // The legend has a column of its own, right of the overview.
  cv::Mat top = img(cv::Rect(0, kTitle, kOverviewWidth, overview_height));
  top.setTo(kBackground);
  if (overview) {
    draw_scene(top, *overview, scene);
    scale_bar(top, *overview);
  } else {
    text(top, "nothing to draw", cv::Point(kOverviewWidth / 2 - 70, overview_height / 2), kText, 0.6);
  }
  cv::rectangle(top, cv::Rect(0, 0, kOverviewWidth, overview_height), kFrame, 1);
  cv::Mat legend_column = img(cv::Rect(kOverviewWidth, kTitle, kWidth - kOverviewWidth, overview_height));
  legend(legend_column);

  for (int i = 0; i < panels; ++i) {
    const DiffRow& r = result.rows[static_cast<size_t>(i)];
    const int x = (i % kPanelColumns) * kPanel, y = kTitle + overview_height + (i / kPanelColumns) * (kPanel + kPanelTitle);
    cv::Mat head = img(cv::Rect(x, y, kPanel, kPanelTitle));
    std::string heading = row_label(r);
    if (r.entry && r.site_id) heading += " -> site #" + std::to_string(*r.site_id);
    text(head, heading, cv::Point(8, 18), status_color(r.status), 0.45);
    cv::Mat panel = img(cv::Rect(x, y + kPanelTitle, kPanel, kPanel));
    panel.setTo(kBackground);
    if (!row_points[static_cast<size_t>(i)].empty()) {
      // At least 80 m across: the street around a site, and the track that passed it.
      const View v(bbox_of(row_points[static_cast<size_t>(i)]), 80.0, 0.25, kPanel, kPanel);
      draw_scene(panel, v, scene);
      scale_bar(panel, v);
    }
    // The row's note, wrapped, at the top of its panel.
    int line_y = 16;
    for (const auto& line : wrapped(r.note, kPanel - 16, 0.38)) {
      text(panel, line, cv::Point(8, line_y), kText, 0.38);
      line_y += 15;
    }
    cv::rectangle(panel, cv::Rect(0, 0, kPanel, kPanel), kFrame, 1);
  }

  std::vector<unsigned char> png;
  try {
    if (!cv::imencode(".png", img, png)) {
      *error = "cannot encode the PNG for " + path;
      return false;
    }
  } catch (const cv::Exception& e) {
    *error = "cannot encode the PNG for " + path + ": " + e.what();
    return false;
  }
  const Status written =
      write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  if (!written) {
    *error = written.message();
    return false;
  }
  return true;
}

}  // namespace roadwork::map
