// roadwork: run, validate and inspect roadwork detection graphs.
#include <cstdio>
#include <string>

#include <roadwork/version.h>

#include "cli.h"

namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: roadwork <command> [options]\n"
               "\n"
               "Commands:\n"
               "  run GRAPH       run a graph file (a simulated or recorded drive, or a live vehicle)\n"
               "  validate GRAPH  check a graph file and report every problem with file:line\n"
               "  plugins [TYPE]  list the node types on the plugin path, or describe one\n"
               "  graph streams GRAPH  list a graph's streams: type, producer, consumers\n");
  const auto ext = roadwork::cli::external_commands();
  for (const auto& e : ext) std::fprintf(f, "  %-15s (roadwork-%s)\n", e.c_str(), e.c_str());
  std::fprintf(f,
               "\n"
               "`roadwork <command> --help` describes a command.\n"
               "Exit codes: 0 ok, 1 runtime failure, 2 usage error or invalid graph, 130 interrupted.\n"
               "Environment: ROADWORK_PLUGIN_PATH  extra plugin folders or files, colon-separated,\n"
               "searched before the built-in plugin folder.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  roadwork::cli::Args args(argv + 2, argv + argc);
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    usage(stdout);
    return 0;
  }
  if (cmd == "--version") {
    std::printf("roadwork %s (plugin ABI %d, API %d)\n", ROADWORK_VERSION_STRING, ROADWORK_ABI_VERSION,
                ROADWORK_API_VERSION);
    return 0;
  }
  if (cmd == "run") return roadwork::cli::cmd_run(args);
  if (cmd == "validate") return roadwork::cli::cmd_validate(args);
  if (cmd == "plugins") return roadwork::cli::cmd_plugins(args);
  if (cmd == "graph") return roadwork::cli::cmd_graph(args);
  for (const auto& e : roadwork::cli::external_commands())
    if (e == cmd) return roadwork::cli::run_external(cmd, args);
  std::fprintf(stderr, "roadwork: unknown command '%s'\n\n", cmd.c_str());
  usage(stderr);
  return 2;
}
