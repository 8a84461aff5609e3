#include "detector_metrics.h"

#include <algorithm>
#include <tuple>
#include <utility>

#include <roadwork/geometry.h>

namespace roadwork::evaldet {

void accumulate(const std::vector<Detection>& preds, const GroundTruth& truth, double iou_threshold, Matrix* m,
                std::vector<int>* matched_class) {
  if (matched_class) matched_class->assign(truth.objects.size(), -1);
  std::vector<std::tuple<double, int, int>> pairs;  // iou, pred, truth
  for (std::size_t p = 0; p < preds.size(); ++p)
    for (std::size_t t = 0; t < truth.objects.size(); ++t) {
      const double iou = geometry::iou(preds[p].box, truth.objects[t].second);
      if (iou >= iou_threshold) pairs.emplace_back(iou, static_cast<int>(p), static_cast<int>(t));
    }
  std::stable_sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
  std::vector<char> pred_used(preds.size(), 0), truth_used(truth.objects.size(), 0);
  for (const auto& [iou, p, t] : pairs) {
    if (pred_used[p] || truth_used[t]) continue;
    pred_used[p] = truth_used[t] = 1;
    (*m)[preds[p].class_id][truth.objects[t].first] += 1;
    if (matched_class) (*matched_class)[t] = preds[p].class_id;
  }
  for (std::size_t t = 0; t < truth.objects.size(); ++t)
    if (!truth_used[t]) (*m)[kBackground][truth.objects[t].first] += 1;
  for (std::size_t p = 0; p < preds.size(); ++p) {
    if (pred_used[p]) continue;
    bool ignored = false;
    for (const Box& b : truth.ignore) ignored = ignored || geometry::iou(preds[p].box, b) >= iou_threshold;
    if (!ignored) (*m)[preds[p].class_id][kBackground] += 1;
  }
}

DistanceBands::DistanceBands(std::vector<double> upper)
    : upper_m(std::move(upper)), truths(upper_m.size(), std::array<long, kNumClasses>{}), hits(truths) {}

void DistanceBands::add(const GroundTruth& truth, const std::vector<int>& matched_class) {
  for (std::size_t t = 0; t < truth.objects.size(); ++t) {
    const double d = t < truth.distance_m.size() ? truth.distance_m[t] : -1.0;
    if (d < 0) continue;
    const auto band = std::lower_bound(upper_m.begin(), upper_m.end(), d);  // first upper bound >= d
    if (band == upper_m.end()) continue;
    const auto k = static_cast<std::size_t>(band - upper_m.begin());
    const int c = truth.objects[t].first;
    ++truths[k][c];
    if (t < matched_class.size() && matched_class[t] == c) ++hits[k][c];
  }
}

std::array<ClassMetrics, kNumClasses> metrics(const Matrix& m) {
  std::array<ClassMetrics, kNumClasses> out{};
  long total = 0;
  for (const auto& row : m)
    for (long v : row) total += v;
  for (int c = 0; c < kNumClasses; ++c) {
    ClassMetrics& r = out[c];
    r.tp = m[c][c];
    for (int k = 0; k <= kNumClasses; ++k) {
      if (k == c) continue;
      r.fp += m[c][k];
      r.fn += m[k][c];
    }
    r.tn = total - r.tp - r.fp - r.fn;
    r.precision = r.tp + r.fp > 0 ? static_cast<double>(r.tp) / (r.tp + r.fp) : kUndefined;
    r.recall = r.tp + r.fn > 0 ? static_cast<double>(r.tp) / (r.tp + r.fn) : kUndefined;
    if (r.precision >= 0 && r.recall >= 0)
      r.f1 = r.precision + r.recall > 0 ? 2 * r.precision * r.recall / (r.precision + r.recall) : 0.0;
    else
      r.f1 = kUndefined;
    r.accuracy = total > 0 ? static_cast<double>(r.tp + r.tn) / total : 0.0;
  }
  return out;
}

std::vector<Detection> above(const std::vector<Detection>& preds, const std::array<float, kNumClasses>& thr) {
  std::vector<Detection> out;
  for (const auto& d : preds)
    if (d.class_id >= 0 && d.class_id < kNumClasses && d.score >= thr[d.class_id]) out.push_back(d);
  return out;
}

}  // namespace roadwork::evaldet
