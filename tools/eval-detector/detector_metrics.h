// Detection metrics as the paper reports them for YOLO: per-class precision, recall, F1 and
// accuracy from a confusion matrix that includes background, at the class thresholds and at a
// near-zero threshold, plus F1-confidence curves.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::evaldet {

inline constexpr int kBackground = kNumClasses;  // last row/column of the confusion matrix
using Matrix = std::array<std::array<long, kNumClasses + 1>, kNumClasses + 1>;  // [predicted][true]

struct GroundTruth {
  std::vector<std::pair<int, Box>> objects;  // labelled roadwork objects (class, box)
  std::vector<double> distance_m;            // per object: camera distance from the set's truth; < 0 unknown
  std::vector<Box> ignore;                   // roadwork objects not labelled (too far, hidden, tiny)
};

// Precision without predictions, recall without truths: reported as "-" / null.
inline constexpr double kUndefined = -1.0;

struct ClassMetrics {
  long tp = 0, fp = 0, fn = 0, tn = 0;
  double precision = 0, recall = 0, f1 = 0, accuracy = 0;
};

struct Summary {
  Matrix confusion{};
  std::array<ClassMetrics, kNumClasses> per_class{};
  long images = 0;
};

// Adds one image to `m`. Predictions and truths are paired greedily by IoU (highest first,
// class-agnostic, IoU >= iou_threshold) as Ultralytics' confusion matrix does: a pair counts at
// [pred class][true class]; an unpaired truth at [background][class]; an unpaired prediction at
// [class][background] unless it overlaps an ignored object by iou_threshold (then it is not
// counted: detecting a roadwork object 60 m away is not a false positive).
// With `matched_class`, each truth's entry is set to the class of the prediction paired with it,
// or -1 when none is (a hit when it equals the truth's class).
void accumulate(const std::vector<Detection>& predictions, const GroundTruth& truth, double iou_threshold, Matrix* m,
                std::vector<int>* matched_class = nullptr);

// Recall per class in camera-distance bands: where along the 50 m a detector loses objects.
struct DistanceBands {
  std::vector<double> upper_m;                             // band k covers (upper_m[k-1], upper_m[k]]
  std::vector<std::array<long, kNumClasses>> truths, hits;  // per band
  explicit DistanceBands(std::vector<double> upper);
  // Adds one image's truths (objects of unknown distance are skipped) with accumulate()'s pairing.
  void add(const GroundTruth& truth, const std::vector<int>& matched_class);
  double lower_m(std::size_t k) const { return k ? upper_m[k - 1] : 0.0; }
  // hits / truths of band k and class c; kUndefined without truths.
  double recall(std::size_t k, int c) const {
    return truths[k][c] ? static_cast<double>(hits[k][c]) / truths[k][c] : kUndefined;
  }
};

// Per-class metrics of a confusion matrix. accuracy = (TP + TN) / (TP + TN + FP + FN), TN being
// every event with neither prediction nor truth of that class.
std::array<ClassMetrics, kNumClasses> metrics(const Matrix& m);

// Keeps the predictions whose score reaches their class's threshold.
std::vector<Detection> above(const std::vector<Detection>& predictions, const std::array<float, kNumClasses>& thresholds);

}  // namespace roadwork::evaldet
