#include "roadwork_core/graph_builder.h"

#include <roadwork/plugin.h>

#include <algorithm>
#include <functional>
#include <map>

#include "roadwork_core/option_values.h"
#include "roadwork_core/text.h"

namespace roadwork::core {

int BuiltGraph::find_stream(const std::string& name) const {
  for (size_t i = 0; i < streams.size(); ++i)
    if (streams[i].name == name) return static_cast<int>(i);
  return -1;
}

int BuiltGraph::find_node(const std::string& name) const {
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace {

constexpr int kOutputQueueSize = 64;

bool types_fit(const std::string& produced, const std::string& expected) {
  return produced == expected || produced == kAnyType || expected == kAnyType;
}

std::vector<std::string> port_names(const std::vector<PortSpec>& ports) {
  std::vector<std::string> out;
  for (const auto& p : ports) out.push_back(p.name);
  return out;
}

}  // namespace

bool order_graph(BuiltGraph& g, std::vector<std::string>* cycle) {
  const size_t n = g.nodes.size();
  std::vector<std::vector<int>> succ(n);
  for (size_t c = 0; c < n; ++c) {
    const auto& node = g.nodes[c];
    for (size_t i = 0; i < node.input_stream.size(); ++i) {
      const int s = node.input_stream[i];
      if (s < 0 || node.back_edge[i]) continue;
      const int p = g.streams[s].producer.node;
      if (p >= 0) succ[p].push_back(static_cast<int>(c));
    }
  }
  // Depth-first with colours; the first back edge found gives the cycle.
  std::vector<int> colour(n, 0), parent(n, -1), post;
  bool found = false;
  std::function<void(int)> visit = [&](int u) {
    colour[u] = 1;
    for (int v : succ[u]) {
      if (found) return;
      if (colour[v] == 0) {
        parent[v] = u;
        visit(v);
      } else if (colour[v] == 1) {
        found = true;
        if (cycle) {
          cycle->clear();
          for (int x = u; x != v && x >= 0; x = parent[x]) cycle->push_back(g.nodes[x].name);
          cycle->push_back(g.nodes[v].name);
          std::reverse(cycle->begin(), cycle->end());
          cycle->push_back(g.nodes[v].name);
        }
        return;
      }
    }
    colour[u] = 2;
    post.push_back(u);
  };
  for (size_t u = 0; u < n && !found; ++u)
    if (colour[u] == 0) visit(static_cast<int>(u));
  if (found) return false;
  std::reverse(post.begin(), post.end());
  g.topo_order = post;
  return true;
}

BuiltGraph build_graph(const GraphSpec& spec, const Registry& registry, Diagnostics& diags) {
  BuiltGraph g;
  g.file = spec.file;
  g.description = spec.description;

  std::map<std::string, SourceLoc> names;
  std::map<std::string, int> stream_index;
  auto stream_of = [&](const std::string& name) {
    auto it = stream_index.find(name);
    if (it != stream_index.end()) return it->second;
    g.streams.push_back(BuiltStream{name, "", {}, {}});
    const int idx = static_cast<int>(g.streams.size() - 1);
    stream_index[name] = idx;
    return idx;
  };
  std::map<int, SourceLoc> producer_loc;
  struct PendingInput {
    int node, port, stream;
    SourceLoc loc;
  };
  std::vector<PendingInput> pending;
  // Nodes of an unknown type still take part in the stream checks, so one typo in a type name
  // hides nothing else: their outputs count as produced (type unknown, so no type check), their
  // inputs must be produced by someone.
  struct UntypedEnd {
    std::string node;
    SourceLoc loc;
  };
  std::map<int, UntypedEnd> untyped_producer;
  std::vector<std::pair<UntypedEnd, std::pair<std::string, int>>> untyped_inputs;  // (node, (port, stream))
  auto has_producer = [&](int s) { return g.streams[s].producer.node >= 0 || untyped_producer.count(s) > 0; };
  auto second_producer = [&](const OutputBinding& b, const std::string& node, const std::string& port, int s) {
    const auto& st = g.streams[s];
    const std::string first = st.producer.node >= 0 ? g.nodes[st.producer.node].name + "." +
                                                          g.nodes[st.producer.node].contract().outputs()[st.producer.port].name
                                                    : untyped_producer[s].node;
    diags.add(b.loc, node, port,
              "stream '" + b.stream + "' already has a producer (" + first + " at " + producer_loc[s].to_string() +
                  "); a stream has exactly one");
  };
  auto untyped_node = [&](const NodeSpec& ns) {
    for (const auto& [port, b] : ns.outputs) {
      const int s = stream_of(b.stream);
      if (has_producer(s)) {
        second_producer(b, ns.name, port, s);
        continue;
      }
      untyped_producer[s] = UntypedEnd{ns.name, b.loc};
      producer_loc[s] = b.loc;
    }
    for (const auto& [port, b] : ns.inputs) untyped_inputs.push_back({UntypedEnd{ns.name, b.loc}, {port, stream_of(b.stream)}});
  };

  for (const auto& ns : spec.nodes) {
    auto [it, fresh] = names.emplace(ns.name, ns.loc);
    if (!fresh)
      diags.add(ns.loc, ns.name, "name", "duplicate node name '" + ns.name + "' (first defined at " + it->second.to_string() + ")");
    const NodeTypeInfo* type = registry.find(ns.type);
    if (!type)
      diags.add(ns.type_loc, ns.name, "type",
                "unknown node type '" + ns.type + "'" + did_you_mean(ns.type, registry.type_names()) +
                    "; `roadwork plugins` lists the known types");
    if (fresh && !type) untyped_node(ns);
    if (!fresh || !type) continue;
    const Contract& c = type->contract;
    BuiltNode bn;
    bn.name = ns.name;
    bn.type = type;
    bn.loc = ns.loc;
    bn.input_stream.assign(c.inputs().size(), -1);
    bn.back_edge.assign(c.inputs().size(), false);
    bn.output_stream.assign(c.outputs().size(), -1);
    for (const auto& p : c.inputs()) bn.input_policy.push_back(p.policy);
    // Output nodes that say nothing about their queue block rather than drop (contract.h).
    const bool output_default = !c.queue_declared() && type->kind == kind::kOutput;
    bn.queue_size = ns.queue.size.value_or(output_default ? kOutputQueueSize : c.queue_size());
    bn.drop = ns.queue.drop.value_or(output_default ? DropPolicy::kBlock : c.drop_policy());
    const int node_idx = static_cast<int>(g.nodes.size());

    for (const auto& [port, b] : ns.inputs) {
      const auto& ports = c.inputs();
      auto pit = std::find_if(ports.begin(), ports.end(), [&](const PortSpec& p) { return p.name == port; });
      if (pit == ports.end()) {
        diags.add(b.loc, ns.name, port,
                  "unknown input port '" + port + "' of " + ns.type + did_you_mean(port, port_names(ports)) +
                      (ports.empty() ? " (it has no inputs)" : " (inputs: " + join(port_names(ports), ", ") + ")"));
        continue;
      }
      const int pi = static_cast<int>(pit - ports.begin());
      const int s = stream_of(b.stream);
      bn.input_stream[pi] = s;
      bn.back_edge[pi] = b.back_edge;
      if (b.policy) bn.input_policy[pi] = *b.policy;
      pending.push_back({node_idx, pi, s, b.loc});
    }
    for (const auto& [port, b] : ns.outputs) {
      const auto& ports = c.outputs();
      auto pit = std::find_if(ports.begin(), ports.end(), [&](const PortSpec& p) { return p.name == port; });
      if (pit == ports.end()) {
        diags.add(b.loc, ns.name, port,
                  "unknown output port '" + port + "' of " + ns.type + did_you_mean(port, port_names(ports)) +
                      (ports.empty() ? " (it has no outputs)" : " (outputs: " + join(port_names(ports), ", ") + ")"));
        continue;
      }
      const int pi = static_cast<int>(pit - ports.begin());
      const int s = stream_of(b.stream);
      auto& st = g.streams[s];
      if (has_producer(s)) {
        second_producer(b, ns.name, port, s);
        continue;
      }
      st.producer = StreamEnd{node_idx, pi};
      st.type = pit->type;
      producer_loc[s] = b.loc;
      bn.output_stream[pi] = s;
    }
    // Required inputs.
    for (size_t i = 0; i < c.inputs().size(); ++i) {
      if (bn.input_stream[i] < 0 && !c.inputs()[i].optional)
        diags.add(ns.loc, ns.name, c.inputs()[i].name,
                  "input '" + c.inputs()[i].name + "' (" + c.inputs()[i].type + ") is not connected");
    }
    bn.options = resolve_options(c, ns.options, ns.name, ns.loc, diags);
    g.nodes.push_back(std::move(bn));
  }

  // Stream-level checks need every producer known.
  std::vector<std::string> produced;
  for (size_t i = 0; i < g.streams.size(); ++i)
    if (has_producer(static_cast<int>(i))) produced.push_back(g.streams[i].name);
  for (const auto& [who, binding] : untyped_inputs) {
    const auto& st = g.streams[binding.second];
    if (!has_producer(binding.second))
      diags.add(who.loc, who.node, binding.first,
                "dangling input: no node produces stream '" + st.name + "'" + did_you_mean(st.name, produced));
  }
  for (const auto& p : pending) {
    auto& st = g.streams[p.stream];
    const auto& node = g.nodes[p.node];
    const PortSpec& port = node.contract().inputs()[p.port];
    if (untyped_producer.count(p.stream)) continue;  // its producer's type is unknown: reported above
    if (st.producer.node < 0) {
      diags.add(p.loc, node.name, port.name,
                "dangling input: no node produces stream '" + st.name + "'" + did_you_mean(st.name, produced));
      continue;
    }
    if (!types_fit(st.type, port.type)) {
      const auto& prod = g.nodes[st.producer.node];
      diags.add(p.loc, node.name, port.name,
                "type mismatch: stream '" + st.name + "' carries " + st.type + " (from " + prod.name + "." +
                    prod.contract().outputs()[st.producer.port].name + ") but input '" + port.name + "' expects " +
                    port.type);
      continue;
    }
    st.consumers.push_back(StreamEnd{p.node, p.port});
  }

  // Firing: a node that is not a source must have a connected input that fires it.
  for (const auto& node : g.nodes) {
    if (node.is_source()) continue;
    bool any = false, fires = false;
    for (size_t i = 0; i < node.input_stream.size(); ++i) {
      if (node.input_stream[i] < 0) continue;
      any = true;
      if (node.input_policy[i] != InputPolicy::kSample) fires = true;
    }
    if (!any && !node.input_stream.empty())
      diags.add(node.loc, node.name, "", "no input is connected, so the node would never run");
    else if (any && !fires)
      diags.add(node.loc, node.name, "",
                "every connected input is 'sample', so the node never fires; connect a sync/trigger input or set an "
                "input's policy to sync");
  }

  std::vector<std::string> cycle;
  if (!order_graph(g, &cycle)) {
    const int first = g.find_node(cycle.empty() ? "" : cycle.front());
    diags.add(first >= 0 ? g.nodes[first].loc : SourceLoc{spec.file, 0, 0}, cycle.empty() ? "" : cycle.front(), "",
              "cycle: " + join(cycle, " -> ") + " (mark one input 'back_edge: true' if the loop is intended)");
  }

  if (!spec.progress_stream.empty()) {
    g.progress_stream = g.find_stream(spec.progress_stream);
    if (g.progress_stream < 0)
      diags.add(SourceLoc{spec.file, 0, 0}, "", "progress", "progress stream '" + spec.progress_stream + "' does not exist");
  } else {
    // Default: the first connected output of the first source.
    for (const auto& node : g.nodes) {
      if (!node.is_source()) continue;
      for (int s : node.output_stream)
        if (s >= 0) { g.progress_stream = s; break; }
      if (g.progress_stream >= 0) break;
    }
  }
  if (g.nodes.empty() && diags.empty()) diags.add(SourceLoc{spec.file, 0, 0}, "", "", "the graph has no nodes");
  return g;
}

}  // namespace roadwork::core
