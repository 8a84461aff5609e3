// Matching detected roadworks to true sites and the localization error of matched ones.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "eval_input.h"
#include "eval_outline.h"

namespace roadwork::eval {

// The paper's reference points, in this order everywhere.
inline constexpr std::array<const char*, 3> kReferenceNames{{"start", "end", "far_corner"}};

struct SiteResult {
  size_t truth = 0;     // index into TruthFile::sites
  size_t detected = 0;  // index into DetectedFile::sites
  double overlap_m2 = 0.0;
  double iou = 0.0;
  std::array<double, 3> errors{{0, 0, 0}};  // Euclidean error of start, end, far_corner (m)
  OutlineResult outline;                      // the true outline against the detected hull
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
  // Outlines of the matched sites: the share of all their true outline length within the
  // tolerance of its hull, the worst site's share, and the hull-to-outline distance (the mean of
  // the sites' means, the largest of all); none without a matched site.
  double outline_tolerance_m = 0.5;
  std::optional<double> outline_coverage;
  std::optional<double> outline_coverage_min;
  std::optional<double> hull_mean_m;
  std::optional<double> hull_max_m;
};

// Area shared by two convex polygons (any orientation; UTM-sized coordinates are fine).
double convex_overlap_area(const Polyline& a, const Polyline& b);

// Each detection's hull is matched to at most one true site and vice versa, pairs that share
// area taken in order of decreasing IoU (intersection over union of hull and true outline).
// `outline_tolerance`: how far (m) a point of a true outline may lie from the detected hull and
// still count as covered.
Evaluation evaluate(const TruthFile& truth, const DetectedFile& detected, double outline_tolerance = 0.5);

}  // namespace roadwork::eval
