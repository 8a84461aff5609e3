// Running a validated graph: node instances, their contexts, packet delivery with the input
// policies, and the two schedulers.
//
// Deterministic mode: one thread; every packet goes through one queue ordered by (timestamp,
// emission order); sources are polled so that each keeps exactly one packet queued, which makes
// the queue's head the globally earliest packet. Same input, same output, bit for bit.
//
// Real-time mode: one thread per node, a bounded mailbox per node with its drop policy, sources
// paced to the wall clock (`speed` x real time; 0 = as fast as they go, live sources unpaced).
//
// Both end the same way: sources stop, packets in flight are delivered, then nodes are closed in
// topological order and whatever a node emits while closing (a flushed roadwork, say) reaches its
// consumers before they close. A failing node stops the run the same orderly way.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <roadwork/node.h>

#include "roadwork_core/graph_builder.h"
#include "roadwork_core/stats.h"

namespace roadwork::core {

enum class Mode { kDeterministic, kRealtime };

struct Progress {
  std::uint64_t frames = 0;  // packets on the graph's progress stream
  double sim_s = 0.0;        // sensor time covered
  double wall_s = 0.0;
};

struct RuntimeOptions {
  std::string out_dir;                  // created at open(); "" = current folder
  LogLevel log_level = LogLevel::kInfo;
  std::function<void(LogLevel, const std::string& node, const std::string& message)> log_sink;  // default: stderr
  std::vector<std::string> collect;     // streams whose packets are kept (tests)
  double speed = 1.0;                   // real-time mode: pace factor, 0 = unpaced
  std::function<void(const Progress&)> on_progress;
  double progress_interval_s = 1.0;
};

class Runtime {
 public:
  Runtime(BuiltGraph graph, RuntimeOptions options);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // Creates and opens every node in topological order.
  Status open();
  // Runs to the end of all sources (or a stop request / failure), then closes every node.
  Status run(Mode mode);
  // Thread-safe; only stores a flag (safe to call from a signal handler's relay thread).
  void request_stop();
  bool stop_requested() const { return stop_.load(); }
  // The flag behind request_stop(); lock-free, so a signal handler may set it directly.
  std::atomic<bool>* stop_flag() { return &stop_; }

  // Harness access (deterministic mode only): queue a packet on a stream, deliver everything
  // queued, close the nodes.
  Status inject(int stream, Packet packet);
  Status drain();
  Status close();

  const BuiltGraph& graph() const { return graph_; }
  RunStats stats(Mode mode) const;
  const std::vector<Packet>& collected(const std::string& stream) const;
  // The first error of the run (ok if none).
  Status error() const;

  struct NodeRuntime;  // defined in runtime.cpp

 private:
  friend class NodeContext;
  friend class NodeOpenContext;

  void publish(int node, int stream, Packet packet);
  void deliver_event(int stream, const Packet& packet);
  void deliver_to(int node, int port, const Packet& packet);
  void try_sync(int node);
  void fire(int node, Timestamp ts);
  void poll_source(int node);
  void fail(int node, Status status);
  void log(LogLevel level, const std::string& node, const std::string& message);
  void report_progress(bool force);
  void close_all();

  Status run_deterministic();
  Status run_realtime();
  void worker_loop(int node);
  void source_loop(int node);
  void enqueue_realtime(int consumer, int port, const Packet& packet);
  void pace(Timestamp ts);

  struct Impl;
  BuiltGraph graph_;
  RuntimeOptions options_;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
};

}  // namespace roadwork::core
