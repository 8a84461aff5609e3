// `roadwork graph streams GRAPH`: what a graph exposes, for someone wiring a node into it.
#include <algorithm>
#include <cstdio>
#include <string>

#include "cli.h"
#include "roadwork_core/run_graph.h"
#include "roadwork_core/text.h"

namespace roadwork::cli {

namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: roadwork graph streams GRAPH [--set NODE.OPTION=VALUE | --set PARAMETER=VALUE]...\n"
               "\n"
               "Lists every stream of the graph (subgraphs expanded): its message type, the node and port\n"
               "that produce it, and every consumer with its input policy. A node added to the graph\n"
               "reads any of these streams by name, e.g. `inputs: {MATCHES: matches}`.\n");
}

std::string end_name(const core::BuiltGraph& g, const core::StreamEnd& e, bool input) {
  const auto& n = g.nodes[e.node];
  const auto& ports = input ? n.contract().inputs() : n.contract().outputs();
  return n.name + "." + ports[e.port].name;
}

int streams(const std::string& file, const std::vector<core::Override>& sets) {
  core::Registry registry;
  registry.load_default();
  core::LoadedGraph lg = core::load_and_validate(file, sets, registry);
  if (!lg.ok()) {
    std::fprintf(stderr, "%s", lg.diags.to_string().c_str());
    std::fprintf(stderr, "%s: %zu problem%s; the streams of an invalid graph are not listed\n", file.c_str(),
                 lg.diags.size(), lg.diags.size() == 1 ? "" : "s");
    return 2;
  }
  const auto& g = lg.graph;
  std::vector<const core::BuiltStream*> order;
  for (const auto& s : g.streams) order.push_back(&s);
  std::sort(order.begin(), order.end(), [](const auto* a, const auto* b) { return a->name < b->name; });
  std::size_t wn = 6, wt = 4, wp = 8;
  for (const auto* s : order) {
    wn = std::max(wn, s->name.size());
    wt = std::max(wt, s->type.size());
    wp = std::max(wp, end_name(g, s->producer, false).size());
  }
  std::printf("%-*s  %-*s  %-*s  %s\n", static_cast<int>(wn), "stream", static_cast<int>(wt), "type",
              static_cast<int>(wp), "producer", "consumers");
  for (const auto* s : order) {
    std::string consumers;
    for (const auto& c : s->consumers) {
      const auto policy = g.nodes[c.node].input_policy[c.port];
      consumers += (consumers.empty() ? "" : ", ") + end_name(g, c, true) + " (" + input_policy_name(policy) + ")";
    }
    std::printf("%-*s  %-*s  %-*s  %s\n", static_cast<int>(wn), s->name.c_str(), static_cast<int>(wt), s->type.c_str(),
                static_cast<int>(wp), end_name(g, s->producer, false).c_str(),
                consumers.empty() ? "-" : consumers.c_str());
  }
  std::printf("%s: %zu streams, %zu nodes\n", file.c_str(), g.streams.size(), g.nodes.size());
  return 0;
}

}  // namespace

int cmd_graph(const Args& args) {
  if (wants_help(args) || args.empty()) {
    usage(args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  if (args[0] != "streams") {
    std::fprintf(stderr, "roadwork graph: unknown subcommand '%s'\n", args[0].c_str());
    usage(stderr);
    return 2;
  }
  std::string file;
  std::vector<core::Override> sets;
  if (!parse_graph_args(args, 1, "graph streams", &file, &sets)) {
    usage(stderr);
    return 2;
  }
  return streams(file, sets);
}

}  // namespace roadwork::cli
