// Scenario -> World: roads and route in the local frame, RSA site generators, placements,
// geometry validation (surface, overlaps, blocked route), scenery, shading and ground patches.
#include <roadwork/geometry.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "roadwork_sim/random.h"
#include "roadwork_sim/world.h"

namespace roadwork::sim {

// ------------------------------------------------------------------ small pieces of World
bool Road::on_surface(const Vec2& p, double tol, double* d_out) const {
  double s, d;
  const double dist2 = ref.project(p, &s, &d);
  if (d_out) *d_out = d;
  // A point beyond the road's ends projects onto an end with a longitudinal residual.
  if (dist2 > d * d + tol * tol + 1e-9 && !ref.closed()) return false;
  return d >= outer_right() - tol && d <= outer_left() + tol;
}

double Route::station(double q) const {
  double u = start_u + q;
  if (loop) {
    const double l = lane_path.length();
    u = std::fmod(u, l);
    if (u < 0) u += l;
  }
  return u;
}

Polyline Route::polyline(double step) const {
  Polyline out;
  const double d = loop ? std::min(distance, lane_path.length()) : distance;
  const int n = std::max(1, static_cast<int>(std::ceil(d / step)));
  for (int i = 0; i <= n; ++i) out.push_back(pose(d * i / n).position());
  return out;
}

void SpatialIndex::insert(int item, const Vec2& c, double r) {
  const auto x0 = static_cast<std::int64_t>(std::floor((c.x() - r) / cell_));
  const auto x1 = static_cast<std::int64_t>(std::floor((c.x() + r) / cell_));
  const auto y0 = static_cast<std::int64_t>(std::floor((c.y() - r) / cell_));
  const auto y1 = static_cast<std::int64_t>(std::floor((c.y() + r) / cell_));
  for (auto ix = x0; ix <= x1; ++ix)
    for (auto iy = y0; iy <= y1; ++iy) cells_[key(ix, iy)].push_back(item);
}

void SpatialIndex::query(const Vec2& c, double r, std::vector<int>* out) const {
  out->clear();
  const auto x0 = static_cast<std::int64_t>(std::floor((c.x() - r) / cell_));
  const auto x1 = static_cast<std::int64_t>(std::floor((c.x() + r) / cell_));
  const auto y0 = static_cast<std::int64_t>(std::floor((c.y() - r) / cell_));
  const auto y1 = static_cast<std::int64_t>(std::floor((c.y() + r) / cell_));
  for (auto ix = x0; ix <= x1; ++ix)
    for (auto iy = y0; iy <= y1; ++iy) {
      auto it = cells_.find(key(ix, iy));
      if (it != cells_.end()) out->insert(out->end(), it->second.begin(), it->second.end());
    }
  std::sort(out->begin(), out->end());
  out->erase(std::unique(out->begin(), out->end()), out->end());
}

namespace {

std::string fmt(double x, int digits = 1) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << x;
  return o.str();
}

Rgb scale(Rgb c, double f) {
  auto g = [&](std::uint8_t v) { return static_cast<std::uint8_t>(std::clamp(v * f, 0.0, 255.0)); };
  return Rgb{g(c.r), g(c.g), g(c.b)};
}

struct Request {
  ObjectKind kind = ObjectKind::kUnknown;
  Pose2 pose;
  ObjectShape shape;
  int line = 0;
  int site = -1;
  int group = 0;
  bool row_element = false;  // element of a continuous row: lateral jitter only
};

class Builder {
 public:
  Builder(const Scenario& sc, const BuildOptions& opt, Diagnostics& diag) : sc_(sc), opt_(opt), diag_(diag) {}

  std::unique_ptr<World> build() {
    w_ = std::make_unique<World>();
    w_->file = sc_.file;
    w_->name = sc_.name;
    w_->tags = sc_.tags;
    w_->seed = opt_.seed >= 0 ? static_cast<std::uint64_t>(opt_.seed) : sc_.seed;
    w_->origin = sc_.origin;
    w_->rig = sc_.rig;
    if (opt_.noise_m >= 0) w_->rig.ecu.noise_m = opt_.noise_m;
    w_->lighting = sc_.lighting;
    w_->scenery = sc_.scenery;
    rng_seed_ = hash_combine(w_->seed, opt_.variation ? opt_.variation_seed + 1 : 0);
    check_rig();
    if (!build_roads()) return nullptr;
    if (!build_route()) return nullptr;
    if (opt_.variation) vary_environment();
    for (size_t i = 0; i < sc_.sites.size(); ++i) build_site(sc_.sites[i], static_cast<int>(i));
    for (const auto& p : sc_.distractors) place(p, default_road(p.road, p.line), -1, 0.0, 0.0);
    if (!diag_.empty()) return nullptr;
    make_objects();
    validate_objects();
    if (!diag_.empty()) return nullptr;
    if (opt_.variation) add_random_distractors();
    add_scenery();
    shade();
    build_ground();
    for (size_t i = 0; i < w_->objects.size(); ++i)
      w_->object_index.insert(static_cast<int>(i), w_->objects[i].center, w_->objects[i].radius);
    for (size_t i = 0; i < w_->ground.size(); ++i)
      w_->ground_index.insert(static_cast<int>(i), w_->ground[i].center, w_->ground[i].radius);
    return std::move(w_);
  }

 private:
  // -------------------------------------------------------------- rig sanity
  void check_rig() {
    const Rig& r = w_->rig;
    if (r.lidar.sensors.empty()) diag_.error(0, "rig: no LUX sensors");
    const double fov_h = 2 * std::atan(r.camera.width / (2 * r.camera.fx)) / kDegToRad;
    if (fov_h < 10 || fov_h > 150)
      diag_.error(0, "rig.camera: fx " + fmt(r.camera.fx, 0) + " px gives a " + fmt(fov_h, 0) +
                         " deg horizontal field of view (expected 10 .. 150 deg)");
  }

  // -------------------------------------------------------------- roads
  int find_road(const std::string& id) const {
    for (size_t i = 0; i < w_->roads.size(); ++i)
      if (w_->roads[i].spec.id == id) return static_cast<int>(i);
    return -1;
  }

  int default_road(const std::string& id, int line) {
    if (id.empty()) return route_road_;
    const int r = find_road(id);
    if (r < 0) {
      std::vector<std::string> ids;
      for (const auto& road : w_->roads) ids.push_back(road.spec.id);
      diag_.error(line, "unknown road '" + id + "'" + did_you_mean(id, ids));
      return -1;
    }
    return r;
  }

  bool build_roads() {
    for (const auto& spec : sc_.roads) {
      Road road;
      road.spec = spec;
      std::vector<PathPiece> pieces;
      for (const auto& s : spec.segments) pieces.push_back(PathPiece{s.length, s.curvature});
      Pose2 start{spec.start.x(), spec.start.y(), spec.yaw_deg * kDegToRad};
      if (!spec.branch_of.empty()) {
        const int parent = find_road(spec.branch_of);
        if (parent < 0) {
          diag_.error(spec.line, "road '" + spec.id + "': branch of unknown road '" + spec.branch_of +
                                     "' (roads must be listed after the road they branch from)");
          continue;
        }
        const Road& p = w_->roads[static_cast<size_t>(parent)];
        if (spec.branch_s < 0 || spec.branch_s > p.ref.length())
          diag_.error(spec.line, "road '" + spec.id + "': branch station " + fmt(spec.branch_s) +
                                     " m is outside road '" + p.spec.id + "' (0 .. " + fmt(p.ref.length()) + " m)");
        const bool right = spec.branch_side == "right";
        const double edge = right ? p.paved_right() : p.paved_left();
        const Pose2 at = p.ref.pose(spec.branch_s);
        const Vec2 o = p.ref.point(spec.branch_s, edge);
        start = Pose2{o.x(), o.y(), at.yaw + (right ? -M_PI / 2 : M_PI / 2)};
      }
      road.ref = Path(start, pieces);
      w_->roads.push_back(road);
    }
    return !w_->roads.empty() && diag_.empty();
  }

  // -------------------------------------------------------------- route
  bool build_route() {
    const RouteSpec& rs = sc_.route;
    route_road_ = rs.road.empty() ? 0 : find_road(rs.road);
    if (route_road_ < 0) {
      std::vector<std::string> ids;
      for (const auto& r : w_->roads) ids.push_back(r.spec.id);
      diag_.error(rs.line, "route: unknown road '" + rs.road + "'" + did_you_mean(rs.road, ids));
      return false;
    }
    const Road& road = w_->roads[static_cast<size_t>(route_road_)];
    if (rs.speed.empty()) return false;  // reported by the parser
    const bool closed = road.ref.closed();
    if (rs.lane < 1 || rs.lane > road.spec.lanes_right) {
      diag_.error(rs.line, "route.lane " + std::to_string(rs.lane) + ": road '" + road.spec.id + "' has " +
                               std::to_string(road.spec.lanes_right) + " lane(s) in its direction (1 = rightmost)");
      return false;
    }
    const double len = road.ref.length();
    const double to = rs.to ? *rs.to : len;
    bool ok = true;
    if (rs.from < 0 || rs.from > len) {
      diag_.error(rs.line, "route leaves the road: from = " + fmt(rs.from) + " m but road '" + road.spec.id +
                               "' spans 0 .. " + fmt(len) + " m");
      ok = false;
    }
    if (to > len + 1e-6) {
      diag_.error(rs.line, "route leaves the road: to = " + fmt(to) + " m but road '" + road.spec.id + "' ends at " +
                               fmt(len) + " m");
      ok = false;
    }
    if (to <= rs.from && !(closed && !rs.to)) {
      diag_.error(rs.line, "route: 'to' (" + fmt(to) + ") must be greater than 'from' (" + fmt(rs.from) + ")");
      ok = false;
    }
    if (rs.laps > 1 && !closed) {
      diag_.error(rs.line, "route.laps: " + std::to_string(rs.laps) + " laps need a closed road (road '" +
                               road.spec.id + "' does not end where it starts)");
      ok = false;
    }
    if (!ok) return false;

    Route& route = w_->route;
    route.road = route_road_;
    route.lane = rs.lane;
    route.lateral = road.lane_center(rs.lane);
    route.loop = closed;
    // The local frame's origin is the ego's start: shift every road so the start is (0, 0).
    const Vec2 p0 = road.ref.point(rs.from, route.lateral);
    w_->scenario_offset = p0;
    for (auto& r : w_->roads) {
      Pose2 s = r.ref.start();
      s.x -= p0.x();
      s.y -= p0.y();
      r.ref = Path(s, r.ref.pieces());
    }
    const Road& moved = w_->roads[static_cast<size_t>(route_road_)];
    route.lane_path = moved.ref.offset(route.lateral);
    route.start_u = moved.ref.offset_station(rs.from, route.lateral);
    const double lap = route.lane_path.length();
    if (closed && !rs.to)
      route.distance = rs.laps * lap;
    else
      route.distance = (rs.laps - 1) * lap + moved.ref.offset_station(to, route.lateral) - route.start_u;
    if (opt_.speed_kmh > 0) {
      route.speed = {{0.0, opt_.speed_kmh * kKmhToMs}};
    } else {
      for (const auto& k : rs.speed)
        route.speed.emplace_back(moved.ref.offset_station(k.s, route.lateral), k.kmh * kKmhToMs);
    }
    return true;
  }

  // -------------------------------------------------------------- placements
  Pose2 road_pose(const Road& road, double s, double d, double yaw_deg = 0.0) const {
    const Pose2 p = road.ref.pose(s);
    const Vec2 q = road.ref.point(s, d);
    return Pose2{q.x(), q.y(), p.yaw + yaw_deg * kDegToRad};
  }

  static double default_spacing(ObjectKind k) {
    switch (k) {
      case ObjectKind::kPanelPassLeft:
      case ObjectKind::kPanelPassRight: return 10.0;
      case ObjectKind::kTrafficCone: return 3.0;
      case ObjectKind::kPost: return 2.0;
      case ObjectKind::kBin: return 4.0;
      case ObjectKind::kParkedCar: return 6.5;
      case ObjectKind::kPole: return 25.0;
      case ObjectKind::kTree: return 12.0;
      case ObjectKind::kBuilding: return 20.0;
      default: return 5.0;
    }
  }

  // Number and length of barrier elements filling a row continuously (RSA: 1.6-2.0 m elements).
  bool barrier_elements(double row, int line, int* n, double* element) {
    constexpr double kGap = 0.05, kMin = 1.6, kMax = 2.0;
    if (row < kMin - 1e-6) {
      diag_.error(line, "barrier row of " + fmt(row, 2) + " m is shorter than one barrier element (1.6 m)");
      return false;
    }
    *n = std::max(1, static_cast<int>(std::ceil(row / (kMax + kGap) - 1e-9)));
    *element = row / *n - kGap;
    if (*element < kMin) {
      *n = std::max(1, static_cast<int>(std::floor(row / (kMin + kGap))));
      *element = std::min(kMax, row / *n - kGap);
    }
    return true;
  }

  void add(ObjectKind kind, const Pose2& pose, ObjectShape shape, int line, int site, int group = 0, bool row = false) {
    Request r;
    r.kind = kind;
    r.pose = pose;
    r.shape = std::move(shape);
    r.line = line;
    r.site = site;
    r.group = group;
    r.row_element = row;
    requests_.push_back(std::move(r));
    jitter_.push_back({site_jitter_m_, site_jitter_yaw_});
  }

  // Row along the road at offset d from station a to b.
  void row_along(const Road& road, ObjectKind kind, double a, double b, double d, std::optional<double> spacing,
                 const ObjectShape& shape, double yaw_deg, int line, int site) {
    const Path lane = road.ref.offset(d);
    const double ua = road.ref.offset_station(a, d), ub = road.ref.offset_station(b, d);
    const double len = ub - ua;
    if (kind == ObjectKind::kWall || (kind == ObjectKind::kBarrier && !spacing)) {
      int n;
      double e;
      const int group = ++groups_;
      if (kind == ObjectKind::kWall) {
        n = std::max(1, static_cast<int>(std::ceil(len / 4.0)));
        e = len / n;
      } else if (!barrier_elements(len, line, &n, &e)) {
        return;
      }
      for (int i = 0; i < n; ++i) {
        const double u = ua + (i + 0.5) * len / n;
        Pose2 p = lane.pose(u);
        p.yaw += yaw_deg * kDegToRad;
        ObjectShape sh = shape;
        sh.length = e;
        add(kind, p, sh, line, site, kind == ObjectKind::kWall ? group : 0, true);
      }
      return;
    }
    const double sp = spacing ? *spacing : default_spacing(kind);
    const int n = std::max(0, static_cast<int>(std::round(len / sp)));
    for (int i = 0; i <= n; ++i) {
      const double u = n == 0 ? ua : ua + len * i / n;
      Pose2 p = lane.pose(u);
      p.yaw += yaw_deg * kDegToRad;
      add(kind, p, shape, line, site);
    }
  }

  // Straight row between two road points (s, d). Barriers and walls run along the row; other
  // objects keep facing along the road.
  void row_between(const Road& road, ObjectKind kind, Vec2 a_sd, Vec2 b_sd, std::optional<double> spacing,
                   const ObjectShape& shape, double yaw_deg, int line, int site, bool skip_first = false) {
    const Vec2 a = road.ref.point(a_sd.x(), a_sd.y()), b = road.ref.point(b_sd.x(), b_sd.y());
    const double len = (b - a).norm();
    if (len < 1e-6) {
      diag_.error(line, "row 'between' two identical points");
      return;
    }
    const Vec2 dir = (b - a) / len;
    const double yaw_row = std::atan2(dir.y(), dir.x());
    if (kind == ObjectKind::kWall || (kind == ObjectKind::kBarrier && !spacing)) {
      int n;
      double e;
      const int group = ++groups_;
      if (kind == ObjectKind::kWall) {
        n = std::max(1, static_cast<int>(std::ceil(len / 4.0)));
        e = len / n;
      } else if (!barrier_elements(len, line, &n, &e)) {
        return;
      }
      for (int i = 0; i < n; ++i) {
        const Vec2 c = a + dir * ((i + 0.5) * len / n);
        ObjectShape sh = shape;
        sh.length = e;
        add(kind, Pose2{c.x(), c.y(), yaw_row + yaw_deg * kDegToRad}, sh, line, site,
            kind == ObjectKind::kWall ? group : 0, true);
      }
      return;
    }
    const double sp = spacing ? *spacing : default_spacing(kind);
    const int n = std::max(0, static_cast<int>(std::round(len / sp)));
    for (int i = skip_first ? 1 : 0; i <= n; ++i) {
      const double t = n == 0 ? 0.0 : static_cast<double>(i) / n;
      const Vec2 sd = a_sd + t * (b_sd - a_sd);
      add(kind, road_pose(road, sd.x(), sd.y(), yaw_deg), shape, line, site);
    }
  }

  void place(const PlacementSpec& p, int road_index, int site, double jitter_m, double jitter_yaw) {
    if (road_index < 0) return;
    site_jitter_m_ = jitter_m;
    site_jitter_yaw_ = jitter_yaw;
    const Road& road = w_->roads[static_cast<size_t>(road_index)];
    const ObjectKind kind = object_kind_from_name(p.cls);
    ObjectShape shape;
    shape.length = p.length;
    shape.width = p.width;
    shape.height = p.height;
    shape.light = p.light;
    shape.color = p.color;
    if (p.xy) {
      const Vec2 q = *p.xy - w_->scenario_offset;
      add(kind, Pose2{q.x(), q.y(), p.yaw_deg * kDegToRad}, shape, p.line, site);
    } else if (p.from) {
      row_along(road, kind, *p.from, *p.to, p.d, p.spacing, shape, p.yaw_deg, p.line, site);
    } else if (p.between) {
      row_between(road, kind, (*p.between)[0], (*p.between)[1], p.spacing, shape, p.yaw_deg, p.line, site);
    } else {
      add(kind, road_pose(road, p.s, p.d, p.yaw_deg), shape, p.line, site);
    }
  }

  // -------------------------------------------------------------- site generators
  void build_site(const SiteSpec& s, int index) {
    Site site;
    site.index = index;
    site.id = static_cast<std::uint32_t>(index + 1);
    site.name = s.name;
    site.type = s.type;
    site.line = s.line;
    w_->sites.push_back(site);
    const int road_index = default_road(s.road, s.line);
    if (road_index < 0) return;
    const Road& road = w_->roads[static_cast<size_t>(road_index)];
    site_jitter_m_ = s.jitter_m;
    site_jitter_yaw_ = s.jitter_yaw_deg;
    const std::string what = "site '" + s.name + "'";
    if (!s.generator.empty()) {
      const double end = s.from + s.length;
      if (s.from < 0 || (s.generator != "road_block" && end > road.ref.length() + 1e-6) ||
          s.from > road.ref.length())
        diag_.error(s.line, what + ": stations " + fmt(s.from) + " .. " + fmt(end) + " m are outside road '" +
                                road.spec.id + "' (0 .. " + fmt(road.ref.length()) + " m)");
      else if (s.generator == "lane_closure" || s.generator == "cone_closure" || s.generator == "shoulder_closure")
        closure(s, road, index);
      else if (s.generator == "excavation")
        excavation(s, road, index, s.from, s.from + s.length, (*s.lateral)[0], (*s.lateral)[1], s.enclosure_sides);
      else if (s.generator == "road_block")
        road_block(s, road, index);
    }
    for (const auto& p : s.objects) {
      place(p, p.road.empty() ? road_index : default_road(p.road, p.line), index, s.jitter_m, s.jitter_yaw_deg);
    }
  }

  void closure(const SiteSpec& s, const Road& road, int site) {
    const std::string what = "site '" + s.name + "'";
    const double w = road.spec.lane_width;
    const int nr = road.spec.lanes_right;
    const bool cones = s.generator == "cone_closure";
    const bool shoulder = s.generator == "shoulder_closure";
    std::string element = s.element.empty() ? (cones ? "cone" : "panel") : s.element;
    if (cones && element != "cone") diag_.error(s.line, what + ": a cone_closure uses cones (element: cone)");
    if (cones && s.length > 50.0)
      diag_.error(s.line, what + ": cones only mark short temporary sites (RSA); " + fmt(s.length) +
                              " m is too long for a cone_closure (at most 50 m; use panels or barriers)");
    if (element == "cone" && !cones && s.length > 50.0)
      diag_.error(s.line, what + ": cones only mark short temporary sites (RSA); use panels or barriers for " +
                              fmt(s.length) + " m");
    double d_line, d_edge;
    bool pass_left;
    if (shoulder) {
      if (road.spec.shoulder_right <= 0.5) {
        diag_.error(s.line, what + ": road '" + road.spec.id + "' has no right shoulder to close");
        return;
      }
      d_line = road.lanes_right_edge() - s.offset;
      d_edge = road.paved_right() + 0.3;
      pass_left = true;
    } else {
      if (s.lanes > nr) {
        diag_.error(s.line, what + ": closes " + std::to_string(s.lanes) + " lane(s) but road '" + road.spec.id +
                                "' has " + std::to_string(nr) + " in its direction");
        return;
      }
      if (s.side == "right") {
        d_line = -(nr - s.lanes) * w - s.offset;
        d_edge = road.lanes_right_edge() + 0.3;
        pass_left = true;
      } else {
        d_line = -s.lanes * w + s.offset;
        d_edge = -0.3;
        pass_left = false;
      }
    }
    const ObjectKind panel = pass_left ? ObjectKind::kPanelPassLeft : ObjectKind::kPanelPassRight;
    const ObjectKind kind = element == "barrier" ? ObjectKind::kBarrier : element == "cone" ? ObjectKind::kTrafficCone : panel;
    ObjectShape shape;
    shape.light = s.lights && is_panel_kind(kind);
    const double spacing = s.spacing > 0 ? s.spacing : default_spacing(kind);
    const double a = s.from, b = s.from + s.length;
    const double taper = std::min(s.taper, s.length * 0.5), end_taper = std::min(s.end_taper, s.length * 0.5);
    const double la = a + taper, lb = b - end_taper;
    // Taper: lateral step between consecutive elements at most 1 m and longitudinal step at most
    // the line's spacing (RSA).
    auto taper_row = [&](double s0, double d0, double s1, double d1, bool skip_first) {
      if (kind == ObjectKind::kBarrier) {
        row_between(road, kind, Vec2(s0, d0), Vec2(s1, d1), std::nullopt, shape, 0.0, s.line, site);
        return;
      }
      const int n = std::max({1, static_cast<int>(std::ceil(std::abs(d1 - d0) / 1.0 - 1e-9)),
                              static_cast<int>(std::ceil(std::abs(s1 - s0) / spacing - 1e-9))});
      for (int i = skip_first ? 1 : 0; i <= n; ++i) {
        const double t = static_cast<double>(i) / n;
        add(kind, road_pose(road, s0 + t * (s1 - s0), d0 + t * (d1 - d0)), shape, s.line, site);
      }
    };
    const bool barrier_line = kind == ObjectKind::kBarrier;
    if (taper > 0.5) taper_row(a, d_edge, la, d_line, false);
    if (barrier_line) {
      // Continuous row; leave a small gap after a diagonal taper row.
      const double start = taper > 0.5 ? la + 0.3 : la;
      const double stop = end_taper > 0.5 ? lb - 0.3 : lb;
      if (stop - start >= 1.6) row_along(road, kind, start, stop, d_line, std::nullopt, shape, 0.0, s.line, site);
    } else {
      const double len = lb - la;
      const int n = std::max(1, static_cast<int>(std::round(len / spacing)));
      for (int i = taper > 0.5 ? 1 : 0; i <= n; ++i)
        add(kind, road_pose(road, la + len * i / n, d_line), shape, s.line, site);
    }
    if (end_taper > 0.5) taper_row(lb, d_line, b, d_edge, !barrier_line);
    if (s.end_row == "barrier") {
      const double at = (end_taper > 0.5 ? b : lb) + 0.6;
      row_between(road, ObjectKind::kBarrier, Vec2(at, d_line), Vec2(at, d_edge), std::nullopt, ObjectShape{}, 0.0,
                  s.line, site);
    }
    if (s.work_area == "barrier") {
      const double inner = pass_left ? d_line - 1.0 : d_line + 1.0;  // RSA: lateral spacing <= 1 m
      const double outer = pass_left ? d_edge - 0.1 : d_edge + 0.1;
      const double s0 = la + 3.0, s1 = lb - 3.0;
      if (s1 - s0 < 4.0 || std::abs(outer - inner) < 1.7) {
        diag_.error(s.line, what + ": no room for a barrier work area inside the closure");
      } else {
        excavation(s, road, site, s0, s1, std::min(inner, outer), std::max(inner, outer), {"front", "back", "left", "right"});
      }
    }
  }

  // Barrier enclosure of the rectangle [s0, s1] x [d0, d1] (road frame).
  void excavation(const SiteSpec& s, const Road& road, int site, double s0, double s1, double d0, double d1,
                  const std::vector<std::string>& sides) {
    auto has = [&](const char* n) { return std::find(sides.begin(), sides.end(), n) != sides.end(); };
    constexpr double kInset = 0.03;  // side rows start 3 cm behind the cross rows' boards: corners closed
    if (has("front")) row_between(road, ObjectKind::kBarrier, Vec2(s0, d0), Vec2(s0, d1), std::nullopt, {}, 0.0, s.line, site);
    if (has("back")) row_between(road, ObjectKind::kBarrier, Vec2(s1, d0), Vec2(s1, d1), std::nullopt, {}, 0.0, s.line, site);
    const double a = s0 + (has("front") ? kInset : 0.0), b = s1 - (has("back") ? kInset : 0.0);
    if (has("right")) row_along(road, ObjectKind::kBarrier, a, b, d0, std::nullopt, {}, 0.0, s.line, site);
    if (has("left")) row_along(road, ObjectKind::kBarrier, a, b, d1, std::nullopt, {}, 0.0, s.line, site);
  }

  void road_block(const SiteSpec& s, const Road& road, int site) {
    double d0 = road.lanes_right_edge() + 0.2, d1 = road.lanes_left_edge() - 0.2;
    if (s.lateral) {
      d0 = (*s.lateral)[0];
      d1 = (*s.lateral)[1];
    }
    row_between(road, ObjectKind::kBarrier, Vec2(s.from, d0), Vec2(s.from, d1), std::nullopt, {}, 0.0, s.line, site);
  }

  // -------------------------------------------------------------- objects
  void make_objects() {
    Rng rng(rng_seed_, Stream::kWorld, 1);
    for (size_t i = 0; i < requests_.size(); ++i) {
      Request& r = requests_[i];
      double jm = jitter_[i].first, jy = jitter_[i].second;
      if (opt_.variation && is_roadwork_kind(r.kind)) { jm *= 1.5; jy *= 1.5; }
      const double along = rng.normal(), across = rng.normal(), turn = rng.normal();
      if (is_roadwork_kind(r.kind) && r.site >= 0) {
        const Vec2 h = r.pose.heading(), n(-h.y(), h.x());
        if (r.row_element) {
          // Clamped rows stay neat: at most 1 cm sideways and 0.2 deg, less than the 3 cm
          // joints at enclosure corners.
          r.pose.x += n.x() * std::clamp(across * jm * 0.3, -0.01, 0.01);
          r.pose.y += n.y() * std::clamp(across * jm * 0.3, -0.01, 0.01);
          r.pose.yaw += std::clamp(turn * jy * 0.1, -0.2, 0.2) * kDegToRad;
        } else {
          const Vec2 off = n * (across * jm) + h * (along * jm);
          r.pose.x += off.x();
          r.pose.y += off.y();
          r.pose.yaw += turn * jy * kDegToRad;
        }
      }
      add_object(r);
    }
  }

  void add_object(const Request& r) {
    WorldObject o;
    o.id = static_cast<std::uint32_t>(w_->objects.size() + 1);
    o.kind = r.kind;
    o.class_id = object_class_id(r.kind);
    o.site = r.site;
    o.line = r.line;
    o.group = r.group;
    o.pose = r.pose;
    // The pieces of one wall share their look.
    const std::uint64_t variant = o.group ? hash_combine(rng_seed_, 1000000 + static_cast<std::uint64_t>(o.group)) : hash_combine(rng_seed_, o.id);
    // Randomised devices: their own look per object and drive, from a stream nothing else draws on.
    if (opt_.randomise.materials && is_roadwork_kind(r.kind))
      o.appearance = draw_device_appearance(hash_combine(hash_combine(w_->seed, opt_.variation_seed), o.id));
    o.model = build_object_model(r.kind, r.pose, r.shape, variant, o.appearance ? &*o.appearance : nullptr);
    bound(o);
    if (o.site >= 0) w_->sites[static_cast<size_t>(o.site)].object_ids.push_back(o.id);
    w_->objects.push_back(std::move(o));
  }

  static void bound(WorldObject& o) {
    Vec2 lo(1e18, 1e18), hi(-1e18, -1e18);
    auto grow = [&](const Vec2& p) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); };
    for (const auto& s : o.model.solids)
      for (const auto& p : s.footprint) grow(p);
    for (const auto& f : o.model.faces)
      for (const auto& p : f.points) grow(p.head<2>());
    if (lo.x() > hi.x()) lo = hi = o.pose.position();
    o.center = 0.5 * (lo + hi);
    o.radius = 0.5 * (hi - lo).norm() + 1e-3;
  }

  std::string where(const Vec2& p) const {
    const Road& road = w_->roads[static_cast<size_t>(route_road_)];
    double s, d;
    road.ref.project(p, &s, &d);
    return "s=" + fmt(s) + " m, d=" + fmt(d, 2) + " m on road '" + road.spec.id + "'";
  }

  std::string label(const WorldObject& o) const {
    std::string out = object_kind_name(o.kind);
    if (o.site >= 0) out += " of site '" + w_->sites[static_cast<size_t>(o.site)].name + "'";
    return out;
  }

  void validate_objects() {
    // Dimensions where RSA or plausibility fixes them.
    for (const auto& o : w_->objects) {
      if (o.kind == ObjectKind::kBarrier && (o.model.length < 1.55 || o.model.length > 2.05))
        diag_.error(o.line, "barrier element of " + fmt(o.model.length, 2) + " m: barrier elements are 1.6 .. 2.0 m long");
      if (is_panel_kind(o.kind) && (o.model.height < 0.9 || o.model.height > 1.7))
        diag_.error(o.line, "vertical panel of " + fmt(o.model.height, 2) + " m height: expected 1.0 .. 1.3 m (+0.3 m light)");
      if (o.kind == ObjectKind::kTrafficCone && (o.model.height < 0.3 || o.model.height > 1.0))
        diag_.error(o.line, "traffic cone of " + fmt(o.model.height, 2) + " m height: expected 0.3 .. 1.0 m");
    }
    // On the road surface (carriageway, shoulders, sidewalks, verges of some road). A row of
    // objects from one line is reported once, with its first offending place and a count.
    struct Offence {
      int count = 0;
      std::string first;
    };
    std::map<std::pair<int, std::string>, Offence> off_road;
    for (const auto& o : w_->objects) {
      bool off = false;
      double beyond = 0.0;
      Vec2 worst_p = o.pose.position();
      for (const auto& p : o.model.footprint) {
        bool on = false;
        double nearest = 1e18, excess = 0.0;
        for (const auto& road : w_->roads) {
          double d;
          if (road.on_surface(p, 0.05, &d)) { on = true; break; }
          double s;
          const double dist = std::sqrt(road.ref.project(p, &s, &d));
          if (dist < nearest) { nearest = dist; excess = std::max({d - road.outer_left(), road.outer_right() - d, 0.0}); }
        }
        if (!on && (!off || excess > beyond)) { off = true; beyond = excess; worst_p = p; }
      }
      if (!off) continue;
      Offence& f = off_road[{o.line, label(o)}];
      if (f.count++ == 0)
        f.first = where(worst_p) + " (" + (beyond > 0.0 ? fmt(beyond, 2) + " m beyond the road's outer edge" : "past the road's end") + ")";
    }
    for (const auto& [key, f] : off_road)
      diag_.error(key.first, key.second + (f.count > 1 ? " (" + std::to_string(f.count) + " elements)" : "") +
                                 " is off the road surface at " + f.first +
                                 "; objects must stand on a carriageway, shoulder, sidewalk or verge");
    // Overlaps (touching is fine; elements of one wall may share corners on curves).
    SpatialIndex idx(10.0);
    for (size_t i = 0; i < w_->objects.size(); ++i) idx.insert(static_cast<int>(i), w_->objects[i].center, w_->objects[i].radius);
    std::vector<int> near;
    std::map<std::pair<int, int>, Offence> overlaps;
    for (size_t i = 0; i < w_->objects.size(); ++i) {
      const auto& a = w_->objects[i];
      idx.query(a.center, a.radius, &near);
      for (int j : near) {
        if (j <= static_cast<int>(i)) continue;
        const auto& b = w_->objects[static_cast<size_t>(j)];
        if (a.group != 0 && a.group == b.group) continue;
        if ((a.center - b.center).norm() > a.radius + b.radius) continue;
        const Polyline inter = geometry::convex_intersection(a.model.footprint, b.model.footprint);
        if (inter.size() >= 3 && geometry::area(inter) > 1e-4) {
          Offence& f = overlaps[{a.line, b.line}];
          if (f.count++ == 0)
            f.first = label(a) + " overlaps " + label(b) + " (line " + std::to_string(b.line) + ") at " + where(a.pose.position());
        }
      }
    }
    for (const auto& [key, f] : overlaps)
      diag_.error(key.first, f.first + (f.count > 1 ? " (and " + std::to_string(f.count - 1) + " more overlaps between these lines)" : ""));
    // The route must not drive through anything.
    const Route& route = w_->route;
    const VehicleRig& v = w_->rig.vehicle;
    const double drive = route.loop ? std::min(route.distance, route.lane_path.length()) : route.distance;
    std::vector<bool> hit(w_->objects.size(), false);
    std::map<int, Offence> blocked;
    for (double q = 0.0; q <= drive; q += 0.5) {
      const Pose2 p = route.pose(q);
      const double front = v.length - v.rear_overhang, half = v.width / 2 + 0.05;
      Polyline car{p.to_world(Vec2(-v.rear_overhang, -half)), p.to_world(Vec2(front, -half)),
                   p.to_world(Vec2(front, half)), p.to_world(Vec2(-v.rear_overhang, half))};
      idx.query(p.to_world(Vec2(front / 2, 0)), v.length, &near);
      for (int j : near) {
        if (hit[static_cast<size_t>(j)]) continue;
        const auto& o = w_->objects[static_cast<size_t>(j)];
        const Polyline inter = geometry::convex_intersection(car, o.model.footprint);
        if (inter.size() >= 3 && geometry::area(inter) > 1e-5) {
          hit[static_cast<size_t>(j)] = true;
          Offence& f = blocked[o.line];
          if (f.count++ == 0) f.first = label(o) + " at " + where(o.pose.position());
        }
      }
    }
    for (const auto& [line, f] : blocked)
      diag_.error(line, "route (line " + std::to_string(sc_.route.line) + ") passes through " + f.first +
                            (f.count > 1 ? " and " + std::to_string(f.count - 1) + " more object(s) of this line" : "") +
                            "; move the objects or the route lane");
  }

  // -------------------------------------------------------------- environment
  void vary_environment() {
    Rng rng(rng_seed_, Stream::kDataset, 7);
    auto& l = w_->lighting;
    l.brightness = rng.uniform(0.6, 1.3);
    l.variation = rng.uniform(0.0, 0.2);
    l.sun_azimuth_deg = rng.uniform(0, 360);
    l.sun_elevation_deg = rng.uniform(8, 65);
    l.noise = rng.uniform(1.0, 7.0);
    l.hue_shift = rng.uniform(-0.6, 0.6);
    const double sky = rng.uniform();
    const auto& w = opt_.sky_weights;
    const double total = w[0] + w[1] + w[2];
    l.sky = sky < w[0] / total ? "clear" : sky < (w[0] + w[1]) / total ? "overcast" : "dusk";
    if (w_->scenery.style == "none" || rng.chance(0.3)) {
      static const char* styles[] = {"urban", "suburban", "rural", "motorway"};
      w_->scenery.style = styles[rng.below(4)];
    }
    w_->scenery.density = rng.uniform(0.4, 1.6);
  }

  bool clear_of_everything(const Polyline& fp, double margin) const {
    for (const auto& p : fp)
      for (const auto& road : w_->roads)
        if (road.on_surface(p, -margin)) return false;
    Vec2 c(0, 0);
    for (const auto& p : fp) c += p;
    c /= static_cast<double>(fp.size());
    double r = 0;
    for (const auto& p : fp) r = std::max(r, (p - c).norm());
    for (const auto& o : w_->objects) {
      if ((o.center - c).norm() > o.radius + r + margin) continue;
      const Polyline inter = geometry::convex_intersection(fp, o.model.footprint);
      if (inter.size() >= 3) return false;
    }
    return true;
  }

  bool free_on_surface(const Polyline& fp) const {
    Vec2 c(0, 0);
    for (const auto& p : fp) c += p;
    c /= static_cast<double>(fp.size());
    double r = 0;
    for (const auto& p : fp) r = std::max(r, (p - c).norm());
    for (const auto& o : w_->objects) {
      if ((o.center - c).norm() > o.radius + r + 0.3) continue;
      const Polyline inter = geometry::convex_intersection(fp, o.model.footprint);
      if (inter.size() >= 3) return false;
    }
    // Not in the ego's lane corridor.
    const Route& route = w_->route;
    double s, d;
    route.lane_path.project(c, &s, &d);
    if (std::abs(d) < w_->roads[static_cast<size_t>(route.road)].spec.lane_width * 0.5 + r + 0.3) return false;
    return true;
  }

  // Dataset mode: red/white and orange look-alikes and cars on sidewalks and verges.
  void add_random_distractors() {
    Rng rng(rng_seed_, Stream::kDataset, 11);
    const Road& road = w_->roads[static_cast<size_t>(w_->route.road)];
    const double len = road.ref.length();
    const int n = static_cast<int>(len / 25.0 * rng.uniform(0.3, 1.5));
    for (int i = 0; i < n; ++i) {
      static const ObjectKind kinds[] = {ObjectKind::kPost, ObjectKind::kBin, ObjectKind::kParkedCar, ObjectKind::kPole,
                                         ObjectKind::kPost, ObjectKind::kBin};
      const ObjectKind k = kinds[rng.below(6)];
      const bool right = rng.chance(0.6);
      const double edge = right ? road.paved_right() : road.paved_left();
      const double room = right ? road.spec.sidewalk_right + road.spec.verge_right : road.spec.sidewalk_left + road.spec.verge_left;
      double d;
      if (k == ObjectKind::kParkedCar) {
        d = right ? road.lanes_right_edge() + 1.1 : road.lanes_left_edge() - 1.1;  // parked at the kerb
        if (rng.chance(0.5) && room > 2.5) d = right ? edge - 1.2 : edge + 1.2;
      } else {
        if (room < 0.6) continue;
        d = right ? edge - rng.uniform(0.3, room - 0.3) : edge + rng.uniform(0.3, room - 0.3);
      }
      const double s = rng.uniform(0, len);
      Request r;
      r.kind = k;
      r.pose = road_pose(road, s, d, rng.uniform(-10, 10));
      const ObjectModel m = build_object_model(k, r.pose, {}, hash_combine(rng_seed_, 100000 + i));
      bool on = true;
      for (const auto& p : m.footprint) on = on && road.on_surface(p, 0.0);
      if (!on || !free_on_surface(m.footprint)) continue;
      add_object(r);
    }
  }

  void add_scenery() {
    const std::string& style = w_->scenery.style;
    if (style == "none") return;
    Rng rng(rng_seed_, Stream::kWorld, 2);
    const double density = w_->scenery.density;
    const bool urban = style == "urban", suburban = style == "suburban";
    for (const auto& road : w_->roads) {
      const double len = road.ref.length();
      for (int side = 0; side < 2; ++side) {
        const bool right = side == 0;
        const double edge = right ? road.outer_right() : road.outer_left();
        const double sign = right ? -1.0 : 1.0;
        // Buildings.
        double s = rng.uniform(0, 10);
        while (s < len && (urban || suburban || rng.chance(0.5))) {
          const double l = urban ? rng.uniform(12, 30) : suburban ? rng.uniform(8, 13) : rng.uniform(8, 20);
          const double depth = urban ? rng.uniform(10, 16) : rng.uniform(8, 12);
          const double h = urban ? rng.uniform(9, 22) : suburban ? rng.uniform(5, 9) : rng.uniform(4, 8);
          const double setback = urban ? rng.uniform(0.5, 3) : suburban ? rng.uniform(5, 10) : rng.uniform(15, 60);
          const double sc = s + l / 2;
          if (sc < len && (rng.uniform() < std::min(1.0, density * (urban ? 0.95 : 0.6)))) {
            const double d = edge + sign * (setback + depth / 2);
            Request r;
            r.kind = ObjectKind::kBuilding;
            r.pose = road_pose(road, sc, d);
            r.shape.length = l;
            r.shape.width = depth;
            r.shape.height = h;
            try_scenery(r, 0.5);
          }
          s += l + (urban ? rng.uniform(0, 6) : rng.uniform(4, 25));
        }
        // Trees on the verge or beyond.
        const double verge = right ? road.spec.verge_right : road.spec.verge_left;
        const double step = (urban ? 14.0 : 9.0) / std::max(0.2, density);
        for (double st = rng.uniform(0, step); st < len; st += step * rng.uniform(0.6, 1.4)) {
          double d;
          if (verge >= 2.5 && rng.chance(0.6))
            d = edge - sign * verge * 0.5;
          else
            d = edge + sign * rng.uniform(urban ? 0.5 : 2.0, urban ? 3.0 : 25.0);
          Request r;
          r.kind = ObjectKind::kTree;
          r.pose = road_pose(road, st, d);
          r.shape.height = rng.uniform(5, 11);
          r.shape.width = rng.uniform(2.5, 5.0);
          try_scenery(r, 0.2);
        }
      }
    }
  }

  void try_scenery(Request r, double margin) {
    const ObjectModel m = build_object_model(r.kind, r.pose, r.shape, hash_combine(rng_seed_, 500000 + w_->objects.size()));
    // Scenery stays off every road surface except a tree's crown hanging over a verge.
    Polyline base = r.kind == ObjectKind::kTree ? m.solids.front().footprint : m.footprint;
    if (r.kind == ObjectKind::kTree) {
      for (const auto& p : base) {
        for (const auto& road : w_->roads) {
          double d;
          const bool on = road.on_surface(p, 0.0, &d);
          if (on && d <= road.paved_left() + road.spec.sidewalk_left && d >= road.paved_right() - road.spec.sidewalk_right)
            return;  // trunk on a carriageway or sidewalk
        }
      }
      // The crown must not hang over the route corridor.
      double s, d;
      w_->route.lane_path.project(r.pose.position(), &s, &d);
      if (std::abs(d) < 2.0 + r.shape.width / 2) return;
      for (const auto& o : w_->objects) {
        if ((o.center - r.pose.position()).norm() > o.radius + r.shape.width / 2 + margin) continue;
        if (!o.scenery() || o.kind == ObjectKind::kBuilding) {
          const Polyline inter = geometry::convex_intersection(m.solids.back().footprint, o.model.footprint);
          if (inter.size() >= 3) return;
        }
      }
    } else if (!clear_of_everything(base, margin)) {
      return;
    }
    add_object(r);
  }

  // -------------------------------------------------------------- colours
  void shade() {
    const auto& l = w_->lighting;
    const double az = l.sun_azimuth_deg * kDegToRad, el = l.sun_elevation_deg * kDegToRad;
    w_->sun_direction = Vec3(std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el));
    double ambient = 0.58, diffuse = 0.50;
    if (l.sky == "overcast") { ambient = 0.82; diffuse = 0.16; }
    if (l.sky == "dusk") { ambient = 0.50; diffuse = 0.32; }
    ambient_ = ambient;
    diffuse_ = diffuse;
    const Vec3 sun = w_->sun_direction;
    for (auto& o : w_->objects)
      for (auto& f : o.model.faces) {
        const double c = f.normal.dot(sun);
        const double k = ambient + diffuse * (f.two_sided ? std::abs(c) : std::max(0.0, c));
        f.color = tint(scale(f.color, k));
        for (auto& d : f.decals) d.color = tint(scale(d.color, k));
      }
    if (l.sky == "clear") { w_->sky_top = {95, 140, 205}; w_->sky_horizon = {185, 205, 225}; }
    if (l.sky == "overcast") { w_->sky_top = {160, 166, 175}; w_->sky_horizon = {205, 208, 212}; }
    if (l.sky == "dusk") { w_->sky_top = {70, 85, 135}; w_->sky_horizon = {230, 165, 115}; }
    const std::string& st = w_->scenery.style;
    Rgb g = st == "urban" ? Rgb{118, 116, 108} : st == "suburban" ? Rgb{98, 112, 72} : Rgb{92, 114, 62};
    if (opt_.variation) g = scale(g, Rng(rng_seed_, Stream::kDataset, 13).uniform(0.8, 1.2));
    w_->ground_color = tint(scale(g, ambient + diffuse * std::max(0.0, sun.z())));
  }

  Rgb tint(Rgb c) const {
    const double h = w_->lighting.hue_shift;
    auto f = [](std::uint8_t v, double k) { return static_cast<std::uint8_t>(std::clamp(v * k, 0.0, 255.0)); };
    return Rgb{f(c.r, 1.0 + 0.12 * h), f(c.g, 1.0 + 0.02 * h), f(c.b, 1.0 - 0.12 * h)};
  }

  // -------------------------------------------------------------- ground
  void patch(const Road& road, double s0, double s1, double d0, double d1, Rgb c, int layer) {
    GroundPatch g;
    g.polygon = {road.ref.point(s0, d0), road.ref.point(s1, d0), road.ref.point(s1, d1), road.ref.point(s0, d1)};
    if (geometry::signed_area(g.polygon) < 0) std::reverse(g.polygon.begin(), g.polygon.end());
    g.color = c;
    g.layer = layer;
    Vec2 lo(1e18, 1e18), hi(-1e18, -1e18);
    for (const auto& p : g.polygon) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
    g.center = 0.5 * (lo + hi);
    g.radius = 0.5 * (hi - lo).norm() + 1e-3;
    w_->ground.push_back(std::move(g));
  }

  // Stations subdividing the road so that arcs stay within a few centimetres of their chords.
  static std::vector<double> stations(const Road& road, double max_step) {
    std::vector<double> out{0.0};
    double s0 = 0.0;
    for (const auto& p : road.ref.pieces()) {
      double step = max_step;
      if (std::abs(p.curvature) > 1e-9) step = std::min(max_step, std::sqrt(8.0 * 0.02 / std::abs(p.curvature)));
      const int n = std::max(1, static_cast<int>(std::ceil(p.length / step)));
      for (int i = 1; i <= n; ++i) out.push_back(s0 + p.length * i / n);
      s0 += p.length;
    }
    return out;
  }

  void build_ground() {
    Rng rng(rng_seed_, Stream::kWorld, 3);
    const double k = ambient_ + diffuse_ * std::max(0.0, w_->sun_direction.z());
    auto lit = [&](Rgb c) { return tint(scale(c, k)); };
    Rgb asphalt{92, 93, 96};
    if (opt_.variation) {
      const auto v = static_cast<std::uint8_t>(rng.uniform(70, 125));
      asphalt = Rgb{v, v, static_cast<std::uint8_t>(v + rng.uniform(0, 6))};
    }
    const bool urban_style = w_->scenery.style == "urban" || w_->scenery.style == "suburban";
    const Rgb verge_c = urban_style ? Rgb{105, 100, 88} : Rgb{88, 110, 58};
    const Rgb sidewalk_c{158, 155, 150}, curb_c{175, 175, 172};
    const Rgb shoulder_c = scale(asphalt, 1.08);
    const Rgb mark_c{225, 225, 220};
    for (const auto& road : w_->roads) {
      const auto& sp = road.spec;
      const std::vector<double> st = stations(road, 8.0);
      for (size_t i = 0; i + 1 < st.size(); ++i) {
        const double a = st[i], b = st[i + 1];
        for (int side = 0; side < 2; ++side) {
          const double sg = side == 0 ? -1.0 : 1.0;
          const double lanes = side == 0 ? road.lanes_right_edge() : road.lanes_left_edge();
          const double paved = side == 0 ? road.paved_right() : road.paved_left();
          const double walk = side == 0 ? sp.sidewalk_right : sp.sidewalk_left;
          const double outer = side == 0 ? road.outer_right() : road.outer_left();
          if (std::abs(outer - (paved + sg * walk)) > 1e-6) patch(road, a, b, paved + sg * walk, outer, lit(verge_c), 0);
          if (walk > 0) {
            patch(road, a, b, paved, paved + sg * walk, lit(sidewalk_c), 1);
            patch(road, a, b, paved, paved + sg * 0.15, lit(curb_c), 2);
          }
          if (std::abs(paved - lanes) > 1e-6) patch(road, a, b, lanes, paved, lit(shoulder_c), 3);
          if (std::abs(lanes) > 1e-6) patch(road, a, b, 0.0, lanes, lit(asphalt), 3);
        }
      }
      // Repair patches and manholes: texture for the detector, no geometry.
      const double len = road.ref.length();
      for (double s = rng.uniform(5, 30); s < len; s += rng.uniform(10, 45)) {
        const double d = rng.uniform(road.lanes_right_edge() + 0.5, std::max(road.lanes_right_edge() + 0.6, road.lanes_left_edge() - 0.5));
        if (rng.chance(0.3)) {
          patch(road, s, s + 0.6, d, d + 0.6, lit(scale(asphalt, 0.55)), 4);
        } else {
          const double l = rng.uniform(1.0, 5.0), wd = rng.uniform(0.5, 2.5);
          patch(road, s, std::min(len, s + l), d - wd / 2, d + wd / 2, lit(scale(asphalt, rng.uniform(0.8, 1.12))), 4);
        }
      }
      if (sp.marking == "none") continue;
      const bool motorway = sp.marking == "motorway";
      const double dash = motorway ? 6.0 : 3.0, gap = motorway ? 12.0 : 6.0;
      const double wline = motorway ? 0.15 : 0.12;
      auto solid = [&](double d, double width) {
        for (size_t i = 0; i + 1 < st.size(); ++i) patch(road, st[i], st[i + 1], d - width / 2, d + width / 2, lit(mark_c), 5);
      };
      auto dashed = [&](double d, double width) {
        for (double s = 1.0; s < len; s += dash + gap) {
          const double e = std::min(len, s + dash);
          for (double p = s; p < e - 1e-6; p += 2.0) patch(road, p, std::min(e, p + 2.0), d - width / 2, d + width / 2, lit(mark_c), 5);
        }
      };
      for (int i = 1; i < sp.lanes_right; ++i) dashed(-i * sp.lane_width, wline);
      for (int i = 1; i < sp.lanes_left; ++i) dashed(i * sp.lane_width, wline);
      if (sp.lanes_right > 0 && sp.lanes_left > 0) {
        if (motorway) { solid(-0.15, 0.15); solid(0.15, 0.15); }
        else dashed(0.0, wline);
      }
      if (motorway || sp.shoulder_right > 0.3) solid(road.lanes_right_edge() + (motorway ? 0.15 : 0.06), motorway ? 0.30 : 0.12);
      if (sp.lanes_left == 0 && (motorway || sp.shoulder_left > 0.3)) solid(-(motorway ? 0.15 : 0.06), motorway ? 0.15 : 0.12);
      if (sp.lanes_left > 0 && (motorway || sp.shoulder_left > 0.3)) solid(road.lanes_left_edge() - 0.1, 0.15);
    }
    std::stable_sort(w_->ground.begin(), w_->ground.end(), [](const GroundPatch& a, const GroundPatch& b) { return a.layer < b.layer; });
  }

  const Scenario& sc_;
  const BuildOptions& opt_;
  Diagnostics& diag_;
  std::unique_ptr<World> w_;
  std::uint64_t rng_seed_ = 0;
  int route_road_ = 0;
  int groups_ = 0;
  double site_jitter_m_ = 0.0, site_jitter_yaw_ = 0.0;
  double ambient_ = 0.6, diffuse_ = 0.5;
  std::vector<Request> requests_;
  std::vector<std::pair<double, double>> jitter_;
};

}  // namespace

std::unique_ptr<World> build_world(const Scenario& scenario, const BuildOptions& options, Diagnostics& diag) {
  if (!diag.empty()) return nullptr;
  return Builder(scenario, options, diag).build();
}

std::unique_ptr<World> load_world(const std::string& path, const BuildOptions& options, Diagnostics& diag) {
  Scenario sc = parse_scenario_file(path, diag);
  if (!diag.empty()) return nullptr;
  return build_world(sc, options, diag);
}

}  // namespace roadwork::sim
