// Finished roadworks -> GeoJSON features (docs/formats.md, `roadworks.geojson`).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <roadwork/messages.h>
#include <roadwork/status.h>

namespace roadwork::outputs {

using Json = nlohmann::ordered_json;

struct GeoJsonOptions {
  // A roadwork without a GEO_ORIGIN is written in local metres (not RFC 7946) instead of failing.
  bool allow_local = false;
  // Half-width of the polygon drawn around an outline with fewer than three distinct points or
  // no area, so that every feature is a valid polygon.
  double degenerate_buffer_m = 0.05;
};

// A polygon ring that GeoJSON readers accept: at least three distinct points, counter-clockwise,
// given without the closing point.
struct ValidRing {
  Polyline ring;
  bool buffered = false;  // the input had < 3 distinct points or no area; `ring` surrounds it
};

// Makes `points` a valid ring: drops repeated points (and a closing point), orients it
// counter-clockwise, and replaces a degenerate outline by a rectangle of half-width `buffer_m`
// around its extent (a square around a single point). Empty input gives an empty ring.
ValidRing make_valid_ring(const Polyline& points, double buffer_m);

// The two features (`polygon`: "raw", then "hull") of one finished roadwork.
Status roadwork_features(const Roadwork& rw, const GeoJsonOptions& options, std::vector<Json>* features);

// Top-level `roadwork` member: kind "detected", format version, origin and UTM zone
// (origin null until a roadwork with an origin was written).
Json detected_header(const GeoOrigin* origin);

}  // namespace roadwork::outputs
