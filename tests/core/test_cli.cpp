// The `roadwork` command line: help, exit codes, messages, Ctrl-C.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <thread>

#include "test_support.h"

namespace {

const std::string kRoadwork = std::string(ROADWORK_BINARY_DIR) + "/bin/roadwork";

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr together
};

// `env`: VAR=value pairs for this run only.
Result run(const std::string& args, const std::string& env = "") {
  Result r;
  const std::string cmd = (env.empty() ? "" : "env " + env + " ") + kRoadwork + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string counter_graph(const std::string& dir, const std::string& extra = "") {
  return rwtest::write_file(dir, "g.yaml",
                            "parameters: {count: 5}\n"
                            "nodes:\n"
                            "  - name: c\n"
                            "    type: example.counter\n"
                            "    options: {count: $(count)}\n"
                            "    outputs: {OUT: v}\n" +
                                extra +
                                "  - name: rec\n"
                                "    type: example.record\n"
                                "    inputs: {IN: v}\n");
}

}  // namespace

TEST(Cli, HelpOnEveryCommand) {
  for (const char* cmd : {"--help", "run --help", "validate --help", "plugins --help"}) {
    Result r = run(cmd);
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_NE(r.output.find("usage: roadwork"), std::string::npos) << cmd << "\n" << r.output;
  }
}

TEST(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  EXPECT_EQ(run("run").code, 2);
  EXPECT_EQ(run("run a.yaml --bogus").code, 2);
  Result r = run("run a.yaml --set novalue");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--set expects NODE.OPTION=VALUE"), std::string::npos);
  EXPECT_EQ(run("plugins example.nothing").code, 2);
  for (const char* speed : {"nan", "fast", "''", "-1"}) {
    r = run(std::string("run a.yaml --speed ") + speed);
    EXPECT_EQ(r.code, 2) << speed;
    EXPECT_NE(r.output.find("--speed expects a number >= 0"), std::string::npos) << r.output;
  }
}

TEST(Cli, RunWritesOutputsAndStats) {
  const std::string dir = rwtest::temp_dir("cli-run");
  Result r = run("run " + counter_graph(dir) + " --set count=3 --out " + dir + "/out --stats");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("example.record"), std::string::npos) << "per-node statistics table";
  const std::string values = rwtest::read_file(dir + "/out/values.txt");
  EXPECT_EQ(std::count(values.begin(), values.end(), '\n'), 4);
  EXPECT_NE(rwtest::read_file(dir + "/out/stats.json").find("\"p99_us\""), std::string::npos);
}

TEST(Cli, InvalidGraphExitsTwoWithPlaces) {
  const std::string dir = rwtest::temp_dir("cli-invalid");
  const std::string file = rwtest::write_file(dir, "bad.yaml",
                                              "nodes:\n"
                                              "  - name: c\n"
                                              "    type: example.counter\n"
                                              "    options: {count: x}\n"
                                              "  - name: s\n"
                                              "    type: example.scal\n");
  for (const char* cmd : {"validate ", "run "}) {
    Result r = run(cmd + file);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("bad.yaml:4:"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("bad.yaml:6:"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("2 problems"), std::string::npos) << r.output;
  }
  EXPECT_EQ(run("validate " + dir + "/missing.yaml").code, 2);
}

TEST(Cli, ValidGraphValidates) {
  const std::string dir = rwtest::temp_dir("cli-valid");
  Result r = run("validate " + counter_graph(dir));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("valid (2 nodes"), std::string::npos);
}

TEST(Cli, FailingNodeExitsOneAndSinksFlush) {
  const std::string dir = rwtest::temp_dir("cli-fail");
  const std::string file = rwtest::write_file(dir, "g.yaml",
                                              "nodes:\n"
                                              "  - name: c\n"
                                              "    type: example.counter\n"
                                              "    outputs: {OUT: v}\n"
                                              "  - name: boom\n"
                                              "    type: example.fault\n"
                                              "    options: {at: 2, mode: throw}\n"
                                              "    inputs: {IN: v}\n"
                                              "    outputs: {OUT: w}\n"
                                              "  - name: rec\n"
                                              "    type: example.record\n"
                                              "    inputs: {IN: w}\n");
  Result r = run("run " + file + " --out " + dir + "/out");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("node 'boom'"), std::string::npos) << r.output;
  EXPECT_NE(rwtest::read_file(dir + "/out/values.txt").find("# closed"), std::string::npos);
}

TEST(Cli, PluginsDescribesATypeLikeInspect) {
  Result r = run("plugins example.counter");
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("Options:"), std::string::npos);
  EXPECT_NE(r.output.find("rate_hz"), std::string::npos);
  EXPECT_NE(r.output.find("default 10 "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[0.001 to 1000000]"), std::string::npos) << r.output;
  Result all = run("plugins");
  EXPECT_NE(all.output.find("example.scale"), std::string::npos);
  Result json = run("plugins --json");
  EXPECT_NE(json.output.find("\"search_path\""), std::string::npos);
}

TEST(Cli, InterruptStopsCleanly) {
  const std::string dir = rwtest::temp_dir("cli-sigint");
  const std::string file = counter_graph(dir);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string out = dir + "/out";
    freopen("/dev/null", "w", stderr);
    execl(kRoadwork.c_str(), "roadwork", "run", file.c_str(), "--set", "count=2000000000", "--out", out.c_str(),
          "--realtime", "--speed", "0", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the run has started writing, then interrupt it.
  for (int i = 0; i < 100 && !std::filesystem::exists(dir + "/out/values.txt"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string values = rwtest::read_file(dir + "/out/values.txt");
  EXPECT_NE(values.find("# closed"), std::string::npos) << "sinks flush and close on Ctrl-C";
}

TEST(Cli, GraphStreamsListsTypeProducerAndConsumers) {
  Result r = run("graph streams " + std::string(ROADWORK_SOURCE_DIR) + "/graphs/sim_oracle.yaml");
  ASSERT_EQ(r.code, 0) << r.output;
  // a stream inside a subgraph, with its producer's port and every consumer's policy
  EXPECT_NE(r.output.find("matches             MATCHES          fusion/matcher.MATCHES      fusion/tracker.MATCHES (sync)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("detector.TRIGGER (sync), fusion/projector.OBJECTS (trigger)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("12 streams, 13 nodes"), std::string::npos) << r.output;  // with output.track
  EXPECT_EQ(run("graph").code, 2);
  EXPECT_EQ(run("graph edges x.yaml").code, 2);
  const std::string dir = rwtest::temp_dir("cli-streams");
  const std::string bad = rwtest::write_file(dir, "bad.yaml", "nodes:\n  - name: c\n    type: example.conter\n");
  r = run("graph streams " + bad);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("unknown node type 'example.conter'"), std::string::npos) << r.output;
}

TEST(Cli, ValidateNotesTheNodesThatCanDropAndOutputsBlockByDefault) {
  const std::string dir = rwtest::temp_dir("cli-drops");
  Result r = run("validate " + counter_graph(dir, "  - name: s\n    type: example.scale\n    inputs: {IN: v}\n    outputs: {OUT: w}\n"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("these nodes drop packets when their input queue is full"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("example.scale              drop_oldest, queue 8"), std::string::npos) << r.output;
  // example.record is an output node: it declares a blocking queue; nothing to note for it
  EXPECT_EQ(r.output.find("  rec "), std::string::npos) << r.output;
}

TEST(Cli, ACopiedShippedGraphRunsUnchangedFromAnotherFolder) {
  // graphs/sim_oracle.yaml names ../scenarios/..., subgraphs/...: resolved against the shipped
  // graphs folder when nothing of that name lies beside the copy.
  const std::string dir = rwtest::temp_dir("cli-copied-graph");
  const std::string copy = rwtest::write_file(dir, "my_oracle.yaml",
                                              rwtest::read_file(std::string(ROADWORK_SOURCE_DIR) + "/graphs/sim_oracle.yaml"));
  Result r = run("validate " + copy);
  EXPECT_EQ(r.code, 0) << r.output;
  r = run("run " + copy + " --set render=false --set video= --out " + dir + "/out --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(rwtest::read_file(dir + "/out/roadworks.geojson").find("\"FeatureCollection\""), std::string::npos);
  // A file beside the copy wins over the shipped one; a missing one names every place looked.
  const std::string own = rwtest::write_file(dir, "own.yaml",
                                             "nodes:\n  - name: rig\n    subgraph: subgraphs/nowhere.yaml\n");
  r = run("validate " + own);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find(dir + "/subgraphs/nowhere.yaml, " + std::string(ROADWORK_SOURCE_DIR) + "/graphs/subgraphs/nowhere.yaml"),
            std::string::npos)
      << r.output;
}

TEST(Cli, APluginPathFileAddsPluginFolders) {
  const std::string dir = rwtest::temp_dir("cli-plugin-path");
  const std::string plugins = std::string(ROADWORK_BINARY_DIR) + "/tests/plugins/newer_api";
  rwtest::write_file(dir, "plugin-path", "# folders of my plugins\n" + plugins + "\n\n");
  Result r = run("plugins --json");
  EXPECT_EQ(r.output.find("newer_api"), std::string::npos) << "not on the default path";
  const std::string out = run("plugins --json", "ROADWORK_CONFIG_DIR=" + dir).output;
  EXPECT_NE(out.find(plugins), std::string::npos) << out;
}

TEST(Cli, ARealtimeRunWarnsWhereANodeLostPacketsToAFullQueue) {
  const std::string dir = rwtest::temp_dir("cli-queue-warning");
  const std::string file = rwtest::write_file(dir, "g.yaml",
                                              "nodes:\n"
                                              "  - name: c\n"
                                              "    type: example.counter\n"
                                              "    options: {count: 60, rate_hz: 1000}\n"
                                              "    outputs: {OUT: v}\n"
                                              "  - name: slow\n"
                                              "    type: example.fault\n"
                                              "    options: {at: 1000000, delay_ms: 5}\n"
                                              "    queue: {size: 2, drop: drop_oldest}\n"
                                              "    inputs: {IN: v}\n"
                                              "    outputs: {OUT: w}\n"
                                              "  - name: rec\n"
                                              "    type: example.record\n"
                                              "    inputs: {IN: w}\n");
  Result r = run("run " + file + " --realtime --out " + dir + "/out");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: node 'slow' lost "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("to its full input queue (2, drop_oldest)"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("node 'rec' lost"), std::string::npos) << "the recorder blocks: " << r.output;
  EXPECT_NE(rwtest::read_file(dir + "/out/stats.json").find("\"queue_drops\""), std::string::npos);
}
