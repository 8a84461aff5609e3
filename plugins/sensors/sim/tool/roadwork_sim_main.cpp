// roadwork-sim: scenario tools beside the simulator plugin (`roadwork sim ...`).
//   validate SCENARIO...            all problems with file:line, exit 2 on any
//   view SCENARIO -o out.png        top-down picture: road, objects, sites, ego path
//   frame SCENARIO -t T -o out.png  one camera frame, optionally with truth boxes
//   render-dataset --out DIR ...    detector training images + YOLO labels
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <roadwork/parse.h>

#include "roadwork_sim/dataset.h"
#include "roadwork_sim/renderer.h"
#include "roadwork_sim/topdown.h"
#include "roadwork_sim/trajectory.h"
#include "roadwork_sim/truth.h"

#ifndef ROADWORK_SIM_SCENARIO_DIR
#define ROADWORK_SIM_SCENARIO_DIR "scenarios"
#endif

namespace fs = std::filesystem;
using namespace roadwork::sim;
using roadwork::parse_integer;
using roadwork::parse_number;

namespace {

constexpr int kOk = 0, kFailure = 1, kUsage = 2;

const char* kUsageText =
    "usage: roadwork-sim COMMAND [ARGS]\n"
    "\n"
    "commands:\n"
    "  validate SCENARIO...                check scenario files; every problem with file:line (exit 2)\n"
    "  view SCENARIO -o OUT.png [--seed S] [--no-scenery] [--size PX]\n"
    "                                      top-down picture: road, objects by class, sites, ego path\n"
    "  frame SCENARIO -t SECONDS -o OUT.png [--speed KMH] [--seed S] [--boxes] [--no-distortion]\n"
    "                                      render one camera frame (with truth boxes if --boxes)\n"
    "  render-dataset --out DIR [--scenarios A.yaml B.yaml ...|--all] [--speeds 30,50,80]\n"
    "                 [--every N] [--seed S] [--size 640x352|full] [--background-fraction F]\n"
    "                 [--scenario-dir DIR] [--no-variation] [--sky-weights CLEAR,OVERCAST,DUSK]\n"
    "                 [--masks] [--randomise]\n"
    "                                      detector images + YOLO labels (roadwork objects within 50 m)\n"
    "                                      --masks: also masks/NAME.png, 16-bit object ids of the\n"
    "                                        roadwork objects drawn at each pixel (0 elsewhere)\n"
    "                                      --randomise: domain randomisation for sim-to-real training:\n"
    "                                        camera height, pitch and focal length per drive; device\n"
    "                                        colours, wear, retroreflection, stripe widths per object\n"
    "\n"
    "Scenario format and sensor models: docs/simulator.md.\n";

struct Args {
  std::vector<std::string> v;
  size_t i = 0;
  bool more() const { return i < v.size(); }
  const std::string& peek() const { return v[i]; }
  std::string next() { return v[i++]; }
};

int usage_error(const std::string& msg) {
  std::cerr << "roadwork-sim: " << msg << "\n\n" << kUsageText;
  return kUsage;
}

std::unique_ptr<World> load(const std::string& file, const BuildOptions& bo) {
  Diagnostics diag(file);
  auto w = load_world(file, bo, diag);
  if (!w) std::cerr << diag.to_string();
  return w;
}

int cmd_validate(Args& a) {
  std::vector<std::string> files;
  while (a.more()) {
    const std::string s = a.next();
    if (s == "--help" || s == "-h") { std::cout << kUsageText; return kOk; }
    files.push_back(s);
  }
  if (files.empty()) return usage_error("validate: no scenario files given");
  int bad = 0;
  for (const auto& f : files) {
    Diagnostics diag(f);
    auto w = load_world(f, BuildOptions{}, diag);
    if (!w) {
      std::cerr << diag.to_string();
      ++bad;
      continue;
    }
    int roadwork = 0;
    for (const auto& o : w->objects) roadwork += o.class_id >= 0;
    std::cout << "ok  " << f << ": " << w->sites.size() << " site(s), " << roadwork << " roadwork object(s), "
              << w->objects.size() << " objects in all, route " << static_cast<int>(w->route.distance) << " m\n";
  }
  if (bad) {
    std::cerr << bad << " of " << files.size() << " scenario file(s) invalid\n";
    return kUsage;
  }
  return kOk;
}

int cmd_view(Args& a) {
  std::string file, out;
  BuildOptions bo;
  TopdownOptions to;
  while (a.more()) {
    const std::string s = a.next();
    long long n;
    if (s == "--help" || s == "-h") { std::cout << kUsageText; return kOk; }
    if (s == "-o" || s == "--out") { if (!a.more()) return usage_error("view: -o needs a file"); out = a.next(); }
    else if (s == "--seed") { if (!a.more() || !parse_integer(a.next(), &n)) return usage_error("view: --seed needs an integer"); bo.seed = n; }
    else if (s == "--size") { if (!a.more() || !parse_integer(a.next(), &n) || n < 200) return usage_error("view: --size needs pixels >= 200"); to.max_size = static_cast<int>(n); }
    else if (s == "--no-scenery") to.scenery = false;
    else if (!s.empty() && s[0] == '-') return usage_error("view: unknown option " + s);
    else if (file.empty()) file = s;
    else return usage_error("view: one scenario at a time");
  }
  if (file.empty() || out.empty()) return usage_error("view: needs SCENARIO and -o OUT.png");
  auto w = load(file, bo);
  if (!w) return kUsage;
  const GroundTruth gt = compute_ground_truth(*w);
  const cv::Mat img = render_topdown(*w, &gt, to);
  if (!cv::imwrite(out, img)) { std::cerr << "roadwork-sim: cannot write " << out << "\n"; return kFailure; }
  std::cout << "wrote " << out << " (" << img.cols << "x" << img.rows << ")\n";
  return kOk;
}

int cmd_frame(Args& a) {
  std::string file, out;
  double t = 0.0;
  bool boxes = false;
  BuildOptions bo;
  RenderOptions ro;
  while (a.more()) {
    const std::string s = a.next();
    long long n;
    double x;
    if (s == "--help" || s == "-h") { std::cout << kUsageText; return kOk; }
    if (s == "-o" || s == "--out") { if (!a.more()) return usage_error("frame: -o needs a file"); out = a.next(); }
    else if (s == "-t") { if (!a.more() || !parse_number(a.next(), &t) || t < 0) return usage_error("frame: -t needs seconds >= 0"); }
    else if (s == "--speed") { if (!a.more() || !parse_number(a.next(), &x) || x <= 0 || x > 250) return usage_error("frame: --speed needs km/h in (0, 250]"); bo.speed_kmh = x; }
    else if (s == "--seed") { if (!a.more() || !parse_integer(a.next(), &n)) return usage_error("frame: --seed needs an integer"); bo.seed = n; }
    else if (s == "--boxes") boxes = true;
    else if (s == "--no-distortion") ro.distortion = false;
    else if (!s.empty() && s[0] == '-') return usage_error("frame: unknown option " + s);
    else if (file.empty()) file = s;
    else return usage_error("frame: one scenario at a time");
  }
  if (file.empty() || out.empty()) return usage_error("frame: needs SCENARIO and -o OUT.png");
  auto w = load(file, bo);
  if (!w) return kUsage;
  Trajectory traj(w->route);
  t = std::min(t, traj.duration());
  Renderer r(*w, ro);
  cv::Mat img;
  roadwork::TruthBoxes truth;
  const std::uint64_t frame = static_cast<std::uint64_t>(std::llround(t * w->rig.camera.fps));
  r.render(traj.at(t).pose, t, frame, &img, &truth);
  if (boxes)
    for (const auto& b : truth.items) {
      const cv::Scalar c = b.class_id >= 0 ? cv::Scalar(0, 255, 0) : cv::Scalar(255, 0, 255);
      cv::rectangle(img, cv::Point(static_cast<int>(b.box.x0), static_cast<int>(b.box.y0)),
                    cv::Point(static_cast<int>(b.box.x1), static_cast<int>(b.box.y1)), c, 1);
      std::ostringstream l;
      l.precision(2);
      l << b.kind << " " << std::fixed << b.distance << "m " << b.visible_fraction;
      cv::putText(img, l.str(), cv::Point(static_cast<int>(b.box.x0), static_cast<int>(b.box.y0) - 3),
                  cv::FONT_HERSHEY_SIMPLEX, 0.35, c, 1, cv::LINE_AA);
    }
  if (!cv::imwrite(out, img)) { std::cerr << "roadwork-sim: cannot write " << out << "\n"; return kFailure; }
  std::cout << "wrote " << out << " (t=" << t << " s, " << truth.items.size() << " objects in view)\n";
  return kOk;
}

std::vector<std::string> all_scenarios(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".yaml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

int cmd_render_dataset(Args& a) {
  DatasetOptions opt;
  bool all = false;
  std::string dir;
  while (a.more()) {
    const std::string s = a.next();
    long long n;
    double x;
    if (s == "--help" || s == "-h") { std::cout << kUsageText; return kOk; }
    if (s == "--out") { if (!a.more()) return usage_error("render-dataset: --out needs a folder"); opt.out_dir = a.next(); }
    else if (s == "--all") all = true;
    else if (s == "--scenario-dir") { if (!a.more()) return usage_error("render-dataset: --scenario-dir needs a folder"); dir = a.next(); }
    else if (s == "--scenarios") {
      while (a.more() && a.peek().rfind("--", 0) != 0) opt.scenarios.push_back(a.next());
      if (opt.scenarios.empty()) return usage_error("render-dataset: --scenarios needs files");
    } else if (s == "--speeds") {
      if (!a.more()) return usage_error("render-dataset: --speeds needs a list like 30,50,80");
      opt.speeds_kmh.clear();
      std::stringstream ss(a.next());
      std::string item;
      while (std::getline(ss, item, ',')) {
        if (!parse_number(item, &x) || x <= 0 || x > 250) return usage_error("render-dataset: bad speed '" + item + "'");
        opt.speeds_kmh.push_back(x);
      }
    } else if (s == "--every") {
      if (!a.more() || !parse_integer(a.next(), &n) || n < 1) return usage_error("render-dataset: --every needs an integer >= 1");
      opt.every = static_cast<int>(n);
    } else if (s == "--seed") {
      if (!a.more() || !parse_integer(a.next(), &n)) return usage_error("render-dataset: --seed needs an integer");
      opt.seed = n;
    } else if (s == "--size") {
      if (!a.more()) return usage_error("render-dataset: --size needs WxH or full");
      const std::string v = a.next();
      if (v == "full") { opt.width = opt.height = 0; }
      else {
        const auto xpos = v.find('x');
        long long w, h;
        if (xpos == std::string::npos || !parse_integer(v.substr(0, xpos), &w) || !parse_integer(v.substr(xpos + 1), &h) || w < 32 || h < 32 || w > 8192 || h > 8192)
          return usage_error("render-dataset: --size expects WxH (e.g. 640x352) or full");
        opt.width = static_cast<int>(w);
        opt.height = static_cast<int>(h);
      }
    } else if (s == "--background-fraction") {
      if (!a.more() || !parse_number(a.next(), &x) || x < 0 || x >= 1) return usage_error("render-dataset: --background-fraction needs 0 <= F < 1");
      opt.background_fraction = x;
    } else if (s == "--no-variation") {
      opt.variation = false;
    } else if (s == "--masks") {
      opt.masks = true;
    } else if (s == "--randomise" || s == "--randomize") {
      opt.randomise.camera = true;
      opt.randomise.materials = true;
    } else if (s == "--sky-weights") {
      // Weights, not shares: 0,0,1 renders every drive at dusk.
      const std::string bad = "render-dataset: --sky-weights needs three weights >= 0 for clear,overcast,dusk, not all 0";
      if (!a.more()) return usage_error(bad);
      std::stringstream ss(a.next());
      std::string item;
      std::vector<double> w;
      while (std::getline(ss, item, ',')) {
        if (!parse_number(item, &x) || !(x >= 0) || x > 1e6) return usage_error(bad);
        w.push_back(x);
      }
      if (w.size() != 3 || w[0] + w[1] + w[2] <= 0) return usage_error(bad);
      opt.sky_weights = {w[0], w[1], w[2]};
    } else {
      return usage_error("render-dataset: unknown argument " + s);
    }
  }
  if (opt.out_dir.empty()) return usage_error("render-dataset: --out DIR is required");
  if (all) {
    if (dir.empty()) dir = fs::exists("scenarios") ? "scenarios" : ROADWORK_SIM_SCENARIO_DIR;
    for (const auto& f : all_scenarios(dir)) {
      // Long drives (memory benchmarks) would dominate the set.
      Diagnostics diag(f);
      const Scenario sc = parse_scenario_file(f, diag);
      if (std::find(sc.tags.begin(), sc.tags.end(), "long") == sc.tags.end()) opt.scenarios.push_back(f);
    }
    if (opt.scenarios.empty()) return usage_error("render-dataset: no scenarios found in " + dir);
  }
  if (opt.scenarios.empty()) return usage_error("render-dataset: give --scenarios FILES or --all");
  for (const auto& f : opt.scenarios) {
    Diagnostics diag(f);
    if (!load_world(f, BuildOptions{}, diag)) {
      std::cerr << diag.to_string();
      return kUsage;
    }
  }
  DatasetStats stats;
  std::string error;
  if (!render_dataset(opt, &stats, &error, std::cerr)) {
    std::cerr << "roadwork-sim: " << error << "\n";
    return kFailure;
  }
  std::cout << "wrote " << stats.frames << " frames to " << opt.out_dir << ": " << stats.labelled << " labelled, "
            << stats.background << " background (" << stats.background_dropped << " background frames left out); labels: "
            << stats.labels[0] << " barrier, " << stats.labels[1] << " traffic_cone, " << stats.labels[2]
            << " panel_pass_left, " << stats.labels[3] << " panel_pass_right\n";
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) a.v.emplace_back(argv[i]);
  if (!a.more()) return usage_error("no command given");
  const std::string cmd = a.next();
  try {
    if (cmd == "--help" || cmd == "-h" || cmd == "help") { std::cout << kUsageText; return kOk; }
    if (cmd == "validate") return cmd_validate(a);
    if (cmd == "view") return cmd_view(a);
    if (cmd == "frame") return cmd_frame(a);
    if (cmd == "render-dataset") return cmd_render_dataset(a);
  } catch (const std::exception& e) {
    std::cerr << "roadwork-sim: " << e.what() << "\n";
    return kFailure;
  }
  return usage_error("unknown command '" + cmd + "'");
}
