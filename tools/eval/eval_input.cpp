#include "eval_input.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include <GeographicLib/UTMUPS.hpp>
#include <nlohmann/json.hpp>

#include <roadwork/geometry.h>

namespace roadwork::eval {
namespace {

using Json = nlohmann::json;

// Where the reader is, for error messages: "truth file 'x': /features/3/properties: ..."
class Reader {
 public:
  explicit Reader(std::string what) : what_(std::move(what)) {}

  [[noreturn]] void fail(const std::string& ptr, const std::string& msg) const {
    throw InputError(what_ + ": " + (ptr.empty() ? std::string() : ptr + ": ") + msg);
  }
  const Json& member(const Json& obj, const std::string& ptr, const char* key) const {
    if (!obj.is_object()) fail(ptr, std::string("expected an object, found ") + obj.type_name());
    auto it = obj.find(key);
    if (it == obj.end()) fail(ptr, std::string("missing '") + key + "'");
    return *it;
  }
  const Json* optional_member(const Json& obj, const char* key) const {
    if (!obj.is_object()) return nullptr;
    auto it = obj.find(key);
    return it == obj.end() || it->is_null() ? nullptr : &*it;
  }
  double number(const Json& v, const std::string& ptr) const {
    if (!v.is_number()) fail(ptr, std::string("expected a number, found ") + v.type_name());
    return v.get<double>();
  }
  std::int64_t integer(const Json& v, const std::string& ptr) const {
    if (!v.is_number_integer()) fail(ptr, std::string("expected an integer, found ") + v.type_name());
    return v.get<std::int64_t>();
  }
  std::string string(const Json& v, const std::string& ptr) const {
    if (!v.is_string()) fail(ptr, std::string("expected a string, found ") + v.type_name());
    return v.get<std::string>();
  }
  Vec2 pair(const Json& v, const std::string& ptr) const {
    if (!v.is_array() || v.size() < 2) fail(ptr, "expected a position [x, y]");
    return Vec2(number(v[0], ptr + "/0"), number(v[1], ptr + "/1"));
  }
  Polyline positions(const Json& v, const std::string& ptr) const {
    if (!v.is_array()) fail(ptr, std::string("expected an array of positions, found ") + v.type_name());
    Polyline out;
    for (size_t i = 0; i < v.size(); ++i) out.push_back(pair(v[i], ptr + "/" + std::to_string(i)));
    return out;
  }
  Polyline ring(const Json& v, const std::string& ptr) const {
    Polyline r = positions(v, ptr);
    if (r.size() >= 2 && r.front() == r.back()) r.pop_back();
    return r;
  }

 private:
  std::string what_;
};

// The UTM zone all geometry of one file is expressed in.
class Zone {
 public:
  bool known() const { return zone_ > 0; }
  const std::string& name() const { return name_; }

  void set(const std::string& name, const Reader& r, const std::string& ptr) {
    int zone = 0;
    char hemi = 0;
    if (std::sscanf(name.c_str(), "%d%c", &zone, &hemi) != 2 || zone < 1 || zone > 60 || (hemi != 'N' && hemi != 'S'))
      r.fail(ptr, "'" + name + "' is not a UTM zone like \"33N\"");
    zone_ = zone;
    north_ = hemi == 'N';
    name_ = name;
  }
  void check(const std::string& name, const Reader& r, const std::string& ptr) {
    if (!known()) return set(name, r, ptr);
    if (name != name_) r.fail(ptr, "UTM zone " + name + " differs from the file's zone " + name_);
  }
  // lon/lat -> UTM in this zone (picking the zone of the first point when none is declared).
  Vec2 forward(const Vec2& lonlat, const Reader& r, const std::string& ptr) {
    const double lon = lonlat.x(), lat = lonlat.y();
    if (!(lat >= -90 && lat <= 90 && lon >= -180 && lon <= 180)) r.fail(ptr, "position is not [lon, lat]");
    if (!known()) {
      zone_ = GeographicLib::UTMUPS::StandardZone(lat, lon);
      north_ = lat >= 0;
      name_ = std::to_string(zone_) + (north_ ? "N" : "S");
    }
    int zone;
    bool north;
    double e, n;
    GeographicLib::UTMUPS::Forward(lat, lon, zone, north, e, n, zone_);
    if (north != north_) n += north_ ? -10'000'000.0 : 10'000'000.0;
    return Vec2(e, n);
  }

 private:
  int zone_ = 0;
  bool north_ = true;
  std::string name_;
};

Json parse_file(const std::string& path, const Reader& r) {
  std::ifstream in(path, std::ios::binary);
  if (!in) r.fail("", std::string("cannot open: ") + std::strerror(errno));
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return Json::parse(ss.str());
  } catch (const Json::parse_error& e) {
    std::string msg = e.what();
    const auto close = msg.find("] ");
    if (msg.rfind("[json.exception", 0) == 0 && close != std::string::npos) msg = msg.substr(close + 2);
    r.fail("", "not valid JSON: " + msg + " (byte " + std::to_string(e.byte) + ")");
  }
}

const Json& features_of(const Json& doc, const Reader& r) {
  if (!doc.is_object()) r.fail("", std::string("expected a GeoJSON FeatureCollection object, found ") + doc.type_name());
  const Json& type = r.member(doc, "", "type");
  if (!type.is_string() || type.get<std::string>() != "FeatureCollection")
    r.fail("/type", "expected \"FeatureCollection\"");
  const Json& f = r.member(doc, "", "features");
  if (!f.is_array()) r.fail("/features", std::string("expected an array, found ") + f.type_name());
  return f;
}

// Reads the "roadwork" member: checks the file kind and picks up the zone.
void read_header(const Json& doc, const char* expected_kind, const Reader& r, Zone* zone) {
  const Json* h = r.optional_member(doc, "roadwork");
  if (!h) return;
  if (const Json* kind = r.optional_member(*h, "kind")) {
    const std::string k = r.string(*kind, "/roadwork/kind");
    if (k != expected_kind)
      r.fail("/roadwork/kind", "this is a '" + k + "' file, expected '" + expected_kind +
                                   "' (are --truth and --detected swapped?)");
  }
  if (const Json* z = r.optional_member(*h, "utm_zone")) zone->set(r.string(*z, "/roadwork/utm_zone"), r, "/roadwork/utm_zone");
}

Vec2 read_point(const Json& props, const char* key, const std::string& ptr, const Reader& r, Zone* zone) {
  const Json& p = r.member(props, ptr, key);
  const std::string pp = ptr + "/" + key;
  if (!p.is_object()) r.fail(pp, std::string("expected a point object, found ") + p.type_name());
  if (p.contains("easting") && p.contains("northing"))
    return Vec2(r.number(p["easting"], pp + "/easting"), r.number(p["northing"], pp + "/northing"));
  if (p.contains("lon") && p.contains("lat"))
    return zone->forward(Vec2(r.number(p["lon"], pp + "/lon"), r.number(p["lat"], pp + "/lat")), r, pp);
  r.fail(pp, "point needs 'easting' and 'northing' (or 'lon' and 'lat')");
}

ReferencePoints read_reference(const Json& props, const std::string& ptr, const Reader& r, Zone* zone) {
  ReferencePoints ref;
  ref.start = read_point(props, "start", ptr, r, zone);
  ref.end = read_point(props, "end", ptr, r, zone);
  ref.far_corner = read_point(props, "far_corner", ptr, r, zone);
  return ref;
}

// A polygon's outer ring in UTM: `coordinates_utm` when present, else the lon/lat geometry.
Polyline read_polygon(const Json& feature, const Json& props, const std::string& ptr, const Reader& r, Zone* zone) {
  if (const Json* utm = r.optional_member(props, "coordinates_utm")) {
    // Accept both a bare ring and GeoJSON's list of rings.
    if (utm->is_array() && !utm->empty() && (*utm)[0].is_array() && !(*utm)[0].empty() && (*utm)[0][0].is_array())
      return r.ring((*utm)[0], ptr + "/properties/coordinates_utm/0");
    return r.ring(*utm, ptr + "/properties/coordinates_utm");
  }
  const Json* geom = r.optional_member(feature, "geometry");
  if (!geom) return {};
  const std::string gp = ptr + "/geometry";
  const std::string type = r.string(r.member(*geom, gp, "type"), gp + "/type");
  if (type != "Polygon") r.fail(gp + "/type", "expected \"Polygon\", found \"" + type + "\"");
  const Json& coords = r.member(*geom, gp, "coordinates");
  if (!coords.is_array() || coords.empty()) r.fail(gp + "/coordinates", "expected a list of rings");
  Polyline ring = r.ring(coords[0], gp + "/coordinates/0");
  for (auto& p : ring) p = zone->forward(p, r, gp + "/coordinates/0");
  return ring;
}

std::vector<Polyline> read_lines(const Json& feature, const std::string& ptr, const Reader& r, Zone* zone) {
  std::vector<Polyline> out;
  const Json* geom = r.optional_member(feature, "geometry");
  if (!geom) return out;
  const std::string gp = ptr + "/geometry";
  const std::string type = r.string(r.member(*geom, gp, "type"), gp + "/type");
  const Json& coords = r.member(*geom, gp, "coordinates");
  if (type == "LineString") {
    out.push_back(r.positions(coords, gp + "/coordinates"));
  } else if (type == "MultiLineString") {
    if (!coords.is_array()) r.fail(gp + "/coordinates", "expected a list of lines");
    for (size_t i = 0; i < coords.size(); ++i) out.push_back(r.positions(coords[i], gp + "/coordinates/" + std::to_string(i)));
  } else {
    r.fail(gp + "/type", "expected \"LineString\", found \"" + type + "\"");
  }
  for (auto& line : out)
    for (auto& p : line) p = zone->forward(p, r, gp + "/coordinates");
  return out;
}

double optional_number(const Json& props, const char* key, const std::string& ptr, const Reader& r) {
  const Json* v = r.optional_member(props, key);
  return v ? r.number(*v, ptr + "/" + key) : 0.0;
}

}  // namespace

TruthFile load_truth(const std::string& path) {
  const Reader r("truth file '" + path + "'");
  const Json doc = parse_file(path, r);
  const Json& features = features_of(doc, r);
  TruthFile out;
  out.path = path;
  Zone zone;
  read_header(doc, "truth", r, &zone);
  for (size_t i = 0; i < features.size(); ++i) {
    const std::string ptr = "/features/" + std::to_string(i);
    const Json& f = features[i];
    const Json& props = r.member(f, ptr, "properties");
    const std::string pp = ptr + "/properties";
    const std::string kind = r.string(r.member(props, pp, "kind"), pp + "/kind");
    if (kind == "site") {
      TruthSite s;
      s.site_id = r.integer(r.member(props, pp, "site_id"), pp + "/site_id");
      if (const Json* n = r.optional_member(props, "name")) s.name = r.string(*n, pp + "/name");
      if (const Json* t = r.optional_member(props, "site_type")) s.site_type = r.string(*t, pp + "/site_type");
      s.outline = read_polygon(f, props, ptr, r, &zone);
      if (s.outline.size() < 3) r.fail(ptr, "site " + std::to_string(s.site_id) + " has no polygon with >= 3 points");
      s.ref = read_reference(props, pp, r, &zone);
      s.length_m = optional_number(props, "length_m", pp, r);
      s.depth_m = optional_number(props, "depth_m", pp, r);
      out.sites.push_back(std::move(s));
    } else if (kind == "object") {
      TruthObject o;
      if (const Json* id = r.optional_member(props, "object_id")) o.object_id = r.integer(*id, pp + "/object_id");
      if (const Json* c = r.optional_member(props, "class")) o.class_name = r.string(*c, pp + "/class");
      if (const Json* s = r.optional_member(props, "site_id")) o.site_id = r.integer(*s, pp + "/site_id");
      o.footprint = read_polygon(f, props, ptr, r, &zone);
      out.objects.push_back(std::move(o));
    } else if (kind == "route") {
      for (auto& line : read_lines(f, ptr, r, &zone)) out.routes.push_back(std::move(line));
    }
  }
  out.utm_zone = zone.name();
  return out;
}

DetectedFile load_detected(const std::string& path) {
  const Reader r("detected file '" + path + "'");
  const Json doc = parse_file(path, r);
  const Json& features = features_of(doc, r);
  DetectedFile out;
  out.path = path;
  Zone zone;
  read_header(doc, "detected", r, &zone);
  std::map<std::int64_t, size_t> index;
  std::vector<bool> has_hull_ref;
  for (size_t i = 0; i < features.size(); ++i) {
    const std::string ptr = "/features/" + std::to_string(i);
    const Json& f = features[i];
    const Json& props = r.member(f, ptr, "properties");
    const std::string pp = ptr + "/properties";
    const std::int64_t id = r.integer(r.member(props, pp, "roadwork_id"), pp + "/roadwork_id");
    const std::string kind = r.string(r.member(props, pp, "polygon"), pp + "/polygon");
    if (kind != "raw" && kind != "hull") r.fail(pp + "/polygon", "expected \"raw\" or \"hull\", found \"" + kind + "\"");
    if (const Json* frame = r.optional_member(props, "frame"))
      if (r.string(*frame, pp + "/frame") == "local")
        r.fail(pp + "/frame", "roadwork " + std::to_string(id) +
                                  " was written in local coordinates (no geo origin); evaluation needs UTM");
    if (const Json* z = r.optional_member(props, "utm_zone")) zone.check(r.string(*z, pp + "/utm_zone"), r, pp + "/utm_zone");

    auto [it, added] = index.emplace(id, out.sites.size());
    if (added) {
      out.sites.emplace_back();
      out.sites.back().roadwork_id = id;
      has_hull_ref.push_back(false);
    }
    DetectedSite& s = out.sites[it->second];
    const Polyline ring = read_polygon(f, props, ptr, r, &zone);
    (kind == "raw" ? s.raw : s.hull) = ring;
    // Reference points and measures: from the hull feature, else the first one read.
    if (added || (kind == "hull" && !has_hull_ref[it->second])) {
      s.ref = read_reference(props, pp, r, &zone);
      s.length_m = optional_number(props, "length_m", pp, r);
      s.depth_m = optional_number(props, "depth_m", pp, r);
      if (const Json* n = r.optional_member(props, "object_count")) s.object_count = static_cast<int>(r.integer(*n, pp + "/object_count"));
      if (const Json* c = r.optional_member(props, "close_reason")) s.close_reason = r.string(*c, pp + "/close_reason");
      if (kind == "hull") has_hull_ref[it->second] = true;
    }
    if (const Json* d = r.optional_member(props, "degenerate"))
      if (d->is_boolean() && d->get<bool>()) s.degenerate = true;
  }
  for (auto& s : out.sites) s.hull = geometry::convex_hull(s.hull.empty() ? s.raw : s.hull);
  out.utm_zone = zone.name();
  return out;
}

}  // namespace roadwork::eval
