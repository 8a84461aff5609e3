// roadwork-map (`roadwork map ...`): the roadwork map for fleets and authorities.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "map_cli.h"

namespace roadwork::map::cli {

bool wants_help(const Args& args) {
  for (const auto& a : args)
    if (a == "--help" || a == "-h") return true;
  return false;
}

bool take_value(const Args& args, size_t* i, std::string* value) {
  if (*i + 1 >= args.size()) {
    std::fprintf(stderr, "roadwork map: %s needs a value\n", args[*i].c_str());
    return false;
  }
  *value = args[++*i];
  return true;
}

}  // namespace roadwork::map::cli

namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: roadwork map <command> [options]\n"
               "\n"
               "The roadwork map: finished roadworks of many vehicles and drives merged into sites.\n"
               "A STORE is a GeoPackage file (map.gpkg) or a PostGIS database (postgresql://... or\n"
               "postgres:KEY=VALUE ...).\n"
               "\n"
               "Commands:\n"
               "  ingest --map STORE RUN_DIR|FILE...  merge past drives' roadworks.geojson into the map\n"
               "  sites --map STORE                   list the map's sites and their states\n"
               "  wzdx --map STORE -o FILE            write the current sites as a WZDx 4.2 Work Zone Feed\n"
               "  diff --official FILE --map STORE    compare official roadwork data with the map\n"
               "  serve --map STORE                   serve the feed and a web map over HTTP (loopback)\n"
               "  bench                               measure the stores and the feed\n"
               "\n"
               "`roadwork map <command> --help` describes a command.\n"
               "Exit codes: 0 ok, 1 runtime failure (store unreachable, write failed), 2 usage error or bad input.\n");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace roadwork::map::cli;
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  const Args args(argv + 2, argv + argc);
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    usage(stdout);
    return 0;
  }
  // Every command reports its own errors; what escapes them is still a message and an exit
  // code, never an abort.
  try {
    if (cmd == "ingest") return cmd_ingest(args);
    if (cmd == "sites") return cmd_sites(args);
    if (cmd == "wzdx") return cmd_wzdx(args);
    if (cmd == "diff") return cmd_diff(args);
    if (cmd == "serve") return cmd_serve(args);
    if (cmd == "bench") return cmd_bench(args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "roadwork map %s: %s\n", cmd.c_str(), e.what());
    return 1;
  }
  std::fprintf(stderr, "roadwork map: unknown command '%s'\n\n", cmd.c_str());
  usage(stderr);
  return 2;
}
