// A recorded drive replayed from a bag, against the I/O floor. Records the demo drive once per
// storage (graphs/sim_record.yaml; --render records the camera images too, ~5 MB a frame), then
// per bag, median over --repeat runs of:
//   cat_MBps     reading the storage file to the end in 1 MiB blocks (what `cat BAG > /dev/null` does)
//   read_MBps    the bag library's Reader over every message (decompression, CRC, sqlite)
//   replay_s     graphs/bag_oracle.yaml, the whole fusion from the bag, deterministic, wall seconds
//   x_realtime   the drive's sensor time / replay_s
//
//   build/bin/bench_bag_replay [--render] [--repeat N] [--scenario S.yaml] [--dir DIR]
//
// The page cache is warm after the first run (the files were just written), so cat_MBps is the
// memory-copy floor, not the disk's.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <roadwork/parse.h>
#include <roadwork/testing.h>

#include "bag.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

std::string storage_file(const std::string& bag) {
  for (const auto& e : fs::directory_iterator(bag))
    if (e.path().extension() == ".mcap" || e.path().extension() == ".db3") return e.path().string();
  return {};
}

double cat_seconds(const std::string& file) {
  const auto t0 = Clock::now();
  std::FILE* f = std::fopen(file.c_str(), "rb");
  std::vector<char> buf(1 << 20);
  while (f && std::fread(buf.data(), 1, buf.size(), f) == buf.size()) {
  }
  if (f) std::fclose(f);
  return seconds_since(t0);
}

double read_seconds(const std::string& bag, std::uint64_t* messages) {
  const auto t0 = Clock::now();
  std::string error;
  auto r = roadwork::bag::Reader::open(bag, &error);
  if (!r) {
    std::fprintf(stderr, "bench_bag_replay: %s\n", error.c_str());
    return 0;
  }
  roadwork::bag::Message m;
  *messages = 0;
  while (r->next(&m)) ++*messages;
  return seconds_since(t0);
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 5;
  bool render = false;
  std::string scenario = std::string(ROADWORK_SOURCE_DIR) + "/scenarios/urban_lane_closure.yaml";
  std::string dir = (fs::temp_directory_path() / "roadwork_bench_bags").string();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    long long n = 0;
    if (a == "--repeat" && i + 1 < argc && roadwork::parse_integer(argv[i + 1], &n) && n >= 1 && n <= 1000) {
      repeat = static_cast<int>(n);
      ++i;
    } else if (a == "--render") {
      render = true;
    } else if (a == "--scenario" && i + 1 < argc) {
      scenario = fs::absolute(argv[++i]).string();
    } else if (a == "--dir" && i + 1 < argc) {
      dir = argv[++i];
    } else {
      std::fprintf(stderr, "usage: bench_bag_replay [--render] [--repeat N] [--scenario S.yaml] [--dir DIR]\n");
      return 2;
    }
  }
  std::printf("%-14s %10s %9s %10s %11s %10s %11s\n", "bag", "MB", "messages", "cat_MBps", "read_MBps", "replay_s",
              "x_realtime");
  const std::string src = ROADWORK_SOURCE_DIR;
  for (const auto& [storage, compression] : std::vector<std::pair<std::string, std::string>>{
           {"sqlite3", "none"}, {"mcap", "none"}, {"mcap", "zstd"}, {"mcap", "lz4"}}) {
    const std::string name = storage + (compression == "none" ? "" : "+" + compression);
    const fs::path out = fs::path(dir) / name;
    fs::remove_all(out);
    roadwork::testing::GraphRunner rec(src + "/graphs/sim_record.yaml");
    rec.set("scenario", scenario).set("storage", storage).set("compression", compression);
    rec.set("render", render ? "true" : "false").out_dir(out.string());
    if (!rec.run().is_ok()) {
      std::fprintf(stderr, "bench_bag_replay: recording failed: %s\n", rec.errors().c_str());
      return 1;
    }
    const std::string bag = (out / "drive").string(), file = storage_file(bag);
    const double mb = static_cast<double>(fs::file_size(file)) / 1e6;
    roadwork::bag::BagSummary summary;
    std::string error;
    roadwork::bag::summarize(bag, &summary, &error);
    const double drive_s = (summary.end_ns - summary.start_ns) * 1e-9;
    std::vector<double> cat, read, replay;
    std::uint64_t messages = 0;
    for (int r = 0; r < repeat; ++r) {
      cat.push_back(cat_seconds(file));
      read.push_back(read_seconds(bag, &messages));
      roadwork::testing::GraphRunner play(src + "/graphs/bag_oracle.yaml");
      play.set("bag", bag).out_dir((out / "replay").string());
      const auto t0 = Clock::now();
      if (!play.run().is_ok()) {
        std::fprintf(stderr, "bench_bag_replay: replay failed: %s\n", play.errors().c_str());
        return 1;
      }
      replay.push_back(seconds_since(t0));
      fs::remove_all(out / "replay");
    }
    std::printf("%-14s %10.1f %9llu %10.0f %11.0f %10.3f %11.0f\n", name.c_str(), mb,
                static_cast<unsigned long long>(messages), mb / median(cat), mb / median(read), median(replay),
                drive_s / median(replay));
    std::fflush(stdout);
    fs::remove_all(out);
  }
  return 0;
}
