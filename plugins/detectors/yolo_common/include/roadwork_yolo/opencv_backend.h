// OpenCV DNN backend for ONNX models (Debian's OpenCV 4.6: see docs/detector.md for what runs).
#pragma once

#include <opencv2/dnn.hpp>

#include "roadwork_yolo/detector.h"
#include "roadwork_yolo/onnx_info.h"

namespace roadwork::yolo {

class OpenCvBackend final : public Backend {
 public:
  const char* name() const override { return "opencv-dnn"; }
  Status load(const std::string& path, int threads, ModelInfo* info) override;
  Status run(const cv::Mat& blob, std::vector<Tensor>* outputs) override;
  const OnnxInfo& onnx_info() const { return onnx_; }

 private:
  cv::dnn::Net net_;
  std::vector<std::string> out_names_;
  std::vector<cv::Mat> outs_;
  OnnxInfo onnx_;
};

}  // namespace roadwork::yolo
