// Cost per frame of the output side: annotating a 1820x940 frame at the video scale, encoding
// it into the MJPG AVI, and one summary line. Medians over repetitions (--benchmark_repetitions).
#include <benchmark/benchmark.h>

#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "annotate.h"
#include "annotated_video_file.h"
#include "level_camera.h"
#include "summary_text.h"

namespace {

roadwork::CameraInfo camera() {
  roadwork::CameraInfo c = roadwork::test_support::level_camera();
  c.distortion = {-0.05, 0.01, 0, 0, 0};
  return c;
}

// A busy frame: two sites with 12 objects (2 ghosts), 15 CNN boxes, 20 contour boxes.
struct Scene {
  roadwork::CameraInfo info = camera();
  roadwork::Roadworks active;
  roadwork::Detections detections;
  roadwork::ContourBoxes contours;
  roadwork::Odometry odom;
  cv::Mat image = cv::Mat(940, 1820, CV_8UC3);
  Scene() {
    // A camera-like frame (sky, road, facades, mild sensor noise) rather than pure noise, which
    // would make JPEG encoding look several times dearer than on rendered frames.
    image.rowRange(0, 380).setTo(cv::Scalar(230, 200, 160));
    image.rowRange(380, 940).setTo(cv::Scalar(90, 90, 95));
    for (int k = 0; k < 12; ++k)
      cv::rectangle(image, cv::Rect(150 * k, 120 + 15 * (k % 4), 140, 300), cv::Scalar(60 + 12 * k, 120, 200 - 10 * k), cv::FILLED);
    cv::Mat noise(image.size(), CV_8UC3);
    cv::randn(noise, 0, 3);
    image += noise;
    for (int s = 0; s < 2; ++s) {
      roadwork::Roadwork rw;
      rw.id = static_cast<std::uint64_t>(s + 1);
      const double x0 = 8 + 40 * s, side = s ? 4.0 : -3.0;
      rw.outline_world = {{x0, side}, {x0 + 30, side}, {x0 + 30, side + 2}, {x0, side + 2}};
      rw.hull_world = rw.outline_world;
      for (int k = 0; k < 6; ++k) {
        roadwork::RoadworkObject o;
        o.class_id = roadwork::kPanelPassLeft;
        o.ghost = k >= 5;
        o.points_world = {{x0 + 5 * k, side + 2}};
        rw.objects.push_back(o);
      }
      active.sites.push_back(rw);
    }
    detections.image_width = contours.image_width = 1820;
    for (int k = 0; k < 15; ++k) {
      roadwork::Detection d;
      d.class_id = k % 4;
      d.score = 0.8f;
      d.box = {100.0 + 100 * k, 400, 150.0 + 100 * k, 560};
      detections.items.push_back(d);
    }
    for (int k = 0; k < 20; ++k) {
      roadwork::ContourBox b;
      b.in_image = true;
      b.bottom_px = {{90.0 + 85 * k, 560}, {120.0 + 85 * k, 565}, {160.0 + 85 * k, 560}};
      b.top_px = {{90.0 + 85 * k, 380}, {120.0 + 85 * k, 385}, {160.0 + 85 * k, 380}};
      contours.boxes.push_back(b);
    }
    odom.speed = 13.9;
  }
  roadwork::outputs::FrameLayers layers() const {
    roadwork::outputs::FrameLayers l;
    l.time = 1'000'000'000;
    l.active = &active;
    l.detections = &detections;
    l.contours = &contours;
    l.camera = &info;
    l.odometry = &odom;
    return l;
  }
};

void BM_ResizeAndAnnotate(benchmark::State& state) {
  const Scene scene;
  const double scale = static_cast<double>(state.range(0)) / 100.0;
  cv::Mat canvas;
  for (auto _ : state) {
    cv::resize(scene.image, canvas, cv::Size(), scale, scale, cv::INTER_AREA);
    roadwork::outputs::annotate(canvas, scene.layers(), {});
    benchmark::DoNotOptimize(canvas.data);
  }
}
BENCHMARK(BM_ResizeAndAnnotate)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_EncodeMjpgFrame(benchmark::State& state) {
  const Scene scene;
  const double scale = static_cast<double>(state.range(0)) / 100.0;
  cv::Mat canvas;
  cv::resize(scene.image, canvas, cv::Size(), scale, scale, cv::INTER_AREA);
  const std::string path = (std::filesystem::temp_directory_path() / "bench_output_nodes.avi").string();
  roadwork::outputs::AnnotatedVideoFile video(path, 12.5, 85);
  for (auto _ : state) benchmark::DoNotOptimize(video.write(canvas).is_ok());
  (void)video.close();
  std::filesystem::remove(path);
}
BENCHMARK(BM_EncodeMjpgFrame)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_SummaryLine(benchmark::State& state) {
  const Scene scene;
  for (auto _ : state) benchmark::DoNotOptimize(roadwork::outputs::frame_line(1'000'000'000, scene.active));
}
BENCHMARK(BM_SummaryLine)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
