// Everything but the CNN, per LiDAR frame: contour projection of the scan, the paper's matcher,
// the speed-adaptive tracker and the aggregation, as the graph runs them (without the
// scheduler). The scan always holds 20 contours; the open site holds N = 10, 50, 61 (the size the
// plain Python implementation was measured with) or 200 objects.
//
// Per-frame latencies are timed one by one; the counters p50_us and p99_us are their median and
// 99th percentile within a run (Google Benchmark's own time is the mean).
//
//   build/bin/bench_fusion --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <random>
#include <vector>

#include "box_matching.h"
#include "contour_projection.h"
#include "object_tracker.h"
#include "roadwork_aggregator.h"
#include "level_camera.h"

namespace {

using namespace roadwork;

constexpr int kContours = 20;
constexpr double kSpacing = 2.5;  // m between site objects: 20 of them fill the 50 m range
constexpr int kNoisyScans = 32;

// The rig's camera: the level test camera moved to the windscreen and pitched down.
CameraInfo camera() {
  CameraInfo c = test_support::level_camera();
  c.position = Vec3(1.6, 0.0, 1.4);
  c.pitch = 0.03;
  return c;
}

struct Frame {
  LidarObjects scan;
  Detections dets;
  Pose2 pose;
};

// The world: N panels along the right edge, parked cars on the left to fill the scan up to 20
// contours. Builds the scan and the CNN boxes (true 1.3 m panels, 1% box jitter) at `pose`.
class World {
 public:
  explicit World(int n) : n_(n), truth_cam_(camera(), [] {
    projection::ProjectionParams p;
    p.assumed_height = 1.3;
    return p;
  }()) {}

  double end() const { return 10.0 + kSpacing * (n_ - 1); }

  Frame frame(const Pose2& pose, std::mt19937& rng) const {
    std::normal_distribution<double> noise(0.0, 0.10);
    std::normal_distribution<double> jitter(0.0, 1.0);
    Frame f;
    f.pose = pose;
    f.dets.image_width = 1820;
    f.dets.image_height = 940;
    int contours = 0;
    for (int k = 0; k < n_ && contours < kContours; ++k) {
      const Vec2 c(10.0 + kSpacing * k, -3.0);
      const Vec2 v = pose.to_vehicle(c);
      if (v.x() < -10.0 || v.x() > 50.0) continue;
      LidarObject o;
      o.id = static_cast<std::uint32_t>(k + 1);
      for (const Vec2& p : {Vec2(c.x(), c.y() + 0.15), Vec2(c.x(), c.y() - 0.15)}) {
        const Vec2 pv = pose.to_vehicle(p);
        o.contour.push_back(Vec2(pv.x() + noise(rng), pv.y() + noise(rng)));
      }
      ContourBox truth;
      truth_cam_.project({pose.to_vehicle(Vec2(c.x(), c.y() + 0.15)), pose.to_vehicle(Vec2(c.x(), c.y() - 0.15))},
                         &truth);
      if (truth.in_image) {
        Detection d;
        d.class_id = kPanelPassLeft;
        d.score = 0.9f;
        d.box = truth.box;
        d.box.x0 += jitter(rng);
        d.box.x1 += jitter(rng);
        f.dets.items.push_back(d);
      }
      f.scan.objects.push_back(std::move(o));
      ++contours;
    }
    for (int k = 0; contours < kContours; ++k, ++contours) {  // parked cars, never detected
      LidarObject o;
      o.id = 100000 + static_cast<std::uint32_t>(k);
      const double x = 5.0 + 5.0 * k;
      o.contour = {Vec2(x, 6.0), Vec2(x + 4.5, 6.0), Vec2(x + 4.5, 7.8)};
      f.scan.objects.push_back(std::move(o));
    }
    return f;
  }

 private:
  int n_;
  projection::ContourProjector truth_cam_;
};

struct Pipeline {
  projection::ContourProjector projector{camera(), projection::ProjectionParams{}};
  matching::MatchParams match;
  tracking::ObjectTracker tracker;
  aggregation::RoadworkAggregator aggregator{aggregation::AggregatorParams{},
                                             aggregation::make_paper_rule(aggregation::GapParams{})};
  size_t sites = 0;

  void run(const Frame& f, Timestamp t, double speed) {
    const ContourBoxes contours = projection::project_scan(f.scan, f.pose, f.pose, &projector, t);
    const Matches matches = matching::match_paper(f.dets, contours, match);
    const TrackedObjects tracked = tracker.update(t, matches, contours, speed);
    Odometry odom;
    odom.pose = f.pose;
    odom.speed = speed;
    Roadworks active, finished;
    aggregator.update(t, tracked, &odom, nullptr, &active, &finished);
    sites = active.sites.size();
    benchmark::DoNotOptimize(active);
  }
};

void BM_FusionFrame(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  World world(n);
  std::mt19937 rng(1);
  Pipeline pipe;
  Timestamp t = 0;
  // Drive along the site at 1 m per 80 ms frame until every object is in it, then stand with the
  // last 20 objects ahead.
  const double stop = std::max(0.0, world.end() - 48.0);
  for (double x = -40.0; x <= stop; x += 1.0) {
    t += from_seconds(0.08);
    pipe.run(world.frame(Pose2{x, 0.0, 0.0}, rng), t, 12.5);
  }
  std::vector<Frame> frames;
  for (int i = 0; i < kNoisyScans; ++i) frames.push_back(world.frame(Pose2{stop, 0.0, 0.0}, rng));
  // Let the standing frames fill the averaging windows before timing.
  for (int i = 0; i < 2 * kNoisyScans; ++i) {
    t += from_seconds(0.08);
    pipe.run(frames[i % kNoisyScans], t, 0.0);
  }

  std::vector<double> us;
  us.reserve(1 << 16);
  size_t i = 0;
  for (auto _ : state) {
    t += from_seconds(0.08);
    const auto t0 = std::chrono::steady_clock::now();
    pipe.run(frames[i++ % kNoisyScans], t, 0.0);
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(us.begin(), us.end());
  auto pct = [&](double q) { return us.empty() ? 0.0 : us[std::min(us.size() - 1, static_cast<size_t>(q * us.size()))]; };
  state.counters["p50_us"] = pct(0.50);
  state.counters["p99_us"] = pct(0.99);
  state.counters["site_objects"] = n;
  state.counters["contours"] = kContours;
  state.counters["sites"] = static_cast<double>(pipe.sites);
}

BENCHMARK(BM_FusionFrame)->Arg(10)->Arg(50)->Arg(61)->Arg(200)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
