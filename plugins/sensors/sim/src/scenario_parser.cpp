// Scenario YAML -> Scenario. A small schema reader checks every map for unknown keys (with a
// suggestion), types and ranges, and keeps going after an error so that one run reports all.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "roadwork_sim/object_model.h"
#include "roadwork_sim/scenario.h"

namespace roadwork::sim {

Rig default_rig() {
  Rig rig;
  // Six LUX scanners, low on the bumpers (DESIGN §5): front corners, front centre, both sides, rear.
  rig.lidar.sensors = {
      {"front_left", Vec3(3.55, 0.80, 0.40), 45.0, 0.0},
      {"front_center", Vec3(3.75, 0.00, 0.40), 0.0, 0.0},
      {"front_right", Vec3(3.55, -0.80, 0.40), -45.0, 0.0},
      {"side_left", Vec3(1.40, 0.93, 0.45), 90.0, 0.0},
      {"side_right", Vec3(1.40, -0.93, 0.45), -90.0, 0.0},
      {"rear", Vec3(-1.05, 0.00, 0.45), 180.0, 0.0},
  };
  return rig;
}

namespace {

int line_of(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }
int column_of(const YAML::Node& n) { return n.Mark().column >= 0 ? n.Mark().column + 1 : 0; }

std::string describe(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}

// Reads one YAML map against a list of allowed keys.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string what, Diagnostics& diag, std::vector<std::string> keys)
      : node_(node), what_(std::move(what)), diag_(diag), keys_(std::move(keys)) {
    ok_ = node_.IsMap();
    if (!ok_) {
      diag_.error(line_of(node_), what_ + ": expected a map of keys, got " + describe(node_), column_of(node_));
      return;
    }
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string key = it->first.Scalar();
      bool known = false;
      for (const auto& k : keys_) known = known || k == key;
      if (!known)
        diag_.error(line_of(it->first),
                    what_ + ": unknown key '" + key + "'" + did_you_mean(key, keys_) + expected_keys(),
                    column_of(it->first));
    }
  }

  bool ok() const { return ok_; }
  int line() const { return line_of(node_); }
  bool has(const std::string& key) const { return ok_ && node_[key].IsDefined() && !node_[key].IsNull(); }
  YAML::Node get(const std::string& key) const { return ok_ ? node_[key] : YAML::Node(); }
  int line_of_key(const std::string& key) const {
    if (!ok_) return line();
    for (auto it = node_.begin(); it != node_.end(); ++it)
      if (it->first.Scalar() == key) return line_of(it->first);
    return line();
  }
  const std::string& what() const { return what_; }

  void missing(const std::string& key, const std::string& hint = {}) {
    diag_.error(line(), what_ + ": missing '" + key + "'" + hint);
  }

  bool number(const std::string& key, double* out, double lo, double hi, bool required = false,
              const std::string& unit = {}) {
    if (!has(key)) {
      if (required) missing(key);
      return false;
    }
    const YAML::Node v = node_[key];
    double x;
    if (!to_number(v, &x)) {
      diag_.error(line_of(v), what_ + "." + key + ": expected a number" + (unit.empty() ? "" : " (" + unit + ")") +
                                  ", got " + describe(v),
                  column_of(v));
      return false;
    }
    if (!(x >= lo && x <= hi)) {
      diag_.error(line_of(v), what_ + "." + key + ": " + format(x) + " is out of range, expected " + format(lo) +
                                  " .. " + format(hi) + (unit.empty() ? "" : " " + unit),
                  column_of(v));
      return false;
    }
    *out = x;
    return true;
  }

  bool integer(const std::string& key, int* out, int lo, int hi, bool required = false) {
    double x;
    if (!number(key, &x, lo, hi, required)) return false;
    if (x != std::floor(x)) {
      diag_.error(line_of(node_[key]), what_ + "." + key + ": expected a whole number, got " + format(x));
      return false;
    }
    *out = static_cast<int>(x);
    return true;
  }

  bool boolean(const std::string& key, bool* out) {
    if (!has(key)) return false;
    const YAML::Node v = node_[key];
    try {
      *out = v.as<bool>();
      return true;
    } catch (const YAML::Exception&) {
      diag_.error(line_of(v), what_ + "." + key + ": expected true or false, got " + describe(v), column_of(v));
      return false;
    }
  }

  bool string(const std::string& key, std::string* out, const std::vector<std::string>& choices = {},
              bool required = false) {
    if (!has(key)) {
      if (required) missing(key);
      return false;
    }
    const YAML::Node v = node_[key];
    if (!v.IsScalar()) {
      diag_.error(line_of(v), what_ + "." + key + ": expected a text value, got " + describe(v), column_of(v));
      return false;
    }
    const std::string s = v.Scalar();
    if (!choices.empty()) {
      bool found = false;
      for (const auto& c : choices) found = found || c == s;
      if (!found) {
        diag_.error(line_of(v), what_ + "." + key + ": '" + s + "' is not one of " + join(choices) +
                                    did_you_mean(s, choices),
                    column_of(v));
        return false;
      }
    }
    *out = s;
    return true;
  }

  // A flow list of exactly n numbers.
  bool numbers(const std::string& key, std::vector<double>* out, size_t n, bool required = false) {
    if (!has(key)) {
      if (required) missing(key);
      return false;
    }
    return read_numbers(node_[key], what_ + "." + key, out, n);
  }

  bool read_numbers(const YAML::Node& v, const std::string& name, std::vector<double>* out, size_t n) {
    if (!v.IsSequence() || v.size() != n) {
      diag_.error(line_of(v), name + ": expected a list of " + std::to_string(n) + " numbers, got " + describe(v),
                  column_of(v));
      return false;
    }
    out->clear();
    for (const auto& e : v) {
      double x;
      if (!to_number(e, &x)) {
        diag_.error(line_of(e), name + ": expected a number, got " + describe(e), column_of(e));
        return false;
      }
      out->push_back(x);
    }
    return true;
  }

  static bool to_number(const YAML::Node& v, double* x) {
    if (!v.IsScalar()) return false;
    try {
      *x = v.as<double>();
      return std::isfinite(*x);
    } catch (const YAML::Exception&) {
      return false;
    }
  }

  static std::string format(double x) {
    std::ostringstream o;
    o << x;
    return o.str();
  }
  static std::string join(const std::vector<std::string>& v) {
    std::string out;
    for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + v[i];
    return out;
  }

 private:
  std::string expected_keys() const {
    if (keys_.size() > 12) return {};
    return "; expected one of: " + join(keys_);
  }

  YAML::Node node_;
  std::string what_;
  Diagnostics& diag_;
  std::vector<std::string> keys_;
  bool ok_ = false;
};

class Parser {
 public:
  Parser(Scenario& sc, Diagnostics& diag) : sc_(sc), diag_(diag) {}

  void parse_root(const YAML::Node& root) {
    MapReader r(root, "scenario", diag_,
                {"name", "description", "tags", "seed", "origin", "lighting", "scenery", "rig", "roads", "route", "sites",
                 "distractors"});
    if (!r.ok()) return;
    r.string("name", &sc_.name);
    r.string("description", &sc_.description);
    if (r.has("tags")) {
      const YAML::Node t = r.get("tags");
      if (!t.IsSequence())
        diag_.error(line_of(t), "tags: expected a list of words, got " + describe(t));
      else
        for (const auto& e : t) sc_.tags.push_back(e.IsScalar() ? e.Scalar() : std::string());
    }
    double seed;
    if (r.number("seed", &seed, 0, 9.0e15)) sc_.seed = static_cast<std::uint64_t>(seed);
    if (r.has("origin")) parse_origin(r.get("origin"));
    if (r.has("lighting")) parse_lighting(r.get("lighting"));
    if (r.has("scenery")) parse_scenery(r.get("scenery"));
    if (r.has("rig"))
      parse_rig(r.get("rig"));
    else
      r.missing("rig", " (write `rig: {preset: madeingermany}` for the paper's test vehicle)");
    if (r.has("roads"))
      parse_roads(r.get("roads"));
    else
      r.missing("roads");
    if (r.has("route"))
      parse_route(r.get("route"));
    else
      r.missing("route");
    if (r.has("sites")) {
      const YAML::Node sites = r.get("sites");
      if (!sites.IsSequence())
        diag_.error(line_of(sites), "sites: expected a list of sites, got " + describe(sites));
      else
        for (const auto& s : sites) parse_site(s);
    }
    if (r.has("distractors")) {
      const YAML::Node ds = r.get("distractors");
      if (!ds.IsSequence())
        diag_.error(line_of(ds), "distractors: expected a list of objects, got " + describe(ds));
      else
        for (const auto& d : ds) {
          PlacementSpec p;
          if (parse_placement(d, "distractor", &p)) sc_.distractors.push_back(p);
        }
    }
  }

 private:
  void parse_origin(const YAML::Node& n) {
    MapReader r(n, "origin", diag_, {"latitude", "longitude", "altitude"});
    r.number("latitude", &sc_.origin.latitude, -80.0, 84.0, true, "deg, UTM range");
    r.number("longitude", &sc_.origin.longitude, -180.0, 180.0, true, "deg");
    r.number("altitude", &sc_.origin.altitude, -500.0, 9000.0, false, "m");
  }

  void parse_lighting(const YAML::Node& n) {
    auto& l = sc_.lighting;
    MapReader r(n, "lighting", diag_,
                {"brightness", "variation", "sun_azimuth_deg", "sun_elevation_deg", "noise", "hue_shift", "sky"});
    r.number("brightness", &l.brightness, 0.2, 2.0);
    r.number("variation", &l.variation, 0.0, 0.5);
    r.number("sun_azimuth_deg", &l.sun_azimuth_deg, -360.0, 360.0, false, "deg");
    r.number("sun_elevation_deg", &l.sun_elevation_deg, 0.0, 90.0, false, "deg");
    r.number("noise", &l.noise, 0.0, 30.0);
    r.number("hue_shift", &l.hue_shift, -1.0, 1.0);
    r.string("sky", &l.sky, {"clear", "overcast", "dusk"});
  }

  void parse_scenery(const YAML::Node& n) {
    MapReader r(n, "scenery", diag_, {"style", "density"});
    r.string("style", &sc_.scenery.style, {"none", "urban", "suburban", "rural", "motorway"});
    r.number("density", &sc_.scenery.density, 0.0, 3.0);
  }

  // ---------------------------------------------------------------- rig
  void parse_rig(const YAML::Node& n) {
    MapReader r(n, "rig", diag_, {"preset", "camera", "lux", "lidar", "ecu", "odometry", "gnss", "vehicle"});
    if (!r.ok()) return;
    std::string preset = "none";
    r.string("preset", &preset, {"madeingermany", "none"});
    full_ = preset == "none";  // without a preset every parameter must be given
    Rig& rig = sc_.rig;
    if (full_) rig.lidar.sensors.clear();
    const std::string hint = " (no preset: every rig parameter must be set, or use `preset: madeingermany`)";

    if (r.has("camera")) {
      MapReader c(r.get("camera"), "rig.camera", diag_,
                  {"width", "height", "fps", "fx", "fy", "cx", "cy", "distortion", "position", "yaw_deg", "pitch_deg",
                   "roll_deg"});
      auto& cam = rig.camera;
      need(c, c.integer("width", &cam.width, 64, 8192), "width", hint);
      need(c, c.integer("height", &cam.height, 64, 8192), "height", hint);
      need(c, c.number("fps", &cam.fps, 1.0, 120.0), "fps", hint);
      need(c, c.number("fx", &cam.fx, 10.0, 20000.0), "fx", hint);
      need(c, c.number("fy", &cam.fy, 10.0, 20000.0), "fy", hint);
      need(c, c.number("cx", &cam.cx, 0.0, 8192.0), "cx", hint);
      need(c, c.number("cy", &cam.cy, 0.0, 8192.0), "cy", hint);
      std::vector<double> v;
      if (c.numbers("distortion", &v, 5)) {
        for (int i = 0; i < 5; ++i) cam.distortion[static_cast<size_t>(i)] = v[static_cast<size_t>(i)];
        if (std::abs(v[0]) > 1.0 || std::abs(v[1]) > 1.0 || std::abs(v[4]) > 1.0 || std::abs(v[2]) > 0.1 ||
            std::abs(v[3]) > 0.1)
          diag_.error(c.line_of_key("distortion"), "rig.camera.distortion: coefficients too large for a road "
                                                   "camera (|k| <= 1, |p| <= 0.1)");
      }
      if (need(c, c.numbers("position", &v, 3), "position", hint)) cam.position = Vec3(v[0], v[1], v[2]);
      c.number("yaw_deg", &cam.yaw_deg, -180, 180);
      c.number("pitch_deg", &cam.pitch_deg, -30, 30);
      c.number("roll_deg", &cam.roll_deg, -30, 30);
      if (cam.position.z() <= 0.2 || cam.position.z() > 4.0)
        diag_.error(c.line_of_key("position"), "rig.camera.position: height " + MapReader::format(cam.position.z()) +
                                                   " m is not a plausible mount (0.2 .. 4 m)");
      if (cam.cx > cam.width || cam.cy > cam.height)
        diag_.error(c.line(), "rig.camera: principal point (cx, cy) must lie inside the image");
    } else if (full_) {
      r.missing("camera", hint);
    }

    if (r.has("lux")) {
      const YAML::Node lux = r.get("lux");
      if (!lux.IsSequence() || lux.size() == 0) {
        diag_.error(line_of(lux), "rig.lux: expected a list of LUX sensors, got " + describe(lux));
      } else {
        rig.lidar.sensors.clear();
        for (const auto& s : lux) {
          MapReader m(s, "rig.lux[" + std::to_string(rig.lidar.sensors.size()) + "]", diag_,
                      {"name", "position", "yaw_deg", "pitch_deg"});
          LuxSensor sensor;
          sensor.name = "lux" + std::to_string(rig.lidar.sensors.size());
          m.string("name", &sensor.name);
          std::vector<double> v;
          if (m.numbers("position", &v, 3, true)) sensor.position = Vec3(v[0], v[1], v[2]);
          if (!m.number("yaw_deg", &sensor.yaw_deg, -360, 360, false)) m.missing("yaw_deg");
          m.number("pitch_deg", &sensor.pitch_deg, -10, 10);
          if (sensor.position.z() < 0.05 || sensor.position.z() > 3.0)
            diag_.error(m.line(), m.what() + ".position: height " + MapReader::format(sensor.position.z()) +
                                      " m is not a plausible LUX mount (0.05 .. 3 m)");
          rig.lidar.sensors.push_back(sensor);
        }
      }
    } else if (full_) {
      r.missing("lux", hint);
    }

    if (r.has("lidar")) {
      MapReader l(r.get("lidar"), "rig.lidar", diag_, {"layers", "layer_spacing_deg", "fov_deg", "step_deg", "range_m"});
      auto& li = rig.lidar;
      need(l, l.integer("layers", &li.layers, 1, 128), "layers", hint);
      need(l, l.number("layer_spacing_deg", &li.layer_spacing_deg, 0.05, 5.0), "layer_spacing_deg", hint);
      need(l, l.number("fov_deg", &li.fov_deg, 1.0, 360.0), "fov_deg", hint);
      need(l, l.number("step_deg", &li.step_deg, 0.01, 2.0), "step_deg", hint);
      need(l, l.number("range_m", &li.range_m, 1.0, 500.0), "range_m", hint);
    } else if (full_) {
      r.missing("lidar", hint);
    }

    if (r.has("ecu")) {
      MapReader e(r.get("ecu"), "rig.ecu", diag_,
                  {"rate_hz", "noise_m", "ground_filter_m", "cluster_gap_m", "cluster_gap_beams", "min_points",
                   "small_object_size_m", "small_object_height_m", "small_object_range_m", "coast_scans",
                   "track_gate_m", "max_contour_points", "contour_tolerance_m"});
      auto& ecu = rig.ecu;
      need(e, e.number("rate_hz", &ecu.rate_hz, 1.0, 100.0), "rate_hz", hint);
      e.number("noise_m", &ecu.noise_m, 0.0, 2.0);
      e.number("ground_filter_m", &ecu.ground_filter_m, 0.0, 1.0);
      e.number("cluster_gap_m", &ecu.cluster_gap_m, 0.05, 5.0);
      e.number("cluster_gap_beams", &ecu.cluster_gap_beams, 0.0, 20.0);
      e.integer("min_points", &ecu.min_points, 1, 1000);
      e.number("small_object_size_m", &ecu.small_object_size_m, 0.0, 10.0);
      e.number("small_object_height_m", &ecu.small_object_height_m, 0.0, 5.0);
      e.number("small_object_range_m", &ecu.small_object_range_m, 0.0, 500.0);
      e.integer("coast_scans", &ecu.coast_scans, 0, 100);
      e.number("track_gate_m", &ecu.track_gate_m, 0.05, 10.0);
      e.integer("max_contour_points", &ecu.max_contour_points, 2, 1000);
      e.number("contour_tolerance_m", &ecu.contour_tolerance_m, 0.0, 1.0);
    } else if (full_) {
      r.missing("ecu", hint);
    }

    if (r.has("odometry")) {
      MapReader o(r.get("odometry"), "rig.odometry", diag_, {"rate_hz"});
      need(o, o.number("rate_hz", &rig.odometry_rate_hz, 1.0, 1000.0), "rate_hz", hint);
    } else if (full_) {
      r.missing("odometry", hint);
    }
    if (r.has("gnss")) {
      MapReader g(r.get("gnss"), "rig.gnss", diag_, {"rate_hz", "noise_m"});
      need(g, g.number("rate_hz", &rig.gnss_rate_hz, 0.1, 100.0), "rate_hz", hint);
      g.number("noise_m", &rig.gnss_noise_m, 0.0, 50.0);
    } else if (full_) {
      r.missing("gnss", hint);
    }
    if (r.has("vehicle")) {
      MapReader v(r.get("vehicle"), "rig.vehicle", diag_, {"length", "width", "rear_overhang", "wheelbase"});
      v.number("length", &rig.vehicle.length, 1.0, 20.0);
      v.number("width", &rig.vehicle.width, 0.5, 3.0);
      v.number("rear_overhang", &rig.vehicle.rear_overhang, 0.0, 5.0);
      v.number("wheelbase", &rig.vehicle.wheelbase, 0.5, 10.0);
    }
  }

  // In a preset-less rig a parameter that is absent is an error.
  bool need(MapReader& r, bool got, const std::string& key, const std::string& hint) {
    if (!got && full_ && !r.has(key)) r.missing(key, hint);
    return got;
  }

  // ---------------------------------------------------------------- roads
  void parse_roads(const YAML::Node& n) {
    if (!n.IsSequence() || n.size() == 0) {
      diag_.error(line_of(n), "roads: expected a list with at least one road, got " + describe(n));
      return;
    }
    for (const auto& rn : n) {
      RoadSpec road;
      road.id = "road" + std::to_string(sc_.roads.size());
      MapReader r(rn, "road", diag_,
                  {"id", "start", "yaw_deg", "branch", "segments", "lanes_right", "lanes_left", "lane_width",
                   "shoulder_right", "shoulder_left", "sidewalk_right", "sidewalk_left", "verge_right", "verge_left",
                   "marking"});
      if (!r.ok()) continue;
      road.line = r.line();
      r.string("id", &road.id);
      const std::string what = "road '" + road.id + "'";
      std::vector<double> v;
      if (r.numbers("start", &v, 2)) road.start = Vec2(v[0], v[1]);
      r.number("yaw_deg", &road.yaw_deg, -360, 360);
      if (r.has("branch")) {
        MapReader b(r.get("branch"), what + ".branch", diag_, {"road", "s", "side"});
        b.string("road", &road.branch_of, {}, true);
        b.number("s", &road.branch_s, 0.0, 1e6, true);
        b.string("side", &road.branch_side, {"left", "right"});
        if (r.has("start")) diag_.error(r.line_of_key("start"), what + ": give either 'start' or 'branch', not both");
      }
      r.integer("lanes_right", &road.lanes_right, 0, 8);
      r.integer("lanes_left", &road.lanes_left, 0, 8);
      if (road.lanes_left + road.lanes_right == 0) diag_.error(r.line(), what + ": a road needs at least one lane");
      r.number("lane_width", &road.lane_width, 2.0, 5.0, false, "m");
      r.number("shoulder_right", &road.shoulder_right, 0.0, 6.0, false, "m");
      r.number("shoulder_left", &road.shoulder_left, 0.0, 6.0, false, "m");
      r.number("sidewalk_right", &road.sidewalk_right, 0.0, 10.0, false, "m");
      r.number("sidewalk_left", &road.sidewalk_left, 0.0, 10.0, false, "m");
      r.number("verge_right", &road.verge_right, 0.0, 30.0, false, "m");
      r.number("verge_left", &road.verge_left, 0.0, 30.0, false, "m");
      r.string("marking", &road.marking, {"urban", "motorway", "none"});
      if (!r.has("segments")) {
        r.missing("segments", " (a list of `straight: LENGTH` and `arc: {length, radius, turn}`)");
      } else {
        const YAML::Node segs = r.get("segments");
        if (!segs.IsSequence() || segs.size() == 0)
          diag_.error(line_of(segs), what + ".segments: expected a non-empty list, got " + describe(segs));
        else
          for (const auto& s : segs) parse_segment(s, what, &road);
      }
      for (const auto& other : sc_.roads)
        if (other.id == road.id) diag_.error(road.line, "duplicate road id '" + road.id + "'");
      sc_.roads.push_back(road);
    }
  }

  void parse_segment(const YAML::Node& s, const std::string& what, RoadSpec* road) {
    MapReader r(s, what + " segment", diag_, {"straight", "arc"});
    if (!r.ok()) return;
    SegmentSpec seg;
    seg.line = r.line();
    if (r.has("straight") == r.has("arc")) {
      diag_.error(r.line(), what + " segment: expected exactly one of 'straight: LENGTH' or 'arc: {...}'");
      return;
    }
    if (r.has("straight")) {
      if (!r.number("straight", &seg.length, 0.5, 1e5, true, "m")) return;
    } else {
      MapReader a(r.get("arc"), what + " arc", diag_, {"length", "angle_deg", "radius", "turn"});
      if (!a.ok()) return;
      double radius = 0, angle = 0;
      std::string turn = "left";
      if (!a.number("radius", &radius, 5.0, 1e5, true, "m")) return;
      a.string("turn", &turn, {"left", "right"}, true);
      const bool has_len = a.number("length", &seg.length, 0.5, 1e5, false, "m");
      const bool has_ang = a.number("angle_deg", &angle, 0.1, 360.0, false, "deg");
      if (has_len == has_ang) {
        diag_.error(a.line(), what + " arc: give exactly one of 'length' or 'angle_deg'");
        return;
      }
      if (has_ang) seg.length = angle * kDegToRad * radius;
      seg.curvature = (turn == "left" ? 1.0 : -1.0) / radius;
    }
    road->segments.push_back(seg);
  }

  // ---------------------------------------------------------------- route
  void parse_route(const YAML::Node& n) {
    MapReader r(n, "route", diag_, {"road", "lane", "from", "to", "laps", "speed_kmh"});
    if (!r.ok()) return;
    auto& route = sc_.route;
    route.line = r.line();
    r.string("road", &route.road);
    if (r.has("lane")) {
      double lane;
      if (r.number("lane", &lane, -100, 100)) {
        route.lane = static_cast<int>(lane);
        if (lane != std::floor(lane) || lane < 1)
          diag_.error(r.line_of_key("lane"), "route.lane: expected a lane number >= 1 (1 = rightmost lane in "
                                             "the road's direction), got " + MapReader::format(lane));
      }
    }
    r.number("from", &route.from, -1e6, 1e6, false, "m");
    double to;
    if (r.number("to", &to, -1e6, 1e6, false, "m")) route.to = to;
    r.integer("laps", &route.laps, 1, 100000);
    if (!r.has("speed_kmh")) {
      r.missing("speed_kmh", " (a number, or a list of [station, km/h] pairs)");
      return;
    }
    const YAML::Node sp = r.get("speed_kmh");
    if (sp.IsScalar()) {
      double v;
      if (!MapReader::to_number(sp, &v)) {
        diag_.error(line_of(sp), "route.speed_kmh: expected a number in km/h, got " + describe(sp));
        return;
      }
      add_speed(route.from, v, line_of(sp));
    } else if (sp.IsSequence() && sp.size() > 0) {
      for (const auto& k : sp) {
        std::vector<double> v;
        if (r.read_numbers(k, "route.speed_kmh entry ([station, km/h])", &v, 2)) add_speed(v[0], v[1], line_of(k));
      }
      for (size_t i = 1; i < route.speed.size(); ++i)
        if (route.speed[i].s <= route.speed[i - 1].s)
          diag_.error(route.speed[i].line, "route.speed_kmh: stations must increase (" +
                                               MapReader::format(route.speed[i].s) + " after " +
                                               MapReader::format(route.speed[i - 1].s) + ")");
    } else {
      diag_.error(line_of(sp), "route.speed_kmh: expected a number or a list of [station, km/h] pairs, got " +
                                   describe(sp));
    }
  }

  void add_speed(double s, double kmh, int line) {
    if (kmh <= 0.0) {
      diag_.error(line, "route.speed_kmh: speed must be positive, got " + MapReader::format(kmh) + " km/h");
      return;
    }
    if (kmh > 250.0) {
      diag_.error(line, "route.speed_kmh: " + MapReader::format(kmh) + " km/h is not a plausible test-drive speed "
                        "(expected 1 .. 250 km/h)");
      return;
    }
    if (kmh < 1.0) {
      diag_.error(line, "route.speed_kmh: " + MapReader::format(kmh) + " km/h is too slow (expected >= 1 km/h)");
      return;
    }
    sc_.route.speed.push_back(SpeedKnot{s, kmh, line});
  }

  // ---------------------------------------------------------------- sites and objects
  void parse_site(const YAML::Node& n) {
    MapReader r(n, "site", diag_,
                {"name", "type", "generator", "road", "from", "length", "side", "lanes", "taper", "end_taper",
                 "element", "spacing", "offset", "lights", "work_area", "end_row", "lateral", "sides", "jitter_m",
                 "jitter_yaw_deg", "objects"});
    if (!r.ok()) return;
    SiteSpec site;
    site.line = r.line();
    site.name = "site" + std::to_string(sc_.sites.size() + 1);
    r.string("name", &site.name);
    r.string("generator", &site.generator,
             {"lane_closure", "shoulder_closure", "excavation", "cone_closure", "road_block"});
    site.type = site.generator.empty() ? "custom" : site.generator;
    r.string("type", &site.type);
    r.string("road", &site.road);
    const std::string what = "site '" + site.name + "'";
    const bool gen = !site.generator.empty();
    if (gen && site.generator != "road_block") r.number("from", &site.from, -1e6, 1e6, true, "m");
    if (site.generator == "road_block") r.number("from", &site.from, -1e6, 1e6, true, "m");
    if (gen && site.generator != "road_block") r.number("length", &site.length, 1.0, 5000.0, true, "m");
    r.string("side", &site.side, {"left", "right"});
    r.integer("lanes", &site.lanes, 1, 8);
    r.number("taper", &site.taper, 0.0, 500.0, false, "m");
    r.number("end_taper", &site.end_taper, 0.0, 500.0, false, "m");
    r.string("element", &site.element, {"panel", "barrier", "cone"});
    r.number("spacing", &site.spacing, 0.3, 100.0, false, "m");
    r.number("offset", &site.offset, -2.0, 3.0, false, "m");
    r.boolean("lights", &site.lights);
    r.string("work_area", &site.work_area, {"none", "barrier"});
    r.string("end_row", &site.end_row, {"none", "barrier"});
    std::vector<double> v;
    if (r.numbers("lateral", &v, 2)) {
      if (v[0] >= v[1])
        diag_.error(r.line_of_key("lateral"), what + ".lateral: expected [d_min, d_max] with d_min < d_max");
      else
        site.lateral = std::array<double, 2>{v[0], v[1]};
    }
    if (r.has("sides")) {
      const YAML::Node s = r.get("sides");
      const std::vector<std::string> allowed{"front", "back", "left", "right"};
      if (!s.IsSequence()) {
        diag_.error(line_of(s), what + ".sides: expected a list of front/back/left/right");
      } else {
        site.enclosure_sides.clear();
        for (const auto& e : s) {
          const std::string name = e.IsScalar() ? e.Scalar() : "";
          bool ok = false;
          for (const auto& a : allowed) ok = ok || a == name;
          if (!ok)
            diag_.error(line_of(e), what + ".sides: '" + name + "' is not one of front, back, left, right" +
                                        did_you_mean(name, allowed));
          else
            site.enclosure_sides.push_back(name);
        }
      }
    }
    r.number("jitter_m", &site.jitter_m, 0.0, 0.5, false, "m");
    r.number("jitter_yaw_deg", &site.jitter_yaw_deg, 0.0, 20.0, false, "deg");
    if (site.generator == "excavation" && !site.lateral)
      diag_.error(r.line(), what + ": the excavation generator needs 'lateral: [d_min, d_max]'");
    if (r.has("objects")) {
      const YAML::Node objs = r.get("objects");
      if (!objs.IsSequence()) {
        diag_.error(line_of(objs), what + ".objects: expected a list of objects, got " + describe(objs));
      } else {
        for (const auto& o : objs) {
          PlacementSpec p;
          if (parse_placement(o, what + " object", &p)) site.objects.push_back(p);
        }
      }
    }
    if (!gen && site.objects.empty() && !r.has("objects"))
      diag_.error(r.line(), what + ": needs a 'generator' or a list of 'objects'");
    sc_.sites.push_back(site);
  }

  bool parse_placement(const YAML::Node& n, const std::string& what, PlacementSpec* p) {
    MapReader r(n, what, diag_,
                {"class", "road", "xy", "s", "d", "from", "to", "between", "spacing", "yaw_deg", "length", "width",
                 "height", "light", "color"});
    if (!r.ok()) return false;
    p->line = r.line();
    if (!r.string("class", &p->cls, {}, true)) return false;
    const ObjectKind kind = object_kind_from_name(p->cls);
    if (kind == ObjectKind::kUnknown) {
      diag_.error(r.line_of_key("class"), what + ": unknown class '" + p->cls + "'" +
                                              did_you_mean(p->cls, object_kind_names()) + "; expected one of " +
                                              MapReader::join(object_kind_names()));
      return false;
    }
    p->cls = object_kind_name(kind);  // canonical spelling (aliases like `cone`)
    r.string("road", &p->road);
    std::vector<double> v;
    if (r.numbers("xy", &v, 2)) p->xy = Vec2(v[0], v[1]);
    const bool has_s = r.number("s", &p->s, -1e6, 1e6, false, "m");
    r.number("d", &p->d, -200.0, 200.0, false, "m");
    double x;
    if (r.number("from", &x, -1e6, 1e6, false, "m")) p->from = x;
    if (r.number("to", &x, -1e6, 1e6, false, "m")) p->to = x;
    if (r.has("between")) {
      const YAML::Node b = r.get("between");
      std::vector<double> a, c;
      if (!b.IsSequence() || b.size() != 2) {
        diag_.error(line_of(b), what + ".between: expected [[s0, d0], [s1, d1]]");
      } else if (r.read_numbers(b[0], what + ".between[0]", &a, 2) && r.read_numbers(b[1], what + ".between[1]", &c, 2)) {
        p->between = std::array<Vec2, 2>{Vec2(a[0], a[1]), Vec2(c[0], c[1])};
      }
    }
    if (r.number("spacing", &x, 0.1, 1000.0, false, "m")) p->spacing = x;
    r.number("yaw_deg", &p->yaw_deg, -360.0, 360.0, false, "deg");
    r.number("length", &p->length, 0.05, 10000.0, false, "m");
    r.number("width", &p->width, 0.02, 100.0, false, "m");
    r.number("height", &p->height, 0.05, 100.0, false, "m");
    r.boolean("light", &p->light);
    r.string("color", &p->color, color_names());
    const int forms = (p->xy ? 1 : 0) + (has_s ? 1 : 0) + ((p->from || p->to) ? 1 : 0) + (p->between ? 1 : 0);
    if (forms != 1) {
      diag_.error(r.line(), what + " '" + p->cls + "': give exactly one position form: 's' (+ 'd'), 'xy', "
                            "'from'/'to' (+ 'd'), or 'between'");
      return false;
    }
    if ((p->from.has_value()) != (p->to.has_value())) {
      diag_.error(r.line(), what + " '" + p->cls + "': a row along the road needs both 'from' and 'to'");
      return false;
    }
    if (p->from && *p->to <= *p->from) {
      diag_.error(r.line(), what + " '" + p->cls + "': 'to' must be greater than 'from'");
      return false;
    }
    if (p->light && !is_panel_kind(kind)) diag_.error(r.line_of_key("light"), what + ": only panels carry a light");
    return true;
  }

  Scenario& sc_;
  Diagnostics& diag_;
  bool full_ = false;
};

}  // namespace

Scenario parse_scenario_text(const std::string& text, const std::string& file_name, Diagnostics& diag) {
  Scenario sc;
  sc.file = file_name;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    diag.error(e.mark.line + 1, "YAML syntax error: " + e.msg, e.mark.column + 1);
    return sc;
  } catch (const YAML::Exception& e) {
    diag.error(0, std::string("YAML error: ") + e.what());
    return sc;
  }
  if (!root.IsDefined() || root.IsNull()) {
    diag.error(1, "empty scenario file");
    return sc;
  }
  try {
    Parser(sc, diag).parse_root(root);
  } catch (const YAML::Exception& e) {
    diag.error(e.mark.line + 1, std::string("unexpected YAML structure: ") + e.msg);
  }
  return sc;
}

Scenario parse_scenario_file(const std::string& path, Diagnostics& diag) {
  std::ifstream in(path);
  if (!in) {
    diag.error(0, "cannot read scenario file '" + path + "'");
    Scenario sc;
    sc.file = path;
    return sc;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scenario_text(ss.str(), path, diag);
}

}  // namespace roadwork::sim
