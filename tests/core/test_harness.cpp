// The SDK test harness: one node from its class or type name, a whole graph from its file.
#include <gtest/gtest.h>

#include <roadwork/testing.h>

#include "scalar.h"
#include "test_support.h"

using namespace roadwork;
using roadwork::testing::GraphRunner;
using roadwork::testing::NodeRunner;
using roadwork_examples::Scalar;

namespace {

// Running mean over a window: a node with state, options and a sample input.
class WindowMean : public Node {
 public:
  static void contract(Contract& c) {
    c.input<Scalar>("IN");
    c.input<Scalar>("RESET").trigger().optional_port();
    c.output<Scalar>("MEAN");
    c.option_int("window", 3).range(1, 100);
  }
  Status open(OpenContext& ctx) override {
    window_ = static_cast<size_t>(ctx.options().get_int("window"));
    return Status::ok();
  }
  Status process(Context& ctx) override {
    if (ctx.fired("RESET")) {
      values_.clear();
      return Status::ok();
    }
    values_.push_back(ctx.get<Scalar>("IN")->value);
    if (values_.size() > window_) values_.erase(values_.begin());
    double sum = 0;
    for (double v : values_) sum += v;
    ctx.emit("MEAN", ctx.timestamp(), Scalar{sum / values_.size()});
    return Status::ok();
  }

 private:
  size_t window_ = 3;
  std::vector<double> values_;
};

}  // namespace

TEST(NodeRunner, InProcessNodeWithOptions) {
  auto r = NodeRunner::of<WindowMean>("test.window_mean", {{"window", "2"}});
  r.push("IN", 10, Scalar{1}).push("IN", 20, Scalar{3}).push("IN", 30, Scalar{5});
  ASSERT_TRUE(r.run().is_ok());
  auto out = r.outputs_as<Scalar>("MEAN");
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0]->value, 1.0);
  EXPECT_EQ(out[1]->value, 2.0);
  EXPECT_EQ(out[2]->value, 4.0);
  EXPECT_EQ(r.outputs("MEAN")[2].timestamp(), 30);
}

TEST(NodeRunner, DeliversInTimestampOrderAcrossPorts) {
  auto r = NodeRunner::of<WindowMean>("test.window_mean", {{"window", "10"}});
  r.push("IN", 10, Scalar{4}).push("IN", 30, Scalar{8}).push("RESET", 20, Scalar{0});
  ASSERT_TRUE(r.run().is_ok());
  auto out = r.outputs_as<Scalar>("MEAN");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1]->value, 8.0) << "the reset at t=20 comes before the value at t=30";
}

TEST(NodeRunner, StepwiseFeeding) {
  auto r = NodeRunner::of<WindowMean>("test.window_mean");
  r.push("IN", 1, Scalar{2});
  ASSERT_TRUE(r.run(/*close=*/false).is_ok());
  EXPECT_EQ(r.outputs("MEAN").size(), 1u);
  r.push("IN", 2, Scalar{4});
  ASSERT_TRUE(r.run().is_ok());
  ASSERT_EQ(r.outputs("MEAN").size(), 2u);
  EXPECT_EQ(r.outputs_as<Scalar>("MEAN")[1]->value, 3.0);
}

TEST(NodeRunner, BadOptionIsReported) {
  auto r = NodeRunner::of<WindowMean>("test.window_mean", {{"window", "0"}, {"colour", "red"}});
  Status st = r.run();
  ASSERT_FALSE(st.is_ok());
  EXPECT_NE(st.message().find("'window'"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("unknown option 'colour'"), std::string::npos) << st.message();
}

struct Other {
  static constexpr const char* kType = "test.OTHER";
};

TEST(NodeRunner, WrongPacketTypeIsReported) {
  auto r = NodeRunner::of<WindowMean>("test.window_mean");
  r.push("IN", 1, Other{});
  Status st = r.run();
  ASSERT_FALSE(st.is_ok());
  EXPECT_NE(st.message().find("test.OTHER"), std::string::npos);
}

TEST(NodeRunner, PluginTypeByName) {
  auto r = NodeRunner::from_type("example.scale", {{"gain", "-2"}});
  r.push("IN", 5, Scalar{21});
  ASSERT_TRUE(r.run().is_ok());
  ASSERT_EQ(r.outputs_as<Scalar>("OUT").size(), 1u);
  EXPECT_EQ(r.outputs_as<Scalar>("OUT")[0]->value, -42.0);
}

TEST(NodeRunner, SourceRunsToItsEnd) {
  auto r = NodeRunner::from_type("example.counter", {{"count", "7"}});
  ASSERT_TRUE(r.run().is_ok());
  EXPECT_EQ(r.outputs("OUT").size(), 7u);
}

TEST(NodeRunner, UnknownTypeIsReported) {
  auto r = NodeRunner::from_type("example.nothing");
  Status st = r.run();
  ASSERT_FALSE(st.is_ok());
  EXPECT_NE(st.message().find("example.nothing"), std::string::npos);
}

TEST(GraphRunner, CollectsStreamsOfAGraphFile) {
  const std::string dir = rwtest::temp_dir("graphrunner");
  const std::string file = rwtest::write_file(dir, "g.yaml",
                                              "parameters: {n: 3}\n"
                                              "nodes:\n"
                                              "  - name: c\n"
                                              "    type: example.counter\n"
                                              "    options: {count: $(n)}\n"
                                              "    outputs: {OUT: v}\n"
                                              "  - name: s\n"
                                              "    type: example.scale\n"
                                              "    inputs: {IN: v}\n"
                                              "    outputs: {OUT: w}\n");
  GraphRunner g(file);
  g.set("n", "5").set("s.gain", "3").collect("w").out_dir(dir + "/out");
  ASSERT_TRUE(g.run().is_ok()) << g.errors();
  auto w = g.packets_as<Scalar>("w");
  ASSERT_EQ(w.size(), 5u);
  EXPECT_EQ(w[4]->value, 12.0);
  EXPECT_NE(g.report().find("example.scale"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir + "/out/stats.json"));
}

TEST(GraphRunner, InvalidGraphGivesDiagnostics) {
  const std::string dir = rwtest::temp_dir("graphrunner-bad");
  const std::string file = rwtest::write_file(dir, "g.yaml", "nodes:\n  - name: c\n    type: example.countr\n");
  GraphRunner g(file);
  ASSERT_FALSE(g.run().is_ok());
  EXPECT_NE(g.errors().find("g.yaml:3"), std::string::npos) << g.errors();
}

TEST(GraphRunner, UnknownCollectedStreamIsAnError) {
  const std::string dir = rwtest::temp_dir("graphrunner-collect");
  const std::string file = rwtest::write_file(dir, "g.yaml",
                                              "nodes:\n  - name: c\n    type: example.counter\n    outputs: {OUT: v}\n");
  GraphRunner g(file);
  g.collect("vv");
  Status st = g.run();
  ASSERT_FALSE(st.is_ok());
  EXPECT_NE(st.message().find("no stream 'vv'"), std::string::npos);
}
