// One simulated drive over three processes joined by DDS topics on loopback (graphs/split/:
// sensors | detector | fusion and outputs) writes the roadworks the single-process deterministic
// run writes: the same count, every vertex within 1 mm. Also when the middle process starts last.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <roadwork/testing.h>

extern char** environ;

namespace {

namespace fs = std::filesystem;

struct Process {
  pid_t pid = -1;
  std::string log;
};

Process start(const std::string& graph, const std::string& out, int domain) {
  const std::string exe = std::string(ROADWORK_BINARY_DIR) + "/bin/roadwork";
  Process p;
  p.log = out + ".log";
  std::vector<std::string> args = {exe, "run", graph, "--set", "domain=" + std::to_string(domain), "--set",
                                   "transport=loopback", "--set", "wait_s=60", "--out", out};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, p.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  EXPECT_EQ(posix_spawn(&p.pid, exe.c_str(), &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return p;
}

// Exit code, or -1 when it had to be killed after `seconds`.
int finish(const Process& p, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(p.pid, &status, WNOHANG) == p.pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(p.pid, SIGKILL);
  waitpid(p.pid, &status, 0);
  return -1;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

std::vector<std::vector<std::array<double, 2>>> polygons(const std::string& geojson) {
  std::vector<std::vector<std::array<double, 2>>> out;
  const auto j = nlohmann::json::parse(slurp(geojson));
  for (const auto& f : j.at("features")) out.push_back(f.at("properties").at("coordinates_local"));
  return out;
}

void split_run_matches_the_single_process_run(bool middle_last) {
  const fs::path dir = fs::temp_directory_path() / ("roadwork_split_" + std::to_string(getpid()) + (middle_last ? "_b" : "_a"));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int domain = 150 + static_cast<int>(getpid() % 70) + (middle_last ? 1 : 0);

  roadwork::testing::GraphRunner single("graphs/sim_oracle.yaml");
  single.set("render", "false").set("video", "\"\"").out_dir((dir / "single").string());
  ASSERT_TRUE(single.run().is_ok()) << single.errors();

  const Process sensors = start("graphs/split/sensors.yaml", (dir / "sensors").string(), domain);
  const Process fusion = start("graphs/split/fusion.yaml", (dir / "fusion").string(), domain);
  if (middle_last) std::this_thread::sleep_for(std::chrono::seconds(2));
  const Process detector = start("graphs/split/detector.yaml", (dir / "detector").string(), domain);
  const int rd = finish(detector, 120), rs = finish(sensors, 30), rf = finish(fusion, 30);
  ASSERT_EQ(rs, 0) << slurp(sensors.log);
  ASSERT_EQ(rd, 0) << slurp(detector.log);
  ASSERT_EQ(rf, 0) << slurp(fusion.log);

  const auto want = polygons((dir / "single" / "roadworks.geojson").string());
  const auto got = polygons((dir / "fusion" / "roadworks.geojson").string());
  ASSERT_FALSE(want.empty());
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    ASSERT_EQ(got[i].size(), want[i].size()) << "polygon " << i;
    for (size_t k = 0; k < want[i].size(); ++k)
      EXPECT_LT(std::hypot(got[i][k][0] - want[i][k][0], got[i][k][1] - want[i][k][1]), 1e-3);
  }
  // Nothing was lost on the way: every subscriber emitted what it received.
  const std::string log = slurp(fusion.log);
  EXPECT_NE(log.find("rt/lux/objects: 226 received, 226 emitted"), std::string::npos) << log;
  EXPECT_EQ(log.find("dropped"), std::string::npos) << log;
  fs::remove_all(dir);
}

TEST(SplitGraph, ThreeProcessesOnLoopbackWriteTheRoadworksOfOne) { split_run_matches_the_single_process_run(false); }

TEST(SplitGraph, ThreeProcessesWithTheMiddleOneStartedLast) { split_run_matches_the_single_process_run(true); }

}  // namespace
