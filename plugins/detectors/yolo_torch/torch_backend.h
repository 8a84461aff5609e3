// LibTorch backend: runs a TorchScript export of the network (tools/detector/export.py writes
// <stem>.torchscript.pt returning the raw head maps; a decoded [1, 4+nc, N] module works too).
#pragma once

#include <torch/script.h>

#include "roadwork_yolo/detector.h"

namespace roadwork::yolo {

class TorchBackend final : public Backend {
 public:
  const char* name() const override { return "libtorch"; }
  Status load(const std::string& path, int threads, ModelInfo* info) override;
  Status run(const cv::Mat& blob, std::vector<Tensor>* outputs) override;

 private:
  torch::jit::script::Module module_;
  bool loaded_ = false;
};

}  // namespace roadwork::yolo
