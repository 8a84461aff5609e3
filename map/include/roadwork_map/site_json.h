// The map as GeoJSON for the web page and the HTTP API of `roadwork map serve`.
//
//   sites_geojson(store.all_sites())                 /api/sites: outlines with their state and counts
//   site_history_json(site, observations, passes)    /api/sites/<id>: who saw it when, who passed it
//   tracks_geojson(store.tracks())                   /api/tracks: where the vehicles drove
//
// Coordinates are lon/lat (RFC 7946), times UTC strings (format_utc). Unlike the WZDx feed,
// these keep everything the map knows, gone sites included: the page shows the map's own view.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "roadwork_map/model.h"

namespace roadwork::map {

// One Feature: the site's outline as a Polygon and its properties (id, state, first_seen,
// last_seen, gone_since or null, observation_count, drive_count, last_vehicle, length_m, depth_m,
// objects by class name, start/end/far_corner as [lon, lat]).
nlohmann::ordered_json site_feature(const Site& site);
// A FeatureCollection of site_feature, in the order given.
nlohmann::ordered_json sites_geojson(const std::vector<Site>& sites);

// The site's feature plus its observations (vehicle, drive, first/last seen, outline, object
// counts, source), oldest first, and the passes that saw nothing there.
nlohmann::ordered_json site_history_json(const Site& site, const std::vector<Observation>& observations,
                                         const std::vector<Pass>& passes);

// A FeatureCollection of LineStrings (a track of a single point is a Point), with vehicle,
// drive, start_time and end_time.
nlohmann::ordered_json tracks_geojson(const std::vector<Track>& tracks);

// Per class name ("barrier": 2, ...), every class listed.
nlohmann::ordered_json object_counts_json(const ObjectCounts& counts);

// The text of any of the JSON above, or of a WZDx feed: compact for indent -1, else indented by
// that many spaces. Invalid UTF-8 in a string (a vehicle or drive name from a report file) is
// written as U+FFFD instead of failing the whole document.
std::string json_text(const nlohmann::ordered_json& j, int indent = -1);

}  // namespace roadwork::map
