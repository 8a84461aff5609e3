#include "roadwork_core/runtime.h"

#include <cstdio>
#include <filesystem>

#include "runtime_internal.h"

namespace roadwork::core {

const std::vector<Packet> Runtime::Impl::kNoPackets;

int find_port(const std::vector<PortSpec>& ports, std::string_view name) {
  for (size_t i = 0; i < ports.size(); ++i)
    if (ports[i].name == name) return static_cast<int>(i);
  return -1;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

namespace {
const char* level_name(LogLevel l) {
  switch (l) {
    case LogLevel::kDebug: return "debug";
    case LogLevel::kInfo: return "info";
    case LogLevel::kWarning: return "warning";
    case LogLevel::kError: return "error";
  }
  return "";
}
std::string join_out(const std::string& dir, std::string_view file) {
  std::filesystem::path f{std::string(file)};
  if (f.is_absolute() || dir.empty()) return f.string();
  return (std::filesystem::path(dir) / f).string();
}
}  // namespace

// ------------------------------------------------------------------ contexts
std::string_view NodeContext::node_name() const { return rt_->graph_.nodes[node_].name; }
Timestamp NodeContext::timestamp() const { return rt_->impl_->nodes[node_]->fire_ts; }

const Packet* NodeContext::input(std::string_view port) const {
  auto& n = *rt_->impl_->nodes[node_];
  const int i = find_port(n.spec->contract().inputs(), port);
  return i < 0 ? nullptr : n.current[i];
}

bool NodeContext::fired(std::string_view port) const {
  auto& n = *rt_->impl_->nodes[node_];
  const int i = find_port(n.spec->contract().inputs(), port);
  return i >= 0 && n.fired[i];
}

void NodeContext::emit(std::string_view port, Packet packet) {
  auto& n = *rt_->impl_->nodes[node_];
  const int o = find_port(n.spec->contract().outputs(), port);
  if (o < 0) {
    if (n.emit_error.is_ok()) n.emit_error = Status::internal("emit on undeclared output port '" + std::string(port) + "'");
    return;
  }
  if (packet.empty()) {
    if (n.emit_error.is_ok()) n.emit_error = Status::internal("emitted an empty packet", std::string(port));
    return;
  }
  const auto& spec = n.spec->contract().outputs()[o];
  if (spec.type != kAnyType && packet.type() != spec.type) {
    if (n.emit_error.is_ok())
      n.emit_error = Status::internal("emitted a " + std::string(packet.type()) + " packet on a " + spec.type + " port",
                                      std::string(port));
    return;
  }
  if (n.has_out[o] && packet.timestamp() < n.last_out_ts[o]) {
    if (n.emit_error.is_ok())
      n.emit_error = Status::internal("timestamp went backwards (" + std::to_string(packet.timestamp()) + " ns after " +
                                          std::to_string(n.last_out_ts[o]) + " ns)",
                                      std::string(port));
    return;
  }
  n.has_out[o] = 1;
  n.last_out_ts[o] = packet.timestamp();
  n.emitted = true;
  ++n.stats.packets_out;
  const int stream = n.spec->output_stream[o];
  if (stream >= 0) rt_->publish(node_, stream, std::move(packet));
}

bool NodeContext::connected(std::string_view port) const {
  const auto& spec = rt_->graph_.nodes[node_];
  const int i = find_port(spec.contract().inputs(), port);
  if (i >= 0) return spec.input_stream[i] >= 0;
  const int o = find_port(spec.contract().outputs(), port);
  return o >= 0 && spec.output_stream[o] >= 0;
}

void NodeContext::finish() { rt_->impl_->nodes[node_]->finished = true; }
std::string NodeContext::output_path(std::string_view file) const { return join_out(rt_->options_.out_dir, file); }
void NodeContext::log(LogLevel level, std::string_view message) {
  rt_->log(level, rt_->graph_.nodes[node_].name, std::string(message));
}

std::string_view NodeOpenContext::node_name() const { return rt_->graph_.nodes[node_].name; }
const Options& NodeOpenContext::options() const { return rt_->graph_.nodes[node_].options; }
std::string NodeOpenContext::output_path(std::string_view file) const { return join_out(rt_->options_.out_dir, file); }
bool NodeOpenContext::connected(std::string_view port) const {
  const auto& spec = rt_->graph_.nodes[node_];
  const int i = find_port(spec.contract().inputs(), port);
  if (i >= 0) return spec.input_stream[i] >= 0;
  const int o = find_port(spec.contract().outputs(), port);
  return o >= 0 && spec.output_stream[o] >= 0;
}
void NodeOpenContext::log(LogLevel level, std::string_view message) {
  rt_->log(level, rt_->graph_.nodes[node_].name, std::string(message));
}

// ------------------------------------------------------------------ lifecycle
Runtime::Runtime(BuiltGraph graph, RuntimeOptions options)
    : graph_(std::move(graph)), options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  impl_->collect_stream.assign(graph_.streams.size(), 0);
  for (const auto& name : options_.collect) {
    const int s = graph_.find_stream(name);
    if (s >= 0) {
      impl_->collect_stream[s] = 1;
      impl_->collected[s];
    }
  }
  for (size_t i = 0; i < graph_.nodes.size(); ++i) {
    auto n = std::make_unique<NodeRuntime>();
    n->spec = &graph_.nodes[i];
    const size_t ni = n->spec->contract().inputs().size(), no = n->spec->contract().outputs().size();
    n->latest.resize(ni);
    n->sync_q.resize(ni);
    n->current.assign(ni, nullptr);
    n->fired.assign(ni, 0);
    n->queued.assign(ni, 0);
    n->last_out_ts.assign(no, 0);
    n->has_out.assign(no, 0);
    for (size_t p = 0; p < ni; ++p)
      if (n->spec->input_stream[p] >= 0 && n->spec->input_policy[p] == InputPolicy::kSync)
        n->sync_inputs.push_back(static_cast<int>(p));
    n->stats.name = n->spec->name;
    n->stats.type = n->spec->type->name;
    n->stats.queue_size = n->spec->queue_size;
    n->stats.drop_policy = drop_policy_name(n->spec->drop);
    n->ctx = std::make_unique<NodeContext>(this, static_cast<int>(i));
    n->octx = std::make_unique<NodeOpenContext>(this, static_cast<int>(i));
    impl_->nodes.push_back(std::move(n));
  }
}

Runtime::~Runtime() {
  for (auto& n : impl_->nodes) {
    if (n->thread.joinable()) n->thread.join();
    if (n->node) n->spec->type->destroy(n->node);
    n->node = nullptr;
  }
}

Status Runtime::open() {
  if (!options_.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options_.out_dir, ec);
    if (ec) return Status::not_found("cannot create output folder " + options_.out_dir + ": " + ec.message());
  }
  for (int idx : graph_.topo_order) {
    auto& n = *impl_->nodes[idx];
    void* obj = n.spec->type->create();
    if (!obj) {
      Status st = Status::internal("could not construct node of type " + n.spec->type->name);
      st.with_node(n.spec->name);
      close_all();
      return st;
    }
    n.node = static_cast<Node*>(obj);
    Status st = n.node->open(*n.octx);
    if (!st.is_ok()) {
      st.with_node(n.spec->name);
      {
        std::lock_guard<std::mutex> lock(impl_->error_mu);
        if (impl_->first_error.is_ok()) impl_->first_error = st;
      }
      close_all();
      return st;
    }
    n.opened = true;
  }
  return Status::ok();
}

void Runtime::request_stop() { stop_.store(true); }

Status Runtime::error() const {
  std::lock_guard<std::mutex> lock(impl_->error_mu);
  return impl_->first_error;
}

void Runtime::fail(int node, Status status) {
  auto& n = *impl_->nodes[node];
  n.failed = true;
  status.with_node(n.spec->name);
  {
    std::lock_guard<std::mutex> lock(impl_->error_mu);
    if (impl_->first_error.is_ok()) impl_->first_error = status;
  }
  log(LogLevel::kError, n.spec->name, status.message() + (status.port().empty() ? "" : " (port " + status.port() + ")"));
  request_stop();
}

void Runtime::log(LogLevel level, const std::string& node, const std::string& message) {
  if (static_cast<int>(level) < static_cast<int>(options_.log_level)) return;
  std::lock_guard<std::mutex> lock(impl_->log_mu);
  if (options_.log_sink) {
    options_.log_sink(level, node, message);
    return;
  }
  std::fprintf(stderr, "[%s] %s: %s\n", level_name(level), node.c_str(), message.c_str());
}

// ------------------------------------------------------------------ delivery
void Runtime::publish(int node, int stream, Packet packet) {
  if (impl_->collect_stream[stream]) {
    std::lock_guard<std::mutex> lock(impl_->collect_mu);
    impl_->collected[stream].push_back(packet);
  }
  if (impl_->realtime_active) {
    if (node >= 0 && graph_.nodes[node].is_source() && !graph_.nodes[node].contract().is_live()) pace(packet.timestamp());
    if (stream == graph_.progress_stream) ++impl_->frames;
    Timestamp first = impl_->first_ts.load();
    if (first == INT64_MIN) impl_->first_ts.compare_exchange_strong(first, packet.timestamp());
    if (packet.timestamp() > impl_->last_ts.load()) impl_->last_ts.store(packet.timestamp());
    for (const auto& c : graph_.streams[stream].consumers) enqueue_realtime(c.node, c.port, packet);
    return;
  }
  const bool from_source = node >= 0 && graph_.nodes[node].is_source();
  if (from_source) ++impl_->nodes[node]->pending_events;
  impl_->queue.push(Impl::Event{packet.timestamp(), impl_->seq++, stream, from_source ? node : -1, std::move(packet)});
}

void Runtime::deliver_event(int stream, const Packet& packet) {
  if (stream == graph_.progress_stream) ++impl_->frames;
  if (impl_->first_ts.load() == INT64_MIN) impl_->first_ts.store(packet.timestamp());
  if (packet.timestamp() > impl_->last_ts.load()) impl_->last_ts.store(packet.timestamp());
  for (const auto& c : graph_.streams[stream].consumers) deliver_to(c.node, c.port, packet);
}

void Runtime::deliver_to(int node, int port, const Packet& packet) {
  auto& n = *impl_->nodes[node];
  ++n.stats.packets_in;
  if (n.failed || n.closed || !n.opened) {
    ++n.stats.drops;
    return;
  }
  switch (n.spec->input_policy[port]) {
    case InputPolicy::kSample:
      n.latest[port] = packet;
      break;
    case InputPolicy::kTrigger:
      n.current[port] = &packet;
      n.fired[port] = 1;
      fire(node, packet.timestamp());
      break;
    case InputPolicy::kSync:
      n.sync_q[port].push_back(packet);
      try_sync(node);
      break;
  }
}

void Runtime::try_sync(int node) {
  auto& n = *impl_->nodes[node];
  for (;;) {
    Timestamp t = INT64_MIN;
    for (int p : n.sync_inputs) {
      if (n.sync_q[p].empty()) return;
      t = std::max(t, n.sync_q[p].front().timestamp());
    }
    // Heads older than the newest head can never be matched: their partners were skipped.
    bool ready = true;
    for (int p : n.sync_inputs) {
      auto& q = n.sync_q[p];
      while (!q.empty() && q.front().timestamp() < t) {
        q.pop_front();
        ++n.stats.drops;
      }
      if (q.empty()) ready = false;
    }
    if (!ready) return;
    std::vector<Packet> held;
    held.reserve(n.sync_inputs.size());
    for (int p : n.sync_inputs) {
      held.push_back(std::move(n.sync_q[p].front()));
      n.sync_q[p].pop_front();
    }
    for (size_t k = 0; k < n.sync_inputs.size(); ++k) {
      n.current[n.sync_inputs[k]] = &held[k];
      n.fired[n.sync_inputs[k]] = 1;
    }
    fire(node, t);
    if (n.failed) return;
  }
}

void Runtime::fire(int node, Timestamp ts) {
  auto& n = *impl_->nodes[node];
  const auto& inputs = n.spec->contract().inputs();
  for (size_t p = 0; p < inputs.size(); ++p)
    if (n.spec->input_policy[p] == InputPolicy::kSample && !n.latest[p].empty()) n.current[p] = &n.latest[p];
  n.fire_ts = ts;
  const std::int64_t t0 = now_ns();
  Status st = n.node->process(*n.ctx);
  n.stats.latency.add(now_ns() - t0);
  ++n.stats.calls;
  std::fill(n.current.begin(), n.current.end(), nullptr);
  std::fill(n.fired.begin(), n.fired.end(), 0);
  if (!st.is_ok()) fail(node, st);
  else if (!n.emit_error.is_ok()) fail(node, n.emit_error);
}

void Runtime::poll_source(int node) {
  // A source that returns at once without emitting or finishing, again and again, is a bug (it
  // would spin forever); one that waits in process() for data (a socket, a DDS reader) is not,
  // however long its ECU stays silent. So the limit counts only polls at spinning speed: 100000
  // of them within 10 s (an average under 100 us).
  constexpr int kMaxEmptyPolls = 100000;
  constexpr std::int64_t kSpinWindowNs = 10'000'000'000;
  auto& n = *impl_->nodes[node];
  n.emitted = false;
  const std::int64_t t0 = now_ns();
  Status st = n.node->process(*n.ctx);
  n.stats.latency.add(now_ns() - t0);
  ++n.stats.calls;
  if (!st.is_ok()) {
    fail(node, st);
    return;
  }
  if (!n.emit_error.is_ok()) {
    fail(node, n.emit_error);
    return;
  }
  if (n.emitted) {
    n.empty_polls = 0;
    n.empty_since_ns = 0;
    for (size_t o = 0; o < n.has_out.size(); ++o)
      if (n.has_out[o]) n.fire_ts = std::max(n.fire_ts, n.last_out_ts[o]);
  } else if (!n.finished && !n.spec->contract().is_live()) {
    if (n.empty_polls++ == 0) n.empty_since_ns = t0;
    if (n.empty_polls > kMaxEmptyPolls) {
      if (now_ns() - n.empty_since_ns < kSpinWindowNs) {
        fail(node, Status::internal("source emitted nothing in " + std::to_string(kMaxEmptyPolls) +
                                    " polls and did not finish"));
        return;
      }
      n.empty_polls = 0;  // slow polls: it waits for data; start counting afresh
    }
  }
}

void Runtime::report_progress(bool force) {
  if (!options_.on_progress) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && std::chrono::duration<double>(now - impl_->last_progress).count() < options_.progress_interval_s) return;
  impl_->last_progress = now;
  Progress p;
  p.frames = impl_->frames.load();
  const Timestamp first = impl_->first_ts.load(), last = impl_->last_ts.load();
  p.sim_s = first == INT64_MIN ? 0.0 : to_seconds(last - first);
  p.wall_s = std::chrono::duration<double>(now - impl_->start).count();
  options_.on_progress(p);
}

void Runtime::close_all() {
  impl_->realtime_active = false;
  for (int idx : graph_.topo_order) {
    auto& n = *impl_->nodes[idx];
    if (n.opened && !n.closed) {
      n.fire_ts = std::max(n.fire_ts, impl_->last_ts.load() == INT64_MIN ? 0 : impl_->last_ts.load());
      std::fill(n.current.begin(), n.current.end(), nullptr);
      for (size_t p = 0; p < n.latest.size(); ++p)
        if (n.spec->input_policy[p] == InputPolicy::kSample && !n.latest[p].empty()) n.current[p] = &n.latest[p];
      Status st = n.node->close(*n.ctx);
      std::fill(n.current.begin(), n.current.end(), nullptr);
      if (!st.is_ok()) fail(idx, st);
      else if (!n.emit_error.is_ok()) fail(idx, n.emit_error);
    }
    n.closed = true;
    // What the node emitted while closing reaches its consumers, which close later.
    while (!impl_->queue.empty()) {
      Impl::Event ev = impl_->queue.top();
      impl_->queue.pop();
      if (ev.source >= 0) --impl_->nodes[ev.source]->pending_events;
      deliver_event(ev.stream, ev.packet);
    }
  }
}

Status Runtime::close() {
  close_all();
  return error();
}

Status Runtime::run(Mode mode) {
  impl_->start = std::chrono::steady_clock::now();
  impl_->last_progress = impl_->start;
  Status st = mode == Mode::kDeterministic ? run_deterministic() : run_realtime();
  close_all();
  impl_->wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - impl_->start).count();
  report_progress(true);
  if (!st.is_ok()) return st;
  return error();
}

Status Runtime::inject(int stream, Packet packet) {
  if (stream < 0 || stream >= static_cast<int>(graph_.streams.size())) return Status::invalid("no such stream");
  publish(-1, stream, std::move(packet));
  return Status::ok();
}

Status Runtime::drain() {
  while (!impl_->queue.empty()) {
    Impl::Event ev = impl_->queue.top();
    impl_->queue.pop();
    if (ev.source >= 0) --impl_->nodes[ev.source]->pending_events;
    deliver_event(ev.stream, ev.packet);
  }
  return error();
}

RunStats Runtime::stats(Mode mode) const {
  RunStats s;
  s.mode = mode == Mode::kDeterministic ? "deterministic" : "realtime";
  s.wall_s = impl_->wall_s;
  const Timestamp first = impl_->first_ts.load(), last = impl_->last_ts.load();
  s.sim_s = first == INT64_MIN ? 0.0 : to_seconds(last - first);
  s.frames = impl_->frames.load();
  for (const auto& n : impl_->nodes) {
    s.nodes.push_back(n->stats);
    std::lock_guard<std::mutex> lock(n->mu);
    s.nodes.back().drops += n->mailbox_drops;
    s.nodes.back().queue_drops = n->mailbox_drops;
  }
  return s;
}

const std::vector<Packet>& Runtime::collected(const std::string& stream) const {
  const int s = graph_.find_stream(stream);
  auto it = impl_->collected.find(s);
  return it == impl_->collected.end() ? Impl::kNoPackets : it->second;
}

}  // namespace roadwork::core
