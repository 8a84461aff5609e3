#include "roadwork_yolo/opencv_backend.h"

#include <opencv2/core/utility.hpp>

#include "roadwork_yolo/opencv46_checks.h"

namespace roadwork::yolo {

namespace {
// OpenCV's messages carry the whole source location; keep the part that says what went wrong.
std::string short_cv_error(const cv::Exception& e) {
  std::string m = e.err.empty() ? e.what() : e.err;
  if (m.size() > 600) m = m.substr(0, 600) + "...";
  return m;
}
}  // namespace

Status OpenCvBackend::load(const std::string& path, int threads, ModelInfo* info) {
  Status s = read_onnx_info(path, &onnx_);
  if (!s) return s;
  info->metadata = onnx_.metadata;
  info->input_dims = onnx_.inputs.empty() ? std::vector<std::int64_t>{} : onnx_.inputs[0].dims;
  // Refused before OpenCV sees them: graphs it cannot import at all, and graphs it imports but
  // computes wrongly (measured: docs/detector.md, "What runs where").
  const auto quant = quantized_ops(onnx_);
  if (!quant.empty()) return Status::invalid(path + ": " + import_failure_hint(onnx_));
  const auto wrong = wrongly_computed(onnx_);
  if (!wrong.empty())
    return Status::invalid(path + ": OpenCV " CV_VERSION " would compute this graph wrongly: it fuses " + wrong.front() +
                           " into the MatMul and never applies it" +
                           (wrong.size() > 1 ? " (" + std::to_string(wrong.size() - 1) + " more such)" : std::string()) +
                           "; YOLO11's C2PSA attention has this -- convert the model with "
                           "tools/detector/convert_ultralytics.py, which rewrites it into an equivalent graph and checks the result");
  if (threads > 0) cv::setNumThreads(threads);
  try {
    net_ = cv::dnn::readNetFromONNX(path);
    net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    out_names_ = net_.getUnconnectedOutLayersNames();
  } catch (const cv::Exception& e) {
    return Status::invalid(path + ": OpenCV " CV_VERSION " cannot import this ONNX graph (opset " +
                           std::to_string(onnx_.opset) + "): " + short_cv_error(e) + " -- " + import_failure_hint(onnx_));
  }
  if (net_.empty() || out_names_.empty()) return Status::invalid(path + ": OpenCV loaded an empty network");
  return Status::ok();
}

Status OpenCvBackend::run(const cv::Mat& blob, std::vector<Tensor>* outputs) {
  try {
    net_.setInput(blob);
    net_.forward(outs_, out_names_);
  } catch (const cv::Exception& e) {
    return Status::internal("OpenCV DNN forward failed: " + short_cv_error(e));
  }
  outputs->clear();
  for (const cv::Mat& m : outs_) {
    Tensor t;
    t.shape.assign(m.size.p, m.size.p + m.dims);
    auto keep = std::make_shared<cv::Mat>(m.isContinuous() ? m : m.clone());
    t.data = keep->ptr<float>();
    t.owner = keep;
    outputs->push_back(std::move(t));
  }
  return Status::ok();
}

}  // namespace roadwork::yolo
