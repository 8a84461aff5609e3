// The SDK's helpers for output nodes: crash-safe files, the messages as JSON, matches joined to
// their contours; and the runtime's queue defaults and drop warnings that protect such nodes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <roadwork/json.h>
#include <roadwork/output_file.h>
#include <roadwork/plugin.h>

#include "roadwork_core/graph_builder.h"
#include "roadwork_core/stats.h"
#include "test_support.h"

using namespace roadwork;

TEST(LineFile, EveryLineWrittenBeforeAKillIsKeptWhole) {
  const std::string path = rwtest::temp_dir("linefile") + "/records.jsonl";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    LineFile f;
    if (!f.open(path).is_ok()) _exit(3);
    for (int i = 0; i < 1000; ++i) f.write_line("{\"i\": " + std::to_string(i) + "}");
    ::kill(::getpid(), SIGKILL);  // no close, no destructor
    _exit(4);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const std::string text = rwtest::read_file(path);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1000);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text.substr(text.size() - 11), "{\"i\": 999}\n");
}

TEST(LineFile, AppendKeepsWhatIsThereAndErrorsNameTheFile) {
  const std::string dir = rwtest::temp_dir("linefile-append");
  LineFile f;
  ASSERT_TRUE(f.open(dir + "/a.csv").is_ok());
  ASSERT_TRUE(f.write_line("t,x").is_ok());
  ASSERT_TRUE(f.close().is_ok());
  ASSERT_TRUE(f.open(dir + "/a.csv", /*append=*/true).is_ok());
  ASSERT_TRUE(f.write_line("1,2").is_ok());
  EXPECT_EQ(f.lines(), 1u);
  ASSERT_TRUE(f.close().is_ok());
  EXPECT_EQ(rwtest::read_file(dir + "/a.csv"), "t,x\n1,2\n");
  ASSERT_TRUE(f.open(dir + "/a.csv").is_ok());  // without append: starts empty
  ASSERT_TRUE(f.close().is_ok());
  EXPECT_EQ(rwtest::read_file(dir + "/a.csv"), "");
  const Status s = f.open(dir + "/no/such/folder/a.csv");
  EXPECT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("no/such/folder/a.csv"), std::string::npos) << s.message();
  EXPECT_FALSE(f.write_line("x").is_ok());
}

TEST(Json, MatchesCarryTheirContoursAndDetections) {
  auto dets = std::make_shared<Detections>();
  Detection d;
  d.class_id = kTrafficCone;
  d.score = 0.9f;
  d.box = Box{10, 20, 30, 60};
  dets->items.push_back(d);
  auto contours = std::make_shared<ContourBoxes>();
  ContourBox c;
  c.lidar_id = 7;
  c.contour_vehicle = {Vec2(12.0, 1.5), Vec2(12.3, 1.7)};
  c.contour_world = {Vec2(112.0, 51.5), Vec2(112.3, 51.7)};
  c.distance = 12.1;
  contours->boxes = {ContourBox{}, c};
  Matches ms;
  Match m;
  m.lidar_id = 7;
  m.class_id = kTrafficCone;
  m.detection_index = 0;
  m.box_index = 1;
  ms.items.push_back(m);
  Match stale = m;
  stale.box_index = 5;  // out of range: no contour, no crash
  ms.items.push_back(stale);
  EXPECT_EQ(ms.contour_of(m), nullptr) << "nothing attached yet";
  ms.detections = dets;
  ms.contours = contours;
  ASSERT_NE(ms.contour_of(m), nullptr);
  EXPECT_EQ(ms.contour_of(m)->lidar_id, 7u);
  EXPECT_EQ(ms.contour_of(stale), nullptr);
  const nlohmann::json j = ms;
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["class"], "traffic_cone");
  EXPECT_EQ(j[0]["contour_world"][1][0], 112.3);
  EXPECT_EQ(j[0]["box"][3], 60.0);
  EXPECT_FALSE(j[1].contains("contour_world"));
  Odometry o;
  o.pose = Pose2{1, 2, 0.5};
  o.speed = 13.9;
  EXPECT_EQ(nlohmann::json(o).dump(), R"({"pose":{"x":1.0,"y":2.0,"yaw":0.5},"speed":13.9,"yaw_rate":0.0})");
}

namespace {

struct Quiet : Node {
  static void contract(Contract& c) { c.input("IN", "example.SCALAR"); }
  Status process(Context&) override { return Status::ok(); }
};
struct Dropping : Node {
  static void contract(Contract& c) {
    c.input("IN", "example.SCALAR");
    c.queue(3, DropPolicy::kDropNewest);
  }
  Status process(Context&) override { return Status::ok(); }
};

}  // namespace

TEST(Queues, OutputNodesBlockUnlessTheySayOtherwiseAndTheGraphFileWins) {
  core::Registry registry;
  registry.load_default();
  ASSERT_TRUE(registry.add_in_process(node_type<Quiet>("test.quiet_output", kind::kOutput, "")).is_ok());
  ASSERT_TRUE(registry.add_in_process(node_type<Quiet>("test.quiet_filter", kind::kUtility, "")).is_ok());
  ASSERT_TRUE(registry.add_in_process(node_type<Dropping>("test.dropping_output", kind::kOutput, "")).is_ok());
  core::Diagnostics d;
  const core::GraphSpec spec = core::load_graph_text(
      "nodes:\n"
      "  - {name: c, type: example.counter, outputs: {OUT: v}}\n"
      "  - {name: out, type: test.quiet_output, inputs: {IN: v}}\n"
      "  - {name: filter, type: test.quiet_filter, inputs: {IN: v}}\n"
      "  - {name: declared, type: test.dropping_output, inputs: {IN: v}}\n"
      "  - {name: overridden, type: test.quiet_output, inputs: {IN: v}, queue: {size: 2, drop: drop_oldest}}\n",
      "/tmp/q/graph.yaml", {}, d);
  const core::BuiltGraph g = core::build_graph(spec, registry, d);
  ASSERT_TRUE(d.empty()) << d.to_string();
  auto node = [&](const char* n) { return g.nodes[g.find_node(n)]; };
  EXPECT_EQ(node("out").drop, DropPolicy::kBlock);
  EXPECT_EQ(node("out").queue_size, 64);
  EXPECT_EQ(node("filter").drop, DropPolicy::kDropOldest);
  EXPECT_EQ(node("filter").queue_size, 8);
  EXPECT_EQ(node("declared").drop, DropPolicy::kDropNewest);
  EXPECT_EQ(node("declared").queue_size, 3);
  EXPECT_EQ(node("overridden").drop, DropPolicy::kDropOldest);
  EXPECT_EQ(node("overridden").queue_size, 2);
}

TEST(Queues, RunStatisticsWarnWhereANodeLostPackets) {
  core::RunStats s;
  core::NodeStats a;
  a.name = "recorder";
  a.queue_drops = 17;
  a.queue_size = 8;
  a.drop_policy = "drop_oldest";
  core::NodeStats b;
  b.name = "fine";
  s.nodes = {a, b};
  const auto w = s.queue_warnings();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("node 'recorder' lost 17 packets to its full input queue (8, drop_oldest)"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("queue: {size: N, drop: block}"), std::string::npos);
  EXPECT_NE(s.json().find("\"queue_drops\": 17"), std::string::npos);
}
