// Whole-graph validation: a GraphSpec checked against the registry becomes a BuiltGraph whose
// nodes, ports, streams and options are all known to fit together.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <roadwork/contract.h>
#include <roadwork/options.h>

#include "roadwork_core/diagnostics.h"
#include "roadwork_core/graph_file.h"
#include "roadwork_core/registry.h"

namespace roadwork::core {

struct BuiltNode {
  std::string name;
  const NodeTypeInfo* type = nullptr;
  Options options;
  SourceLoc loc;
  // Indexed like the contract's ports; -1 = unconnected.
  std::vector<int> input_stream;
  std::vector<InputPolicy> input_policy;
  std::vector<bool> back_edge;
  std::vector<int> output_stream;
  int queue_size = 8;
  DropPolicy drop = DropPolicy::kDropOldest;

  const Contract& contract() const { return type->contract; }
  bool is_source() const { return type->contract.is_source(); }
};

struct StreamEnd {
  int node = -1;
  int port = -1;
};

struct BuiltStream {
  std::string name;
  std::string type;  // message type of the producer port
  StreamEnd producer;
  std::vector<StreamEnd> consumers;
};

struct BuiltGraph {
  std::string file;
  std::string description;
  std::vector<BuiltNode> nodes;
  std::vector<BuiltStream> streams;
  std::vector<int> topo_order;  // producers before consumers (back edges ignored)
  int progress_stream = -1;

  int find_stream(const std::string& name) const;
  int find_node(const std::string& name) const;
};

// Reports every problem; the graph is runnable only if `diags` stayed empty.
BuiltGraph build_graph(const GraphSpec& spec, const Registry& registry, Diagnostics& diags);

// Computes topo_order; returns false (and fills `cycle` with node names) if there is a cycle
// that no back edge breaks.
bool order_graph(BuiltGraph& g, std::vector<std::string>* cycle);

}  // namespace roadwork::core
