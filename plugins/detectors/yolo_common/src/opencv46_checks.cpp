#include "roadwork_yolo/opencv46_checks.h"

#include <algorithm>
#include <map>
#include <set>

namespace roadwork::yolo {

namespace {

const std::set<std::string> kQuantized = {
    "QuantizeLinear", "DequantizeLinear", "DynamicQuantizeLinear", "MatMulInteger", "ConvInteger",
    "QLinearConv",    "QLinearMatMul",    "QLinearAdd",            "QLinearMul",    "QLinearSigmoid",
    "QLinearConcat",  "QLinearAveragePool", "QLinearGlobalAveragePool", "QLinearLeakyRelu"};

const std::set<std::string> kKnown = {
    "Conv", "Relu", "LeakyRelu", "Sigmoid", "Mul", "Add", "Sub", "Div", "Concat", "Split", "Slice", "Reshape",
    "Transpose", "Softmax", "MatMul", "MaxPool", "AveragePool", "GlobalAveragePool", "Resize", "Upsample", "Constant",
    "Flatten", "Gemm", "Identity", "Clip", "Tanh", "HardSigmoid", "HardSwish", "Pow", "Sqrt", "Exp", "Abs", "Neg",
    "Squeeze", "Unsqueeze", "Cast", "Gather", "Shape", "BatchNormalization", "Pad", "Expand", "ReduceMean",
    "ReduceMax", "ReduceSum", "ConvTranspose", "Elu", "PRelu"};

// Ops OpenCV may fuse into the layer before them as its activation.
const std::set<std::string> kUnaryFusable = {"Relu", "LeakyRelu", "Sigmoid", "Tanh", "Clip", "Elu", "HardSigmoid",
                                             "HardSwish", "Exp", "Abs", "Sqrt", "Neg", "Floor", "Ceil", "Log",
                                             "Softplus", "Mish", "PRelu"};
const std::set<std::string> kBinaryFusable = {"Mul", "Div", "Add", "Sub", "Pow"};

bool default_domain(const OnnxNode& n) { return n.domain.empty() || n.domain == "ai.onnx"; }

std::string label(const OnnxNode& n) { return n.name.empty() ? (n.outputs.empty() ? n.op_type : n.outputs[0]) : n.name; }

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

std::vector<std::string> quantized_ops(const OnnxInfo& info) {
  std::set<std::string> found;
  for (const auto& n : info.nodes)
    if (kQuantized.count(n.op_type)) found.insert(n.op_type);
  return {found.begin(), found.end()};
}

std::vector<std::string> wrongly_computed(const OnnxInfo& info) {
  std::set<std::string> constants = info.initializers;
  for (const auto& n : info.nodes)
    if (n.op_type == "Constant")
      for (const auto& o : n.outputs) constants.insert(o);
  std::map<std::string, std::vector<const OnnxNode*>> consumers;
  for (const auto& n : info.nodes)
    for (const auto& i : n.inputs) consumers[i].push_back(&n);
  std::vector<std::string> found;
  for (const auto& mm : info.nodes) {
    if (mm.op_type != "MatMul" || mm.outputs.empty() || mm.inputs.size() != 2) continue;
    if (constants.count(mm.inputs[0]) || constants.count(mm.inputs[1])) continue;
    for (const OnnxNode* c : consumers[mm.outputs[0]]) {
      bool others_constant = true;
      int others = 0;
      for (const auto& i : c->inputs) {
        if (i == mm.outputs[0] || i.empty()) continue;
        ++others;
        others_constant = others_constant && constants.count(i) > 0;
      }
      const bool fused = (kUnaryFusable.count(c->op_type) && others_constant) ||
                         (kBinaryFusable.count(c->op_type) && others > 0 && others_constant);
      if (fused)
        found.push_back(c->op_type + " '" + label(*c) + "' after MatMul '" + label(mm) + "' of two computed tensors");
    }
  }
  return found;
}

std::vector<std::string> unknown_ops(const OnnxInfo& info) {
  std::set<std::string> found;
  for (const auto& n : info.nodes) {
    if (!default_domain(n)) found.insert(n.domain + "::" + n.op_type);
    else if (!kKnown.count(n.op_type)) found.insert(n.op_type);
  }
  return {found.begin(), found.end()};
}

bool converted_by_the_tool(const OnnxInfo& info) { return info.metadata.count("roadwork_converted_from") > 0; }

std::string import_failure_hint(const OnnxInfo& info) {
  const auto quant = quantized_ops(info);
  if (!quant.empty())
    return "a quantized (int8) graph (" + joined(quant) +
           "): OpenCV 4.6 DNN runs float ONNX graphs only; export the model in float32";
  const auto unknown = unknown_ops(info);
  if (converted_by_the_tool(info))
    return "the file was already converted by tools/detector/convert_ultralytics.py, so converting again will not help" +
           (unknown.empty() ? std::string() : "; ops OpenCV 4.6 may not support: " + joined(unknown)) +
           "; please report the model";
  // An Ultralytics Detect-head export: its decode works on 3-D tensors, which 4.6 cannot import.
  bool three_d_output = false;
  for (const auto& o : info.outputs) three_d_output = three_d_output || o.dims.size() == 3;
  const bool ultralytics = info.metadata.count("stride") && info.metadata.count("names");
  if (ultralytics || three_d_output)
    return "a known OpenCV 4.6 limitation with the Ultralytics Detect-head decode (3-D Reshape/Slice/Softmax)"
           " -- convert it with tools/detector/convert_ultralytics.py first" +
           (unknown.empty() ? std::string() : " (ops OpenCV 4.6 may not support: " + joined(unknown) + ")");
  if (!unknown.empty()) return "ops OpenCV 4.6 may not support: " + joined(unknown);
  return "no op of the graph is known to be unsupported; the OpenCV message above names the layer";
}

}  // namespace roadwork::yolo
