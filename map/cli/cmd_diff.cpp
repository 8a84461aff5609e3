// roadwork map diff: an authority's official roadwork data against the map (rules in diff.h).
#include <cstdio>
#include <exception>
#include <string>

#include <roadwork/output_file.h>
#include <roadwork/parse.h>

#include "map_cli.h"
#include "roadwork_map/diff.h"
#include "roadwork_map/store.h"

namespace roadwork::map::cli {
namespace {

const char* kUsage =
    "usage: roadwork map diff --official FILE --map STORE [--layer NAME] [--json FILE] [--png FILE]\n"
    "                         [--match-m M] [--offset-tolerance-m M] [--now UTC] [--all-sites]\n"
    "                         [--id-field NAME] [--start-field NAME] [--end-field NAME]\n"
    "\n"
    "Compares official roadwork data (any vector file GDAL reads: GeoJSON, GeoPackage, Shapefile,\n"
    "a WZDx feed; polygons, lines or points in any CRS GDAL can convert to WGS84) with the map's\n"
    "sites. One row per official entry: the matched site, the offset between their centroids (m),\n"
    "the gap between the geometries (m), their overlap, the dates on both sides and a status:\n"
    "\n"
    "  ok                   matched, offset within the tolerance, dates consistent\n"
    "  offset               matched, offset beyond the tolerance\n"
    "  stale                the dates contradict the map: the site is gone since before the\n"
    "                       official end, or still seen after the official end has passed, or\n"
    "                       seen before the official start (each with a day's slack)\n"
    "  missing_in_map       no site within --match-m; the note says whether a vehicle drove past\n"
    "                       while it was listed (not there), only at other times, or never\n"
    "and one row per site of the map (not gone) that no entry lists, within --match-m of the\n"
    "official data's extent (the box around its entries): missing_in_official. A file without\n"
    "entries has no extent, so then no site is reported unless --all-sites is given.\n"
    "\n"
    "  --official FILE        the official data\n"
    "  --map STORE            the map (map.gpkg, postgresql://..., postgres:KEY=VALUE ...)\n"
    "  --layer NAME           read only this layer (default: every layer with geometries)\n"
    "  --json FILE            also write the result as JSON\n"
    "  --png FILE             also draw it: sites by state, official geometries, offsets, scale\n"
    "  --match-m M            an entry matches sites within M metres (default 150)\n"
    "  --offset-tolerance-m M offsets up to M metres are ok (default 10)\n"
    "  --now UTC              the time against which end dates have passed (default: now),\n"
    "                         RFC 3339 (2026-03-25T12:00:00Z) or a date (2026-03-25)\n"
    "  --all-sites            report every unlisted site, also outside the official extent\n"
    "  --id-field NAME        the entries' id (default: id, road_event_id, event_id, the FID)\n"
    "  --start-field NAME     their start date (default: start_date, start, begin, ..., WZDx's)\n"
    "  --end-field NAME       their end date (default: end_date, end, ...)\n"
    "\n"
    "Exit status: 0 the diff ran (whatever it found), 1 the store could not be read or an output\n"
    "not written, 2 bad usage or input (unreadable official file, layer, CRS or geometry, store\n"
    "location or file, a site outline beyond repair).\n";

int usage_error(const std::string& message) {
  std::fprintf(stderr, "roadwork map diff: %s\n\n%s", message.c_str(), kUsage);
  return 2;
}

bool parse_metres(const std::string& text, double* out) { return parse_number(text, out) && *out >= 0.0; }

int run_diff(const Args& args) {
  if (wants_help(args)) {
    std::printf("%s", kUsage);
    return 0;
  }
  std::string official_path, location, json_path, png_path, now_text;
  OfficialReadOptions read_options;
  DiffOptions options;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    std::string value;
    auto metres = [&](double* out) {
      if (!take_value(args, &i, &value)) return false;
      if (!parse_metres(value, out)) {
        std::fprintf(stderr, "roadwork map diff: %s needs a distance in metres, not '%s'\n", a.c_str(), value.c_str());
        return false;
      }
      return true;
    };
    if (a == "--official") {
      if (!take_value(args, &i, &official_path)) return 2;
    } else if (a == "--map") {
      if (!take_value(args, &i, &location)) return 2;
    } else if (a == "--layer") {
      if (!take_value(args, &i, &read_options.layer)) return 2;
    } else if (a == "--json") {
      if (!take_value(args, &i, &json_path)) return 2;
    } else if (a == "--png") {
      if (!take_value(args, &i, &png_path)) return 2;
    } else if (a == "--match-m") {
      if (!metres(&options.match_m)) return 2;
    } else if (a == "--offset-tolerance-m") {
      if (!metres(&options.offset_tolerance_m)) return 2;
    } else if (a == "--now") {
      if (!take_value(args, &i, &now_text)) return 2;
    } else if (a == "--all-sites") {
      options.all_sites = true;
    } else if (a == "--id-field") {
      if (!take_value(args, &i, &read_options.id_field)) return 2;
    } else if (a == "--start-field") {
      if (!take_value(args, &i, &read_options.start_field)) return 2;
    } else if (a == "--end-field") {
      if (!take_value(args, &i, &read_options.end_field)) return 2;
    } else {
      return usage_error("unknown argument '" + a + "'");
    }
  }
  if (official_path.empty()) return usage_error("--official FILE is required");
  if (location.empty()) return usage_error("--map STORE is required");
  options.now = utc_now();
  if (!now_text.empty() && !parse_utc(now_text, &options.now))
    return usage_error("--now needs a UTC time (2026-03-25T12:00:00Z) or a date (2026-03-25), not '" + now_text + "'");

  OfficialData official;
  try {
    official = read_official(official_path, read_options);
  } catch (const MapError& e) {
    std::fprintf(stderr, "roadwork map diff: %s\n", e.what());
    return 2;
  }

  // The diff only reads: no writer lock, so it never waits behind an ingest.
  std::unique_ptr<Store> store;
  try {
    store = open_store_for_reading(location);
  } catch (const MapError& e) {
    std::fprintf(stderr, "roadwork map diff: %s\n", e.what());
    return store_open_failure_code(location);
  }

  MapSnapshot snapshot;
  DiffResult result;
  try {
    snapshot = snapshot_of(*store);
    result = diff_official(official, snapshot, options);
  } catch (const DiffInputError& e) {
    // An entry or a site the diff cannot use: the input is bad, not the moment.
    std::fprintf(stderr, "roadwork map diff: %s\n", e.what());
    return 2;
  } catch (const MapError& e) {
    // The store failed while it was read.
    std::fprintf(stderr, "roadwork map diff: %s\n", e.what());
    return 1;
  }
  for (const auto& w : official.warnings) std::fprintf(stderr, "roadwork map diff: warning: %s\n", w.c_str());
  for (const auto& w : result.warnings) std::fprintf(stderr, "roadwork map diff: warning: %s\n", w.c_str());

  std::printf("%s against %s (now %s)\n\n%s", official_path.c_str(), store->describe().c_str(),
              format_utc(options.now).c_str(), diff_table(official, result).c_str());

  int rc = 0;
  if (!json_path.empty()) {
    const auto j = diff_json(official, result, options, store->describe());
    // Ids and names from CSV or DBF files need not be UTF-8; they come out with U+FFFD.
    const Status s =
        write_file_atomically(json_path, j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n");
    if (!s) {
      std::fprintf(stderr, "roadwork map diff: cannot write %s: %s\n", json_path.c_str(), s.message().c_str());
      rc = 1;
    }
  }
  if (!png_path.empty()) {
    std::string error;
    try {
      if (!write_diff_png(png_path, official, snapshot, result, &error)) {
        std::fprintf(stderr, "roadwork map diff: cannot write %s: %s\n", png_path.c_str(), error.c_str());
        rc = 1;
      }
    } catch (const MapError& e) {
      std::fprintf(stderr, "roadwork map diff: cannot draw %s: %s\n", png_path.c_str(), e.what());
      rc = 1;
    }
  }
  return rc;
}

}  // namespace

int cmd_diff(const Args& args) {
  // Whatever escapes (a file system call, memory, OpenCV) ends the command with its reason,
  // never with an abort.
  try {
    return run_diff(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "roadwork map diff: %s\n", e.what());
    return 1;
  }
}

}  // namespace roadwork::map::cli
