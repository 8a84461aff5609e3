#include "roadwork_geojson.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <roadwork/geo.h>
#include <roadwork/geometry.h>
#include <roadwork/packet.h>

namespace roadwork::outputs {
namespace {

constexpr double kSamePointM = 1e-9;
// A ring whose area is below this (m^2) is a line as far as GIS tools are concerned.
constexpr double kMinAreaM2 = 1e-6;

Polyline without_repeats(const Polyline& pts) {
  Polyline out;
  for (const auto& p : pts)
    if (out.empty() || (p - out.back()).norm() > kSamePointM) out.push_back(p);
  while (out.size() > 1 && (out.front() - out.back()).norm() <= kSamePointM) out.pop_back();
  return out;
}

// Rectangle of half-width r around segment a-b, extended by r at both ends, counter-clockwise.
Polyline buffer_segment(const Vec2& a, const Vec2& b, double r) {
  Vec2 u = b - a;
  const double len = u.norm();
  u = len > kSamePointM ? Vec2(u / len) : Vec2(1.0, 0.0);
  const Vec2 n(-u.y(), u.x());
  return {a - r * u - r * n, b + r * u - r * n, b + r * u + r * n, a - r * u + r * n};
}

// Written precision: 1e-9 degrees and 0.1 mm, far below the sensors' centimetres, instead of
// 17 significant digits that only add noise to the file.
double degrees(double v) { return std::round(v * 1e9) / 1e9; }
double metres(double v) { return std::round(v * 1e4) / 1e4; }

Json point_json(const Vec2& local, const std::optional<geo::LocalFrame>& frame) {
  Json p;
  if (frame) {
    const auto ll = frame->to_lonlat(local);
    const auto utm = frame->to_utm(local);
    p["lon"] = degrees(ll.lon);
    p["lat"] = degrees(ll.lat);
    p["easting"] = metres(utm.easting);
    p["northing"] = metres(utm.northing);
  }
  p["x"] = metres(local.x());
  p["y"] = metres(local.y());
  return p;
}

int object_total(const Roadwork& rw) {
  int n = 0;
  for (int c : rw.class_counts) n += c;
  return n;
}

}  // namespace

ValidRing make_valid_ring(const Polyline& points, double buffer_m) {
  ValidRing out;
  Polyline pts = without_repeats(points);
  if (pts.empty()) return out;
  if (pts.size() >= 3 && geometry::area(pts) > kMinAreaM2) {
    if (geometry::signed_area(pts) < 0) std::reverse(pts.begin(), pts.end());
    out.ring = std::move(pts);
    return out;
  }
  out.buffered = true;
  // All points on one line (or one spot): buffer the segment between the two farthest apart.
  size_t ia = 0, ib = 0;
  double best = -1.0;
  for (size_t i = 0; i < pts.size(); ++i)
    for (size_t j = i + 1; j < pts.size(); ++j) {
      const double d = (pts[i] - pts[j]).squaredNorm();
      if (d > best) { best = d; ia = i; ib = j; }
    }
  out.ring = buffer_segment(pts[ia], pts[ib], buffer_m);
  return out;
}

Json detected_header(const GeoOrigin* origin) {
  Json h;
  h["kind"] = "detected";
  h["format_version"] = 1;
  if (origin) {
    const geo::LocalFrame frame(*origin);
    h["origin"] = {{"latitude", origin->latitude}, {"longitude", origin->longitude}, {"altitude", origin->altitude}};
    h["utm_zone"] = frame.utm_zone_name();
    h["epsg"] = frame.utm_epsg();
  } else {
    h["origin"] = nullptr;
  }
  return h;
}

Status roadwork_features(const Roadwork& rw, const GeoJsonOptions& options, std::vector<Json>* features) {
  const std::string who = "roadwork #" + std::to_string(rw.id);
  if (!rw.has_origin && !options.allow_local)
    return Status::precondition(who +
                                " has no geo origin (wire GEO_ORIGIN into the aggregator), so it "
                                "cannot be written in lon/lat; set allow_local: true to write local metres",
                                "FINISHED");
  std::optional<geo::LocalFrame> frame;
  if (rw.has_origin) frame.emplace(rw.origin);

  const Polyline hull_source = rw.hull_world.empty() ? geometry::convex_hull(rw.outline_world) : rw.hull_world;
  const std::pair<const char*, const Polyline*> polygons[] = {{"raw", &rw.outline_world}, {"hull", &hull_source}};

  for (const auto& [kind, pts] : polygons) {
    const ValidRing vr = make_valid_ring(*pts, options.degenerate_buffer_m);
    for (const auto& p : vr.ring)
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
        return Status::invalid(who + " has a non-finite outline point", "FINISHED");

    Json geometry = nullptr;
    Json ring_utm = Json::array();
    Json ring_local = Json::array();
    if (!vr.ring.empty()) {
      Json ring = Json::array();
      Polyline closed = vr.ring;
      closed.push_back(vr.ring.front());
      for (const auto& p : closed) {
        if (frame) {
          const auto ll = frame->to_lonlat(p);
          const auto utm = frame->to_utm(p);
          ring.push_back({degrees(ll.lon), degrees(ll.lat)});
          ring_utm.push_back({metres(utm.easting), metres(utm.northing)});
        } else {
          ring.push_back({metres(p.x()), metres(p.y())});
        }
        ring_local.push_back({metres(p.x()), metres(p.y())});
      }
      geometry = {{"type", "Polygon"}, {"coordinates", Json::array({ring})}};
    }

    Json props;
    props["roadwork_id"] = rw.id;
    props["polygon"] = kind;
    props["frame"] = frame ? "wgs84" : "local";
    if (frame) {
      props["utm_zone"] = frame->utm_zone_name();
      props["epsg"] = frame->utm_epsg();
      props["coordinates_utm"] = ring_utm;
    }
    props["coordinates_local"] = ring_local;
    props["degenerate"] = vr.buffered || vr.ring.empty();
    if (vr.buffered) props["buffer_m"] = options.degenerate_buffer_m;
    props["length_m"] = rw.length_m;
    props["depth_m"] = rw.depth_m;
    Json objects;
    for (int c = 0; c < kNumClasses; ++c) objects[class_name(c)] = rw.class_counts[c];
    props["objects"] = objects;
    props["object_count"] = object_total(rw);
    props["first_seen_s"] = to_seconds(rw.first_seen);
    props["last_seen_s"] = to_seconds(rw.last_seen);
    props["start"] = point_json(rw.start_world, frame);
    props["end"] = point_json(rw.end_world, frame);
    props["far_corner"] = point_json(rw.far_corner_world, frame);
    props["close_reason"] = rw.close_reason.empty() ? "distance" : rw.close_reason;

    Json f;
    f["type"] = "Feature";
    f["id"] = "roadwork-" + std::to_string(rw.id) + "-" + kind;
    f["geometry"] = geometry;
    f["properties"] = props;
    features->push_back(std::move(f));
  }
  return Status::ok();
}

}  // namespace roadwork::outputs
