// What Debian 12's OpenCV 4.6 DNN cannot import or computes wrongly in an ONNX graph, read from
// the graph's nodes before OpenCV sees it, so that the detector refuses such a model with the real
// cause instead of running it silently wrong. The Python side (tools/detector/rwdet/opencv46.py)
// rewrites the same constructs; the lists here mirror its lists.
#pragma once

#include <string>
#include <vector>

#include "roadwork_yolo/onnx_info.h"

namespace roadwork::yolo {

// Quantized (int8) op types in the graph, sorted; OpenCV 4.6 runs float graphs only.
std::vector<std::string> quantized_ops(const OnnxInfo& info);

// One line per construct OpenCV 4.6 computes wrongly ("Mul 'x' after MatMul 'y' of two computed
// tensors"): an op OpenCV fuses into such a MatMul as its activation (Mul/Div/Add/Sub by a
// constant, ReLU, Sigmoid, ...) and then never applies.
std::vector<std::string> wrongly_computed(const OnnxInfo& info);

// Op types (with their domain if not the default one) outside what OpenCV 4.6's importer is known
// to handle in detection graphs, sorted.
std::vector<std::string> unknown_ops(const OnnxInfo& info);

// True when the file was written by tools/detector/convert_ultralytics.py.
bool converted_by_the_tool(const OnnxInfo& info);

// What to tell the user when OpenCV fails to import the graph: the likely cause and what to do.
std::string import_failure_hint(const OnnxInfo& info);

}  // namespace roadwork::yolo
