#include "roadwork_map/drive_files.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace roadwork::map {
namespace {

using Json = nlohmann::json;
namespace fs = std::filesystem;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MapError(path + ": cannot read the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Json parse_json(const std::string& text, const std::string& path) {
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    // parse_error, and out_of_range for a number beyond a double (1e4639): found by fuzzing
    throw MapError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
}

const Json& member(const Json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw MapError(where + ": missing '" + key + "'");
  return j.at(key);
}

double number(const Json& j, const char* key, const std::string& where) {
  const Json& v = member(j, key, where);
  if (!v.is_number()) throw MapError(where + ": '" + key + "' is not a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw MapError(where + ": '" + key + "' is not finite");
  return d;
}

std::string text_or(const Json& j, const char* key, const std::string& fallback) {
  return j.is_object() && j.contains(key) && j.at(key).is_string() ? j.at(key).get<std::string>() : fallback;
}

// j[key] when it is an object, else an empty object.
Json object_or_empty(const Json& j, const char* key) {
  return j.is_object() && j.contains(key) && j.at(key).is_object() ? j.at(key) : Json::object();
}

LonLat point(const Json& props, const char* key, const std::string& where) {
  const Json& p = member(props, key, where);
  return LonLat{number(p, "lon", where + " " + key), number(p, "lat", where + " " + key)};
}

UtcMicros utc_member(const Json& props, const char* key, const std::string& where) {
  UtcMicros t;
  const std::string s = text_or(props, key, "");
  if (!parse_utc(s, &t)) throw MapError(where + ": '" + key + "' is not a UTC time: '" + s + "'");
  return t;
}

// Seconds since the drive's start, as written: bounded so that the conversion cannot overflow.
UtcMicros plus_seconds(UtcMicros start, double s, const std::string& where) {
  if (!std::isfinite(s) || std::abs(s) > 1e9) throw MapError(where + ": a time of " + std::to_string(s) + " s is not a time of a drive");
  return start + static_cast<UtcMicros>(std::llround(s * 1e6));
}

// The drive's absolute start: the file's header, else the option (for files written before the
// header carried it).
std::optional<UtcMicros> drive_start(const Json& header, const DriveFileOptions& o, const std::string& where) {
  const std::string s = text_or(header, "drive_start_utc", "");
  if (s.empty()) return o.drive_start;
  UtcMicros t;
  if (!parse_utc(s, &t)) throw MapError(where + ": drive_start_utc '" + s + "' is not a UTC time");
  return t;
}

std::optional<Track> parse_track(const std::string& text, const std::string& path, const DriveReport& d,
                                 const DriveFileOptions& o) {
  const Json j = parse_json(text, path);
  const Json header = object_or_empty(j, "roadwork");
  const auto start = drive_start(header, o, path);
  if (!start) throw MapError(path + ": no drive_start_utc; give the drive's start time");
  const Json& features = member(j, "features", path);
  if (!features.is_array() || features.empty()) return std::nullopt;
  const std::string where = path + " feature 0";
  const Json& g = member(features[0], "geometry", where);
  if (text_or(g, "type", "") != "LineString") throw MapError(where + ": geometry is not a LineString");
  const Json& coords = member(g, "coordinates", where);
  const Json& times = member(member(features[0], "properties", where), "times_s", where);
  if (!coords.is_array() || !times.is_array() || coords.size() != times.size())
    throw MapError(where + ": coordinates and times_s differ in number");
  Track t;
  t.vehicle = d.vehicle;
  t.drive = d.drive;
  for (size_t i = 0; i < coords.size(); ++i) {
    const Json& c = coords[i];
    if (!c.is_array() || c.size() < 2 || !c[0].is_number() || !c[1].is_number() || !times[i].is_number())
      throw MapError(where + ": point " + std::to_string(i) + " is not [lon, lat] with a time");
    t.points.push_back({c[0].get<double>(), c[1].get<double>()});
    t.times.push_back(plus_seconds(*start, times[i].get<double>(), where));
  }
  return t;
}

}  // namespace

DriveReport load_drive(const std::string& path_in, const DriveFileOptions& o) {
  std::string path = path_in;
  std::error_code ec;
  if (fs::is_directory(path, ec)) path = (fs::path(path) / "roadworks.geojson").string();
  if (!fs::exists(path, ec)) throw MapError(path + ": no such file");
  const fs::path track_path = fs::path(path).parent_path() / "track.geojson";
  std::optional<std::string> track_text;
  if (fs::exists(track_path, ec)) track_text = read_text(track_path.string());
  return parse_drive(read_text(path), path, track_text, track_path.string(), o);
}

DriveReport parse_drive(const std::string& text, const std::string& path, const std::optional<std::string>& track_text,
                        const std::string& track_path, const DriveFileOptions& o) {
  const Json j = parse_json(text, path);
  if (text_or(j, "type", "") != "FeatureCollection") throw MapError(path + ": not a GeoJSON FeatureCollection");
  const Json header = object_or_empty(j, "roadwork");
  if (text_or(header, "kind", "detected") != "detected")
    throw MapError(path + ": a '" + text_or(header, "kind", "") + "' file, not finished roadworks (roadworks.geojson)");

  DriveReport d;
  d.vehicle = !o.vehicle.empty() ? o.vehicle : text_or(header, "vehicle", "");
  if (d.vehicle.empty()) throw MapError(path + ": the file names no vehicle; give one (--vehicle NAME)");
  const auto start = drive_start(header, o, path);
  d.drive = !o.drive.empty() ? o.drive : text_or(header, "drive", start ? format_utc(*start) : std::string());
  if (d.drive.empty()) throw MapError(path + ": the file names no drive and no start time; give --drive-start UTC");

  const Json& features = member(j, "features", path);
  if (!features.is_array()) throw MapError(path + ": 'features' is not an array");
  for (size_t i = 0; i < features.size(); ++i) {
    const Json& f = features[i];
    const std::string where = path + " feature " + std::to_string(i);
    const Json& props = member(f, "properties", where);
    if (text_or(props, "polygon", "hull") != "hull") continue;  // one outline per site: the hull
    if (text_or(props, "frame", "wgs84") != "wgs84")
      throw MapError(where + ": written in local metres (allow_local), the map needs lon/lat");
    Report r;
    r.vehicle = d.vehicle;
    r.drive = d.drive;
    const Json& id = member(props, "roadwork_id", where);
    if (!id.is_number_integer()) throw MapError(where + ": 'roadwork_id' is not an integer");
    r.roadwork_id = id.get<std::int64_t>();
    r.source = path + "#roadwork-" + std::to_string(r.roadwork_id);
    const std::string rwhere = where + " (roadwork " + std::to_string(r.roadwork_id) + ")";
    const Json& g = member(f, "geometry", rwhere);
    if (text_or(g, "type", "") != "Polygon") throw MapError(rwhere + ": geometry is not a Polygon");
    const Json& rings = member(g, "coordinates", rwhere);
    if (!rings.is_array() || rings.empty() || !rings[0].is_array()) throw MapError(rwhere + ": polygon has no ring");
    for (const Json& c : rings[0]) {
      if (!c.is_array() || c.size() < 2 || !c[0].is_number() || !c[1].is_number())
        throw MapError(rwhere + ": a ring position is not [lon, lat]");
      r.outline.push_back({c[0].get<double>(), c[1].get<double>()});
    }
    if (r.outline.size() > 1 && r.outline.front().lon == r.outline.back().lon &&
        r.outline.front().lat == r.outline.back().lat)
      r.outline.pop_back();
    if (props.contains("first_seen_utc")) {  // absolute already: no start time needed
      r.first_seen = utc_member(props, "first_seen_utc", rwhere);
      r.last_seen = utc_member(props, "last_seen_utc", rwhere);
    } else {
      if (!start)
        throw MapError(rwhere + ": times are seconds since the start of the run and the file gives no "
                                "drive_start_utc; give --drive-start UTC");
      r.first_seen = plus_seconds(*start, number(props, "first_seen_s", rwhere), rwhere);
      r.last_seen = plus_seconds(*start, number(props, "last_seen_s", rwhere), rwhere);
    }
    r.start = point(props, "start", rwhere);
    r.end = point(props, "end", rwhere);
    r.far_corner = point(props, "far_corner", rwhere);
    r.length_m = number(props, "length_m", rwhere);
    r.depth_m = number(props, "depth_m", rwhere);
    const Json& objects = member(props, "objects", rwhere);
    for (int c = 0; c < kNumClasses; ++c)
      if (objects.contains(class_name(c))) {
        const Json& n = objects.at(class_name(c));
        if (!n.is_number_integer() || n.get<double>() < 0 || n.get<double>() > 1e6)
          throw MapError(rwhere + ": objects." + class_name(c) + " is not a count (an integer from 0 to 1000000)");
        r.objects[c] = n.get<int>();
      }
    d.reports.push_back(std::move(r));
  }

  if (track_text) d.track = parse_track(*track_text, track_path, d, o);
  if (d.track && d.track->points.size() < 2) d.track.reset();  // the car never moved
  return d;
}

}  // namespace roadwork::map
