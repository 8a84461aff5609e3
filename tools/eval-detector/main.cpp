// roadwork-eval-detector (`roadwork eval-detector`): runs a detector node type from the plugin
// registry over a held-out rendered dataset (roadwork-sim render-dataset) and reports per-class
// precision, recall, F1 and accuracy with the confusion matrix (background included) at the
// class thresholds and at 0.001, as a table, as JSON, and as F1-confidence curves (PNG).
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <roadwork/geometry.h>
#include <roadwork/opencv.h>
#include <roadwork/output_file.h>
#include <roadwork/parse.h>
#include <roadwork/testing.h>

#include "dataset_classes.h"
#include "detector_metrics.h"

namespace fs = std::filesystem;
using namespace roadwork;
using evaldet::kBackground;

namespace {

const char* const kUsage =
    "usage: roadwork eval-detector --data DIR [--data DIR ...] [--model FILE] [--type TYPE]\n"
    "                              [--set OPTION=VALUE ...] [--iou 0.3] [--out DIR] [--limit N]\n"
    "\n"
    "  --data DIR   a rendered set: DIR/images/*.jpg, DIR/labels/*.txt (YOLO), DIR/frames.jsonl\n"
    "               (truth of every object: roadwork objects that are not labelled, e.g. beyond\n"
    "               50 m, are ignored rather than counted as false positives); or any YOLO-format\n"
    "               split of images of any size with a data.yaml in DIR or beside it: its classes\n"
    "               are mapped onto the model's by name (\"road-cone\" is traffic_cone), boxes of\n"
    "               other things are dropped from the truth, and the report counts the images\n"
    "               with a box of a class the set does not label\n"
    "  --type TYPE  detector node type (default detector.yolo_opencv; detector.yolo_torch, ...)\n"
    "  --model FILE the node's `model` option (default models/roadwork_yolo.onnx)\n"
    "  --set K=V    any node option; threshold_* set the class thresholds of the report (the\n"
    "               node itself runs at 0.001 so both reports come from one pass)\n"
    "  --iou X      IoU for a prediction to match a truth (default 0.3, as the paper's confusion\n"
    "               matrices; 0.5 is the stricter COCO-style match)\n"
    "  --out DIR    writes DIR/eval_detector.json, DIR/f1_confidence.png and, where the truth gives\n"
    "               distances, DIR/recall_by_distance.png (default out/eval-detector)\n"
    "\n"
    "At the class thresholds the report also gives recall per 10 m of camera distance (from the\n"
    "objects' truth in frames.jsonl) and, where frames.jsonl names each drive's sky (clear,\n"
    "overcast, dusk), precision and recall per sky.\n";

const char* const kThresholdOption[kNumClasses] = {"threshold_barrier", "threshold_traffic_cone",
                                                   "threshold_panel_pass_left", "threshold_panel_pass_right"};

struct Frame {
  std::string name;
  std::string image;
  std::string sky;  // the drive's sky from frames.jsonl; empty where the set does not say
  evaldet::GroundTruth truth;
  const evaldet::ClassMap* classes = nullptr;  // its set's
  long other_things = 0;                       // labelled boxes of classes that are none of the model's
};

// Reads one YOLO label file through the set's class map. Returns false with *err on a class id
// the set does not name.
bool read_labels(const std::string& path, int w, int h, const evaldet::ClassMap& classes, evaldet::GroundTruth* gt,
                 long* other_things, std::string* err) {
  std::ifstream f(path);
  if (!f) return true;  // a frame without a label file is a background frame
  std::string line;
  int line_no = 0;
  while (std::getline(f, line)) {
    ++line_no;
    std::istringstream ss(line);
    int c;
    double cx, cy, bw, bh;
    if (!(ss >> c >> cx >> cy >> bw >> bh)) continue;
    if (!classes.names.count(c)) {
      *err = path + ":" + std::to_string(line_no) + ": class id " + std::to_string(c) + " is not one of " +
             (classes.source.empty() ? std::string("the model's 0..3 (a set with other ids needs a data.yaml naming them)")
                                     : "the names in " + classes.source);
      return false;
    }
    const auto it = classes.to_model.find(c);
    if (it == classes.to_model.end()) {
      if (other_things) ++*other_things;
      continue;
    }
    gt->objects.emplace_back(it->second, Box{(cx - bw / 2) * w, (cy - bh / 2) * h, (cx + bw / 2) * w, (cy + bh / 2) * h});
  }
  return true;
}

// Roadwork objects in the full truth that carry no label become ignore regions; a labelled one
// lends its label its camera distance.
void add_truth(const nlohmann::json& truth, double sx, double sy, evaldet::GroundTruth* gt) {
  gt->distance_m.assign(gt->objects.size(), -1.0);
  for (const auto& t : truth) {
    const int cls = t.value("class_id", -1);
    if (cls < 0) continue;
    const auto& b = t.at("box");  // at(): a short box throws rather than reads past its end
    const Box box{b.at(0).get<double>() * sx, b.at(1).get<double>() * sy, b.at(2).get<double>() * sx, b.at(3).get<double>() * sy};
    bool labelled = false;
    for (std::size_t k = 0; k < gt->objects.size(); ++k) {
      if (geometry::iou(box, gt->objects[k].second) <= 0.9) continue;
      labelled = true;
      if (gt->objects[k].first == cls) gt->distance_m[k] = t.value("distance", -1.0);
    }
    if (!labelled) gt->ignore.push_back(box);
  }
}

bool load_set_records(const std::string& dir, const evaldet::ClassMap& classes, std::vector<Frame>* frames,
                      std::string* err) {
  const fs::path root(dir);
  if (!fs::is_directory(root / "images")) {
    *err = dir + ": no images/ folder (expected a roadwork-sim render-dataset output)";
    return false;
  }
  std::map<std::string, nlohmann::json> records;
  if (std::ifstream idx(root / "frames.jsonl"); idx) {
    std::string line;
    while (std::getline(idx, line)) {
      if (line.empty()) continue;
      auto j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.contains("name")) {
        *err = (root / "frames.jsonl").string() + ": malformed line";
        return false;
      }
      const std::string name = j["name"].get<std::string>();  // before j is moved from
      records[name] = std::move(j);
    }
  }
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(root / "images")) {
    const auto ext = e.path().extension().string();
    if (ext == ".jpg" || ext == ".jpeg" || ext == ".png") images.push_back(e.path());
  }
  std::sort(images.begin(), images.end());
  for (const auto& p : images) {
    Frame f;
    f.name = p.stem().string();
    f.image = p.string();
    const auto rec = records.find(f.name);
    // Label coordinates are normalised; the image size comes from the index or the file itself.
    int w = 0, h = 0;
    if (rec != records.end()) {
      w = rec->second.value("image_width", 0);
      h = rec->second.value("image_height", 0);
      if (rec->second.contains("sky") && rec->second["sky"].is_string()) f.sky = rec->second["sky"].get<std::string>();
    }
    if (w <= 0 || h <= 0) {
      const cv::Mat full = cv::imread(f.image);
      if (full.empty()) {
        *err = "cannot read " + f.image;
        return false;
      }
      w = full.cols;
      h = full.rows;
    }
    f.classes = &classes;
    if (!read_labels((root / "labels" / (f.name + ".txt")).string(), w, h, classes, &f.truth, &f.other_things, err))
      return false;
    if (rec != records.end() && rec->second.contains("truth")) {
      const double tw = rec->second.value("truth_image_width", w), th = rec->second.value("truth_image_height", h);
      add_truth(rec->second["truth"], w / tw, h / th, &f.truth);
    } else if (std::ifstream ig(root / "ignore" / (f.name + ".txt")); ig) {
      evaldet::GroundTruth tmp;
      if (!read_labels((root / "ignore" / (f.name + ".txt")).string(), w, h, classes, &tmp, nullptr, err)) return false;
      for (const auto& [c, b] : tmp.objects) f.truth.ignore.push_back(b);
    }
    frames->push_back(std::move(f));
  }
  if (images.empty()) {
    *err = dir + ": no images";
    return false;
  }
  return true;
}

// A frames.jsonl record with fields of the wrong type (a string width, a box of three numbers)
// is bad input like any other: a message, not an uncaught exception.
bool load_set(const std::string& dir, const evaldet::ClassMap& classes, std::vector<Frame>* frames, std::string* err) {
  try {
    return load_set_records(dir, classes, frames, err);
  } catch (const nlohmann::json::exception& e) {
    *err = (fs::path(dir) / "frames.jsonl").string() + ": a record's fields have the wrong type or shape (" + e.what() + ")";
    return false;
  }
}

std::string fmt(double v, int prec = 3) {
  if (v < 0) return "-";
  std::ostringstream s;
  s << std::fixed << std::setprecision(prec) << v;
  return s.str();
}

nlohmann::json num(double v) { return v < 0 ? nlohmann::json(nullptr) : nlohmann::json(v); }

void print_report(const std::string& title, const evaldet::Matrix& m, std::ostream& os) {
  const auto r = evaldet::metrics(m);
  os << "\n" << title << "\n";
  os << "  class              precision  recall     F1  accuracy     TP     FP     FN\n";
  for (int c = 0; c < kNumClasses; ++c)
    os << "  " << std::left << std::setw(18) << class_name(c) << std::right << std::setw(10) << fmt(r[c].precision)
       << std::setw(8) << fmt(r[c].recall) << std::setw(7) << fmt(r[c].f1) << std::setw(10) << fmt(r[c].accuracy)
       << std::setw(7) << r[c].tp << std::setw(7) << r[c].fp << std::setw(7) << r[c].fn << "\n";
  os << "  confusion matrix (rows: predicted, columns: true)\n  " << std::setw(18) << "";
  static const char* const kShort[] = {"barrier", "cone", "pass_left", "pass_right", "background"};
  for (int k = 0; k <= kNumClasses; ++k) os << std::setw(11) << kShort[k];
  os << "\n";
  for (int p = 0; p <= kNumClasses; ++p) {
    os << "  " << std::left << std::setw(18) << kShort[p] << std::right;
    for (int t = 0; t <= kNumClasses; ++t) os << std::setw(11) << (p == kBackground && t == kBackground ? std::string("-") : std::to_string(m[p][t]));
    os << "\n";
  }
}

// Precision / recall per class and sky, one row per sky: the conditions a model is weakest in.
void print_by_sky(const std::map<std::string, std::pair<long, evaldet::Matrix>>& by_sky, std::ostream& os) {
  os << "\nat the class thresholds, by sky (precision / recall)\n  " << std::left << std::setw(10) << "sky" << std::right
     << std::setw(8) << "frames";
  for (int c = 0; c < kNumClasses; ++c) os << std::setw(20) << class_name(c);
  os << "\n";
  for (const auto& [sky, entry] : by_sky) {
    const auto r = evaldet::metrics(entry.second);
    os << "  " << std::left << std::setw(10) << sky << std::right << std::setw(8) << entry.first;
    for (int c = 0; c < kNumClasses; ++c) os << std::setw(20) << (fmt(r[c].precision) + " / " + fmt(r[c].recall));
    os << "\n";
  }
}

// Recall per class and 10 m band at the class thresholds: where along the 50 m objects are lost.
void print_by_distance(const evaldet::DistanceBands& bands, std::ostream& os) {
  os << "\nrecall at the class thresholds, by distance (recall (truths))\n  " << std::left << std::setw(10) << "distance"
     << std::right;
  for (int c = 0; c < kNumClasses; ++c) os << std::setw(20) << class_name(c);
  os << "\n";
  for (std::size_t k = 0; k < bands.upper_m.size(); ++k) {
    os << "  " << std::left << std::setw(10) << (fmt(bands.lower_m(k), 0) + "-" + fmt(bands.upper_m[k], 0) + " m") << std::right;
    for (int c = 0; c < kNumClasses; ++c)
      os << std::setw(20) << (fmt(bands.recall(k, c)) + " (" + std::to_string(bands.truths[k][c]) + ")");
    os << "\n";
  }
}

nlohmann::json bands_json(const evaldet::DistanceBands& bands) {
  nlohmann::json j;
  j["upper_m"] = bands.upper_m;
  for (int c = 0; c < kNumClasses; ++c) {
    auto& rows = j["classes"][class_name(c)];
    rows = nlohmann::json::array();
    for (std::size_t k = 0; k < bands.upper_m.size(); ++k)
      rows.push_back({{"truths", bands.truths[k][c]}, {"hits", bands.hits[k][c]}, {"recall", num(bands.recall(k, c))}});
  }
  return j;
}

nlohmann::json report_json(const evaldet::Matrix& m, const std::array<float, kNumClasses>& thr) {
  const auto r = evaldet::metrics(m);
  nlohmann::json j;
  for (int c = 0; c < kNumClasses; ++c)
    j["classes"][class_name(c)] = {{"threshold", thr[c]},   {"precision", num(r[c].precision)}, {"recall", num(r[c].recall)},
                                   {"f1", num(r[c].f1)},    {"accuracy", num(r[c].accuracy)},   {"tp", r[c].tp},
                                   {"fp", r[c].fp},         {"fn", r[c].fn},                    {"tn", r[c].tn}};
  nlohmann::json cm = nlohmann::json::array();
  for (const auto& row : m) cm.push_back(std::vector<long>(row.begin(), row.end()));
  j["confusion_matrix"] = cm;
  j["confusion_axes"] = {{"rows", "predicted"}, {"columns", "true"},
                         {"order", {"barrier", "traffic_cone", "panel_pass_left", "panel_pass_right", "background"}}};
  return j;
}

// A line chart with y in [0, 1] and a legend, shared by the report's plots.
class Chart {
 public:
  static constexpr int W = 1040, H = 640, L = 120, R = 280, T = 50, B = 70;
  // x_ticks: (position in [0, 1], label) for the vertical grid lines.
  Chart(const std::string& title, const std::string& x_label, const std::string& y_label,
        const std::vector<std::pair<double, std::string>>& x_ticks)
      : img_(H, W, CV_8UC3, cv::Scalar(255, 255, 255)) {
    const cv::Scalar grid(225, 225, 225), ink(60, 60, 60), black(0, 0, 0);
    for (const auto& [x, label] : x_ticks) {
      cv::line(img_, px(x, 0), px(x, 1), grid, 1);
      cv::putText(img_, label, px(x, 0) + cv::Point(-12, 22), cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
    }
    for (int i = 0; i <= 10; ++i) {
      cv::line(img_, px(0, i / 10.0), px(1, i / 10.0), grid, 1);
      cv::putText(img_, fmt(i / 10.0, 1), px(0, i / 10.0) + cv::Point(-40, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
    }
    cv::rectangle(img_, px(0, 1), px(1, 0), black, 1);
    cv::putText(img_, x_label, cv::Point(L + (W - L - R) / 2 - 40, H - 20), cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
    cv::putText(img_, y_label, cv::Point(12, T + (H - T - B) / 2), cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
    cv::putText(img_, title, cv::Point(L, 30), cv::FONT_HERSHEY_SIMPLEX, 0.65, black, 1, cv::LINE_AA);
  }

  cv::Point px(double x, double y) const {
    return cv::Point(L + static_cast<int>(x * (W - L - R)), H - B - static_cast<int>(std::clamp(y, 0.0, 1.0) * (H - T - B)));
  }

  // One class's line (points in chart coordinates; a break where a point is missing) and its
  // legend entry; circles at `marks`.
  void series(int cls, const std::string& name, const std::vector<std::vector<cv::Point2d>>& pieces,
              const std::vector<cv::Point2d>& marks) {
    for (const auto& piece : pieces) {
      std::vector<cv::Point> pts;
      for (const auto& p : piece) pts.push_back(px(p.x, p.y));
      cv::polylines(img_, pts, false, color(cls), 2, cv::LINE_AA);
    }
    for (const auto& m : marks) cv::circle(img_, px(m.x, m.y), 6, color(cls), 2, cv::LINE_AA);
    const cv::Point lp(W - R + 15, T + 20 + 28 * legend_++);
    cv::line(img_, lp, lp + cv::Point(30, 0), color(cls), 3);
    cv::putText(img_, name, lp + cv::Point(38, 5), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }

  void note(const std::string& text) {
    cv::putText(img_, text, cv::Point(W - R + 15, T + 20 + 28 * legend_++), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  }

  // Replaced atomically, like the JSON, so a reader never sees half a PNG.
  bool write(const std::string& path) const {
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", img_, png)) return false;
    return write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size())).is_ok();
  }

 private:
  static cv::Scalar color(int cls) {
    static const cv::Scalar colors[kNumClasses] = {cv::Scalar(40, 40, 220), cv::Scalar(0, 140, 255), cv::Scalar(200, 120, 0),
                                                   cv::Scalar(160, 0, 160)};
    return colors[cls];
  }
  cv::Mat img_;
  int legend_ = 0;
};

bool draw_curves(const std::vector<double>& conf, const std::vector<std::array<double, kNumClasses>>& f1,
                 const std::array<float, kNumClasses>& thr, const std::array<bool, kNumClasses>& has_truth,
                 const std::string& path) {
  std::vector<std::pair<double, std::string>> ticks;
  for (int i = 0; i <= 10; ++i) ticks.emplace_back(i / 10.0, fmt(i / 10.0, 1));
  Chart chart("F1-confidence per class (held-out renders)", "confidence", "F1", ticks);
  for (int c = 0; c < kNumClasses; ++c) {
    if (!has_truth[c]) continue;
    std::vector<cv::Point2d> line;
    for (std::size_t i = 0; i < conf.size(); ++i) line.emplace_back(conf[i], std::max(0.0, f1[i][c]));
    std::size_t k = 0;  // the marker sits at the class threshold
    while (k + 1 < conf.size() && conf[k] < thr[c]) ++k;
    chart.series(c, class_name(c), {line}, {line[k]});
  }
  chart.note("o = class threshold");
  return chart.write(path);
}

// Recall per class against camera distance, a point per band at its middle.
bool draw_recall_by_distance(const evaldet::DistanceBands& bands, const std::string& path) {
  const double far = bands.upper_m.back();
  std::vector<std::pair<double, std::string>> ticks{{0.0, "0"}};
  for (double u : bands.upper_m) ticks.emplace_back(u / far, fmt(u, 0));
  Chart chart("Recall per class at the class thresholds by camera distance", "distance (m)", "recall", ticks);
  for (int c = 0; c < kNumClasses; ++c) {
    std::vector<std::vector<cv::Point2d>> pieces(1);
    std::vector<cv::Point2d> marks;
    long n = 0;
    for (std::size_t k = 0; k < bands.upper_m.size(); ++k) {
      n += bands.truths[k][c];
      if (bands.truths[k][c] == 0) {  // no object of the class in this band: break the line
        if (!pieces.back().empty()) pieces.emplace_back();
        continue;
      }
      marks.emplace_back((bands.lower_m(k) + bands.upper_m[k]) / 2 / far, bands.recall(k, c));
      pieces.back().push_back(marks.back());
    }
    if (n > 0) chart.series(c, std::string(class_name(c)) + " (" + std::to_string(n) + ")", pieces, marks);
  }
  chart.note("(n) = labelled objects");
  return chart.write(path);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> data;
  std::string type = "detector.yolo_opencv", model, out_dir = "out/eval-detector";
  testing::OptionStrings sets;
  double iou = 0.3;  // the paper's confusion matrices; --iou 0.5 for the COCO-style match
  long long limit = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "eval-detector: " << a << " needs " << what << "\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--data") data.push_back(value("a folder"));
    else if (a == "--type") type = value("a node type");
    else if (a == "--model") model = value("a file");
    else if (a == "--out") out_dir = value("a folder");
    else if (a == "--iou") {
      const std::string v = value("a number");
      if (!parse_number(v, &iou)) {
        std::cerr << "eval-detector: --iou expects a number in (0, 1], got '" << v << "'\n";
        return 2;
      }
    } else if (a == "--limit") {
      const std::string v = value("a count");
      long long n = 0;
      if (!parse_integer(v, &n) || n < 1) {
        std::cerr << "eval-detector: --limit expects a whole number of frames >= 1, got '" << v << "'\n";
        return 2;
      }
      limit = n;
    }
    else if (a == "--set") {
      const std::string kv = value("OPTION=VALUE");
      const auto eq = kv.find('=');
      if (eq == std::string::npos) {
        std::cerr << "eval-detector: --set expects OPTION=VALUE, got '" << kv << "'\n";
        return 2;
      }
      sets[kv.substr(0, eq)] = kv.substr(eq + 1);
    } else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else {
      std::cerr << "eval-detector: unknown argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  if (data.empty()) {
    std::cerr << "eval-detector: give at least one --data DIR\n" << kUsage;
    return 2;
  }
  if (!(iou > 0 && iou <= 1)) {
    std::cerr << "eval-detector: --iou must be in (0, 1]\n";
    return 2;
  }

  std::vector<Frame> frames;
  // One map per set, kept alive here: frames point at theirs.
  std::vector<std::unique_ptr<evaldet::ClassMap>> class_maps;
  for (const auto& d : data) {
    std::string err;
    class_maps.push_back(std::make_unique<evaldet::ClassMap>());
    if (!evaldet::class_map_for_set(d, class_maps.back().get(), &err) || !load_set(d, *class_maps.back(), &frames, &err)) {
      std::cerr << "eval-detector: " << err << "\n";
      return 2;
    }
  }
  if (limit > 0 && static_cast<long long>(frames.size()) > limit) frames.resize(static_cast<std::size_t>(limit));

  // Class thresholds of the report: the paper's unless set; the node runs at 0.001.
  std::array<float, kNumClasses> thr{{0.75f, 0.70f, 0.70f, 0.70f}};
  testing::OptionStrings options = sets;
  for (int c = 0; c < kNumClasses; ++c) {
    if (auto it = sets.find(kThresholdOption[c]); it != sets.end()) {
      double v = 0;
      if (!parse_number(it->second, &v) || v < 0 || v > 1) {
        std::cerr << "eval-detector: --set " << it->first << " expects a confidence in [0, 1], got '" << it->second << "'\n";
        return 2;
      }
      thr[c] = static_cast<float>(v);
    }
    options[kThresholdOption[c]] = "0.001";
  }
  if (!model.empty()) options["model"] = model;
  else if (!options.count("model") && type.rfind("detector.yolo", 0) == 0) options["model"] = "models/roadwork_yolo.onnx";
  if (!options.count("max_detections")) options["max_detections"] = "300";
  if (!options.count("image_width")) options["image_width"] = "0";
  if (!options.count("image_height")) options["image_height"] = "0";

  auto runner = testing::NodeRunner::from_type(type, options);
  const int kSteps = 101;
  std::vector<double> conf(kSteps);
  for (int i = 0; i < kSteps; ++i) conf[i] = i / 100.0;
  std::vector<evaldet::Matrix> curve(kSteps, evaldet::Matrix{});
  evaldet::Matrix at_thr{}, at_min{};
  std::map<std::string, std::pair<long, evaldet::Matrix>> by_sky;  // sky -> (frames, matrix at the class thresholds)
  evaldet::DistanceBands bands({10, 20, 30, 40, 50});
  std::vector<int> matched;
  std::array<long, kNumClasses> truths{};
  double infer_s = 0.0;
  long background = 0;
  // Sets that cannot grade every model class (a cone set grades no panel): the images where a box
  // above its class threshold has a class the set does not label, and the labelled other things.
  long partial_set_images = 0, images_with_other_class = 0, other_things = 0;
  std::array<long, kNumClasses> other_class_boxes{};
  std::size_t consumed = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const cv::Mat img = cv::imread(frames[i].image, cv::IMREAD_COLOR);
    if (img.empty()) {
      std::cerr << "eval-detector: cannot read " << frames[i].image << "\n";
      return 2;
    }
    const Timestamp t = static_cast<Timestamp>(i + 1) * 50'000'000;
    runner.push("IMAGE", Packet::make(t, image_from_mat(img, i)));
    runner.push("TRIGGER", Packet::make(t, LidarObjects{}));
    const auto t0 = std::chrono::steady_clock::now();
    const Status s = runner.run(/*close=*/false);
    infer_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!s) {
      std::cerr << "eval-detector: " << s.to_string() << "\n";
      return 1;
    }
    const auto& outs = runner.outputs("DETECTIONS");
    if (outs.size() != consumed + 1) {
      std::cerr << "eval-detector: " << type << " emitted " << outs.size() - consumed << " packets for one frame\n";
      return 1;
    }
    const Detections* det = outs[consumed++].get<Detections>();
    const auto& gt = frames[i].truth;
    if (gt.objects.empty()) ++background;
    for (const auto& [c, b] : gt.objects) ++truths[c];
    evaldet::accumulate(det->items, gt, iou, &at_min);
    const auto kept = evaldet::above(det->items, thr);
    evaldet::accumulate(kept, gt, iou, &at_thr, &matched);
    bands.add(gt, matched);
    const auto& labelled = frames[i].classes->labelled;
    if (std::count(labelled.begin(), labelled.end(), true) < kNumClasses) {
      ++partial_set_images;
      other_things += frames[i].other_things;
      bool any = false;
      for (const auto& d : kept)
        if (!labelled[static_cast<std::size_t>(d.class_id)]) {
          ++other_class_boxes[static_cast<std::size_t>(d.class_id)];
          any = true;
        }
      images_with_other_class += any;
    }
    if (!frames[i].sky.empty()) {
      auto& [n, m] = by_sky[frames[i].sky];
      ++n;
      evaldet::accumulate(kept, gt, iou, &m);
    }
    for (int k = 0; k < kSteps; ++k) {
      const float v = static_cast<float>(std::max(conf[k], 0.001));
      evaldet::accumulate(evaldet::above(det->items, {v, v, v, v}), gt, iou, &curve[k]);
    }
    if ((i + 1) % 200 == 0) std::cerr << "  " << i + 1 << "/" << frames.size() << " frames\n";
  }
  runner.run(/*close=*/true);

  std::ostream& os = std::cout;
  os << "roadwork eval-detector: " << type << " " << options["model"] << "\n"
     << "  " << frames.size() << " frames (" << background << " background), IoU match " << iou << ", truths: ";
  for (int c = 0; c < kNumClasses; ++c) os << (c ? ", " : "") << class_name(c) << " " << truths[c];
  for (const auto& cm : class_maps) {
    if (cm->source.empty()) continue;
    os << "\n  classes of " << cm->source << ": ";
    bool first = true;
    for (const auto& [id, name] : cm->names) {
      const auto it = cm->to_model.find(id);
      os << (first ? "" : ", ") << id << " " << name << " -> " << (it == cm->to_model.end() ? "(not ours)" : class_name(it->second));
      first = false;
    }
  }
  os << "\n  mean time per frame " << fmt(1000.0 * infer_s / std::max<std::size_t>(1, frames.size()), 1)
     << " ms (preprocessing + inference + decode)\n";
  print_report("at the class thresholds (barrier " + fmt(thr[0], 2) + ", cone " + fmt(thr[1], 2) + ", pass_left " +
                   fmt(thr[2], 2) + ", pass_right " + fmt(thr[3], 2) + ")",
               at_thr, os);
  print_report("at confidence 0.001", at_min, os);
  if (partial_set_images > 0) {
    os << "\nimages whose set does not label some of the model's classes: " << partial_set_images << " (" << other_things
       << " labelled boxes of other things, not the model's classes, dropped from the truth)\n"
       << "  images with a box of a class the set does not label, at the class thresholds: " << images_with_other_class
       << " (" << fmt(static_cast<double>(images_with_other_class) / partial_set_images) << "); without one: "
       << fmt(1.0 - static_cast<double>(images_with_other_class) / partial_set_images) << "\n  those boxes by class: ";
    for (int c = 0; c < kNumClasses; ++c) os << (c ? ", " : "") << class_name(c) << " " << other_class_boxes[c];
    os << "\n";
  }
  if (!by_sky.empty()) print_by_sky(by_sky, os);
  long with_distance = 0;
  for (const auto& row : bands.truths)
    for (long n : row) with_distance += n;
  if (with_distance > 0) print_by_distance(bands, os);

  std::vector<std::array<double, kNumClasses>> f1(kSteps);
  nlohmann::json curves = nlohmann::json::object();
  for (int k = 0; k < kSteps; ++k) {
    const auto r = evaldet::metrics(curve[k]);
    for (int c = 0; c < kNumClasses; ++c) {
      f1[k][c] = r[c].f1;
      curves[class_name(c)]["f1"].push_back(num(r[c].f1));
      curves[class_name(c)]["precision"].push_back(num(r[c].precision));
      curves[class_name(c)]["recall"].push_back(num(r[c].recall));
    }
  }
  os << "\n  best F1 per class: ";
  for (int c = 0; c < kNumClasses; ++c) {
    int best = 0;
    for (int k = 1; k < kSteps; ++k)
      if (f1[k][c] > f1[best][c]) best = k;
    os << (c ? ", " : "") << class_name(c) << " " << fmt(f1[best][c]) << " at " << fmt(conf[best], 2);
  }
  os << "\n";

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  nlohmann::json j;
  j["type"] = type;
  j["options"] = options;
  j["data"] = data;
  j["frames"] = frames.size();
  j["background_frames"] = background;
  j["iou_threshold"] = iou;
  j["mean_ms_per_frame"] = 1000.0 * infer_s / std::max<std::size_t>(1, frames.size());
  for (int c = 0; c < kNumClasses; ++c) j["truths"][class_name(c)] = truths[c];
  j["at_class_thresholds"] = report_json(at_thr, thr);
  if (partial_set_images > 0) {
    auto& o = j["classes_the_sets_do_not_label"];
    o["images"] = partial_set_images;
    o["images_with_such_a_box"] = images_with_other_class;
    o["share_without_such_a_box"] = 1.0 - static_cast<double>(images_with_other_class) / partial_set_images;
    o["labelled_other_things_dropped"] = other_things;
    for (int c = 0; c < kNumClasses; ++c) o["boxes"][class_name(c)] = other_class_boxes[c];
  }
  for (const auto& cm : class_maps)
    if (!cm->source.empty())
      for (const auto& [id, name] : cm->names) {
        const auto it = cm->to_model.find(id);
        j["class_maps"][cm->source][std::to_string(id)] = {{"name", name},
                                                          {"model_class", it == cm->to_model.end() ? nlohmann::json(nullptr) : nlohmann::json(class_name(it->second))}};
      }
  j["at_0.001"] = report_json(at_min, {0.001f, 0.001f, 0.001f, 0.001f});
  if (with_distance > 0) j["recall_by_distance"] = bands_json(bands);
  for (const auto& [sky, entry] : by_sky) {
    j["at_class_thresholds_by_sky"][sky] = report_json(entry.second, thr);
    j["at_class_thresholds_by_sky"][sky]["frames"] = entry.first;
  }
  j["f1_confidence"] = {{"confidence", conf}, {"classes", curves}};
  const fs::path json_path = fs::path(out_dir) / "eval_detector.json";
  if (const Status w = write_file_atomically(json_path.string(), j.dump(1) + "\n"); !w.is_ok()) {
    std::cerr << "eval-detector: cannot write " << json_path << ": " << w.message() << "\n";
    return 1;
  }
  std::array<bool, kNumClasses> has{};
  for (int c = 0; c < kNumClasses; ++c) has[c] = truths[c] > 0;
  const fs::path png = fs::path(out_dir) / "f1_confidence.png";
  if (!draw_curves(conf, f1, thr, has, png.string())) {
    std::cerr << "eval-detector: cannot write " << png << "\n";
    return 1;
  }
  const fs::path distance_png = fs::path(out_dir) / "recall_by_distance.png";
  if (with_distance > 0 && !draw_recall_by_distance(bands, distance_png.string())) {
    std::cerr << "eval-detector: cannot write " << distance_png << "\n";
    return 1;
  }
  os << "  wrote " << json_path.string() << ", " << png.string();
  if (with_distance > 0) os << ", " << distance_png.string();
  os << "\n";
  return 0;
}
