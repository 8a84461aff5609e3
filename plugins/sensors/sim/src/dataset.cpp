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
#include <unordered_map>

#include <roadwork/geometry.h>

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
  std::string sky;  // the drive's sky (clear | overcast | dusk), for per-condition analysis
  std::int64_t frame = 0;
  double t = 0.0;
  std::vector<std::string> label_lines;
  nlohmann::json truth;
  std::vector<std::uint32_t> mask_ids;  // roadwork objects in the truth: what the mask may show
  std::string name;
};

std::string stem(const std::string& path) { return fs::path(path).stem().string(); }

constexpr std::uint32_t kMaxMaskId = 65535;

nlohmann::json rgb_json(const Rgb& c) { return nlohmann::json::array({c.r, c.g, c.b}); }

nlohmann::json appearance_json(const DeviceAppearance& a) {
  return {{"red", rgb_json(a.red)},         {"white", rgb_json(a.white)}, {"orange", rgb_json(a.orange)},
          {"stripe_scale", a.stripe_scale}, {"wear", a.wear},             {"retro_gain", a.retro_gain}};
}

// Share of an object's projected extent that lies inside the camera's view. The renderer's
// visible fraction is measured on its canvas only, so an element mostly beyond the image border
// counts as whole there; a label must also account for what the border cuts off. Measured on the
// undistorted (pinhole) image plane, where the view is the rectangle spanned by the image border
// (the renderer's canvas), and with the object's box standing in for its area.
class ViewShare {
 public:
  ViewShare(const World& world, const CameraModel& model) : world_(world), model_(model) {
    const CameraInfo& ci = model.info();
    view_ = Box{1e18, 1e18, -1e18, -1e18};
    auto add = [&](double u, double v) {
      const Vec3 r = model.ray_camera(Vec2(u, v));
      const double x = ci.fx * r.x() / r.z() + ci.cx, y = ci.fy * r.y() / r.z() + ci.cy;
      view_.x0 = std::min(view_.x0, x), view_.x1 = std::max(view_.x1, x);
      view_.y0 = std::min(view_.y0, y), view_.y1 = std::max(view_.y1, y);
    };
    for (int i = 0; i <= 32; ++i) {
      const double u = ci.width * i / 32.0, v = ci.height * i / 32.0;
      add(u, 0), add(u, ci.height), add(0, v), add(ci.width, v);
    }
    for (size_t i = 0; i < world.objects.size(); ++i) by_id_[world.objects[i].id] = i;
  }

  double operator()(std::uint32_t object_id, const Pose2& vehicle) const {
    const auto it = by_id_.find(object_id);
    if (it == by_id_.end()) return 1.0;
    const CameraInfo& ci = model_.info();
    constexpr double kNear = 0.3;  // the renderer's near plane
    Box box{1e18, 1e18, -1e18, -1e18};
    std::vector<Vec3> cam;
    for (const auto& f : world_.objects[it->second].model.faces) {
      cam.clear();
      for (const auto& p : f.points) {
        const Vec2 v = vehicle.to_vehicle(p.head<2>());
        cam.push_back(model_.to_camera(Vec3(v.x(), v.y(), p.z())));
      }
      // Clip the face at the near plane, then take the pinhole image of what is left.
      for (size_t i = 0; i < cam.size(); ++i) {
        const Vec3& a = cam[i];
        const Vec3& b = cam[(i + 1) % cam.size()];
        auto add = [&](const Vec3& q) {
          const double x = std::clamp(ci.fx * q.x() / q.z() + ci.cx, -1e7, 1e7);
          const double y = std::clamp(ci.fy * q.y() / q.z() + ci.cy, -1e7, 1e7);
          box.x0 = std::min(box.x0, x), box.x1 = std::max(box.x1, x);
          box.y0 = std::min(box.y0, y), box.y1 = std::max(box.y1, y);
        };
        if (a.z() >= kNear) add(a);
        if ((a.z() >= kNear) != (b.z() >= kNear)) add(a + (kNear - a.z()) / (b.z() - a.z()) * (b - a));
      }
    }
    if (!box.valid() || box.area() <= 0) return 1.0;
    return std::clamp(geometry::intersection_area(box, view_) / box.area(), 0.0, 1.0);
  }

 private:
  const World& world_;
  const CameraModel& model_;
  Box view_;
  std::unordered_map<std::uint32_t, size_t> by_id_;
};

}  // namespace

bool roadwork_id_mask(const World& world, const cv::Mat& ids, const std::vector<std::uint32_t>& truth_ids, cv::Mat* mask,
                      std::string* error) {
  CV_Assert(ids.type() == CV_32SC1);
  // Object index + 1 -> mask value.
  std::vector<std::uint16_t> lut(world.objects.size() + 1, 0);
  for (size_t i = 0; i < world.objects.size(); ++i) {
    const WorldObject& o = world.objects[i];
    if (o.class_id < 0 || std::find(truth_ids.begin(), truth_ids.end(), o.id) == truth_ids.end()) continue;
    if (o.id > kMaxMaskId) {
      *error = "mask: object id " + std::to_string(o.id) + " (" + object_kind_name(o.kind) + ") exceeds " +
               std::to_string(kMaxMaskId) + ", the largest id a 16-bit mask holds";
      return false;
    }
    lut[i + 1] = static_cast<std::uint16_t>(o.id);
  }
  mask->create(ids.size(), CV_16UC1);
  for (int y = 0; y < ids.rows; ++y) {
    const int* in = ids.ptr<int>(y);
    auto* out = mask->ptr<std::uint16_t>(y);
    for (int x = 0; x < ids.cols; ++x) {
      const int v = in[x];
      out[x] = v > 0 && static_cast<size_t>(v) < lut.size() ? lut[static_cast<size_t>(v)] : 0;
    }
  }
  return true;
}

bool render_dataset(const DatasetOptions& opt, DatasetStats* stats, std::string* error, std::ostream& log) {
  *stats = DatasetStats{};
  std::error_code ec;
  fs::create_directories(fs::path(opt.out_dir) / "images", ec);
  fs::create_directories(fs::path(opt.out_dir) / "labels", ec);
  if (!ec && opt.masks) fs::create_directories(fs::path(opt.out_dir) / "masks", ec);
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
      bo.sky_weights = opt.sky_weights;
      bo.randomise = opt.randomise;
      Diagnostics diag(opt.scenarios[si]);
      auto world = load_world(opt.scenarios[si], bo, diag);
      if (!world) {
        *error = diag.to_string();
        return false;
      }
      if (opt.masks)  // fail before rendering rather than at the first frame that shows the object
        for (const auto& o : world->objects)
          if (o.class_id >= 0 && o.id > kMaxMaskId) {
            *error = opt.scenarios[si] + ": roadwork object id " + std::to_string(o.id) + " (" + object_kind_name(o.kind) +
                     ", line " + std::to_string(o.line) + ") exceeds " + std::to_string(kMaxMaskId) +
                     ", the largest id a 16-bit mask holds; --masks needs fewer objects per scenario";
            return false;
          }
      Trajectory traj(world->route);
      // Camera randomisation applies to this renderer only: colour, truth and view share follow it.
      const CameraJitter camera_jitter = draw_camera_jitter(opt.randomise, variation);
      RenderOptions ro;
      ro.camera = camera_jitter;
      Renderer renderer(*world, ro);
      const CameraInfo& info = renderer.info();
      const ViewShare view_share(*world, renderer.model());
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
        task.sky = world->lighting.sky;
        task.frame = f;
        task.t = t;
        task.truth = nlohmann::json::array();
        for (const auto& b : truth.items) {
          const double in_view = b.class_id >= 0 ? view_share(b.object_id, st.pose) : 1.0;
          task.truth.push_back({{"object_id", b.object_id}, {"class_id", b.class_id}, {"kind", b.kind},
                                {"box", {b.box.x0, b.box.y0, b.box.x1, b.box.y1}}, {"distance", b.distance},
                                {"visible_fraction", b.visible_fraction}, {"in_view_fraction", in_view}});
          const WorldObject* wo = world->object(b.object_id);
          if (wo && wo->appearance) task.truth.back()["appearance"] = appearance_json(*wo->appearance);
          if (b.class_id >= 0) task.mask_ids.push_back(b.object_id);
          // What an annotator would box: near enough, at least `min_visible` of the whole object
          // seen (neither hidden behind others nor cut off by the image border), and not a sliver.
          if (b.class_id < 0 || b.distance > opt.max_distance_m || b.visible_fraction * in_view < opt.min_visible)
            continue;
          if (b.box.width() < opt.min_box_px || b.box.height() < opt.min_box_px) continue;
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
          cv::Mat image, ids;
          const EgoState st = traj.at(task.t);
          renderer.render(st.pose, task.t, static_cast<std::uint64_t>(task.frame), &image, nullptr,
                          opt.masks ? &ids : nullptr);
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
          if (opt.masks) {
            // Nearest neighbour, sampling at the output pixel's centre like the area resize does
            // (ids first: the same result as resizing the mask, on fewer pixels).
            cv::Mat ids_out, mask;
            if (ids.cols != ow || ids.rows != oh)
              cv::resize(ids, ids_out, cv::Size(ow, oh), 0, 0, cv::INTER_NEAREST_EXACT);
            else
              ids_out = ids;
            if (!roadwork_id_mask(*world, ids_out, task.mask_ids, &mask, error)) return false;
            const fs::path mp = fs::path(opt.out_dir) / "masks" / (task.name + ".png");
            if (!cv::imwrite(mp.string(), mask)) {
              *error = "cannot write " + mp.string();
              return false;
            }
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
                             {"sky", task.sky},
                             {"frame", task.frame},
                             {"t", task.t},
                             {"labels", task.label_lines.size()},
                             {"background", task.label_lines.empty()},
                             {"image_width", ow},
                             {"image_height", oh},
                             {"truth_image_width", info.width},
                             {"truth_image_height", info.height},
                             {"truth", task.truth}};
          if (opt.masks) rec["mask"] = "masks/" + task.name + ".png";
          if (opt.randomise.camera)
            rec["camera"] = {{"height_scale", camera_jitter.height_scale}, {"pitch_deg", camera_jitter.pitch_deg},
                             {"focal_scale", camera_jitter.focal_scale},   {"height_m", info.position.z()},
                             {"pitch_total_deg", info.pitch / kDegToRad}, {"fx", info.fx},
                             {"fy", info.fy}};
          index << rec.dump() << '\n';
          ++stats->frames;
          if (task.label_lines.empty())
            ++stats->background;
          else
            ++stats->labelled;
        }
      log << stem(opt.scenarios[si]) << " @ " << speed << " km/h: " << labelled.size() << " labelled, "
          << background.size() << " background frames";
      if (opt.randomise.camera)
        log << std::fixed << std::setprecision(3) << " (camera: height x" << camera_jitter.height_scale << ", pitch "
            << std::showpos << camera_jitter.pitch_deg << std::noshowpos << " deg, focal x" << camera_jitter.focal_scale << ")"
            << std::defaultfloat;
      log << '\n';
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
