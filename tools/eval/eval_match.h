// Matching detected roadworks to true sites and the localization error of matched ones.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "eval_input.h"

namespace roadwork::eval {

// The paper's reference points, in this order everywhere.
inline constexpr std::array<const char*, 3> kReferenceNames{{"start", "end", "far_corner"}};

struct SiteResult {
  size_t truth = 0;     // index into TruthFile::sites
  size_t detected = 0;  // index into DetectedFile::sites
  double overlap_m2 = 0.0;
  double iou = 0.0;
  std::array<double, 3> errors{{0, 0, 0}};  // Euclidean error of start, end, far_corner (m)
};

struct FalseSite {
  size_t detected = 0;
  // The true site it overlaps that another detection already matched (a split site); none
  // when it overlaps no true site at all.
  std::optional<size_t> duplicate_of;
};

struct ErrorStats {
  size_t points = 0;
  double mean = 0.0;
  double sd = 0.0;  // sample standard deviation (n - 1); 0 for a single point
  double max = 0.0;
};

ErrorStats error_stats(const std::vector<double>& errors);

struct Evaluation {
  std::vector<SiteResult> matched;  // in truth order
  std::vector<size_t> missed;       // truth indices
  std::vector<FalseSite> false_sites;
  ErrorStats overall;
  std::array<ErrorStats, 3> by_point;
  size_t sites_truth = 0;
  size_t sites_detected = 0;
  std::optional<double> recall;     // none without true sites
  std::optional<double> precision;  // none without detections
};

// Area shared by two convex polygons (any orientation; UTM-sized coordinates are fine).
double convex_overlap_area(const Polyline& a, const Polyline& b);

// Each detection's hull is matched to at most one true site and vice versa, pairs that share
// area taken in order of decreasing IoU (intersection over union of hull and true outline).
Evaluation evaluate(const TruthFile& truth, const DetectedFile& detected);

}  // namespace roadwork::eval
