// Deterministic scheduler: one thread, one queue ordered by (timestamp, emission order).
#include "runtime_internal.h"

namespace roadwork::core {

Status Runtime::run_deterministic() {
  for (const auto& n : impl_->nodes) {
    if (n->spec->is_source() && n->spec->contract().is_live())
      return Status::precondition("live source '" + n->spec->name +
                                  "' cannot run in deterministic mode (use --realtime, or a recorded source)");
  }
  std::vector<int> sources;
  for (int idx : graph_.topo_order)
    if (graph_.nodes[idx].is_source()) sources.push_back(idx);

  std::uint64_t events = 0;
  for (;;) {
    // Each live source keeps one packet queued, so the queue's head is the earliest packet of
    // the whole graph. After a stop request sources are no longer polled, but everything already
    // queued is still delivered: a finished roadwork on its way to a writer is never dropped.
    if (!stop_requested()) {
      for (int s : sources) {
        auto& n = *impl_->nodes[s];
        while (!n.finished && !n.failed && n.pending_events == 0 && !stop_requested()) poll_source(s);
      }
    }
    if (impl_->queue.empty()) break;
    Impl::Event ev = impl_->queue.top();
    impl_->queue.pop();
    if (ev.source >= 0) --impl_->nodes[ev.source]->pending_events;
    deliver_event(ev.stream, ev.packet);
    if ((++events & 63) == 0) report_progress(false);
  }
  return Status::ok();
}

}  // namespace roadwork::core
