// The backend-independent YOLO detector: options, model checks at open, per-image inference
// (letterbox -> backend -> decode -> per-class NMS -> source pixels) and the node both plugins
// (detector.yolo_opencv, detector.yolo_torch) instantiate, so graphs swap backends by `type`
// and `model` only.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <roadwork/contract.h>
#include <roadwork/messages.h>
#include <roadwork/node.h>
#include <roadwork/options.h>

#include "roadwork_yolo/decode.h"
#include "roadwork_yolo/letterbox.h"

namespace roadwork::yolo {

// What a backend knows about the model file besides its outputs.
struct ModelInfo {
  std::map<std::string, std::string> metadata;  // ONNX metadata_props / TorchScript extra files
  std::vector<std::int64_t> input_dims;         // [1, 3, H, W] when the file declares it, -1 symbolic
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual const char* name() const = 0;
  // Loads the model; not_found for a missing file, invalid for anything unreadable.
  virtual Status load(const std::string& path, int threads, ModelInfo* info) = 0;
  // blob: float32 [1, 3, H, W]. Outputs stay valid until the next run().
  virtual Status run(const cv::Mat& blob, std::vector<Tensor>* outputs) = 0;
};

struct DetectorConfig {
  std::string model;
  std::vector<std::string> class_names;  // empty: from the model's metadata
  int input_width = 640;
  int input_height = 352;
  ResizeMode resize = ResizeMode::kLetterbox;
  std::array<float, kNumClasses> thresholds{{0.75f, 0.70f, 0.70f, 0.70f}};  // by ObjectClass
  double nms_iou = 0.5;
  int max_detections = 100;
  int image_width = 1820;   // expected source size; 0 accepts any
  int image_height = 940;
  bool skip_bad_images = false;  // log and emit no boxes instead of failing the run
  int threads = 0;               // 0: one per core
};

// Declares the options shared by both backends (documented in docs/detector.md).
void declare_options(Contract& c);
Status config_from_options(const Options& o, DetectorConfig* cfg);

class Detector {
 public:
  using Logger = std::function<void(LogLevel, const std::string&)>;

  Status open(const DetectorConfig& cfg, std::unique_ptr<Backend> backend, const Logger& log = {});

  // One image -> detections in source pixels (image_stamp is left to the caller).
  Status detect(const Image& image, Detections* out);
  // Same for a BGR cv::Mat (tools and benchmarks).
  Status detect_mat(const cv::Mat& bgr, Detections* out);
  // Network outputs only (benchmarks, tests of the decode).
  Status infer(const cv::Mat& blob, std::vector<Tensor>* outputs);

  const DetectorConfig& config() const { return cfg_; }
  const OutputLayout& layout() const { return layout_; }
  const std::vector<std::string>& model_class_names() const { return names_; }
  const std::vector<int>& class_map() const { return class_map_; }  // model class -> ObjectClass or -1
  const ModelInfo& model_info() const { return info_; }
  const char* backend_name() const { return backend_ ? backend_->name() : "none"; }
  Letterbox letterbox_for(int width, int height) const;

 private:
  Status run_image(const cv::Mat& image, bool is_bgr, Detections* out);

  DetectorConfig cfg_;
  std::unique_ptr<Backend> backend_;
  ModelInfo info_;
  OutputLayout layout_;
  std::vector<std::string> names_;
  std::vector<int> class_map_;
  std::vector<float> model_thresholds_;
  std::vector<Tensor> outputs_;
};

// The node: IMAGE (sample) + optional TRIGGER (LIDAR_OBJECTS, sync) -> DETECTIONS.
void declare_node_contract(Contract& c);

class YoloNodeBase : public Node {
 public:
  Status process(Context& ctx) override;

 protected:
  Status open_with(OpenContext& ctx, std::unique_ptr<Backend> backend);

 private:
  Detector detector_;
  std::optional<Timestamp> last_image_stamp_;
  Detections last_;
};

template <class B>
class YoloNode final : public YoloNodeBase {
 public:
  static void contract(Contract& c) { declare_node_contract(c); }
  Status open(OpenContext& ctx) override { return open_with(ctx, std::make_unique<B>()); }
};

}  // namespace roadwork::yolo
