#include "roadwork_yolo/decode.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>

#include <roadwork/geometry.h>

namespace roadwork::yolo {

std::size_t Tensor::size() const {
  std::size_t n = 1;
  for (int d : shape) n *= static_cast<std::size_t>(std::max(d, 0));
  return shape.empty() ? 0 : n;
}

std::string Tensor::shape_string() const {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

std::string shapes_string(const std::vector<Tensor>& outputs) {
  std::string s;
  for (std::size_t i = 0; i < outputs.size(); ++i) s += (i ? ", " : "") + outputs[i].shape_string();
  return s.empty() ? "(no outputs)" : s;
}

const char* layout_name(Layout l) { return l == Layout::kDecoded ? "decoded [1, 4+nc, N]" : "raw head maps"; }

std::string strides_string(const OutputLayout& l) {
  std::string s;
  for (std::size_t i = 0; i < l.strides.size(); ++i) s += (i ? "/" : " at strides ") + std::to_string(l.strides[i]);
  return s;
}

const std::vector<std::vector<int>>& known_level_sets() {
  static const std::vector<std::vector<int>> sets = {{8, 16, 32}, {4, 8, 16}, {4, 8, 16, 32}, {8, 16, 32, 64}};
  return sets;
}

namespace {

int anchors_of(const std::vector<int>& strides, int w, int h) {
  int n = 0;
  for (int s : strides) n += (w / s) * (h / s);
  return n;
}

std::string joined(const std::vector<int>& v, const char* sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + std::to_string(v[i]);
  return s;
}

Status layout_error(const std::vector<Tensor>& outputs, int w, int h, const std::string& why) {
  std::string counts;
  for (const auto& set : known_level_sets())
    counts += (counts.empty() ? "" : ", ") + std::to_string(anchors_of(set, w, h)) + " for strides " + joined(set, "/");
  return Status::invalid("model outputs " + shapes_string(outputs) + " fit no known YOLO layout (" + why +
                         "); expected either one decoded output [1, 4+nc, N] (N = " + counts +
                         ") or one raw map [1, 64+nc, H/s, W/s] per head level, s among 4/8/16/32/64, for the " +
                         std::to_string(w) + "x" + std::to_string(h) + " input");
}

// The stride whose grid the map is for this input, or 0.
int stride_of(const Tensor& t, int w, int h) {
  for (int s : kLevelStrides)
    if (t.shape[2] == h / s && t.shape[3] == w / s) return s;
  return 0;
}

}  // namespace

Status detect_layout(const std::vector<Tensor>& outputs, int w, int h, OutputLayout* out) {
  OutputLayout l;
  if (outputs.size() == 1) {
    const auto& t = outputs[0];
    if (t.shape.size() != 3 || t.shape[0] != 1) return layout_error(outputs, w, h, "a single output must be 3-D with batch 1");
    auto known = [&](int n) {
      for (const auto& set : known_level_sets())
        if (anchors_of(set, w, h) == n) return true;
      return false;
    };
    int c = 0;
    if (known(t.shape[2])) c = t.shape[1];
    else if (known(t.shape[1])) { c = t.shape[2]; l.transposed = true; }
    else return layout_error(outputs, w, h, "no dimension is the anchor count of a known level set");
    if (c <= 4) return layout_error(outputs, w, h, "no class channels");
    l.layout = Layout::kDecoded;
    l.num_classes = c - 4;
    *out = l;
    return Status::ok();
  }
  if (outputs.size() < 2 || outputs.size() > std::size(kLevelStrides))
    return layout_error(outputs, w, h, std::to_string(outputs.size()) + " outputs");
  std::vector<int> stride(outputs.size());
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& t = outputs[i];
    if (t.shape.size() != 4 || t.shape[0] != 1) return layout_error(outputs, w, h, "raw maps must be 4-D with batch 1");
    if (t.shape[1] != outputs[0].shape[1]) return layout_error(outputs, w, h, "the maps have different channel counts");
    stride[i] = stride_of(t, w, h);
    if (stride[i] == 0) return layout_error(outputs, w, h, "map " + t.shape_string() + " is the grid of no stride");
  }
  std::vector<int> idx(outputs.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return stride[a] < stride[b]; });
  for (std::size_t k = 1; k < idx.size(); ++k)
    if (stride[idx[k]] == stride[idx[k - 1]])
      return layout_error(outputs, w, h, "two maps on the stride-" + std::to_string(stride[idx[k]]) + " grid");
  const int c = outputs[0].shape[1];
  if (c <= 4 * kRegMax) return layout_error(outputs, w, h, "fewer than 64 + 1 channels");
  l.layout = Layout::kRawMaps;
  l.num_classes = c - 4 * kRegMax;
  l.order = idx;
  for (int i : idx) l.strides.push_back(stride[i]);
  *out = l;
  return Status::ok();
}

namespace {

inline float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

void decode_decoded(const Tensor& t, const OutputLayout& l, const std::vector<float>& thr, std::vector<Candidate>* out) {
  const int nc = l.num_classes;
  const int n = l.transposed ? t.shape[1] : t.shape[2];
  const float* d = t.data;
  // element (channel c, anchor a)
  auto at = [&](int c, int a) { return l.transposed ? d[static_cast<std::size_t>(a) * (4 + nc) + c] : d[static_cast<std::size_t>(c) * n + a]; };
  for (int a = 0; a < n; ++a) {
    int best = 0;
    float score = at(4, a);
    for (int c = 1; c < nc; ++c) {
      const float s = at(4 + c, a);
      if (s > score) { score = s; best = c; }
    }
    if (score < thr[best]) continue;
    const float cx = at(0, a), cy = at(1, a), bw = at(2, a), bh = at(3, a);
    out->push_back(Candidate{best, score, Box{cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2}});
  }
}

void decode_raw(const std::vector<Tensor>& outputs, const OutputLayout& l, const std::vector<float>& thr,
                std::vector<Candidate>* out) {
  const int nc = l.num_classes;
  // Thresholds on logits, so the sigmoid is only evaluated for survivors.
  std::vector<float> logit_thr(nc);
  for (int c = 0; c < nc; ++c) {
    const float p = std::clamp(thr[c], 1e-7f, 1.0f - 1e-7f);
    logit_thr[c] = std::log(p / (1.0f - p));
  }
  for (std::size_t k = 0; k < l.order.size(); ++k) {
    const Tensor& t = outputs[l.order[k]];
    const int gh = t.shape[2], gw = t.shape[3], hw = gh * gw;
    const float stride = static_cast<float>(l.strides[k]);
    const float* d = t.data;
    for (int y = 0; y < gh; ++y) {
      for (int x = 0; x < gw; ++x) {
        const int a = y * gw + x;
        // Best class first, then its threshold: the same rule as the decoded path.
        int arg = 0;
        float top = d[static_cast<std::size_t>(4 * kRegMax) * hw + a];
        for (int c = 1; c < nc; ++c) {
          const float v = d[static_cast<std::size_t>(4 * kRegMax + c) * hw + a];
          if (v > top) { top = v; arg = c; }
        }
        if (top < logit_thr[arg]) continue;
        float dist[4];
        for (int side = 0; side < 4; ++side) {
          const float* bins = d + static_cast<std::size_t>(side * kRegMax) * hw + a;
          float m = bins[0];
          for (int b = 1; b < kRegMax; ++b) m = std::max(m, bins[static_cast<std::size_t>(b) * hw]);
          float sum = 0.0f, acc = 0.0f;
          for (int b = 0; b < kRegMax; ++b) {
            const float e = std::exp(bins[static_cast<std::size_t>(b) * hw] - m);
            sum += e;
            acc += e * static_cast<float>(b);
          }
          dist[side] = acc / sum;
        }
        const float ax = x + 0.5f, ay = y + 0.5f;
        out->push_back(Candidate{arg, sigmoid(top),
                                 Box{(ax - dist[0]) * stride, (ay - dist[1]) * stride, (ax + dist[2]) * stride,
                                     (ay + dist[3]) * stride}});
      }
    }
  }
}

}  // namespace

std::vector<Candidate> decode(const std::vector<Tensor>& outputs, const OutputLayout& layout, const std::vector<float>& thresholds) {
  std::vector<Candidate> out;
  if (layout.layout == Layout::kDecoded) decode_decoded(outputs[0], layout, thresholds, &out);
  else decode_raw(outputs, layout, thresholds, &out);
  return out;
}

std::vector<Candidate> nms_per_class(std::vector<Candidate> c, double iou_threshold, int max_keep) {
  // Stable order (score, then position) so that equal scores give the same result everywhere.
  std::stable_sort(c.begin(), c.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  std::vector<Candidate> kept;
  std::vector<char> removed(c.size(), 0);
  for (std::size_t i = 0; i < c.size() && static_cast<int>(kept.size()) < max_keep; ++i) {
    if (removed[i]) continue;
    kept.push_back(c[i]);
    for (std::size_t j = i + 1; j < c.size(); ++j)
      if (!removed[j] && c[j].model_class == c[i].model_class && geometry::iou(c[i].box, c[j].box) > iou_threshold)
        removed[j] = 1;
  }
  return kept;
}

}  // namespace roadwork::yolo
