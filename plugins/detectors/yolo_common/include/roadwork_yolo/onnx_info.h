// Reads what the detector needs from an ONNX file without a protobuf library: metadata_props
// (Ultralytics writes `names`, `imgsz`, `stride` there), the graph's inputs and outputs with their
// shapes. The walk over the wire format also tells a truncated or non-ONNX file from a model.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <roadwork/status.h>

namespace roadwork::yolo {

struct OnnxValueInfo {
  std::string name;
  std::vector<std::int64_t> dims;  // -1 where the dimension is symbolic or unknown
};

struct OnnxNode {
  std::string name, op_type, domain;
  std::vector<std::string> inputs, outputs;
};

struct OnnxInfo {
  std::int64_t ir_version = 0;
  std::string producer;
  std::int64_t opset = 0;  // default domain
  std::size_t node_count = 0;
  std::vector<OnnxValueInfo> inputs;   // graph inputs that are not initializers
  std::vector<OnnxValueInfo> outputs;
  std::map<std::string, std::string> metadata;
  std::vector<OnnxNode> nodes;         // in graph order
  std::set<std::string> initializers;  // names of the graph's initializers
};

// not_found: missing file; invalid: empty, truncated, not a protobuf ModelProto, or no graph.
Status read_onnx_info(const std::string& path, OnnxInfo* info);
Status parse_onnx_info(const std::string& bytes, OnnxInfo* info);

}  // namespace roadwork::yolo
