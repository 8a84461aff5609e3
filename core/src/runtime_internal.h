// State shared by runtime.cpp and the two scheduler files. Not installed.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <queue>
#include <thread>

#include "roadwork_core/runtime.h"

namespace roadwork::core {

class NodeContext final : public Context {
 public:
  NodeContext(Runtime* rt, int node) : rt_(rt), node_(node) {}
  std::string_view node_name() const override;
  Timestamp timestamp() const override;
  const Packet* input(std::string_view port) const override;
  bool fired(std::string_view port) const override;
  void emit(std::string_view port, Packet packet) override;
  bool connected(std::string_view port) const override;
  void finish() override;
  bool stop_requested() const override { return rt_->stop_requested(); }
  std::string output_path(std::string_view file) const override;
  void log(LogLevel level, std::string_view message) override;

 private:
  Runtime* rt_;
  int node_;
};

class NodeOpenContext final : public OpenContext {
 public:
  NodeOpenContext(Runtime* rt, int node) : rt_(rt), node_(node) {}
  std::string_view node_name() const override;
  const Options& options() const override;
  std::string output_path(std::string_view file) const override;
  bool connected(std::string_view port) const override;
  void log(LogLevel level, std::string_view message) override;

 private:
  Runtime* rt_;
  int node_;
};

struct Runtime::NodeRuntime {
  const BuiltNode* spec = nullptr;
  Node* node = nullptr;
  std::unique_ptr<NodeContext> ctx;
  std::unique_ptr<NodeOpenContext> octx;

  std::vector<Packet> latest;               // per input: last packet (sample inputs)
  std::vector<std::deque<Packet>> sync_q;   // per input: waiting packets (sync inputs)
  std::vector<int> sync_inputs;             // connected sync inputs

  // The firing in progress.
  std::vector<const Packet*> current;
  std::vector<char> fired;
  Timestamp fire_ts = 0;

  std::vector<Timestamp> last_out_ts;  // per output, to refuse decreasing timestamps
  std::vector<char> has_out;
  NodeStats stats;
  bool opened = false, closed = false, failed = false, finished = false;
  bool emitted = false;          // during a source poll
  int pending_events = 0;        // source: its packets still in the deterministic queue
  int empty_polls = 0;
  std::int64_t empty_since_ns = 0;  // when the current run of empty polls began
  Status emit_error;

  // Real-time mode.
  std::mutex mu;
  std::condition_variable cv;        // work arrived
  std::condition_variable space_cv;  // room in the mailbox (block policy)
  std::deque<std::pair<int, Packet>> mailbox;
  std::vector<int> queued;           // per input, packets in the mailbox
  std::uint64_t mailbox_drops = 0;   // guarded by mu
  std::thread thread;
};

struct Runtime::Impl {
  struct Event {
    Timestamp ts;
    std::uint64_t seq;
    int stream;
    int source;  // emitting source node, -1 otherwise
    Packet packet;
  };
  struct Later {
    bool operator()(const Event& a, const Event& b) const {
      return a.ts != b.ts ? a.ts > b.ts : a.seq > b.seq;
    }
  };

  std::vector<std::unique_ptr<NodeRuntime>> nodes;
  std::priority_queue<Event, std::vector<Event>, Later> queue;
  std::uint64_t seq = 0;
  bool realtime_active = false;  // publish() routes to mailboxes

  std::map<int, std::vector<Packet>> collected;  // by stream
  std::vector<char> collect_stream;
  std::mutex collect_mu;

  mutable std::mutex error_mu;
  Status first_error;
  std::mutex log_mu;

  // Progress.
  std::atomic<std::uint64_t> frames{0};
  std::atomic<Timestamp> first_ts{INT64_MIN};
  std::atomic<Timestamp> last_ts{INT64_MIN};
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_progress = start;
  double wall_s = 0.0;

  // Real-time bookkeeping.
  std::atomic<std::int64_t> in_flight{0};
  std::atomic<int> sources_running{0};
  std::atomic<bool> workers_stop{false};
  std::mutex idle_mu;
  std::condition_variable idle_cv;
  std::chrono::steady_clock::time_point pace_start;
  Timestamp pace_t0 = INT64_MIN;
  std::mutex pace_mu;

  static const std::vector<Packet> kNoPackets;
};

int find_port(const std::vector<PortSpec>& ports, std::string_view name);
std::int64_t now_ns();

}  // namespace roadwork::core
