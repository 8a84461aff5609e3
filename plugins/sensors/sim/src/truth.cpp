#include "roadwork_sim/truth.h"

#include <nlohmann/json.hpp>

#include <roadwork/geo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace roadwork::sim {

bool segment_crosses_interior(const Vec2& a, const Vec2& b, const Polyline& poly) {
  // Cyrus-Beck clipping against the polygon's half-planes (counter-clockwise): the segment enters
  // the interior iff a part of positive length survives.
  double t0 = 0.0, t1 = 1.0;
  const Vec2 d = b - a;
  const size_t n = poly.size();
  if (n < 3) return false;
  for (size_t i = 0; i < n; ++i) {
    const Vec2 e0 = poly[i], e1 = poly[(i + 1) % n];
    const Vec2 edge = e1 - e0;
    const double num = geometry::cross(edge, a - e0);  // > 0 inside
    const double den = geometry::cross(edge, d);
    if (std::abs(den) < 1e-15) {
      if (num <= 1e-12) return false;  // parallel and outside or on the edge
      continue;
    }
    const double t = -num / den;
    if (den > 0) t0 = std::max(t0, t);  // entering
    else t1 = std::min(t1, t);          // leaving
    if (t1 - t0 <= 1e-9) return false;
  }
  return (t1 - t0) * d.norm() > 1e-6;
}

namespace {

struct Viewpoint {
  Vec2 position;
  double yaw = 0.0;      // sensor direction, world
  double heading = 0.0;  // the car's
  Vec2 camera{0, 0};     // camera position at the same instant
  double camera_yaw = 0.0;
};

// What blocks a sight line: the footprint, with barrier and wall elements lengthened by 3.5 cm at
// each end so the 5 cm joints of a clamped row do not let a sight line through (a LUX beam is
// wider than the joint), while the neighbours' own corners stay outside.
Polyline occluder(const WorldObject& o) {
  if (o.kind != ObjectKind::kBarrier && o.kind != ObjectKind::kWall) return o.model.footprint;
  const Vec2 h = o.pose.heading();
  Polyline out;
  for (const auto& p : o.model.footprint) {
    const double along = (p - o.pose.position()).dot(h);
    out.push_back(p + h * (along >= 0 ? 0.035 : -0.035));
  }
  return geometry::convex_hull(out);
}

}  // namespace

GroundTruth compute_ground_truth(const World& world, const TruthOptions& opt) {
  GroundTruth gt;
  gt.route = world.route.polyline(1.0);
  // Viewpoints: the forward-looking LUX sensors at every path step.
  const auto& rig = world.rig;
  std::vector<const LuxSensor*> sensors;
  for (const auto& s : rig.lidar.sensors)
    if (std::abs(s.yaw_deg) <= opt.max_sensor_yaw_deg) sensors.push_back(&s);
  const double half_fov = 0.5 * rig.lidar.fov_deg * kDegToRad;
  const double max_bearing = opt.max_bearing_deg * kDegToRad;
  const double drive = world.route.loop ? std::min(world.route.distance, world.route.lane_path.length()) : world.route.distance;
  const auto& cam = rig.camera;
  const double camera_half_fov = std::atan(0.5 * cam.width / cam.fx) + std::max(0.0, opt.camera_margin_deg) * kDegToRad;
  std::vector<Viewpoint> views;
  for (double q = 0.0; q <= drive + 1e-9; q += opt.path_step_m) {
    const Pose2 p = world.route.pose(q);
    const Vec2 c = p.to_world(cam.position.head<2>());
    for (const auto* s : sensors)
      views.push_back(Viewpoint{p.to_world(s->position.head<2>()), p.yaw + s->yaw_deg * kDegToRad, p.yaw, c,
                                p.yaw + cam.yaw_deg * kDegToRad});
  }
  std::vector<Polyline> occluders;
  occluders.reserve(world.objects.size());
  for (const auto& o : world.objects) occluders.push_back(occluder(o));
  std::vector<int> near;
  for (const auto& site : world.sites) {
    SiteTruth st;
    st.site_id = site.id;
    st.name = site.name;
    st.type = site.type;
    st.object_ids = site.object_ids;
    Polyline all;
    Vec2 c(0, 0);
    for (auto id : site.object_ids) {
      const auto* o = world.object(id);
      all.insert(all.end(), o->model.footprint.begin(), o->model.footprint.end());
    }
    st.hull = geometry::convex_hull(all);
    if (all.empty()) {
      gt.sites.push_back(st);
      continue;
    }
    for (const auto& p : all) c += p;
    c /= static_cast<double>(all.size());
    double radius = 0;
    for (const auto& p : all) radius = std::max(radius, (p - c).norm());
    std::vector<const Viewpoint*> relevant;
    for (const auto& v : views)
      if ((v.position - c).norm() <= opt.view_range_m + radius) relevant.push_back(&v);
    for (auto id : site.object_ids) {
      const auto* o = world.object(id);
      for (const auto& vertex : o->model.footprint) {
        bool seen = false;
        for (const auto* v : relevant) {
          const Vec2 to = vertex - v->position;
          const double dist = to.norm();
          if (dist > opt.view_range_m || dist < 1e-6) continue;
          const double bearing = std::atan2(to.y(), to.x());
          if (std::abs(wrap_angle(bearing - v->yaw)) > half_fov) continue;
          if (std::abs(wrap_angle(bearing - v->heading)) > max_bearing) continue;
          if (opt.camera_margin_deg >= 0) {
            const Vec2 tc = vertex - v->camera;
            if (std::abs(wrap_angle(std::atan2(tc.y(), tc.x()) - v->camera_yaw)) > camera_half_fov) continue;
          }
          // The sight line stops 1 mm short of the vertex so its own footprint only blocks it
          // when the vertex lies on the far side.
          const Vec2 end = vertex - to / dist * 1e-3;
          world.objects_near(0.5 * (v->position + end), 0.5 * dist + 1.0, &near);
          bool blocked = false;
          for (int k : near) {
            const auto& b = world.objects[static_cast<size_t>(k)];
            if (b.model.footprint.size() < 3) continue;
            if (geometry::point_segment_distance(b.center, v->position, end) > b.radius) continue;
            const Polyline& occ = b.id == id ? b.model.footprint : occluders[static_cast<size_t>(k)];
            if (segment_crosses_interior(v->position, end, occ)) { blocked = true; break; }
          }
          if (!blocked) { seen = true; break; }
        }
        if (seen) st.visible_vertices.push_back(vertex);
      }
    }
    const Polyline& pts = st.visible_vertices;
    if (!pts.empty() && geometry::driving_frame(gt.route, pts, &st.path_point, &st.heading)) {
      st.reference = geometry::reference_points(pts, st.path_point, st.heading);
      Polyline ordered{st.reference.start};
      for (const auto& p : pts)
        if (p != st.reference.start) ordered.push_back(p);
      const auto m = geometry::measure_site(ordered);
      st.length_m = m.length;
      st.depth_m = m.depth;
    }
    gt.sites.push_back(st);
  }
  return gt;
}

namespace {

using nlohmann::json;

json point_json(const geo::LocalFrame& f, const Vec2& p) {
  const auto ll = f.to_lonlat(p);
  const auto u = f.to_utm(p);
  return json{{"lon", ll.lon}, {"lat", ll.lat}, {"easting", u.easting}, {"northing", u.northing}, {"x", p.x()}, {"y", p.y()}};
}

json ring_lonlat(const geo::LocalFrame& f, Polyline ring) {
  if (geometry::signed_area(ring) < 0) std::reverse(ring.begin(), ring.end());
  json out = json::array();
  for (const auto& p : ring) {
    const auto ll = f.to_lonlat(p);
    out.push_back({ll.lon, ll.lat});
  }
  if (!ring.empty()) out.push_back(out.front());
  return out;
}

json ring_utm(const geo::LocalFrame& f, Polyline ring) {
  if (geometry::signed_area(ring) < 0) std::reverse(ring.begin(), ring.end());
  json out = json::array();
  for (const auto& p : ring) {
    const auto u = f.to_utm(p);
    out.push_back({u.easting, u.northing});
  }
  if (!ring.empty()) out.push_back(out.front());
  return out;
}

}  // namespace

bool write_truth_geojson(const World& world, const GroundTruth& truth, const std::string& path, std::string* error) {
  const geo::LocalFrame frame(world.origin);
  json features = json::array();
  for (const auto& s : truth.sites) {
    if (s.hull.size() < 3) continue;
    json props{{"kind", "site"},
               {"site_id", s.site_id},
               {"name", s.name},
               {"site_type", s.type},
               {"utm_zone", frame.utm_zone_name()},
               {"epsg", frame.utm_epsg()},
               {"coordinates_utm", json::array({ring_utm(frame, s.hull)})},
               {"start", point_json(frame, s.reference.start)},
               {"end", point_json(frame, s.reference.end)},
               {"far_corner", point_json(frame, s.reference.far_corner)},
               {"length_m", s.length_m},
               {"depth_m", s.depth_m},
               {"visible_vertex_count", s.visible_vertices.size()},
               {"object_ids", s.object_ids}};
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "Polygon"}, {"coordinates", json::array({ring_lonlat(frame, s.hull)})}}},
                        {"properties", props}});
  }
  for (const auto& o : world.objects) {
    if (o.scenery() || o.model.footprint.size() < 3) continue;
    json props{{"kind", "object"},
               {"object_id", o.id},
               {"class", object_kind_name(o.kind)},
               {"class_id", o.class_id},
               {"site_id", o.site >= 0 ? json(world.sites[static_cast<size_t>(o.site)].id) : json(nullptr)},
               {"coordinates_utm", json::array({ring_utm(frame, o.model.footprint)})}};
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "Polygon"}, {"coordinates", json::array({ring_lonlat(frame, o.model.footprint)})}}},
                        {"properties", props}});
  }
  {
    json line = json::array();
    for (const auto& p : truth.route) {
      const auto ll = frame.to_lonlat(p);
      line.push_back({ll.lon, ll.lat});
    }
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "LineString"}, {"coordinates", line}}},
                        {"properties", {{"kind", "route"}, {"length_m", world.route.distance}}}});
  }
  json doc{{"type", "FeatureCollection"},
           {"roadwork",
            {{"kind", "truth"},
             {"format_version", 1},
             {"origin", {{"latitude", world.origin.latitude}, {"longitude", world.origin.longitude}, {"altitude", world.origin.altitude}}},
             {"utm_zone", frame.utm_zone_name()},
             {"epsg", frame.utm_epsg()},
             {"scenario", world.name},
             {"seed", world.seed}}},
           {"features", features}};
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) {
      *error = "cannot write " + tmp;
      return false;
    }
    out << doc.dump(1) << '\n';
    out.flush();
    if (!out) {
      *error = "write failed: " + tmp;
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    *error = "cannot rename " + tmp + " to " + path + ": " + ec.message();
    return false;
  }
  return true;
}

}  // namespace roadwork::sim
