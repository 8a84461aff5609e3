// Whole-graph validation against the registry: every problem reported at once, with place.
#include <gtest/gtest.h>

#include <roadwork/plugin.h>

#include "roadwork_core/graph_builder.h"
#include "test_support.h"

using namespace roadwork;
using namespace roadwork::core;

namespace {

struct Text {
  static constexpr const char* kType = "test.TEXT";
  std::string value;
};

struct TextSink : Node {
  static void contract(Contract& c) {
    c.input<Text>("IN");
    c.option_path("dictionary", "").existing().describe("a file that must exist");
    c.option_string("mode", "fast").one_of({"fast", "slow"});
    c.option_doubles("weights", {1, 2}).range(0, 10);
    c.option_bool("verbose", false);
    c.option_int("limit", 5).range(1, 10);
  }
  Status process(Context&) override { return Status::ok(); }
};

struct NeedsValue : Node {
  static void contract(Contract& c) {
    c.input("IN", "example.SCALAR");
    c.option_string("label", "").mandatory().describe("what to call it");
  }
  Status process(Context&) override { return Status::ok(); }
};

struct NeedsFile : Node {
  static void contract(Contract& c) {
    c.input("IN", "example.SCALAR");
    c.option_path("model").mandatory().existing().describe("a model file");
  }
  Status process(Context&) override { return Status::ok(); }
};

class Validation : public ::testing::Test {
 protected:
  void SetUp() override {
    registry.load_default();
    ASSERT_TRUE(registry.find("example.counter")) << "example plugin not on the plugin path";
    ASSERT_TRUE(registry.add_in_process(node_type<TextSink>("test.text_sink", kind::kOutput, "text")).is_ok());
    ASSERT_TRUE(registry.add_in_process(node_type<NeedsValue>("test.needs_value", kind::kOutput, "needs")).is_ok());
    ASSERT_TRUE(registry.add_in_process(node_type<NeedsFile>("test.needs_file", kind::kOutput, "needs a file")).is_ok());
  }
  Diagnostics check(const std::string& text, std::vector<Override> overrides = {}) {
    Diagnostics d;
    GraphSpec spec = load_graph_text(text, "/tmp/v/graph.yaml", overrides, d);
    built = build_graph(spec, registry, d);
    return d;
  }
  Registry registry;
  BuiltGraph built;
};

}  // namespace

TEST_F(Validation, ValidGraphBuilds) {
  Diagnostics d = check(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    outputs: {OUT: v}\n"
      "  - name: s\n"
      "    type: example.scale\n"
      "    inputs: {IN: v, OFFSET: v}\n"
      "    outputs: {OUT: w}\n"
      "  - name: r\n"
      "    type: example.record\n"
      "    inputs: {IN: w}\n");
  ASSERT_TRUE(d.empty()) << d.to_string();
  ASSERT_EQ(built.nodes.size(), 3u);
  ASSERT_EQ(built.topo_order.size(), 3u);
  EXPECT_EQ(built.nodes[built.topo_order[0]].name, "c");
  EXPECT_EQ(built.nodes[built.topo_order[2]].name, "r");
  const int v = built.find_stream("v");
  ASSERT_GE(v, 0);
  EXPECT_EQ(built.streams[v].consumers.size(), 2u);
  EXPECT_EQ(built.streams[v].type, "example.SCALAR");
  EXPECT_EQ(built.nodes[1].options.get_double("gain"), 1.0);  // default filled in
}

TEST_F(Validation, EveryProblemAtOnce) {
  Diagnostics d = check(
      "nodes:\n"
      "  - name: c\n"                              // 2
      "    type: example.counter\n"
      "    options: {count: -1, rate_hz: fast, colour: red}\n"  // 4
      "    outputs: {OUT: v, EXTRA: x}\n"          // 5
      "  - name: c\n"                              // 6
      "    type: example.conter\n"                 // 7
      "  - name: s\n"                              // 8
      "    type: example.scale\n"
      "    inputs: {IN: nowhere}\n"                // 10
      "    outputs: {OUT: v}\n"                    // 11
      "  - name: t\n"                              // 12
      "    type: test.text_sink\n"
      "    inputs: {IN: v}\n"                      // 14
      "    options: {dictionary: missing.txt, mode: medium, weights: [1, 20], verbose: maybe, limit: 2.5}\n"  // 15
      "  - name: n\n"                              // 16
      "    type: test.needs_value\n"               // 17
      "  - name: a\n"                              // 18
      "    type: example.sum\n"
      "    inputs: {A: loop2, B: v}\n"
      "    outputs: {OUT: loop1}\n"
      "  - name: b\n"
      "    type: example.sum\n"
      "    inputs: {A: loop1, B: v}\n"
      "    outputs: {OUT: loop2}\n");
  EXPECT_TRUE(rwtest::has_diag(d, {"node 'c'", "'count'", "out of range", "at least 0"}, 4));
  EXPECT_TRUE(rwtest::has_diag(d, {"'rate_hz'", "expected a number, got 'fast'"}, 4));
  EXPECT_TRUE(rwtest::has_diag(d, {"unknown option 'colour'"}, 4));
  EXPECT_TRUE(rwtest::has_diag(d, {"unknown output port 'EXTRA'"}, 5));
  EXPECT_TRUE(rwtest::has_diag(d, {"duplicate node name 'c'"}, 6));
  EXPECT_TRUE(rwtest::has_diag(d, {"unknown node type 'example.conter'", "did you mean 'example.counter'"}, 7));
  EXPECT_TRUE(rwtest::has_diag(d, {"node 's'", "'IN'", "dangling input", "'nowhere'"}, 10));
  EXPECT_TRUE(rwtest::has_diag(d, {"node 's'", "stream 'v' already has a producer"}, 11));
  EXPECT_TRUE(rwtest::has_diag(d, {"node 't'", "type mismatch", "example.SCALAR", "test.TEXT"}, 14));
  EXPECT_TRUE(rwtest::has_diag(d, {"'dictionary'", "missing.txt", "not found"}, 15));
  EXPECT_TRUE(rwtest::has_diag(d, {"'mode'", "'medium' is not one of: fast, slow"}, 15));
  EXPECT_TRUE(rwtest::has_diag(d, {"'weights'", "out of range"}, 15));
  EXPECT_TRUE(rwtest::has_diag(d, {"'verbose'", "expected true or false"}, 15));
  EXPECT_TRUE(rwtest::has_diag(d, {"'limit'", "expected an integer"}, 15));
  EXPECT_TRUE(rwtest::has_diag(d, {"node 'n'", "'IN'", "is not connected"}, 16));
  EXPECT_TRUE(rwtest::has_diag(d, {"node 'n'", "missing required option 'label'"}, 16));
  EXPECT_TRUE(rwtest::has_diag(d, {"cycle:", "a", "b"}));
  for (const auto& item : d.items()) EXPECT_EQ(item.loc.file, "/tmp/v/graph.yaml") << item.to_string();
}

TEST_F(Validation, ANodeOfUnknownTypeHidesNoStreamProblemAndCausesNoFalseOne) {
  Diagnostics d = check(
      "nodes:\n"
      "  - name: c\n"                                  // 2
      "    type: example.conter\n"                      // 3
      "    inputs: {IN: nowhere}\n"                     // 4
      "    outputs: {OUT: v}\n"                         // 5
      "  - name: s\n"                                  // 6
      "    type: example.scale\n"                       // 7
      "    inputs: {IN: v, OFFSET: missing}\n"          // 8
      "    outputs: {OUT: v}\n"                         // 9
      "  - name: r\n"                                  // 10
      "    type: example.recrod\n"                      // 11
      "    inputs: {IN: absent}\n");                    // 12
  EXPECT_TRUE(rwtest::has_diag(d, {"unknown node type 'example.conter'"}, 3)) << d.to_string();
  EXPECT_TRUE(rwtest::has_diag(d, {"unknown node type 'example.recrod'"}, 11)) << d.to_string();
  // the unknown-type nodes' own inputs, and a second producer of their output stream
  EXPECT_TRUE(rwtest::has_diag(d, {"node 'c'", "'IN'", "dangling input", "'nowhere'"}, 4)) << d.to_string();
  EXPECT_TRUE(rwtest::has_diag(d, {"node 'r'", "'IN'", "dangling input", "'absent'"}, 12)) << d.to_string();
  EXPECT_TRUE(rwtest::has_diag(d, {"node 's'", "'OUT'", "stream 'v' already has a producer (c at"}, 9)) << d.to_string();
  EXPECT_TRUE(rwtest::has_diag(d, {"node 's'", "'OFFSET'", "dangling input", "'missing'"}, 8)) << d.to_string();
  // 'v' is produced (by c, of unknown type): s.IN is not dangling
  EXPECT_FALSE(rwtest::has_diag(d, {"node 's'", "'IN'"}, 8)) << d.to_string();
  EXPECT_EQ(d.items().size(), 6u) << d.to_string();
}

TEST_F(Validation, AMandatoryPathThatDoesNotExistIsOneProblemNotAlsoAMissingOption) {
  Diagnostics d = check(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    outputs: {OUT: v}\n"
      "  - name: m\n"
      "    type: test.needs_file\n"
      "    options: {model: absent.onnx}\n"
      "    inputs: {IN: v}\n");
  ASSERT_EQ(d.items().size(), 1u) << d.to_string();
  EXPECT_TRUE(rwtest::has_diag(d, {"node 'm'", "'model'", "absent.onnx", "not found"}, 7)) << d.to_string();
}

TEST_F(Validation, PathOptionsResolveAgainstTheGraphFile) {
  const std::string dir = rwtest::temp_dir("paths");
  rwtest::write_file(dir, "data/words.txt", "x");
  Diagnostics d;
  GraphSpec spec = load_graph_text(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    outputs: {OUT: v}\n"
      "  - name: t\n"
      "    type: test.text_sink\n"
      "    inputs: {IN: {stream: v}}\n"
      "    options: {dictionary: data/words.txt}\n",
      dir + "/graph.yaml", {}, d);
  built = build_graph(spec, registry, d);
  // Only the type mismatch remains: the path was found next to the graph file.
  ASSERT_EQ(d.size(), 1u) << d.to_string();
  EXPECT_TRUE(rwtest::has_diag(d, {"type mismatch"}));
  EXPECT_EQ(built.nodes[1].options.get_path("dictionary"), dir + "/data/words.txt");
}

TEST_F(Validation, NodeThatNeverFires) {
  Diagnostics d = check(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    outputs: {OUT: v}\n"
      "  - name: s\n"
      "    type: example.scale\n"
      "    inputs: {IN: {stream: v, policy: sample}}\n");
  EXPECT_TRUE(rwtest::has_diag(d, {"node 's'", "never fires"}, 5));
}

TEST_F(Validation, BackEdgeAllowsACycle) {
  Diagnostics d = check(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    outputs: {OUT: v}\n"
      "  - name: a\n"
      "    type: example.scale\n"
      "    inputs: {IN: v, OFFSET: {stream: fb, back_edge: true}}\n"
      "    outputs: {OUT: w}\n"
      "  - name: b\n"
      "    type: example.scale\n"
      "    inputs: {IN: w}\n"
      "    outputs: {OUT: fb}\n");
  EXPECT_TRUE(d.empty()) << d.to_string();
}

TEST_F(Validation, CommandLineOverrideIsChecked) {
  Diagnostics d = check(
      "nodes:\n"
      "  - name: c\n"
      "    type: example.counter\n"
      "    outputs: {OUT: v}\n",
      {{"c.count", "many"}});
  EXPECT_TRUE(rwtest::has_diag(d, {"node 'c'", "'count'", "expected an integer, got 'many'"}));
}
