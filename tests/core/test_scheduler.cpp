// Scheduler semantics: timestamp order, sync/trigger/sample policies, determinism, failures,
// close-time flushing, real-time queues and drop policies.
#include <gtest/gtest.h>

#include <roadwork/plugin.h>

#include <thread>

#include "roadwork_core/graph_builder.h"
#include "roadwork_core/runtime.h"
#include "scalar.h"
#include "test_support.h"

using namespace roadwork;
using namespace roadwork::core;
using roadwork_examples::Scalar;

namespace {

// Emits its input unchanged and remembers which port fired at what time.
struct Tap : Node {
  static void contract(Contract& c) {
    c.input<Scalar>("A").trigger().optional_port();
    c.input<Scalar>("B").trigger().optional_port();
    c.output<Scalar>("OUT");
  }
  Status process(Context& ctx) override {
    const Scalar* a = ctx.get<Scalar>("A");
    const Scalar* b = ctx.get<Scalar>("B");
    if (ctx.fired("A") == ctx.fired("B")) return Status::internal("exactly one trigger input must fire");
    // Encode which port fired: A values as is, B values negated.
    ctx.emit("OUT", ctx.timestamp(), Scalar{a ? a->value : -b->value});
    return Status::ok();
  }
};

// Takes a while per packet, to overflow real-time queues.
struct Slow : Node {
  static void contract(Contract& c) {
    c.input<Scalar>("IN");
    c.output<Scalar>("OUT");
    c.queue(2, DropPolicy::kDropOldest);
  }
  Status process(Context& ctx) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ctx.emit("OUT", *ctx.input("IN"));
    return Status::ok();
  }
};

// Holds back everything until close(), then emits a total.
struct Total : Node {
  static void contract(Contract& c) {
    c.input<Scalar>("IN");
    c.output<Scalar>("OUT");
  }
  Status process(Context& ctx) override {
    sum_ += ctx.get<Scalar>("IN")->value;
    return Status::ok();
  }
  Status close(Context& ctx) override {
    ctx.emit("OUT", ctx.timestamp(), Scalar{sum_});
    return Status::ok();
  }
  double sum_ = 0;
};

// Emits with a timestamp that goes backwards on the second packet.
struct Backwards : Node {
  static void contract(Contract& c) {
    c.input<Scalar>("IN");
    c.output<Scalar>("OUT");
  }
  Status process(Context& ctx) override {
    ctx.emit("OUT", 1000 - ctx.timestamp(), Scalar{0});
    return Status::ok();
  }
};

// A source that returns at once and never emits nor finishes: a bug the runtime must catch.
struct Spinner : Node {
  static void contract(Contract& c) {
    c.source();
    c.output<Scalar>("OUT");
  }
  Status process(Context&) override { return Status::ok(); }
};

// A source that waits in process() for data that comes late (a silent ECU), then finishes.
struct Waiter : Node {
  static void contract(Contract& c) {
    c.source();
    c.output<Scalar>("OUT");
  }
  Status process(Context& ctx) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (++polls_ == 200) {
      ctx.emit("OUT", 0, Scalar{1});
      ctx.finish();
    }
    return Status::ok();
  }
  int polls_ = 0;
};

class Scheduler : public ::testing::Test {
 protected:
  void SetUp() override {
    registry.load_default();
    ASSERT_TRUE(registry.find("example.counter"));
    registry.add_in_process(node_type<Tap>("test.tap", kind::kUtility, "tap"));
    registry.add_in_process(node_type<Slow>("test.slow", kind::kUtility, "slow"));
    registry.add_in_process(node_type<Total>("test.total", kind::kUtility, "total"));
    registry.add_in_process(node_type<Backwards>("test.backwards", kind::kUtility, "backwards"));
    registry.add_in_process(node_type<Spinner>("test.spinner", kind::kSensor, "spinner"));
    registry.add_in_process(node_type<Waiter>("test.waiter", kind::kSensor, "waiter"));
    out_dir = rwtest::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }

  std::unique_ptr<Runtime> make(const std::string& text, std::vector<std::string> collect, double speed = 1.0) {
    Diagnostics d;
    GraphSpec spec = load_graph_text(text, out_dir + "/graph.yaml", {}, d);
    BuiltGraph g = build_graph(spec, registry, d);
    EXPECT_TRUE(d.empty()) << d.to_string();
    RuntimeOptions ro;
    ro.out_dir = out_dir;
    ro.collect = std::move(collect);
    ro.speed = speed;
    ro.log_level = LogLevel::kError;
    ro.log_sink = [this](LogLevel, const std::string& node, const std::string& msg) { logged += node + ": " + msg + "\n"; };
    return std::make_unique<Runtime>(std::move(g), ro);
  }

  static std::vector<std::pair<Timestamp, double>> values(const std::vector<Packet>& ps) {
    std::vector<std::pair<Timestamp, double>> out;
    for (const auto& p : ps) out.emplace_back(p.timestamp(), p.get<Scalar>()->value);
    return out;
  }

  Registry registry;
  std::string out_dir;
  std::string logged;
};

const char* kTwoRates =
    "nodes:\n"
    "  - name: fast\n"
    "    type: example.counter\n"
    "    options: {count: 10, rate_hz: 10}\n"
    "    outputs: {OUT: fast}\n"
    "  - name: slow\n"
    "    type: example.counter\n"
    "    options: {count: 4, rate_hz: 3, start_s: 0.05}\n"
    "    outputs: {OUT: slow}\n"
    "  - name: tap\n"
    "    type: test.tap\n"
    "    inputs: {A: fast, B: slow}\n"
    "    outputs: {OUT: merged}\n";

}  // namespace

TEST_F(Scheduler, MergesSourcesInTimestampOrder) {
  auto rt = make(kTwoRates, {"merged"});
  ASSERT_TRUE(rt->open().is_ok());
  ASSERT_TRUE(rt->run(Mode::kDeterministic).is_ok()) << rt->error().to_string();
  auto v = values(rt->collected("merged"));
  ASSERT_EQ(v.size(), 14u);
  for (size_t i = 1; i < v.size(); ++i) EXPECT_LE(v[i - 1].first, v[i].first) << "at " << i;
  // The slow source's second value (t = 0.05 + 1/3 s) falls between fast values 3 and 4.
  size_t idx = 0;
  while (idx < v.size() && !(v[idx].second == -1.0)) ++idx;
  ASSERT_LT(idx, v.size());
  EXPECT_EQ(v[idx - 1].second, 3.0);
  EXPECT_EQ(v[idx + 1].second, 4.0);
}

TEST_F(Scheduler, DeterministicRunsAreIdentical) {
  std::vector<std::pair<Timestamp, double>> first;
  for (int run = 0; run < 3; ++run) {
    auto rt = make(kTwoRates, {"merged"});
    ASSERT_TRUE(rt->open().is_ok());
    ASSERT_TRUE(rt->run(Mode::kDeterministic).is_ok());
    auto v = values(rt->collected("merged"));
    if (run == 0) first = v;
    else EXPECT_EQ(v, first);
  }
}

TEST_F(Scheduler, SyncJoinsEqualTimestampsAndDropsUnmatched) {
  // b runs at half the rate of a: only every second a has a partner.
  auto rt = make(
      "nodes:\n"
      "  - name: a\n"
      "    type: example.counter\n"
      "    options: {count: 10, rate_hz: 10}\n"
      "    outputs: {OUT: a}\n"
      "  - name: b\n"
      "    type: example.counter\n"
      "    options: {count: 5, rate_hz: 5}\n"
      "    outputs: {OUT: b}\n"
      "  - name: sum\n"
      "    type: example.sum\n"
      "    inputs: {A: a, B: b}\n"
      "    outputs: {OUT: s}\n",
      {"s"});
  ASSERT_TRUE(rt->open().is_ok());
  ASSERT_TRUE(rt->run(Mode::kDeterministic).is_ok());
  auto v = values(rt->collected("s"));
  ASSERT_EQ(v.size(), 5u);
  for (size_t k = 0; k < v.size(); ++k) {
    EXPECT_EQ(v[k].first, static_cast<Timestamp>(k) * 200'000'000);
    EXPECT_EQ(v[k].second, 2.0 * k + k);  // a = 2k at t = 0.2k s, b = k
  }
  const RunStats st = rt->stats(Mode::kDeterministic);
  EXPECT_EQ(st.nodes[2].calls, 5u);
  EXPECT_EQ(st.nodes[2].drops, 4u);  // the odd a values; the last one waits unmatched at the end
}

TEST_F(Scheduler, SampleSeesLatestEarlierValue) {
  auto rt = make(
      "nodes:\n"
      "  - name: a\n"
      "    type: example.counter\n"
      "    options: {count: 4, rate_hz: 10, start_s: 0.01}\n"
      "    outputs: {OUT: a}\n"
      "  - name: off\n"
      "    type: example.counter\n"
      "    options: {count: 2, rate_hz: 5}\n"
      "    outputs: {OUT: off}\n"
      "  - name: s\n"
      "    type: example.scale\n"
      "    options: {gain: 10}\n"
      "    inputs: {IN: a, OFFSET: off}\n"
      "    outputs: {OUT: s}\n",
      {"s"});
  ASSERT_TRUE(rt->open().is_ok());
  ASSERT_TRUE(rt->run(Mode::kDeterministic).is_ok());
  auto v = values(rt->collected("s"));
  ASSERT_EQ(v.size(), 4u);
  // a at 0.01, 0.11, 0.21, 0.31 s; offset 0 at 0 s, 1 at 0.2 s.
  EXPECT_EQ(v[0].second, 0.0);
  EXPECT_EQ(v[1].second, 10.0);
  EXPECT_EQ(v[2].second, 21.0);
  EXPECT_EQ(v[3].second, 31.0);
}

TEST_F(Scheduler, ErrorStopsRunNamesNodeAndSinksClose) {
  auto rt = make(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    options: {count: 100}\n"
      "    outputs: {OUT: v}\n"
      "  - name: f\n"
      "    type: example.fault\n"
      "    options: {at: 3}\n"
      "    inputs: {IN: v}\n"
      "    outputs: {OUT: w}\n"
      "  - name: rec\n"
      "    type: example.record\n"
      "    inputs: {IN: w}\n",
      {});
  ASSERT_TRUE(rt->open().is_ok());
  Status st = rt->run(Mode::kDeterministic);
  ASSERT_FALSE(st.is_ok());
  EXPECT_EQ(st.node(), "f");
  EXPECT_EQ(st.port(), "IN");
  EXPECT_NE(st.to_string().find("deliberate failure at packet 3"), std::string::npos) << st.to_string();
  const std::string recorded = rwtest::read_file(out_dir + "/values.txt");
  EXPECT_NE(recorded.find("# closed"), std::string::npos) << "the sink must be closed and flushed";
  EXPECT_EQ(std::count(recorded.begin(), recorded.end(), '\n'), 4);  // 3 values + closing line
}

TEST_F(Scheduler, ExceptionIsCaughtAtTheBoundary) {
  auto rt = make(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    outputs: {OUT: v}\n"
      "  - name: thrower\n"
      "    type: example.fault\n"
      "    options: {at: 0, mode: throw}\n"
      "    inputs: {IN: v}\n"
      "    outputs: {OUT: w}\n"
      "  - name: rec\n"
      "    type: example.record\n"
      "    inputs: {IN: w}\n",
      {});
  ASSERT_TRUE(rt->open().is_ok());
  Status st = rt->run(Mode::kDeterministic);
  ASSERT_FALSE(st.is_ok());
  EXPECT_EQ(st.node(), "thrower");
  EXPECT_NE(st.message().find("exception in process: deliberate failure"), std::string::npos) << st.message();
  EXPECT_NE(rwtest::read_file(out_dir + "/values.txt").find("# closed"), std::string::npos);
}

TEST_F(Scheduler, DecreasingTimestampIsAnError) {
  auto rt = make(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    outputs: {OUT: v}\n"
      "  - name: back\n"
      "    type: test.backwards\n"
      "    inputs: {IN: v}\n"
      "    outputs: {OUT: w}\n",
      {});
  ASSERT_TRUE(rt->open().is_ok());
  Status st = rt->run(Mode::kDeterministic);
  ASSERT_FALSE(st.is_ok());
  EXPECT_EQ(st.node(), "back");
  EXPECT_NE(st.message().find("timestamp went backwards"), std::string::npos);
}

TEST_F(Scheduler, CloseEmitsReachConsumersBeforeTheyClose) {
  auto rt = make(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    options: {count: 5}\n"
      "    outputs: {OUT: v}\n"
      "  - name: total\n"
      "    type: test.total\n"
      "    inputs: {IN: v}\n"
      "    outputs: {OUT: t}\n"
      "  - name: rec\n"
      "    type: example.record\n"
      "    inputs: {IN: t}\n",
      {"t"});
  ASSERT_TRUE(rt->open().is_ok());
  ASSERT_TRUE(rt->run(Mode::kDeterministic).is_ok());
  auto v = values(rt->collected("t"));
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].second, 10.0);
  const std::string recorded = rwtest::read_file(out_dir + "/values.txt");
  EXPECT_NE(recorded.find(" 10\n# closed"), std::string::npos) << recorded;
}

TEST_F(Scheduler, StopRequestEndsRunCleanly) {
  auto rt = make(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    options: {count: 2000000000}\n"
      "    outputs: {OUT: v}\n"
      "  - name: rec\n"
      "    type: example.record\n"
      "    inputs: {IN: v}\n",
      {});
  ASSERT_TRUE(rt->open().is_ok());
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    rt->request_stop();
  });
  Status st = rt->run(Mode::kDeterministic);
  stopper.join();
  EXPECT_TRUE(st.is_ok()) << st.to_string();
  EXPECT_TRUE(rt->stop_requested());
  EXPECT_NE(rwtest::read_file(out_dir + "/values.txt").find("# closed"), std::string::npos);
}

TEST_F(Scheduler, RealtimeDeliversEverythingWithBlockingQueues) {
  auto rt = make(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    options: {count: 500, rate_hz: 1000}\n"
      "    outputs: {OUT: v}\n"
      "  - name: s\n"
      "    type: example.scale\n"
      "    options: {gain: 2}\n"
      "    inputs: {IN: v}\n"
      "    outputs: {OUT: w}\n"
      "    queue: {size: 4, drop: block}\n"
      "  - name: rec\n"
      "    type: example.record\n"
      "    inputs: {IN: w}\n",
      {"w"}, /*speed=*/0.0);
  ASSERT_TRUE(rt->open().is_ok());
  ASSERT_TRUE(rt->run(Mode::kRealtime).is_ok()) << rt->error().to_string();
  auto v = values(rt->collected("w"));
  ASSERT_EQ(v.size(), 500u);
  for (size_t k = 0; k < v.size(); ++k) EXPECT_EQ(v[k].second, 2.0 * k);
  EXPECT_EQ(rt->stats(Mode::kRealtime).nodes[1].drops, 0u);
}

TEST_F(Scheduler, RealtimeDropOldestForSlowNode) {
  auto rt = make(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    options: {count: 300, rate_hz: 1000}\n"
      "    outputs: {OUT: v}\n"
      "  - name: slow\n"
      "    type: test.slow\n"
      "    inputs: {IN: v}\n"
      "    outputs: {OUT: w}\n",
      {"w"}, /*speed=*/0.0);
  ASSERT_TRUE(rt->open().is_ok());
  ASSERT_TRUE(rt->run(Mode::kRealtime).is_ok());
  const RunStats st = rt->stats(Mode::kRealtime);
  const auto& slow = st.nodes[1];
  EXPECT_GT(slow.drops, 0u);
  EXPECT_EQ(slow.calls + slow.drops, 300u);
  auto v = values(rt->collected("w"));
  EXPECT_EQ(v.size(), slow.calls);
  EXPECT_EQ(v.back().second, 299.0) << "drop_oldest keeps the newest packet";
  for (size_t k = 1; k < v.size(); ++k) EXPECT_LT(v[k - 1].second, v[k].second);
}

TEST_F(Scheduler, RealtimePacesSourcesToTheClock) {
  auto rt = make(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    options: {count: 5, rate_hz: 20}\n"
      "    outputs: {OUT: v}\n"
      "  - name: rec\n"
      "    type: example.record\n"
      "    inputs: {IN: v}\n",
      {"v"}, /*speed=*/1.0);
  ASSERT_TRUE(rt->open().is_ok());
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(rt->run(Mode::kRealtime).is_ok());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(rt->collected("v").size(), 5u);
  EXPECT_GE(wall, 0.19) << "5 packets 50 ms apart cannot arrive in less than 200 ms when paced";
}

TEST_F(Scheduler, StatsCountCallsAndPackets) {
  auto rt = make(kTwoRates, {});
  ASSERT_TRUE(rt->open().is_ok());
  ASSERT_TRUE(rt->run(Mode::kDeterministic).is_ok());
  const RunStats st = rt->stats(Mode::kDeterministic);
  ASSERT_EQ(st.nodes.size(), 3u);
  EXPECT_EQ(st.nodes[0].packets_out, 10u);
  EXPECT_EQ(st.nodes[2].packets_in, 14u);
  EXPECT_EQ(st.nodes[2].calls, 14u);
  EXPECT_EQ(st.nodes[2].latency.count(), 14u);
  EXPECT_GE(st.nodes[2].latency.quantile_us(0.99), st.nodes[2].latency.quantile_us(0.5));
  EXPECT_NE(st.json().find("\"p99_us\""), std::string::npos);
}

TEST(LatencyHistogram, QuantilesWithinBucketResolution) {
  LatencyHistogram h;
  for (int i = 1; i <= 1000; ++i) h.add(i * 1000);  // 1 .. 1000 us
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_NEAR(h.mean_us(), 500.5, 1e-9);
  EXPECT_NEAR(h.quantile_us(0.5), 500.0, 500.0 * 0.05);
  EXPECT_NEAR(h.quantile_us(0.99), 990.0, 990.0 * 0.05);
  EXPECT_DOUBLE_EQ(h.max_us(), 1000.0);
}

// The empty-poll guard: a source spinning without output fails, naming it; one that waits in
// process() for late data is left alone and its packet arrives. (The guard's full window,
// 100000 polls over more than 10 s, is too long for a test.)
TEST_F(Scheduler, ASpinningSourceFailsAndAWaitingOneIsLeftAlone) {
  auto spin = make("nodes:\n  - name: spin\n    type: test.spinner\n    outputs: {OUT: out}\n", {"out"});
  ASSERT_TRUE(spin->open().is_ok());
  EXPECT_FALSE(spin->run(Mode::kDeterministic).is_ok());
  EXPECT_NE(spin->error().to_string().find("emitted nothing in 100000 polls"), std::string::npos)
      << spin->error().to_string();
  auto wait = make("nodes:\n  - name: wait\n    type: test.waiter\n    outputs: {OUT: out}\n", {"out"});
  ASSERT_TRUE(wait->open().is_ok());
  ASSERT_TRUE(wait->run(Mode::kDeterministic).is_ok()) << wait->error().to_string();
  EXPECT_EQ(wait->collected("out").size(), 1u);
}
