#include "torch_backend.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <fstream>
#include <thread>

namespace roadwork::yolo {

namespace {
std::string short_error(const std::string& what) {
  // TorchScript errors append a C++ backtrace; the first lines say what went wrong.
  std::string m = what.substr(0, what.find("\nException raised from"));
  return m.size() > 600 ? m.substr(0, 600) + "..." : m;
}

void add_output(const at::Tensor& t, std::vector<Tensor>* outputs) {
  auto c = std::make_shared<at::Tensor>(t.to(torch::kFloat32).contiguous());
  Tensor out;
  for (auto d : c->sizes()) out.shape.push_back(static_cast<int>(d));
  out.data = c->data_ptr<float>();
  out.owner = c;
  outputs->push_back(std::move(out));
}
}  // namespace

Status TorchBackend::load(const std::string& path, int threads, ModelInfo* info) {
  if (!std::ifstream(path, std::ios::binary)) return Status::not_found("model file not found: " + path);
  // Debian's LibTorch 1.13 starts with one intra-op thread on these machines, where OpenCV DNN
  // takes every core; 0 means one per core for both backends (measured: 2.2 times as fast for the
  // embedded model, 7 times for a YOLO11m, docs/benchmarks.md).
  at::set_num_threads(threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  std::unordered_map<std::string, std::string> extra{{"names", ""}, {"imgsz", ""}};
  try {
    module_ = torch::jit::load(path, torch::kCPU, extra);
    module_.eval();
  } catch (const std::exception& e) {
    return Status::invalid(path + ": not a loadable TorchScript module: " + short_error(e.what()));
  }
  for (const auto& [k, v] : extra)
    if (!v.empty()) info->metadata[k] = v;
  loaded_ = true;
  return Status::ok();
}

Status TorchBackend::run(const cv::Mat& blob, std::vector<Tensor>* outputs) {
  if (!loaded_) return Status::precondition("TorchScript module not loaded");
  if (blob.dims != 4 || blob.type() != CV_32F || !blob.isContinuous()) return Status::internal("input blob must be float32 NCHW");
  try {
    c10::InferenceMode guard;
    const at::Tensor in = torch::from_blob(const_cast<float*>(blob.ptr<float>()),
                                           {blob.size[0], blob.size[1], blob.size[2], blob.size[3]}, torch::kFloat32);
    const c10::IValue out = module_.forward({in});
    outputs->clear();
    if (out.isTensor()) {
      add_output(out.toTensor(), outputs);
    } else if (out.isTuple()) {
      for (const auto& e : out.toTuple()->elements()) {
        if (!e.isTensor()) return Status::invalid("TorchScript module returned a tuple with a non-tensor element");
        add_output(e.toTensor(), outputs);
      }
    } else if (out.isTensorList()) {
      for (const at::Tensor& t : out.toTensorVector()) add_output(t, outputs);
    } else {
      return Status::invalid("TorchScript module must return a tensor or a tuple of tensors");
    }
  } catch (const std::exception& e) {
    return Status::internal("LibTorch forward failed: " + short_error(e.what()));
  }
  return Status::ok();
}

}  // namespace roadwork::yolo
