#include "roadwork_yolo/detector.h"

#include <algorithm>
#include <cmath>

#include <roadwork/opencv.h>

#include "roadwork_yolo/class_names.h"

namespace roadwork::yolo {

namespace {
const char* const kThresholdOption[kNumClasses] = {"threshold_barrier", "threshold_traffic_cone",
                                                   "threshold_panel_pass_left", "threshold_panel_pass_right"};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}
}  // namespace

void declare_options(Contract& c) {
  c.option_path("model").mandatory().existing().describe(
      "model file: ONNX (yolo_opencv) or TorchScript (yolo_torch), decoded or raw head maps");
  c.option_strings("class_names", {}).describe(
      "class names in model order; empty: the model's `names` metadata (Ultralytics), else the four roadwork classes");
  c.option_int("input_width", 640).range(32, 4096).describe("network input width (px), a multiple of 32");
  c.option_int("input_height", 352).range(32, 4096).describe("network input height (px), a multiple of 32");
  c.option_string("resize", "letterbox").one_of({"letterbox", "stretch"}).describe(
      "source -> input: uniform scale with grey padding, or each axis scaled to fill");
  c.option_double("threshold_barrier", 0.75).range(0, 1).describe("minimum score of a barrier (paper: 0.75)");
  c.option_double("threshold_traffic_cone", 0.70).range(0, 1).describe("minimum score of a traffic cone (paper: 0.70)");
  c.option_double("threshold_panel_pass_left", 0.70).range(0, 1).describe("minimum score of a pass-left panel (paper: 0.70)");
  c.option_double("threshold_panel_pass_right", 0.70).range(0, 1).describe("minimum score of a pass-right panel (paper: 0.70)");
  c.option_double("nms_iou", 0.5).range(0, 1).describe("per-class non-maximum suppression: drop boxes overlapping a better one by more than this IoU");
  c.option_int("max_detections", 100).range(1, 10000).describe("most boxes per image after NMS");
  c.option_int("image_width", 1820).at_least(0).describe("expected camera image width (px); 0 accepts any");
  c.option_int("image_height", 940).at_least(0).describe("expected camera image height (px); 0 accepts any");
  c.option_string("on_bad_image", "error").one_of({"error", "skip"}).describe(
      "an image of the wrong size/encoding: fail the run, or log it and emit no boxes");
  c.option_int("threads", 0).range(0, 64).describe("inference threads; 0: one per core");
}

Status config_from_options(const Options& o, DetectorConfig* cfg) {
  DetectorConfig c;
  c.model = o.get_path("model");
  if (c.model.empty()) return Status::invalid("option 'model' is required");
  c.class_names = o.get_strings("class_names");
  c.input_width = static_cast<int>(o.get_int("input_width"));
  c.input_height = static_cast<int>(o.get_int("input_height"));
  if (c.input_width % 32 || c.input_height % 32)
    return Status::invalid("input_width and input_height must be multiples of 32 (got " + std::to_string(c.input_width) +
                           "x" + std::to_string(c.input_height) + ")");
  if (!parse_resize_mode(o.get_string("resize"), &c.resize)) return Status::invalid("resize must be letterbox or stretch");
  for (int k = 0; k < kNumClasses; ++k) c.thresholds[k] = static_cast<float>(o.get_double(kThresholdOption[k]));
  c.nms_iou = o.get_double("nms_iou");
  c.max_detections = static_cast<int>(o.get_int("max_detections"));
  c.image_width = static_cast<int>(o.get_int("image_width"));
  c.image_height = static_cast<int>(o.get_int("image_height"));
  c.skip_bad_images = o.get_string("on_bad_image") == "skip";
  c.threads = static_cast<int>(o.get_int("threads"));
  *cfg = c;
  return Status::ok();
}

Status Detector::open(const DetectorConfig& cfg, std::unique_ptr<Backend> backend, const Logger& log) {
  cfg_ = cfg;
  backend_ = std::move(backend);
  const std::string where = cfg.model + ": ";
  Status s = backend_->load(cfg.model, cfg.threads, &info_);
  if (!s) return s;

  const auto& d = info_.input_dims;
  if (d.size() == 4 && d[2] > 0 && d[3] > 0 && (d[2] != cfg.input_height || d[3] != cfg.input_width))
    return Status::invalid(where + "model input is " + std::to_string(d[3]) + "x" + std::to_string(d[2]) +
                           " (WxH) but input_width/input_height are " + std::to_string(cfg.input_width) + "x" +
                           std::to_string(cfg.input_height));

  // One forward pass on a grey image shows the output layout (and warms the backend up).
  const int sizes[4] = {1, 3, cfg.input_height, cfg.input_width};
  cv::Mat blob(4, sizes, CV_32F, cv::Scalar(kPadValue / 255.0));
  s = backend_->run(blob, &outputs_);
  if (!s) return Status::invalid(where + "inference failed: " + s.message());
  s = detect_layout(outputs_, cfg.input_width, cfg.input_height, &layout_);
  if (!s) return Status::invalid(where + s.message());

  std::string names_from;
  if (!cfg.class_names.empty()) {
    names_ = cfg.class_names;
    names_from = "option class_names";
  } else if (auto it = info_.metadata.find("names"); it != info_.metadata.end()) {
    s = parse_names(it->second, &names_);
    if (!s) return Status::invalid(where + "metadata 'names': " + s.message());
    names_from = "model metadata 'names'";
  } else if (layout_.num_classes == kNumClasses) {
    names_.clear();
    for (int c = 0; c < kNumClasses; ++c) names_.push_back(class_name(c));
    names_from = "the default roadwork classes";
  } else {
    return Status::invalid(where + "the model has " + std::to_string(layout_.num_classes) +
                           " classes and no 'names' metadata: set option class_names");
  }
  if (static_cast<int>(names_.size()) != layout_.num_classes)
    return Status::invalid(where + "the model has " + std::to_string(layout_.num_classes) + " classes (outputs " +
                           shapes_string(outputs_) + ", " + layout_name(layout_.layout) + ") but " + names_from + " lists " +
                           std::to_string(names_.size()) + ": [" + join(names_) + "]");

  class_map_.assign(names_.size(), -1);
  model_thresholds_.assign(names_.size(), 2.0f);  // unmapped classes never pass
  int mapped = 0;
  for (std::size_t i = 0; i < names_.size(); ++i) {
    const int oc = object_class_for_name(names_[i]);
    class_map_[i] = oc;
    if (oc >= 0) {
      model_thresholds_[i] = cfg.thresholds[oc];
      ++mapped;
    } else if (log) {
      log(LogLevel::kWarning, "model class '" + names_[i] + "' is not a roadwork class; its boxes are dropped");
    }
  }
  if (mapped == 0)
    return Status::invalid(where + "none of the model's classes [" + join(names_) +
                           "] is a roadwork class (barrier, traffic_cone, panel_pass_left, panel_pass_right)");
  if (log)
    log(LogLevel::kInfo, std::string(backend_->name()) + " model " + cfg.model + ": " + layout_name(layout_.layout) +
                             strides_string(layout_) + ", outputs " + shapes_string(outputs_) + ", classes [" + join(names_) + "] from " + names_from);
  return Status::ok();
}

Letterbox Detector::letterbox_for(int width, int height) const {
  return make_letterbox(width, height, cfg_.input_width, cfg_.input_height, cfg_.resize);
}

Status Detector::infer(const cv::Mat& blob, std::vector<Tensor>* outputs) {
  if (!backend_) return Status::precondition("detector not open");
  return backend_->run(blob, outputs);
}

Status Detector::detect(const Image& image, Detections* out) {
  Status s = check_image(image);
  if (!s) return s.with_port("IMAGE");
  if (image.channels() != 3)
    return Status::out_of_range("expected a 3-channel colour image (bgr8 or rgb8), got " + image.encoding, "IMAGE");
  return run_image(image_view(image), image.encoding == "bgr8", out);
}

Status Detector::detect_mat(const cv::Mat& bgr, Detections* out) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    return Status::out_of_range("expected a non-empty 8-bit 3-channel image", "IMAGE");
  return run_image(bgr, true, out);
}

Status Detector::run_image(const cv::Mat& image, bool is_bgr, Detections* out) {
  if (!backend_) return Status::precondition("detector not open");
  if ((cfg_.image_width > 0 && image.cols != cfg_.image_width) || (cfg_.image_height > 0 && image.rows != cfg_.image_height))
    return Status::out_of_range("image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) + ", expected " +
                                    std::to_string(cfg_.image_width) + "x" + std::to_string(cfg_.image_height) +
                                    " (options image_width/image_height; 0 accepts any size)",
                                "IMAGE");
  const Letterbox lb = letterbox_for(image.cols, image.rows);
  const cv::Mat blob = make_input_blob(image, is_bgr, lb);
  Status s = backend_->run(blob, &outputs_);
  if (!s) return s;
  if (outputs_.size() != (layout_.layout == Layout::kDecoded ? 1u : layout_.order.size()))
    return Status::internal("model output count changed after open: " + shapes_string(outputs_));
  auto kept = nms_per_class(decode(outputs_, layout_, model_thresholds_), cfg_.nms_iou, cfg_.max_detections);
  out->image_width = image.cols;
  out->image_height = image.rows;
  out->items.clear();
  out->items.reserve(kept.size());
  for (const auto& k : kept) {
    const int oc = class_map_[k.model_class];
    if (oc < 0) continue;
    const Box b = lb.to_source(k.box);
    if (!b.valid()) continue;
    Detection det;
    det.class_id = oc;
    det.label = class_name(oc);
    det.score = k.score;
    det.box = b;
    out->items.push_back(std::move(det));
  }
  return Status::ok();
}

// ------------------------------------------------------------------------------------- node

void declare_node_contract(Contract& c) {
  c.input<Image>("IMAGE").sample().describe(
      "camera frames; sampled at each TRIGGER (set it to sync in the graph when TRIGGER is not wired)");
  c.input<LidarObjects>("TRIGGER").sync().optional_port().describe(
      "LiDAR scans: a frame is processed only when new LiDAR data arrives (the paper)");
  c.output<Detections>("DETECTIONS").describe(
      "boxes in source-image pixels, stamped with the firing time; image_stamp = the image's time");
  declare_options(c);
  c.queue(2, DropPolicy::kDropOldest);
}

Status YoloNodeBase::open_with(OpenContext& ctx, std::unique_ptr<Backend> backend) {
  DetectorConfig cfg;
  ROADWORK_RETURN_IF_ERROR(config_from_options(ctx.options(), &cfg));
  return detector_.open(cfg, std::move(backend), [&ctx](LogLevel l, const std::string& m) { ctx.log(l, m); });
}

Status YoloNodeBase::process(Context& ctx) {
  const Packet* in = ctx.input("IMAGE");
  const Image* image = in ? in->get<Image>() : nullptr;
  Detections det;
  if (!image) {
    // No frame yet: still one packet per firing so sync joins downstream never stall.
    ctx.emit("DETECTIONS", ctx.timestamp(), std::move(det));
    return Status::ok();
  }
  if (last_image_stamp_ && *last_image_stamp_ == in->timestamp()) {
    // The same frame sampled again (LiDAR faster than the camera): reuse its boxes.
    det = last_;
  } else {
    Status s = detector_.detect(*image, &det);
    if (!s) {
      if (!detector_.config().skip_bad_images) return s;
      ctx.log(LogLevel::kWarning, "frame at " + std::to_string(in->timestamp()) + " ns skipped: " + s.message());
      det = Detections{};
      det.image_width = image->width;
      det.image_height = image->height;
    }
    det.image_stamp = in->timestamp();
    last_image_stamp_ = in->timestamp();
    last_ = det;
  }
  ctx.emit("DETECTIONS", ctx.timestamp(), std::move(det));
  return Status::ok();
}

}  // namespace roadwork::yolo
