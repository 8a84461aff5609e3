// Scheduler overhead per packet hop in deterministic mode.
//
// A counter feeds a chain of `hops` pass-through nodes (example.scale). The time per hop is the
// run time divided by packets x hops, so it contains queueing, ordering, delivery, context
// lookups and the node call itself (a multiply), but no real work.
#include <benchmark/benchmark.h>

#include <string>

#include "roadwork_core/graph_builder.h"
#include "roadwork_core/runtime.h"

using namespace roadwork;
using namespace roadwork::core;

namespace {

std::string chain(int hops, int packets) {
  std::string g = "nodes:\n  - name: src\n    type: example.counter\n    options: {count: " + std::to_string(packets) +
                  ", rate_hz: 1000}\n    outputs: {OUT: s0}\n";
  for (int h = 0; h < hops; ++h) {
    g += "  - name: n" + std::to_string(h) + "\n    type: example.scale\n    inputs: {IN: s" + std::to_string(h) +
         "}\n    outputs: {OUT: s" + std::to_string(h + 1) + "}\n";
  }
  return g;
}

void BM_DeterministicHop(benchmark::State& state) {
  const int hops = static_cast<int>(state.range(0));
  const int packets = 20000;
  Registry registry;
  registry.load_default();
  const std::string text = chain(hops, packets);
  for (auto _ : state) {
    state.PauseTiming();
    Diagnostics d;
    GraphSpec spec = load_graph_text(text, "/tmp/bench.yaml", {}, d);
    BuiltGraph g = build_graph(spec, registry, d);
    if (!d.empty()) {
      state.SkipWithError(d.to_string().c_str());
      return;
    }
    RuntimeOptions ro;
    ro.log_level = LogLevel::kError;
    Runtime rt(std::move(g), ro);
    if (!rt.open().is_ok()) {
      state.SkipWithError("open failed");
      return;
    }
    state.ResumeTiming();
    rt.run(Mode::kDeterministic);
  }
  // Items = packet hops; "per_hop" is the wall time of one hop (seconds, SI-prefixed).
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(packets) * hops);
  state.counters["per_hop"] = benchmark::Counter(static_cast<double>(packets) * hops,
                                                 benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_DeterministicHop)->Arg(1)->Arg(4)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
