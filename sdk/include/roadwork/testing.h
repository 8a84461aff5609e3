// Test harness for node and graph tests (link RoadworkSDK::testing).
//
//   // One node, in process, from its class:
//   auto r = roadwork::testing::NodeRunner::of<Scale>("example.scale", {{"gain", "2.5"}});
//   r.push("IN", roadwork::Packet::make(10, Scalar{4.0}));
//   ASSERT_TRUE(r.run().is_ok());
//   EXPECT_EQ(r.outputs_as<Scalar>("OUT")[0]->value, 10.0);
//
//   // A whole graph file, deterministic, with streams collected into vectors:
//   roadwork::testing::GraphRunner g("graphs/sim_oracle.yaml");
//   g.set("sim.scenario", "scenarios/urban_lane_closure.yaml").collect("roadworks/finished");
//   ASSERT_TRUE(g.run().is_ok()) << g.errors();
//   auto sites = g.packets_as<roadwork::Roadworks>("roadworks/finished");
//
// Both use the same runtime and scheduler as `roadwork run`, so what passes here behaves the same
// in a run.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "roadwork/packet.h"
#include "roadwork/plugin.h"
#include "roadwork/status.h"

namespace roadwork::testing {

// Option values are written as in a graph file (YAML scalars or flow lists: "2.5", "[1, 2]").
using OptionStrings = std::map<std::string, std::string>;

class NodeRunner {
 public:
  // A node class compiled into the test; `type_name` is how it is reported in errors.
  template <class T>
  static NodeRunner of(const std::string& type_name, const OptionStrings& options = {}) {
    return NodeRunner(node_type<T>(type_name.c_str(), kind::kUtility, "in-process node under test"),
                      type_name, options);
  }
  // A node type from the plugin search path (as `roadwork plugins` lists them).
  static NodeRunner from_type(const std::string& type_name, const OptionStrings& options = {});

  NodeRunner(NodeRunner&&) noexcept;
  NodeRunner& operator=(NodeRunner&&) noexcept;
  ~NodeRunner();

  // Queue a packet for an input port. Packets of all ports are delivered in timestamp order
  // (ties: push order) with the node's input policies, exactly as the scheduler does.
  NodeRunner& push(const std::string& port, Packet packet);
  template <class T>
  NodeRunner& push(const std::string& port, Timestamp t, T value) {
    return push(port, Packet::make<T>(t, std::move(value)));
  }

  // Opens the node (first call), delivers the queued packets, and, when `close` is true,
  // closes it. Can be called repeatedly with close=false to feed more packets in steps.
  Status run(bool close = true);

  const std::vector<Packet>& outputs(const std::string& port) const;
  template <class T>
  std::vector<std::shared_ptr<const T>> outputs_as(const std::string& port) const {
    std::vector<std::shared_ptr<const T>> out;
    for (const auto& p : outputs(port))
      if (auto v = p.share<T>()) out.push_back(std::move(v));
    return out;
  }
  // Output folder the node sees: unless set before run(), a fresh temporary folder that goes with
  // the runner (set ROADWORK_KEEP_TEST_OUTPUT=1 to keep it). A folder set here is never removed.
  NodeRunner& out_dir(const std::string& dir);
  const std::string& out_dir() const;

 private:
  NodeRunner(const roadwork_node_type_v1& type, const std::string& type_name, const OptionStrings& options);
  NodeRunner(const std::string& registered_type, const OptionStrings& options);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class GraphRunner {
 public:
  explicit GraphRunner(const std::string& graph_file);
  GraphRunner(GraphRunner&&) noexcept;
  ~GraphRunner();

  // Same as `--set node.option=value`.
  GraphRunner& set(const std::string& node_option, const std::string& value);
  // Keep every packet of this stream.
  GraphRunner& collect(const std::string& stream);
  // Output folder of the run; the same rule as NodeRunner::out_dir.
  GraphRunner& out_dir(const std::string& dir);
  const std::string& out_dir() const;

  // Run in real-time mode instead (threads, bounded queues; `speed` x real time, 0 = unpaced):
  // for graphs with live sources, such as DDS subscribers, which deterministic mode refuses.
  GraphRunner& realtime(double speed = 0.0);

  // Validates and runs the graph, deterministic unless realtime() was called.
  Status run();
  // All validation diagnostics / the runtime error, one per line.
  std::string errors() const;
  // Per-node statistics table of the last run.
  std::string report() const;

  const std::vector<Packet>& packets(const std::string& stream) const;
  template <class T>
  std::vector<std::shared_ptr<const T>> packets_as(const std::string& stream) const {
    std::vector<std::shared_ptr<const T>> out;
    for (const auto& p : packets(stream))
      if (auto v = p.share<T>()) out.push_back(std::move(v));
    return out;
  }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace roadwork::testing
