// The map's sites, histories and tracks as GeoJSON for the web page and the serve API.
#include "roadwork_map/site_json.h"

#include <string>

#include "lonlat_json.h"

namespace roadwork::map {
namespace {

using Json = nlohmann::ordered_json;

bool same_point(const LonLat& a, const LonLat& b) { return a.lon == b.lon && a.lat == b.lat; }

// The ring's vertices without consecutive repeats (and without a closing repeat).
Ring distinct_vertices(const Ring& ring) {
  Ring out;
  for (const auto& p : ring)
    if (out.empty() || !same_point(out.back(), p)) out.push_back(p);
  while (out.size() > 1 && same_point(out.front(), out.back())) out.pop_back();
  return out;
}

// A Polygon for a real outline. A degenerate one (a single object, a straight row seen edge-on)
// stays what it is, a Point or a LineString, so the page draws what was seen, not an invented area.
Json outline_geometry(const Ring& outline) {
  const Ring ring = distinct_vertices(outline);
  if (ring.empty()) return nullptr;
  if (ring.size() == 1) return Json{{"type", "Point"}, {"coordinates", position(ring[0])}};
  Json coords = Json::array();
  for (const auto& p : ring) coords.push_back(position(p));
  if (ring.size() == 2) return Json{{"type", "LineString"}, {"coordinates", coords}};
  coords.push_back(position(ring.front()));  // RFC 7946 rings are closed
  return Json{{"type", "Polygon"}, {"coordinates", Json::array({coords})}};
}

Json utc_or_null(const std::optional<UtcMicros>& t) {
  if (!t) return nullptr;
  return format_utc(*t);
}

Json feature(Json geometry, Json properties) {
  return Json{{"type", "Feature"}, {"geometry", std::move(geometry)}, {"properties", std::move(properties)}};
}

}  // namespace

std::string json_text(const Json& j, int indent) {
  // Vehicle and drive names come from report files and databases that nobody checked for UTF-8;
  // a stray byte must not make the whole answer fail (nlohmann's default throws), so it becomes
  // U+FFFD, the replacement character, and the rest is written as it is.
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

Json object_counts_json(const ObjectCounts& counts) {
  Json out = Json::object();
  for (int c = 0; c < kNumClasses; ++c) out[class_name(c)] = counts[static_cast<size_t>(c)];
  return out;
}

Json site_feature(const Site& site) {
  Json props;
  props["id"] = site.id;
  props["state"] = state_name(site.state);
  props["first_seen"] = format_utc(site.first_seen);
  props["last_seen"] = format_utc(site.last_seen);
  props["gone_since"] = utc_or_null(site.gone_since);
  props["observation_count"] = site.observation_count;
  props["drive_count"] = site.drive_count;
  props["last_vehicle"] = site.last_vehicle;
  props["length_m"] = site.length_m;
  props["depth_m"] = site.depth_m;
  props["objects"] = object_counts_json(site.objects);
  props["start"] = position(site.start);
  props["end"] = position(site.end);
  props["far_corner"] = position(site.far_corner);
  Json f = feature(outline_geometry(site.outline), std::move(props));
  f["id"] = site.id;  // also as the feature's own id, for GeoJSON clients that key on it
  return f;
}

Json sites_geojson(const std::vector<Site>& sites) {
  Json features = Json::array();
  for (const auto& s : sites) features.push_back(site_feature(s));
  return Json{{"type", "FeatureCollection"}, {"features", std::move(features)}};
}

Json site_history_json(const Site& site, const std::vector<Observation>& observations,
                       const std::vector<Pass>& passes) {
  Json out;
  out["site"] = site_feature(site);
  Json obs = Json::array();
  for (const auto& o : observations) {
    const Report& r = o.report;
    Json j;
    j["id"] = o.id;
    j["vehicle"] = r.vehicle;
    j["drive"] = r.drive;
    j["roadwork_id"] = r.roadwork_id;
    j["first_seen"] = format_utc(r.first_seen);
    j["last_seen"] = format_utc(r.last_seen);
    j["length_m"] = r.length_m;
    j["depth_m"] = r.depth_m;
    j["objects"] = object_counts_json(r.objects);
    j["outline"] = outline_geometry(r.outline);
    j["source"] = r.source;
    obs.push_back(std::move(j));
  }
  Json ps = Json::array();
  for (const auto& p : passes)
    ps.push_back(Json{{"vehicle", p.vehicle}, {"drive", p.drive}, {"time", format_utc(p.time)}});
  out["observations"] = std::move(obs);
  out["passes"] = std::move(ps);
  return out;
}

Json tracks_geojson(const std::vector<Track>& tracks) {
  Json features = Json::array();
  for (const auto& t : tracks) {
    if (t.points.empty()) continue;  // nothing to draw
    Json coords = Json::array();
    for (const auto& p : t.points) coords.push_back(position(p));
    Json geometry = t.points.size() == 1 ? Json{{"type", "Point"}, {"coordinates", coords[0]}}
                                         : Json{{"type", "LineString"}, {"coordinates", coords}};
    Json props;
    props["vehicle"] = t.vehicle;
    props["drive"] = t.drive;
    props["start_time"] = t.times.empty() ? Json(nullptr) : Json(format_utc(t.times.front()));
    props["end_time"] = t.times.empty() ? Json(nullptr) : Json(format_utc(t.times.back()));
    props["points"] = t.points.size();
    features.push_back(feature(std::move(geometry), std::move(props)));
  }
  return Json{{"type", "FeatureCollection"}, {"features", std::move(features)}};
}

}  // namespace roadwork::map
