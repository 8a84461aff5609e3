// roadwork map sites: the map's sites as a table, or as JSON.
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "map_cli.h"
#include "roadwork_map/geometry.h"
#include "roadwork_map/store.h"

namespace roadwork::map::cli {
namespace {
// To the second, for the table's width.
std::string seconds(UtcMicros t) { return format_utc(t - ((t % kMicrosPerSecond) + kMicrosPerSecond) % kMicrosPerSecond); }
}  // namespace

int cmd_sites(const Args& args) {
  if (wants_help(args)) {
    std::printf(
        "usage: roadwork map sites --map STORE [--json]\n"
        "\n"
        "One line per site: id, state, first and last seen (UTC), observations, drives, length,\n"
        "depth, objects, centre. --json prints the same as a JSON array.\n");
    return 0;
  }
  std::string location;
  bool json = false;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--map") {
      if (!take_value(args, &i, &location)) return 2;
    } else if (args[i] == "--json") {
      json = true;
    } else {
      std::fprintf(stderr, "roadwork map sites: unknown argument '%s'\n", args[i].c_str());
      return 2;
    }
  }
  if (location.empty()) {
    std::fprintf(stderr, "roadwork map sites: --map STORE is required\n");
    return 2;
  }
  std::unique_ptr<Store> store;
  try {
    store = open_store(location, false);
  } catch (const MapError& e) {
    std::fprintf(stderr, "roadwork map sites: %s\n", e.what());
    return store_open_failure_code(location);
  }
  try {
    const auto sites = store->all_sites();
    if (json) {
      nlohmann::ordered_json out = nlohmann::ordered_json::array();
      for (const auto& s : sites) {
        const LonLat c = centroid(s.outline);
        nlohmann::ordered_json o;
        o["id"] = s.id;
        o["state"] = state_name(s.state);
        o["first_seen"] = format_utc(s.first_seen);
        o["last_seen"] = format_utc(s.last_seen);
        o["gone_since"] = s.gone_since ? nlohmann::ordered_json(format_utc(*s.gone_since)) : nullptr;
        o["observations"] = s.observation_count;
        o["drives"] = s.drive_count;
        o["length_m"] = s.length_m;
        o["depth_m"] = s.depth_m;
        for (int k = 0; k < kNumClasses; ++k) o["objects"][class_name(k)] = s.objects[k];
        o["centre"] = {c.lon, c.lat};
        out.push_back(o);
      }
      std::printf("%s\n", out.dump(2).c_str());
      return 0;
    }
    std::printf("%s: %zu sites\n", store->describe().c_str(), sites.size());
    std::printf("%5s %-9s %-20s %-20s %4s %4s %8s %7s %7s  %s\n", "id", "state", "first seen", "last seen", "obs",
                "drv", "length", "depth", "objects", "centre (lon, lat)");
    for (const auto& s : sites) {
      int n = 0;
      for (int k : s.objects) n += k;
      const LonLat c = centroid(s.outline);
      std::printf("%5lld %-9s %-20s %-20s %4d %4d %7.1fm %6.1fm %7d  %.6f, %.6f\n", static_cast<long long>(s.id),
                  state_name(s.state), seconds(s.first_seen).c_str(), seconds(s.last_seen).c_str(),
                  s.observation_count, s.drive_count, s.length_m, s.depth_m, n, c.lon, c.lat);
    }
    return 0;
  } catch (const MapError& e) {
    std::fprintf(stderr, "roadwork map sites: %s\n", e.what());
    return 1;
  }
}

}  // namespace roadwork::map::cli
