// Graph-file reading: parameters, subgraphs, overrides, syntax errors, with places.
#include <gtest/gtest.h>

#include "roadwork_core/graph_file.h"
#include "test_support.h"

using namespace roadwork::core;

namespace {

const NodeSpec* node(const GraphSpec& g, const std::string& name) {
  for (const auto& n : g.nodes)
    if (n.name == name) return &n;
  return nullptr;
}

std::string option(const NodeSpec& n, const std::string& key) {
  for (const auto& [k, v] : n.options)
    if (k == key) return v.to_string();
  return "<unset>";
}

}  // namespace

TEST(GraphFile, ReadsNodesWithPlaces) {
  Diagnostics d;
  GraphSpec g = load_graph_text(
      "description: two nodes\n"
      "nodes:\n"
      "  - name: a\n"
      "    type: example.counter\n"
      "    options: {count: 3}\n"
      "    outputs: {OUT: s}\n"
      "  - name: b\n"
      "    type: example.record\n"
      "    inputs: {IN: {stream: s, policy: trigger}}\n"
      "    queue: {size: 4, drop: block}\n",
      "/tmp/x/g.yaml", {}, d);
  ASSERT_TRUE(d.empty()) << d.to_string();
  EXPECT_EQ(g.description, "two nodes");
  ASSERT_EQ(g.nodes.size(), 2u);
  EXPECT_EQ(g.nodes[0].loc.line, 3);
  EXPECT_EQ(g.nodes[0].type_loc.line, 4);
  EXPECT_EQ(option(g.nodes[0], "count"), "3");
  ASSERT_EQ(g.nodes[1].inputs.size(), 1u);
  EXPECT_EQ(g.nodes[1].inputs[0].second.stream, "s");
  EXPECT_EQ(*g.nodes[1].inputs[0].second.policy, roadwork::InputPolicy::kTrigger);
  EXPECT_EQ(*g.nodes[1].queue.size, 4);
  EXPECT_EQ(*g.nodes[1].queue.drop, roadwork::DropPolicy::kBlock);
}

TEST(GraphFile, SyntaxErrorHasLine) {
  Diagnostics d;
  load_graph_text("nodes:\n  - name: a\n    type: [x\n", "/tmp/bad.yaml", {}, d);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_TRUE(rwtest::has_diag(d, {"bad.yaml:", "YAML syntax error"}));
  EXPECT_GT(d.items()[0].loc.line, 0);
}

TEST(GraphFile, StructuralProblemsAllReported) {
  Diagnostics d;
  load_graph_text(
      "nodez: []\n"
      "nodes:\n"
      "  - type: example.counter\n"
      "  - name: b\n"
      "    typ: example.record\n"
      "  - name: c\n"
      "    type: example.record\n"
      "    subgraph: x.yaml\n"
      "  - name: d.e\n"
      "    type: example.record\n"
      "    inputs: {IN: {stream: s, policy: sometimes}}\n",
      "/tmp/g.yaml", {}, d);
  EXPECT_TRUE(rwtest::has_diag(d, {"unknown top-level key 'nodez'", "did you mean 'nodes'"}, 1));
  EXPECT_TRUE(rwtest::has_diag(d, {"without a 'name'"}, 3));
  EXPECT_TRUE(rwtest::has_diag(d, {"unknown key 'typ'", "did you mean 'type'"}, 5));
  EXPECT_TRUE(rwtest::has_diag(d, {"node without a 'type'"}, 4));
  EXPECT_TRUE(rwtest::has_diag(d, {"either 'type' or 'subgraph'"}, 6));
  EXPECT_TRUE(rwtest::has_diag(d, {"node names use letters"}, 9));
  EXPECT_TRUE(rwtest::has_diag(d, {"policy 'sometimes'"}, 11));
}

TEST(GraphFile, QueueSizeMustBeAWholeNumberInRange) {
  for (const char* bad : {"8x", "0", "2.5", "''", "[4]"}) {
    Diagnostics d;
    load_graph_text(std::string("nodes:\n  - name: a\n    type: t\n    queue: {size: ") + bad + "}\n", "/tmp/g.yaml", {}, d);
    EXPECT_TRUE(rwtest::has_diag(d, {"queue size must be an integer from 1 to 1000000"}, 4)) << bad;
  }
}

TEST(GraphFile, DuplicateKeyReported) {
  Diagnostics d;
  load_graph_text("nodes:\n  - name: a\n    type: t\n    name: b\n", "/tmp/g.yaml", {}, d);
  EXPECT_TRUE(rwtest::has_diag(d, {"key 'name' appears twice"}, 4));
}

TEST(GraphFile, ParametersAndOverrides) {
  const std::string dir = rwtest::temp_dir("params");
  const std::string file = rwtest::write_file(dir, "g.yaml",
                                              "parameters:\n"
                                              "  gain: 2\n"
                                              "  name: run\n"
                                              "nodes:\n"
                                              "  - name: s\n"
                                              "    type: example.scale\n"
                                              "    options:\n"
                                              "      gain: $(gain)\n"
                                              "    inputs: {IN: x}\n"
                                              "  - name: r\n"
                                              "    type: example.record\n"
                                              "    options: {file: \"$(name)-values.txt\"}\n"
                                              "    inputs: {IN: x}\n");
  {
    Diagnostics d;
    GraphSpec g = load_graph_file(file, {}, d);
    ASSERT_TRUE(d.empty()) << d.to_string();
    EXPECT_EQ(option(*node(g, "s"), "gain"), "2");
    EXPECT_EQ(option(*node(g, "r"), "file"), "run-values.txt");
  }
  {
    Diagnostics d;
    GraphSpec g = load_graph_file(file, {{"gain", "7.5"}, {"r.file", "other.txt"}}, d);
    ASSERT_TRUE(d.empty()) << d.to_string();
    EXPECT_EQ(option(*node(g, "s"), "gain"), "7.5");
    EXPECT_EQ(option(*node(g, "r"), "file"), "other.txt");
  }
  {
    Diagnostics d;
    load_graph_file(file, {{"gian", "1"}, {"nobody.gain", "1"}}, d);
    EXPECT_TRUE(rwtest::has_diag(d, {"unknown parameter 'gian'", "did you mean 'gain'"}));
    EXPECT_TRUE(rwtest::has_diag(d, {"no node named 'nobody'"}));
  }
}

TEST(GraphFile, UnknownParameterInOption) {
  Diagnostics d;
  load_graph_text("nodes:\n  - name: s\n    type: example.scale\n    options: {gain: $(gane)}\n", "/tmp/g.yaml", {}, d);
  EXPECT_TRUE(rwtest::has_diag(d, {"unknown parameter '$(gane)'"}, 4));
}

TEST(GraphFile, SubgraphExpansion) {
  const std::string dir = rwtest::temp_dir("subgraph");
  rwtest::write_file(dir, "sub/chain.yaml",
                     "parameters:\n"
                     "  gain: 1\n"
                     "inputs: {IN: in}\n"
                     "outputs: {OUT: out}\n"
                     "nodes:\n"
                     "  - name: first\n"
                     "    type: example.scale\n"
                     "    options: {gain: $(gain)}\n"
                     "    inputs: {IN: in}\n"
                     "    outputs: {OUT: mid}\n"
                     "  - name: second\n"
                     "    type: example.scale\n"
                     "    inputs: {IN: mid}\n"
                     "    outputs: {OUT: out}\n");
  const std::string file = rwtest::write_file(dir, "top.yaml",
                                              "nodes:\n"
                                              "  - name: src\n"
                                              "    type: example.counter\n"
                                              "    outputs: {OUT: values}\n"
                                              "  - name: chain\n"
                                              "    subgraph: sub/chain.yaml\n"
                                              "    options: {gain: 3, second.gain: 5}\n"
                                              "    inputs: {IN: values}\n"
                                              "    outputs: {OUT: result}\n");
  Diagnostics d;
  GraphSpec g = load_graph_file(file, {{"chain/first.gain", "4"}}, d);
  ASSERT_TRUE(d.empty()) << d.to_string();
  ASSERT_EQ(g.nodes.size(), 3u);
  const NodeSpec* first = node(g, "chain/first");
  const NodeSpec* second = node(g, "chain/second");
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->inputs[0].second.stream, "values");
  EXPECT_EQ(first->outputs[0].second.stream, "chain/mid");
  EXPECT_EQ(second->outputs[0].second.stream, "result");
  EXPECT_EQ(option(*first, "gain"), "4");  // command line beats the subgraph parameter
  EXPECT_EQ(option(*second, "gain"), "5");
  EXPECT_TRUE(rwtest::ends_with_file(first->loc.file, "chain.yaml"));
}

TEST(GraphFile, SubgraphProblems) {
  const std::string dir = rwtest::temp_dir("subgraph-bad");
  rwtest::write_file(dir, "self.yaml", "nodes:\n  - name: again\n    subgraph: self.yaml\n");
  rwtest::write_file(dir, "ports.yaml", "inputs: {IN: in}\nnodes: []\n");
  const std::string file = rwtest::write_file(dir, "top.yaml",
                                              "nodes:\n"
                                              "  - name: missing\n"
                                              "    subgraph: nowhere.yaml\n"
                                              "  - name: loop\n"
                                              "    subgraph: self.yaml\n"
                                              "  - name: p\n"
                                              "    subgraph: ports.yaml\n"
                                              "    inputs: {INN: x}\n"
                                              "    options: {nothing: 1}\n");
  Diagnostics d;
  load_graph_file(file, {}, d);
  EXPECT_TRUE(rwtest::has_diag(d, {"subgraph file 'nowhere.yaml' not found"}, 3));
  EXPECT_TRUE(rwtest::has_diag(d, {"includes itself"}));
  EXPECT_TRUE(rwtest::has_diag(d, {"no input port 'INN'", "did you mean 'IN'"}, 8));
  EXPECT_TRUE(rwtest::has_diag(d, {"unknown parameter 'nothing'"}));
}

TEST(GraphFile, MissingFile) {
  Diagnostics d;
  load_graph_file("/nonexistent/graph.yaml", {}, d);
  EXPECT_TRUE(rwtest::has_diag(d, {"graph.yaml", "cannot read graph file"}));
}

TEST(GraphFile, TypeAndSubgraphTakeParameters) {
  const std::string dir = rwtest::temp_dir("param-type");
  rwtest::write_file(dir, "variant_b.yaml", "nodes:\n  - name: inner\n    type: example.record\n    inputs: {IN: x}\n");
  const std::string file = rwtest::write_file(dir, "g.yaml",
                                              "parameters: {kind: example.scale, variant: variant_a.yaml}\n"
                                              "nodes:\n"
                                              "  - name: n\n"
                                              "    type: $(kind)\n"
                                              "  - name: s\n"
                                              "    subgraph: $(variant)\n");
  Diagnostics d;
  GraphSpec g = load_graph_file(file, {{"kind", "example.sum"}, {"variant", dir + "/variant_b.yaml"}}, d);
  ASSERT_TRUE(d.empty()) << d.to_string();
  EXPECT_EQ(node(g, "n")->type, "example.sum");
  EXPECT_NE(node(g, "s/inner"), nullptr);
}
