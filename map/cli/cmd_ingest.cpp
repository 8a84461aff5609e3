// roadwork map ingest: past drives' outputs into the map, one transaction per drive.
#include <cstdio>
#include <string>
#include <vector>

#include "map_cli.h"
#include "roadwork_map/drive_files.h"
#include "roadwork_map/merge.h"
#include "roadwork_map/store.h"

namespace roadwork::map::cli {
namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: roadwork map ingest --map STORE [options] RUN_DIR|roadworks.geojson...\n"
               "\n"
               "Each argument is one drive: a run's output folder (roadworks.geojson, and track.geojson\n"
               "when output.track wrote one) or a roadworks.geojson file. Its reports are matched with\n"
               "the map's sites by overlap; sites its track passed without reporting them become gone.\n"
               "A drive already ingested adds nothing. The store is created if it does not exist.\n"
               "\n"
               "  --map STORE          GeoPackage file or PostGIS database (see `roadwork map --help`)\n"
               "  --vehicle NAME       vehicle name, for files that name none (or to override it)\n"
               "  --drive NAME         drive name (default: the file's, else its start time); --drive and\n"
               "                       --drive-start take one input only\n"
               "  --drive-start UTC    absolute start of a drive whose file has only times since its start\n"
               "                       (a file that carries its own start or UTC times keeps them)\n"
               "  --match-buffer M     outlines grown by M metres before overlap is measured (1.0)\n"
               "  --pass-range M       a site is passed when all of it came within M metres of the track (30)\n");
}

}  // namespace

int cmd_ingest(const Args& args) {
  if (wants_help(args)) {
    usage(stdout);
    return 0;
  }
  std::string store_location;
  DriveFileOptions files;
  MergeOptions merge;
  std::vector<std::string> inputs;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    std::string v;
    if (a == "--map") {
      if (!take_value(args, &i, &store_location)) return 2;
    } else if (a == "--vehicle") {
      if (!take_value(args, &i, &files.vehicle)) return 2;
    } else if (a == "--drive") {
      if (!take_value(args, &i, &files.drive)) return 2;
    } else if (a == "--drive-start") {
      if (!take_value(args, &i, &v)) return 2;
      UtcMicros t;
      if (!parse_utc(v, &t)) {
        std::fprintf(stderr, "roadwork map ingest: --drive-start '%s' is not a UTC time (2026-05-04T08:00:00Z)\n",
                     v.c_str());
        return 2;
      }
      files.drive_start = t;
    } else if (a == "--match-buffer" || a == "--pass-range") {
      if (!take_value(args, &i, &v)) return 2;
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end || !(d > 0)) {
        std::fprintf(stderr, "roadwork map ingest: %s needs a positive number of metres, not '%s'\n", a.c_str(),
                     v.c_str());
        return 2;
      }
      (a == "--match-buffer" ? merge.match_buffer_m : merge.pass_range_m) = d;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "roadwork map ingest: unknown option '%s'\n", a.c_str());
      return 2;
    } else {
      inputs.push_back(a);
    }
  }
  if (store_location.empty() || inputs.empty()) {
    usage(stderr);
    return 2;
  }
  // One name or start time for several drives would merge them into one.
  if (inputs.size() > 1 && (!files.drive.empty() || files.drive_start)) {
    std::fprintf(stderr, "roadwork map ingest: --drive and --drive-start name one drive: give one input with them\n");
    return 2;
  }
  // Every file is read and checked before the first write: a bad one changes nothing.
  std::vector<DriveReport> drives;
  try {
    for (const auto& in : inputs) drives.push_back(load_drive(in, files));
  } catch (const MapError& e) {
    std::fprintf(stderr, "roadwork map ingest: %s\n", e.what());
    return 2;
  }
  for (const auto& d : drives)
    for (const auto& r : d.reports) {
      const std::string why = report_problem(r);
      if (!why.empty()) {
        std::fprintf(stderr, "roadwork map ingest: %s: %s\n", r.source.c_str(), why.c_str());
        return 2;
      }
    }
  std::unique_ptr<Store> store;
  try {
    store = open_store(store_location, true);
  } catch (const MapError& e) {
    std::fprintf(stderr, "roadwork map ingest: %s\n", e.what());
    return store_open_failure_code(store_location);
  }
  for (size_t i = 0; i < drives.size(); ++i) {
    const DriveReport& d = drives[i];
    try {
      const IngestSummary s = ingest_drive(*store, d, merge);
      std::printf("%s: %s %s: %d reports: %d new sites, %d confirmed, %d changed, %d already in the map; %d sites gone%s\n",
                  inputs[i].c_str(), d.vehicle.c_str(), d.drive.c_str(), s.reports, s.new_sites, s.confirmed,
                  s.changed, s.duplicates, s.gone, d.track ? "" : " (no track.geojson: gone not checked)");
    } catch (const MapError& e) {
      std::fprintf(stderr, "roadwork map ingest: %s: nothing of this drive was written: %s\n", inputs[i].c_str(),
                   e.what());
      return 1;
    }
  }
  std::printf("%s: %zu sites, %zu observations\n", store->describe().c_str(), store->site_count(),
              store->observation_count());
  return 0;
}

}  // namespace roadwork::map::cli
