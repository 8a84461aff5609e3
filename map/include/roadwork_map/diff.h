// The map against an authority's official roadwork data (`roadwork map diff`).
//
// The official file is anything GDAL reads as vectors (GeoJSON, GeoPackage, Shapefile, a WZDx
// feed); its features become entries in WGS84 lon/lat with their dates. Each entry is matched
// to a site of the map near it (see Matching below) and classified:
//
//   ok                  matched, offset within the tolerance, dates consistent
//   offset              matched, but its centroid is farther than the tolerance from the site's
//   stale               matched, and its dates contradict the map (any of):
//                         gone_but_listed      the site is gone in the map since G and the entry
//                                              has no end, or ends after G + slack
//                         ended_but_observed   the entry ended (end + slack < now), the site is
//                                              not gone and was seen after end + slack
//                         observed_before_start vehicles saw the site before start - slack
//   missing_in_map      no site within match_m; tracks tell "not_there" (a track came within
//                       pass_range_m of its geometry while it was listed, from start - slack to
//                       min(end, now) + slack, and no site is there), "driven_outside_dates"
//                       (only at other times) or "never_driven"
//   missing_in_official a site of the map, not gone, that no entry matched, inside the official
//                       data's extent (the bounding box of its entries) grown by match_m
//                       (DiffOptions::all_sites: anywhere). Official data without entries has
//                       no extent: then no site is reported unless all_sites is set, and the
//                       sites are counted in DiffResult::sites_outside_extent.
//
// Slack is DiffOptions::date_slack_hours (24 h). A site is gone at Site::gone_since; a site in
// state gone without that time is gone at its first pass (Store::passes) after its last sighting.
// Stale takes precedence over offset; every finding stays in DiffRow::findings.
//
// Matching: every (entry, site) pair whose geometries come within match_m of each other is a
// candidate; candidates are taken by ascending gap (shortest distance between the geometries,
// 0 where they touch), then ascending offset, each entry and each site once. An entry left
// without a site then shares its nearest candidate site with the entry that took it (one entry
// per direction of a road is common in WZDx feeds).
//
// Offset: the distance in metres between the official geometry's centroid (area-weighted for
// polygons, length-weighted for lines, the mean of points) and the centroid of the site's
// outline, measured in a tangent plane at the entry.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "roadwork_map/model.h"
#include "roadwork_map/store.h"

namespace roadwork::map {

// An official entry's geometry, in WGS84 lon/lat, by kind of part.
struct OfficialGeometry {
  std::vector<std::vector<Ring>> polygons;  // each: outer ring (counter-clockwise), then holes
  std::vector<std::vector<LonLat>> lines;
  std::vector<LonLat> points;
  bool empty() const { return polygons.empty() && lines.empty() && points.empty(); }
  std::vector<LonLat> all_points() const;
};

struct OfficialEntry {
  std::string id;     // from an id field, else the feature id
  std::string layer;
  std::int64_t fid = -1;
  std::string geometry_type;  // as the file has it: "LineString", "MultiPolygon", ...
  OfficialGeometry geometry;
  std::optional<UtcMicros> start, end;
  // "feature 3 (id A-7) of layer works", for messages.
  std::string where() const;
};

struct OfficialData {
  std::string path;
  std::vector<std::string> layers;  // the layers read
  std::vector<OfficialEntry> entries;
  std::vector<std::string> warnings;  // a layer without CRS read as lon/lat, dates ignored, ...
};

struct OfficialReadOptions {
  std::string layer;        // empty: every layer that has geometries
  std::string id_field;     // empty: id, road_event_id, event_id, else the feature id
  std::string start_field;  // empty: start_date, start, begin, ... (and WZDx's nested fields)
  std::string end_field;    // empty: end_date, end, ...
};

// MapError naming the file (and layer, feature) when GDAL cannot open it, the layer does not
// exist, a layer's CRS cannot be read or converted to WGS84, a layer without CRS holds
// coordinates that are not lon/lat, or a feature's geometry is of a kind the diff cannot use.
OfficialData read_official(const std::string& path, const OfficialReadOptions& options = {});

enum class DiffStatus { kOk, kOffset, kStale, kMissingInMap, kMissingInOfficial };
const char* status_name(DiffStatus s);

struct DiffOptions {
  double match_m = 150.0;            // an entry and a site farther apart than this never match
  double offset_tolerance_m = 10.0;  // offsets up to this are ok
  // Overlap: both polygons grown by this before their IoU is taken; for lines and points the
  // share within this distance of the outline.
  double overlap_buffer_m = 3.0;
  // Date comparisons allow this much: official dates are often whole days in local time.
  double date_slack_hours = 24.0;
  double pass_range_m = 30.0;  // a track this close to an entry saw it (the LiDAR's range)
  UtcMicros now = 0;           // the reference time for "has ended"
  // Unlisted sites are reported only inside the official file's extent (grown by match_m),
  // unless this is set: an authority's file covers its own area. A file without entries has
  // no extent, so without this no site is reported.
  bool all_sites = false;
};

struct DiffRow {
  DiffStatus status = DiffStatus::kOk;
  // The official side (unset for missing_in_official).
  std::optional<size_t> entry;  // index into OfficialData::entries
  std::string official_id;
  std::optional<UtcMicros> official_start, official_end;
  LonLat official_ref;  // the centroid the offset is measured from
  // The map side (unset for missing_in_map).
  std::optional<std::int64_t> site_id;
  std::optional<SiteState> site_state;
  std::optional<UtcMicros> site_first_seen, site_last_seen, site_gone_since;
  LonLat site_ref;
  bool shared_site = false;  // the site was matched to another entry first
  std::optional<double> offset_m;  // centroid to centroid
  std::optional<double> gap_m;     // shortest distance between the geometries
  std::optional<double> overlap;   // see overlap_kind
  std::string overlap_kind;        // "iou", "line_share", "point_share"
  // Every finding, also those the status does not show: "offset", "gone_but_listed",
  // "ended_but_observed", "observed_before_start", and for missing_in_map one of
  // "not_there", "driven_outside_dates", "never_driven".
  std::vector<std::string> findings;
  std::string note;  // the findings in words
};

struct DiffResult {
  std::vector<DiffRow> rows;  // the official entries in file order, then unlisted sites by id
  std::vector<std::string> warnings;
  // Not gone, unmatched, outside the official extent (all of them when the official data has
  // no entries): not reported.
  int sites_outside_extent = 0;
  int gone_sites_unlisted = 0;   // gone and unmatched: consistent, not reported
  int count(DiffStatus s) const;
};

// What the diff reads of a map. `passes` may be empty (no passes known).
struct MapSnapshot {
  std::vector<Site> sites;
  std::vector<Track> tracks;
  std::function<std::vector<Pass>(std::int64_t site_id)> passes;
};
// All sites and tracks of `store`; passes are read from the store when asked, so the store must
// stay open while the snapshot is used.
MapSnapshot snapshot_of(Store& store);

// Data the diff cannot use: an entry without geometry, an official polygon or a site's outline
// too broken to repair. A MapError of its own so that callers can tell bad input from a store
// that fails while `MapSnapshot::passes` reads it (a plain MapError).
class DiffInputError : public MapError {
 public:
  using MapError::MapError;
};

DiffResult diff_official(const OfficialData& official, const MapSnapshot& map, const DiffOptions& options);

// One row per entry and unlisted site, aligned columns, a summary line at the end.
std::string diff_table(const OfficialData& official, const DiffResult& result);
// `map_description`: the store's describe(), or empty.
nlohmann::ordered_json diff_json(const OfficialData& official, const DiffResult& result, const DiffOptions& options,
                                 const std::string& map_description = {});
// The map drawn (north up, metres): an overview and close-ups of the first rows, with site
// outlines by state, official geometries, a line from each entry to its site labelled with
// the offset, a legend and a scale bar. Each view draws only what falls inside it, and leaves
// the labels out where it shows too many things to read them. Written atomically; false with
// `error` set when it cannot be written.
bool write_diff_png(const std::string& path, const OfficialData& official, const MapSnapshot& map,
                    const DiffResult& result, std::string* error);

}  // namespace roadwork::map
