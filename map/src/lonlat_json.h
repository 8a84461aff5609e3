// Lon/lat positions as JSON, shared by the site JSON (site_json.cpp) and the WZDx feed
// (wzdx.cpp), so that both write coordinates the same way. Internal to the library.
#pragma once

#include <cmath>

#include <nlohmann/json.hpp>

#include "roadwork_map/model.h"

namespace roadwork::map {

// Finite, longitude within ±180° and latitude within ±90°: a point a GeoJSON reader can place.
inline bool valid_lonlat(const LonLat& p) {
  return std::isfinite(p.lon) && std::isfinite(p.lat) && std::fabs(p.lon) <= 180.0 && std::fabs(p.lat) <= 90.0;
}

// 1e-8 degrees is about a millimetre: more digits are noise from the projection.
inline double round_degrees(double v) { return std::round(v * 1e8) / 1e8; }

// A GeoJSON position, [lon, lat] (RFC 7946 order).
inline nlohmann::ordered_json position(const LonLat& p) {
  return nlohmann::ordered_json::array({round_degrees(p.lon), round_degrees(p.lat)});
}

}  // namespace roadwork::map
