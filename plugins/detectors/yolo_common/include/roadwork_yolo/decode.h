// Decoding YOLOv8/YOLO11 outputs in either layout into candidate boxes (network input pixels).
//
//   decoded   one tensor [1, 4 + nc, N] (or its transpose [1, N, 4 + nc]): cx, cy, w, h, then
//             class scores already through the sigmoid (Ultralytics' standard export)
//   raw maps  one tensor [1, 4*reg_max + nc, H/s, W/s] per head level, in any order, its stride
//             s read from its grid (8/16/32 as a rule; 4 to 64 in P2/P6 variants): per side a
//             softmax over reg_max bins, its expectation is the distance (in strides) from the
//             anchor point (cell centre) to that side; class logits need the sigmoid
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <roadwork/messages.h>
#include <roadwork/status.h>

namespace roadwork::yolo {

inline constexpr int kRegMax = 16;

// A float32 tensor owned by whoever produced it (a cv::Mat, an at::Tensor).
struct Tensor {
  std::vector<int> shape;
  const float* data = nullptr;
  std::shared_ptr<const void> owner;

  std::size_t size() const;
  std::string shape_string() const;  // "[1, 68, 44, 80]"
};

std::string shapes_string(const std::vector<Tensor>& outputs);

enum class Layout { kDecoded, kRawMaps };
const char* layout_name(Layout l);

// What the outputs of a model look like, found once at open from a forward pass.
struct OutputLayout {
  Layout layout = Layout::kDecoded;
  int num_classes = 0;
  bool transposed = false;  // decoded only: [1, N, 4 + nc]
  std::vector<int> order;    // raw only: output indices, finest grid first
  std::vector<int> strides;  // raw only: the stride of each of those outputs
};

// Strides a head level may have, and the level sets a decoded output's anchor count is checked
// against: YOLOv8/YOLO11 (8/16/32), their P2 (4/8/16/32) and P6 (8/16/32/64) variants, and the
// embedded model's 4/8/16.
inline constexpr int kLevelStrides[] = {4, 8, 16, 32, 64};
const std::vector<std::vector<int>>& known_level_sets();

// " at strides 4/8/16" for raw maps, empty for a decoded output (for log lines).
std::string strides_string(const OutputLayout& layout);

// Recognises the layout; a clear error with every output shape when it fits neither.
Status detect_layout(const std::vector<Tensor>& outputs, int input_width, int input_height, OutputLayout* layout);

struct Candidate {
  int model_class = 0;  // class index in the model's output
  float score = 0.0f;
  Box box;              // network input pixels, x0 y0 x1 y1
};

// Keeps, per anchor, the best class if its score reaches `thresholds[class]` (one per model class).
std::vector<Candidate> decode(const std::vector<Tensor>& outputs, const OutputLayout& layout,
                              const std::vector<float>& thresholds);

// Greedy non-maximum suppression within each class; result sorted by score, at most `max_keep`.
std::vector<Candidate> nms_per_class(std::vector<Candidate> candidates, double iou_threshold, int max_keep);

}  // namespace roadwork::yolo
