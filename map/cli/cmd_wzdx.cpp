// roadwork map wzdx: the map's current sites as a WZDx 4.2 Work Zone Feed file.
//
// Exit status: 0 written; 1 the store failed while reading or the file could not be written;
// 2 bad usage, bad options, or a store location that cannot be opened as a map.
#include <cstdio>
#include <string>

#include <roadwork/output_file.h>
#include <roadwork/parse.h>

#include "map_cli.h"
#include "roadwork_map/site_json.h"
#include "roadwork_map/store.h"
#include "roadwork_map/wzdx.h"

namespace roadwork::map::cli {

const char* wzdx_flags_help() {
  return
      "  --publisher NAME       feed_info.publisher (default \"roadwork fleet map\")\n"
      "  --organization NAME    the data source's organization_name (default: the publisher)\n"
      "  --data-source-id ID    the data source's id; road event ids derive from it (default\n"
      "                         \"roadwork-fleet-map\")\n"
      "  --contact-name NAME, --contact-email ADDRESS   the publisher's contact\n"
      "  --road-name NAME       a road name for every event (repeatable; default \"unknown\": the map\n"
      "                         does not know which road a site is on)\n"
      "  --direction DIR        northbound, eastbound, southbound, westbound, undefined, unknown\n"
      "                         (default), inner-loop or outer-loop\n"
      "  --end-horizon-days D   end_date = the last sighting + D days, unverified (default 14): WZDx\n"
      "                         needs an end date and no vehicle can see one. A site not seen for\n"
      "                         longer than D days is stale and left out: nobody has confirmed it\n"
      "  --include-stale        publish stale sites too (a feed of old, recorded drives), each with\n"
      "                         its end date in the past\n"
      "  --update-frequency S   feed_info.update_frequency in seconds\n"
      "  --cc0                  declare the feed's data CC0 (feed_info.license)\n";
}

int take_wzdx_flag(const Args& args, size_t* i, WzdxOptions* o) {
  const std::string& a = args[*i];
  std::string v;
  auto value = [&]() { return take_value(args, i, &v); };
  if (a == "--publisher") {
    if (!value()) return -1;
    o->publisher = v;
  } else if (a == "--organization") {
    if (!value()) return -1;
    o->organization_name = v;
  } else if (a == "--data-source-id") {
    if (!value()) return -1;
    o->data_source_id = v;
  } else if (a == "--contact-name") {
    if (!value()) return -1;
    o->contact_name = v;
  } else if (a == "--contact-email") {
    if (!value()) return -1;
    o->contact_email = v;
  } else if (a == "--road-name") {
    if (!value()) return -1;
    o->road_names.push_back(v);
  } else if (a == "--direction") {
    if (!value()) return -1;
    o->direction = v;
  } else if (a == "--end-horizon-days") {
    if (!value()) return -1;
    if (!parse_number(v, &o->end_date_horizon_days)) {
      std::fprintf(stderr, "roadwork map: --end-horizon-days expects a number of days, got '%s'\n", v.c_str());
      return -1;
    }
  } else if (a == "--update-frequency") {
    if (!value()) return -1;
    long long s = 0;
    if (!parse_integer(v, &s) || s < 1 || s > 1'000'000'000) {
      std::fprintf(stderr, "roadwork map: --update-frequency expects whole seconds >= 1, got '%s'\n", v.c_str());
      return -1;
    }
    o->update_frequency_s = static_cast<int>(s);
  } else if (a == "--include-stale") {
    o->include_stale = true;
  } else if (a == "--cc0") {
    o->cc0_license = true;
  } else {
    return 0;
  }
  return 1;
}

int store_open_failure_code(const std::string& location) {
  const bool database = location.rfind("postgres", 0) == 0;
  return database ? 1 : 2;
}

int cmd_wzdx(const Args& args) {
  if (wants_help(args)) {
    std::printf(
        "usage: roadwork map wzdx --map STORE -o FILE [feed options]\n"
        "\n"
        "Writes the map's current sites as a WZDx 4.2 Work Zone Feed: one work-zone road event per\n"
        "site that is neither gone (a vehicle passed and saw nothing) nor stale (not seen within\n"
        "--end-horizon-days), its geometry the line from the site's start to its end, start and end\n"
        "dates from the observations. The file is replaced atomically.\n"
        "\n"
        "  --map STORE            the map (a .gpkg file or a PostGIS database)\n"
        "  -o, --output FILE      the feed file to write (GeoJSON)\n"
        "%s",
        wzdx_flags_help());
    return 0;
  }
  std::string location, output;
  WzdxOptions options;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--map") {
      if (!take_value(args, &i, &location)) return 2;
    } else if (args[i] == "-o" || args[i] == "--output") {
      if (!take_value(args, &i, &output)) return 2;
    } else {
      const int taken = take_wzdx_flag(args, &i, &options);
      if (taken < 0) return 2;
      if (taken == 0) {
        std::fprintf(stderr, "roadwork map wzdx: unknown argument '%s' (see --help)\n", args[i].c_str());
        return 2;
      }
    }
  }
  if (location.empty()) {
    std::fprintf(stderr, "roadwork map wzdx: --map STORE is required\n");
    return 2;
  }
  if (output.empty()) {
    std::fprintf(stderr, "roadwork map wzdx: -o FILE is required\n");
    return 2;
  }
  const std::string problem = wzdx_options_problem(options);
  if (!problem.empty()) {
    std::fprintf(stderr, "roadwork map wzdx: %s\n", problem.c_str());
    return 2;
  }

  std::unique_ptr<Store> store;
  try {
    store = open_store_for_reading(location);  // only reads: never waits behind an ingest's lock
  } catch (const MapError& e) {
    std::fprintf(stderr, "roadwork map wzdx: %s\n", e.what());
    return store_open_failure_code(location);
  }
  nlohmann::ordered_json feed;
  try {
    feed = wzdx_feed(store->all_sites(), options);
  } catch (const MapError& e) {
    std::fprintf(stderr, "roadwork map wzdx: %s: %s\n", store->describe().c_str(), e.what());
    return 1;
  }
  const Status written = write_file_atomically(output, json_text(feed, 2) + "\n");
  if (!written.is_ok()) {
    std::fprintf(stderr, "roadwork map wzdx: %s\n", written.message().c_str());
    return 1;
  }
  std::printf("%s: %zu road events from %s\n", output.c_str(), feed["features"].size(), store->describe().c_str());
  return 0;
}

}  // namespace roadwork::map::cli
