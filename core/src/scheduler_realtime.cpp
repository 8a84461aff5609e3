// Real-time scheduler: a thread per node, bounded mailboxes with drop policies, sources paced to
// the wall clock.
#include <algorithm>

#include "runtime_internal.h"

namespace roadwork::core {

void Runtime::pace(Timestamp ts) {
  if (options_.speed <= 0.0) return;
  std::chrono::steady_clock::time_point target;
  {
    std::lock_guard<std::mutex> lock(impl_->pace_mu);
    if (impl_->pace_t0 == INT64_MIN) {
      impl_->pace_t0 = ts;
      impl_->pace_start = std::chrono::steady_clock::now();
    }
    const double offset_ns = static_cast<double>(ts - impl_->pace_t0) / options_.speed;
    target = impl_->pace_start + std::chrono::nanoseconds(static_cast<std::int64_t>(offset_ns));
  }
  // Sleep in short steps so a stop request is honoured promptly.
  while (!stop_requested()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= target) return;
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(target - now, std::chrono::milliseconds(50)));
  }
}

void Runtime::enqueue_realtime(int consumer, int port, const Packet& packet) {
  auto& n = *impl_->nodes[consumer];
  std::unique_lock<std::mutex> lock(n.mu);
  const int cap = n.spec->queue_size;
  if (n.queued[port] >= cap) {
    switch (n.spec->drop) {
      case DropPolicy::kBlock:
        // After a stop request nothing waits any more: the packet is queued beyond capacity
        // rather than lost.
        n.space_cv.wait(lock, [&] { return n.queued[port] < cap || stop_requested() || impl_->workers_stop.load(); });
        break;
      case DropPolicy::kDropNewest:
        ++n.mailbox_drops;
        return;
      case DropPolicy::kDropOldest: {
        auto it = std::find_if(n.mailbox.begin(), n.mailbox.end(), [&](const auto& e) { return e.first == port; });
        if (it != n.mailbox.end()) {
          n.mailbox.erase(it);
          --n.queued[port];
          ++n.mailbox_drops;
          --impl_->in_flight;
        }
        break;
      }
    }
  }
  n.mailbox.emplace_back(port, packet);
  ++n.queued[port];
  ++impl_->in_flight;
  lock.unlock();
  n.cv.notify_one();
}

void Runtime::worker_loop(int idx) {
  auto& n = *impl_->nodes[idx];
  for (;;) {
    std::unique_lock<std::mutex> lock(n.mu);
    n.cv.wait(lock, [&] { return !n.mailbox.empty() || impl_->workers_stop.load(); });
    if (n.mailbox.empty()) return;
    auto [port, packet] = std::move(n.mailbox.front());
    n.mailbox.pop_front();
    --n.queued[port];
    lock.unlock();
    n.space_cv.notify_all();
    deliver_to(idx, port, packet);
    if (--impl_->in_flight == 0) {
      std::lock_guard<std::mutex> idle(impl_->idle_mu);
      impl_->idle_cv.notify_all();
    }
  }
}

void Runtime::source_loop(int idx) {
  auto& n = *impl_->nodes[idx];
  while (!n.finished && !n.failed && !stop_requested()) poll_source(idx);
  if (--impl_->sources_running == 0) {
    std::lock_guard<std::mutex> idle(impl_->idle_mu);
    impl_->idle_cv.notify_all();
  }
}

Status Runtime::run_realtime() {
  impl_->realtime_active = true;
  std::vector<int> sources, workers;
  for (int idx : graph_.topo_order) (graph_.nodes[idx].is_source() ? sources : workers).push_back(idx);
  for (int idx : workers) impl_->nodes[idx]->thread = std::thread(&Runtime::worker_loop, this, idx);
  impl_->sources_running = static_cast<int>(sources.size());
  for (int idx : sources) impl_->nodes[idx]->thread = std::thread(&Runtime::source_loop, this, idx);

  // Done when every source has finished and nothing is queued or being processed. After a stop
  // request, queued packets are still processed, for at most kDrainLimit.
  constexpr auto kDrainLimit = std::chrono::seconds(10);
  std::chrono::steady_clock::time_point stop_seen{};
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(impl_->idle_mu);
      impl_->idle_cv.wait_for(lock, std::chrono::milliseconds(100));
    }
    report_progress(false);
    if (impl_->sources_running.load() == 0 && impl_->in_flight.load() == 0) break;
    if (stop_requested()) {
      const auto now = std::chrono::steady_clock::now();
      if (stop_seen == std::chrono::steady_clock::time_point{}) stop_seen = now;
      if (impl_->sources_running.load() == 0 && now - stop_seen > kDrainLimit) {
        log(LogLevel::kWarning, "runtime", "stopping with packets still queued (a node did not drain in time)");
        break;
      }
    }
  }
  impl_->workers_stop = true;
  for (auto& n : impl_->nodes) {
    {
      std::lock_guard<std::mutex> lock(n->mu);
    }
    n->cv.notify_all();
    n->space_cv.notify_all();
  }
  for (auto& n : impl_->nodes)
    if (n->thread.joinable()) n->thread.join();
  impl_->realtime_active = false;
  return Status::ok();
}

}  // namespace roadwork::core
