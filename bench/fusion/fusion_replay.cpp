// Tracker + aggregator cost per frame on the recorded frames of real suite drives, not on a
// synthetic site: each scenario runs once through graphs/sim_oracle.yaml (rendering off) with the
// matcher's MATCHES, the projector's CONTOUR_BOXES and the odometry collected, then those frames
// are replayed through the tracker and the aggregation engines, each frame timed on its own.
// Printed per drive: frames, LiDAR objects per scan, mean, p50, p99 and max in microseconds, and
// the mean over the frames in which an open site's object was seen (site_us: what a site costs
// per frame while the car drives along it; bench/fusion/scenarios/barrier_row_1km.yaml against
// barrier_row_100m.yaml).
//
//   build/bin/bench_fusion_replay [--repeat N] [--frames DIR] [scenarios/x.yaml ...]
//                                   (default: the suite, 3 replays)
//
// --frames DIR writes DIR/<drive>.csv, one row per frame in drive order (time, LiDAR objects, open
// sites, the median over the replays of its cost): to see whether a frame's cost grows with the
// open site rather than with the objects near the car.
//
// A drive is replayed --repeat times and the median of each figure over the replays is printed,
// since single runs on a shared machine are noisy.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <roadwork/parse.h>
#include <roadwork/testing.h>

#include "object_tracker.h"
#include "roadwork_aggregator.h"

namespace {

using namespace roadwork;

struct Frame {
  Timestamp t = 0;
  std::shared_ptr<const ContourBoxes> contours;
  std::shared_ptr<const Matches> matches;
  std::shared_ptr<const Odometry> odom;  // latest at or before t (may be null)
};

struct Recording {
  std::vector<Frame> frames;
  std::shared_ptr<const GeoOrigin> origin;
};

// Runs the drive once and keeps what the tracker and the aggregator received.
bool record(const std::string& scenario, Recording* rec, std::string* error) {
  testing::GraphRunner g(std::string(ROADWORK_SOURCE_DIR) + "/graphs/sim_oracle.yaml");
  g.set("scenario", scenario).set("render", "false").set("video", "\"\"");
  g.collect("contours").collect("matches").collect("odom").collect("geo/origin");
  const Status s = g.run();
  if (!s.is_ok()) {
    *error = g.errors();
    return false;
  }
  std::map<Timestamp, std::shared_ptr<const Matches>> matches;
  for (const auto& m : g.packets("matches")) matches[m.timestamp()] = m.share<Matches>();
  const auto& odoms = g.packets("odom");
  size_t oi = 0;
  std::shared_ptr<const Odometry> odom;
  for (const auto& c : g.packets("contours")) {
    while (oi < odoms.size() && odoms[oi].timestamp() <= c.timestamp()) odom = odoms[oi++].share<Odometry>();
    auto m = matches.find(c.timestamp());
    if (m == matches.end()) continue;
    rec->frames.push_back(Frame{c.timestamp(), c.share<ContourBoxes>(), m->second, odom});
  }
  if (!g.packets("geo/origin").empty()) rec->origin = g.packets("geo/origin").front().share<GeoOrigin>();
  return true;
}

struct Figures {
  double mean = 0, p50 = 0, p99 = 0, max = 0;
  double site_mean = 0;  // over the frames in which an open site's object was seen
  size_t site_frames = 0;
  std::vector<double> us;      // per frame, in drive order
  std::vector<size_t> active;  // open sites after each frame
};

Figures replay(const Recording& rec) {
  tracking::ObjectTracker tracker;
  aggregation::RoadworkAggregator aggregator(aggregation::AggregatorParams{},
                                             aggregation::make_paper_rule(aggregation::GapParams{}));
  std::vector<double> us;
  us.reserve(rec.frames.size());
  Figures out;
  for (const Frame& f : rec.frames) {
    Roadworks active, finished;
    const auto t0 = std::chrono::steady_clock::now();
    const TrackedObjects tracked = tracker.update(f.t, *f.matches, *f.contours, f.odom ? f.odom->speed : 0.0);
    aggregator.update(f.t, tracked, f.odom.get(), rec.origin.get(), &active, &finished);
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    out.active.push_back(active.sites.size());
    // A site in view: one of its objects was seen in this frame. The frames after the car has
    // passed a site, while it waits for finish_distance, cost next to nothing and would make a
    // short site look cheaper per frame than a long one.
    const bool in_view = std::any_of(active.sites.begin(), active.sites.end(),
                                     [&](const Roadwork& r) { return r.last_seen == f.t; });
    if (in_view) {
      out.site_mean += us.back();
      ++out.site_frames;
    }
  }
  if (out.site_frames) out.site_mean /= static_cast<double>(out.site_frames);
  out.us = us;
  if (us.empty()) return out;
  for (double v : us) out.mean += v / static_cast<double>(us.size());
  std::sort(us.begin(), us.end());
  auto pct = [&](double q) { return us[std::min(us.size() - 1, static_cast<size_t>(q * us.size()))]; };
  out.p50 = pct(0.50);
  out.p99 = pct(0.99);
  out.max = us.back();
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

bool write_frames(const std::string& path, const Recording& rec, const std::vector<std::vector<double>>& us,
                  const std::vector<size_t>& active) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  std::fprintf(f, "frame,t_s,objects,open_sites,us\n");
  for (size_t i = 0; i < rec.frames.size(); ++i)
    std::fprintf(f, "%zu,%.3f,%zu,%zu,%.2f\n", i, to_seconds(rec.frames[i].t), rec.frames[i].contours->boxes.size(),
                 i < active.size() ? active[i] : 0, median(us[i]));
  return std::fclose(f) == 0;
}

std::vector<std::string> suite() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(std::string(ROADWORK_SOURCE_DIR) + "/scenarios")) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".yaml" && name.find("long") == std::string::npos) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 3;
  std::string frames_dir;
  std::vector<std::string> scenarios;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) {
      long long n = 0;
      if (!parse_integer(argv[++i], &n) || n < 1 || n > 1000) {
        std::fprintf(stderr, "bench_fusion_replay: --repeat expects a whole number 1..1000\n");
        return 2;
      }
      repeat = static_cast<int>(n);
    } else if (a == "--frames" && i + 1 < argc) {
      frames_dir = argv[++i];
      std::error_code ec;
      std::filesystem::create_directories(frames_dir, ec);
      if (ec) {
        std::fprintf(stderr, "bench_fusion_replay: cannot create %s: %s\n", frames_dir.c_str(), ec.message().c_str());
        return 2;
      }
    } else if (a == "-h" || a == "--help") {
      std::printf("usage: bench_fusion_replay [--repeat N] [--frames DIR] [SCENARIO.yaml ...]\n");
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "bench_fusion_replay: unknown option '%s'\n", a.c_str());
      return 2;
    } else {
      scenarios.push_back(std::filesystem::absolute(a).string());
    }
  }
  if (scenarios.empty()) scenarios = suite();
  std::printf("%-28s %7s %9s %9s %9s %9s %9s %12s %9s\n", "drive", "frames", "objects", "mean_us", "p50_us", "p99_us",
              "max_us", "site_frames", "site_us");
  int failed = 0;
  for (const auto& sc : scenarios) {
    Recording rec;
    std::string error;
    const std::string stem = std::filesystem::path(sc).stem().string();
    if (!record(sc, &rec, &error)) {
      std::fprintf(stderr, "%s: the drive failed: %s\n", stem.c_str(), error.c_str());
      ++failed;
      continue;
    }
    double objects = 0;
    for (const auto& f : rec.frames) objects += static_cast<double>(f.contours->boxes.size()) / rec.frames.size();
    std::vector<double> mean, p50, p99, max, site;
    size_t site_frames = 0;
    std::vector<std::vector<double>> per_frame(rec.frames.size());
    std::vector<size_t> active;
    for (int r = 0; r < repeat; ++r) {
      const Figures f = replay(rec);
      mean.push_back(f.mean), p50.push_back(f.p50), p99.push_back(f.p99), max.push_back(f.max);
      site.push_back(f.site_mean);
      site_frames = f.site_frames;
      for (size_t i = 0; i < f.us.size(); ++i) per_frame[i].push_back(f.us[i]);
      active = f.active;
    }
    if (!frames_dir.empty() && !write_frames(frames_dir + "/" + stem + ".csv", rec, per_frame, active)) {
      std::fprintf(stderr, "bench_fusion_replay: cannot write %s/%s.csv\n", frames_dir.c_str(), stem.c_str());
      ++failed;
    }
    std::printf("%-28s %7zu %9.0f %9.1f %9.1f %9.1f %9.1f %12zu %9.1f\n", stem.c_str(), rec.frames.size(), objects,
                median(mean), median(p50), median(p99), median(max), site_frames, median(site));
    std::fflush(stdout);
  }
  return failed ? 1 : 0;
}
