#include "roadwork_yolo/onnx_info.h"

#include <fstream>
#include <set>
#include <sstream>
#include <string_view>

namespace roadwork::yolo {

namespace {

// Protobuf wire format: each field is a varint key (number << 3 | wire type) and a value.
class Reader {
 public:
  explicit Reader(std::string_view b) : b_(b) {}
  bool done() const { return pos_ >= b_.size(); }
  std::size_t pos() const { return pos_; }

  bool varint(std::uint64_t* v) {
    *v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (pos_ >= b_.size()) return false;
      const auto byte = static_cast<std::uint8_t>(b_[pos_++]);
      *v |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
      if (!(byte & 0x80)) return true;
    }
    return false;
  }

  // One field; `payload` is set for length-delimited fields, `value` for varints.
  bool field(std::uint32_t* number, int* wire, std::string_view* payload, std::uint64_t* value) {
    std::uint64_t key;
    if (!varint(&key)) return false;
    *number = static_cast<std::uint32_t>(key >> 3);
    *wire = static_cast<int>(key & 7);
    if (*number == 0) return false;
    switch (*wire) {
      case 0: return varint(value);
      case 1: return skip(8);
      case 5: return skip(4);
      case 2: {
        std::uint64_t len;
        if (!varint(&len) || len > b_.size() - pos_) return false;
        *payload = b_.substr(pos_, static_cast<std::size_t>(len));
        pos_ += static_cast<std::size_t>(len);
        return true;
      }
      default: return false;  // groups (3, 4) are not used by ONNX
    }
  }

 private:
  bool skip(std::size_t n) {
    if (n > b_.size() - pos_) return false;
    pos_ += n;
    return true;
  }
  std::string_view b_;
  std::size_t pos_ = 0;
};

// Iterates the fields of a message; returns false on malformed bytes.
template <class F>
bool for_each_field(std::string_view msg, F&& f) {
  Reader r(msg);
  while (!r.done()) {
    std::uint32_t num;
    int wire;
    std::string_view payload;
    std::uint64_t value = 0;
    if (!r.field(&num, &wire, &payload, &value)) return false;
    if (!f(num, wire, payload, value)) return false;
  }
  return true;
}

bool parse_node(std::string_view msg, OnnxNode* node) {
  // NodeProto { 1 input, 2 output, 3 name, 4 op_type, 7 domain }
  return for_each_field(msg, [&](std::uint32_t n, int w, std::string_view p, std::uint64_t) {
    if (w != 2) return true;
    if (n == 1) node->inputs.emplace_back(p);
    else if (n == 2) node->outputs.emplace_back(p);
    else if (n == 3) node->name = std::string(p);
    else if (n == 4) node->op_type = std::string(p);
    else if (n == 7) node->domain = std::string(p);
    return true;
  });
}

bool parse_value_info(std::string_view msg, OnnxValueInfo* vi) {
  // ValueInfoProto { 1 name, 2 type: TypeProto { 1 tensor_type { 1 elem_type, 2 shape { 1 dim {
  //   1 dim_value, 2 dim_param } } } } }
  return for_each_field(msg, [&](std::uint32_t n, int w, std::string_view p, std::uint64_t) {
    if (n == 1 && w == 2) vi->name = std::string(p);
    if (n == 2 && w == 2) {
      return for_each_field(p, [&](std::uint32_t n2, int w2, std::string_view tensor, std::uint64_t) {
        if (n2 != 1 || w2 != 2) return true;
        return for_each_field(tensor, [&](std::uint32_t n3, int w3, std::string_view shape, std::uint64_t) {
          if (n3 != 2 || w3 != 2) return true;
          return for_each_field(shape, [&](std::uint32_t n4, int w4, std::string_view dim, std::uint64_t) {
            if (n4 != 1 || w4 != 2) return true;
            std::int64_t d = -1;
            const bool ok = for_each_field(dim, [&](std::uint32_t n5, int w5, std::string_view, std::uint64_t v) {
              if (n5 == 1 && w5 == 0) d = static_cast<std::int64_t>(v);
              return true;
            });
            vi->dims.push_back(d);
            return ok;
          });
        });
      });
    }
    return true;
  });
}

}  // namespace

Status parse_onnx_info(const std::string& bytes, OnnxInfo* info) {
  *info = OnnxInfo{};
  if (bytes.empty()) return Status::invalid("file is empty");
  std::string_view graph;
  bool has_graph = false;
  const bool ok = for_each_field(bytes, [&](std::uint32_t n, int w, std::string_view p, std::uint64_t v) {
    if (n == 1 && w == 0) info->ir_version = static_cast<std::int64_t>(v);
    else if (n == 2 && w == 2) info->producer = std::string(p);
    else if (n == 7 && w == 2) { graph = p; has_graph = true; }
    else if (n == 8 && w == 2) {
      // OperatorSetIdProto { 1 domain, 2 version }
      std::string domain;
      std::int64_t version = 0;
      if (!for_each_field(p, [&](std::uint32_t n2, int w2, std::string_view p2, std::uint64_t v2) {
            if (n2 == 1 && w2 == 2) domain = std::string(p2);
            if (n2 == 2 && w2 == 0) version = static_cast<std::int64_t>(v2);
            return true;
          }))
        return false;
      if (domain.empty() || domain == "ai.onnx") info->opset = version;
    } else if (n == 14 && w == 2) {
      // StringStringEntryProto { 1 key, 2 value }
      std::string key, value;
      if (!for_each_field(p, [&](std::uint32_t n2, int w2, std::string_view p2, std::uint64_t) {
            if (n2 == 1 && w2 == 2) key = std::string(p2);
            if (n2 == 2 && w2 == 2) value = std::string(p2);
            return true;
          }))
        return false;
      info->metadata[key] = value;
    }
    return true;
  });
  if (!ok) return Status::invalid("not a valid ONNX file (malformed or truncated protobuf)");
  if (info->ir_version <= 0 || !has_graph) return Status::invalid("not an ONNX model (no ir_version or no graph)");

  std::set<std::string>& initializers = info->initializers;
  std::vector<OnnxValueInfo> inputs;
  const bool graph_ok = for_each_field(graph, [&](std::uint32_t n, int w, std::string_view p, std::uint64_t) {
    if (w != 2) return true;
    if (n == 1) {
      ++info->node_count;
      OnnxNode node;
      if (!parse_node(p, &node)) return false;
      info->nodes.push_back(std::move(node));
    } else if (n == 5) {
      // TensorProto: name is field 8
      return for_each_field(p, [&](std::uint32_t n2, int w2, std::string_view p2, std::uint64_t) {
        if (n2 == 8 && w2 == 2) initializers.insert(std::string(p2));
        return true;
      });
    } else if (n == 11 || n == 12) {
      OnnxValueInfo vi;
      if (!parse_value_info(p, &vi)) return false;
      (n == 11 ? inputs : info->outputs).push_back(std::move(vi));
    }
    return true;
  });
  if (!graph_ok) return Status::invalid("not a valid ONNX file (malformed graph)");
  if (info->node_count == 0) return Status::invalid("ONNX graph has no nodes");
  for (auto& vi : inputs)
    if (!initializers.count(vi.name)) info->inputs.push_back(std::move(vi));
  return Status::ok();
}

Status read_onnx_info(const std::string& path, OnnxInfo* info) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Status::not_found("model file not found: " + path);
  std::ostringstream ss;
  ss << f.rdbuf();
  Status s = parse_onnx_info(ss.str(), info);
  if (!s) return Status::invalid(path + ": " + s.message());
  return s;
}

}  // namespace roadwork::yolo
