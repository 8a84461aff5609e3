// Simulator throughput on one core, along real drives of the suite (each iteration the next
// camera frame or ECU cycle of the drive, wrapping at its end):
//   Render/<scenario>/<mode>   full frame 1820x940: colour + truth, colour only, truth only
//   Ecu/<scenario>             one LUX-ECU cycle: six scanners, clustering, tracking, contours
// Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians; the
// figure of merit is items_per_second (frames or cycles per second). OpenCV runs sequentially
// here, so the figures are what one core does.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include <memory>
#include <string>

#include "roadwork_sim/lux_ecu.h"
#include "roadwork_sim/renderer.h"
#include "roadwork_sim/trajectory.h"

namespace {

using namespace roadwork::sim;

std::unique_ptr<World> load(const std::string& name) {
  Diagnostics diag;
  auto w = load_world(std::string(ROADWORK_SOURCE_DIR) + "/scenarios/" + name, BuildOptions{}, diag);
  if (!w) throw std::runtime_error(diag.to_string());
  return w;
}

enum Mode { kColourAndTruth, kColour, kTruth, kColourNoDistortion };

void render(benchmark::State& state, const std::string& scenario, Mode mode) {
  auto w = load(scenario);
  RenderOptions ro;
  ro.distortion = mode != kColourNoDistortion;
  Renderer r(*w, ro);
  const Trajectory traj(w->route);
  const double fps = w->rig.camera.fps;
  const auto frames = static_cast<std::uint64_t>(traj.duration() * fps);
  cv::Mat image(w->rig.camera.height, w->rig.camera.width, CV_8UC3);
  roadwork::TruthBoxes truth;
  std::uint64_t f = 0;
  for (auto _ : state) {
    const double t = f / fps;
    r.render(traj.at(t).pose, t, f, mode == kTruth ? nullptr : &image,
             mode == kColour || mode == kColourNoDistortion ? nullptr : &truth);
    benchmark::DoNotOptimize(image.data);
    f = (f + 1) % frames;
  }
  state.SetItemsProcessed(state.iterations());
}

void ecu(benchmark::State& state, const std::string& scenario) {
  auto w = load(scenario);
  const Trajectory traj(w->route);
  const double rate = w->rig.ecu.rate_hz;
  const auto cycles = static_cast<std::uint32_t>(traj.duration() * rate);
  auto lux = std::make_unique<LuxEcu>(*w, w->rig.ecu, w->seed);
  std::uint32_t n = 0;
  size_t objects = 0;
  for (auto _ : state) {
    const auto out = lux->scan(n, traj.at(n / rate).pose);
    objects += out.objects.size();
    if (++n == cycles) {
      n = 0;
      state.PauseTiming();
      lux = std::make_unique<LuxEcu>(*w, w->rig.ecu, w->seed);
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["objects_per_cycle"] = static_cast<double>(objects) / static_cast<double>(state.iterations());
}

}  // namespace

BENCHMARK_CAPTURE(render, urban_lane_closure/colour_truth, "urban_lane_closure.yaml", kColourAndTruth)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, urban_lane_closure/colour, "urban_lane_closure.yaml", kColour)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, urban_lane_closure/colour_no_distortion, "urban_lane_closure.yaml", kColourNoDistortion)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, urban_lane_closure/truth, "urban_lane_closure.yaml", kTruth)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, motorway_lane_closure/colour_truth, "motorway_lane_closure.yaml", kColourAndTruth)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render, bend_both_sides/colour_truth, "bend_both_sides.yaml", kColourAndTruth)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(ecu, urban_lane_closure, "urban_lane_closure.yaml")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(ecu, motorway_lane_closure, "motorway_lane_closure.yaml")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(ecu, trap_walls_parked_cars, "trap_walls_parked_cars.yaml")->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  cv::setNumThreads(0);  // no OpenCV worker threads: one core
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
