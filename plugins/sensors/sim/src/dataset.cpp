#include "roadwork_sim/dataset.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "roadwork_sim/random.h"
#include "roadwork_sim/renderer.h"
#include "roadwork_sim/trajectory.h"

namespace roadwork::sim {

namespace fs = std::filesystem;

namespace {

struct FrameTask {
  size_t scenario = 0;
  double speed = 0.0;
  std::uint64_t variation = 0;
  std::int64_t frame = 0;
  double t = 0.0;
  std::vector<std::string> label_lines;
  nlohmann::json truth;
  std::string name;
};

std::string stem(const std::string& path) { return fs::path(path).stem().string(); }

}  // namespace

bool render_dataset(const DatasetOptions& opt, DatasetStats* stats, std::string* error, std::ostream& log) {
  *stats = DatasetStats{};
  std::error_code ec;
  fs::create_directories(fs::path(opt.out_dir) / "images", ec);
  fs::create_directories(fs::path(opt.out_dir) / "labels", ec);
  if (ec) {
    *error = "cannot create " + opt.out_dir + ": " + ec.message();
    return false;
  }
  std::ofstream index(fs::path(opt.out_dir) / "frames.jsonl");
  if (!index) {
    *error = "cannot write " + (fs::path(opt.out_dir) / "frames.jsonl").string();
    return false;
  }
  for (size_t si = 0; si < opt.scenarios.size(); ++si) {
    for (double speed : opt.speeds_kmh) {
      const std::uint64_t variation =
          hash_combine(hash_combine(static_cast<std::uint64_t>(opt.seed), si + 1), static_cast<std::uint64_t>(speed * 10));
      BuildOptions bo;
      bo.speed_kmh = speed;
      bo.variation = opt.variation;
      bo.variation_seed = variation;
      Diagnostics diag(opt.scenarios[si]);
      auto world = load_world(opt.scenarios[si], bo, diag);
      if (!world) {
        *error = diag.to_string();
        return false;
      }
      Trajectory traj(world->route);
      Renderer renderer(*world);
      const CameraInfo& info = renderer.info();
      const int ow = opt.width > 0 ? opt.width : info.width, oh = opt.height > 0 ? opt.height : info.height;
      const double fps = world->rig.camera.fps;
      const auto n_frames = static_cast<std::int64_t>(std::floor(traj.duration() * fps));
      Rng rng(variation, Stream::kDataset, 1);
      const int every = std::max(1, opt.every);
      // Pass 1: truth only (fast) to tell labelled frames from background frames.
      std::vector<FrameTask> labelled, background;
      TruthBoxes truth;
      for (std::int64_t f = rng.below(every); f < n_frames; f += every) {
        const double t = f / fps;
        const EgoState st = traj.at(t);
        renderer.render(st.pose, t, static_cast<std::uint64_t>(f), nullptr, &truth);
        FrameTask task;
        task.scenario = si;
        task.speed = speed;
        task.variation = variation;
        task.frame = f;
        task.t = t;
        task.truth = nlohmann::json::array();
        for (const auto& b : truth.items) {
          task.truth.push_back({{"object_id", b.object_id}, {"class_id", b.class_id}, {"kind", b.kind},
                                {"box", {b.box.x0, b.box.y0, b.box.x1, b.box.y1}}, {"distance", b.distance},
                                {"visible_fraction", b.visible_fraction}});
          if (b.class_id < 0 || b.distance > opt.max_distance_m || b.visible_fraction < opt.min_visible) continue;
          const double sx = static_cast<double>(ow) / info.width, sy = static_cast<double>(oh) / info.height;
          const double w = b.box.width() * sx, h = b.box.height() * sy;
          if (w < opt.min_box_px || h < opt.min_box_px) continue;
          std::ostringstream line;
          line << b.class_id << std::fixed << std::setprecision(6) << ' ' << b.box.center().x() / info.width << ' '
               << b.box.center().y() / info.height << ' ' << b.box.width() / info.width << ' '
               << b.box.height() / info.height;
          task.label_lines.push_back(line.str());
          ++stats->labels[b.class_id];
        }
        std::ostringstream name;
        name << stem(opt.scenarios[si]) << "_v" << static_cast<int>(speed) << "_s" << opt.seed << "_f" << std::setw(5)
             << std::setfill('0') << f;
        task.name = name.str();
        (task.label_lines.empty() ? background : labelled).push_back(std::move(task));
      }
      // Keep a deterministic subset of background frames when a share was asked for.
      if (opt.background_fraction >= 0) {
        const double fb = std::min(opt.background_fraction, 0.95);
        const size_t want = static_cast<size_t>(std::llround(fb / (1.0 - fb) * static_cast<double>(labelled.size())));
        if (background.size() > want) {
          std::vector<size_t> order(background.size());
          for (size_t i = 0; i < order.size(); ++i) order[i] = i;
          for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[static_cast<size_t>(rng.below(static_cast<int>(i)))]);
          order.resize(want);
          std::sort(order.begin(), order.end());
          std::vector<FrameTask> kept;
          for (size_t i : order) kept.push_back(std::move(background[i]));
          stats->background_dropped += static_cast<int>(background.size() - kept.size());
          background = std::move(kept);
        }
      }
      for (auto* list : {&labelled, &background})
        for (const auto& task : *list) {
          // Labels were counted in pass 1 for all frames; dropped background frames carry none.
          cv::Mat image;
          const EgoState st = traj.at(task.t);
          renderer.render(st.pose, task.t, static_cast<std::uint64_t>(task.frame), &image, nullptr);
          cv::Mat out;
          if (ow != info.width || oh != info.height)
            cv::resize(image, out, cv::Size(ow, oh), 0, 0, cv::INTER_AREA);
          else
            out = image;
          const fs::path img = fs::path(opt.out_dir) / "images" / (task.name + ".jpg");
          if (!cv::imwrite(img.string(), out, {cv::IMWRITE_JPEG_QUALITY, opt.jpeg_quality})) {
            *error = "cannot write " + img.string();
            return false;
          }
          std::ofstream lab(fs::path(opt.out_dir) / "labels" / (task.name + ".txt"));
          for (const auto& l : task.label_lines) lab << l << '\n';
          if (!lab) {
            *error = "cannot write labels for " + task.name;
            return false;
          }
          nlohmann::json rec{{"name", task.name},
                             {"scenario", stem(opt.scenarios[task.scenario])},
                             {"speed_kmh", task.speed},
                             {"seed", opt.seed},
                             {"frame", task.frame},
                             {"t", task.t},
                             {"labels", task.label_lines.size()},
                             {"background", task.label_lines.empty()},
                             {"image_width", ow},
                             {"image_height", oh},
                             {"truth_image_width", info.width},
                             {"truth_image_height", info.height},
                             {"truth", task.truth}};
          index << rec.dump() << '\n';
          ++stats->frames;
          if (task.label_lines.empty())
            ++stats->background;
          else
            ++stats->labelled;
        }
      log << stem(opt.scenarios[si]) << " @ " << speed << " km/h: " << labelled.size() << " labelled, "
          << background.size() << " background frames\n";
    }
  }
  std::ofstream yaml(fs::path(opt.out_dir) / "dataset.yaml");
  yaml << "# Written by roadwork-sim render-dataset (YOLO format, boxes normalised to the image).\n"
       << "path: .\ntrain: images\nval: images\nnc: 4\n"
       << "names: [barrier, traffic_cone, panel_pass_left, panel_pass_right]\n";
  if (!yaml) {
    *error = "cannot write dataset.yaml";
    return false;
  }
  return true;
}

}  // namespace roadwork::sim
