#include <cstdio>

#include "cli.h"
#include "roadwork_core/run_graph.h"
#include "roadwork_core/text.h"

namespace roadwork::cli {

namespace {
void usage(FILE* f) {
  std::fprintf(f,
               "usage: roadwork validate GRAPH [--set NODE.OPTION=VALUE | --set PARAMETER=VALUE]...\n"
               "\n"
               "Reads the graph file with its subgraphs, checks node types, ports, stream types, wiring,\n"
               "cycles and option values against the installed plugins, and reports every problem as\n"
               "file:line: node 'name' 'port': what is wrong. Exit 0 if valid, 2 otherwise.\n");
}
}  // namespace

// Nodes that can lose packets in --realtime mode: a note, not a problem (a detector that keeps
// only the latest frame is meant to), so that a recorder that would drop is seen before a drive.
void print_dropping_nodes(const core::BuiltGraph& g, FILE* f) {
  std::vector<const core::BuiltNode*> dropping;
  for (const auto& n : g.nodes) {
    bool fed = false;
    for (int s : n.input_stream) fed = fed || s >= 0;
    if (fed && n.drop != DropPolicy::kBlock) dropping.push_back(&n);
  }
  if (dropping.empty()) return;
  std::fprintf(f, "in --realtime mode, these nodes drop packets when their input queue is full "
                  "(`queue: {drop: block}` on a node keeps every packet):\n");
  for (const auto* n : dropping)
    std::fprintf(f, "  %-28s %-26s %s, queue %d\n", n->name.c_str(), n->type->name.c_str(), drop_policy_name(n->drop),
                 n->queue_size);
}

// Shared by run and validate: --set parsing. Returns false on a malformed argument.
bool parse_set(const std::string& kv, std::vector<core::Override>* out) {
  const size_t eq = kv.find('=');
  if (eq == std::string::npos || eq == 0) {
    std::fprintf(stderr, "roadwork: --set expects NODE.OPTION=VALUE or PARAMETER=VALUE, got '%s'\n", kv.c_str());
    return false;
  }
  out->push_back(core::Override{kv.substr(0, eq), kv.substr(eq + 1)});
  return true;
}

bool parse_graph_args(const Args& args, size_t first, const char* command, std::string* graph,
                      std::vector<core::Override>* sets) {
  for (size_t i = first; i < args.size(); ++i) {
    if (args[i] == "--set" && i + 1 < args.size()) {
      if (!parse_set(args[++i], sets)) return false;
    } else if (core::starts_with(args[i], "--set=")) {
      if (!parse_set(args[i].substr(6), sets)) return false;
    } else if (!args[i].empty() && args[i][0] == '-') {
      std::fprintf(stderr, "roadwork %s: unknown option '%s'\n", command, args[i].c_str());
      return false;
    } else if (graph->empty()) {
      *graph = args[i];
    } else {
      std::fprintf(stderr, "roadwork %s: one graph file at a time\n", command);
      return false;
    }
  }
  if (graph->empty()) std::fprintf(stderr, "roadwork %s: no graph file given\n", command);
  return !graph->empty();
}

int cmd_validate(const Args& args) {
  if (wants_help(args)) {
    usage(stdout);
    return 0;
  }
  std::string graph;
  std::vector<core::Override> sets;
  if (!parse_graph_args(args, 0, "validate", &graph, &sets)) {
    usage(stderr);
    return 2;
  }
  core::Registry registry;
  registry.load_default();
  core::LoadedGraph lg = core::load_and_validate(graph, sets, registry);
  if (!lg.ok()) {
    std::fprintf(stderr, "%s", lg.diags.to_string().c_str());
    std::fprintf(stderr, "%s: %zu problem%s\n", graph.c_str(), lg.diags.size(), lg.diags.size() == 1 ? "" : "s");
    return 2;
  }
  std::printf("%s: valid (%zu nodes, %zu streams)\n", graph.c_str(), lg.graph.nodes.size(), lg.graph.streams.size());
  print_dropping_nodes(lg.graph, stdout);
  return 0;
}

}  // namespace roadwork::cli
