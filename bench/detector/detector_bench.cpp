// Inference of the shipped detector at 640x352 on this CPU: OpenCV DNN (decoded and raw ONNX)
// and LibTorch (TorchScript), network only and end to end (letterbox + inference + decode + NMS
// from a 1820x940 frame). Report the medians: --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// A team's own model: --onnx=FILE (converted raw maps) and/or --torchscript=FILE add the
// benchmarks Given_OpenCv_* and Given_LibTorch_* for it (e.g. a YOLO11m from make_yolo_family.py).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "roadwork_yolo/detector.h"
#include "roadwork_yolo/opencv_backend.h"
#ifdef ROADWORK_BENCH_TORCH
#include "torch_backend.h"
#endif

namespace {

using namespace roadwork;

std::string model(const std::string& f) { return f.find('/') != std::string::npos ? f : std::string(ROADWORK_SOURCE_DIR) + "/models/" + f; }

cv::Mat frame() {
  cv::Mat m = cv::imread(std::string(ROADWORK_SOURCE_DIR) + "/tests/detector/data/sim_frame.jpg");
  if (m.empty()) m = cv::Mat(940, 1820, CV_8UC3, cv::Scalar(120, 120, 120));
  return m;
}

template <class B>
void open_or_skip(benchmark::State& state, yolo::Detector& d, const std::string& path) {
  yolo::DetectorConfig cfg;
  cfg.model = path;
  const Status s = d.open(cfg, std::make_unique<B>());
  if (!s) state.SkipWithError(s.to_string().c_str());
}

template <class B>
void network_only(benchmark::State& state, const std::string& file) {
  yolo::Detector d;
  open_or_skip<B>(state, d, model(file));
  const cv::Mat img = frame();
  const cv::Mat blob = yolo::make_input_blob(img, true, d.letterbox_for(img.cols, img.rows));
  std::vector<yolo::Tensor> out;
  for (auto _ : state) {
    if (!d.infer(blob, &out)) state.SkipWithError("inference failed");
    benchmark::DoNotOptimize(out.data());
  }
}

template <class B>
void end_to_end(benchmark::State& state, const std::string& file) {
  yolo::Detector d;
  open_or_skip<B>(state, d, model(file));
  const cv::Mat img = frame();
  Detections det;
  for (auto _ : state) {
    if (!d.detect_mat(img, &det)) state.SkipWithError("detect failed");
    benchmark::DoNotOptimize(det.items.data());
  }
  state.counters["boxes"] = static_cast<double>(det.items.size());
}

void BM_OpenCvDecoded_Network(benchmark::State& s) { network_only<yolo::OpenCvBackend>(s, "roadwork_yolo.onnx"); }
void BM_OpenCvRaw_Network(benchmark::State& s) { network_only<yolo::OpenCvBackend>(s, "roadwork_yolo_raw.onnx"); }
void BM_OpenCvDecoded_EndToEnd(benchmark::State& s) { end_to_end<yolo::OpenCvBackend>(s, "roadwork_yolo.onnx"); }
void BM_OpenCvRaw_EndToEnd(benchmark::State& s) { end_to_end<yolo::OpenCvBackend>(s, "roadwork_yolo_raw.onnx"); }
BENCHMARK(BM_OpenCvDecoded_Network)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OpenCvRaw_Network)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OpenCvDecoded_EndToEnd)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OpenCvRaw_EndToEnd)->Unit(benchmark::kMillisecond)->UseRealTime();
#ifdef ROADWORK_BENCH_TORCH
void BM_LibTorch_Network(benchmark::State& s) { network_only<yolo::TorchBackend>(s, "roadwork_yolo.torchscript.pt"); }
void BM_LibTorch_EndToEnd(benchmark::State& s) { end_to_end<yolo::TorchBackend>(s, "roadwork_yolo.torchscript.pt"); }
BENCHMARK(BM_LibTorch_Network)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LibTorch_EndToEnd)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

// --onnx=FILE / --torchscript=FILE: taken out of argv before Google Benchmark reads its flags.
std::string take_flag(int* argc, char** argv, const std::string& name) {
  std::string value;
  int out = 1;
  for (int i = 1; i < *argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind(name + "=", 0) == 0) value = a.substr(name.size() + 1);
    else argv[out++] = argv[i];
  }
  *argc = out;
  return value;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string onnx = take_flag(&argc, argv, "--onnx");
  const std::string torchscript = take_flag(&argc, argv, "--torchscript");
  if (!onnx.empty()) {
    benchmark::RegisterBenchmark("Given_OpenCv_Network", network_only<yolo::OpenCvBackend>, onnx)
        ->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark("Given_OpenCv_EndToEnd", end_to_end<yolo::OpenCvBackend>, onnx)
        ->Unit(benchmark::kMillisecond)->UseRealTime();
  }
  if (!torchscript.empty()) {
#ifdef ROADWORK_BENCH_TORCH
    benchmark::RegisterBenchmark("Given_LibTorch_Network", network_only<yolo::TorchBackend>, torchscript)
        ->Unit(benchmark::kMillisecond)->UseRealTime();
#else
    std::fprintf(stderr, "bench_detector: built without LibTorch, --torchscript ignored\n");
#endif
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
