// The evaluation as a human table or one JSON object.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "eval_match.h"

namespace roadwork::eval {

std::string human_report(const TruthFile& truth, const DetectedFile& detected, const Evaluation& ev);

// Fields: mean_error_m, sd_error_m, max_error_m (null without points), points, sites_truth,
// sites_detected, sites_found, sites_missed, sites_false, recall, precision (null when
// undefined), by_point, outline_tolerance_m, outline_coverage, outline_coverage_min,
// hull_to_truth_mean_m, hull_to_truth_max_m (null without a matched site), sites (per matched
// site, with its "outline"), missed_sites, false_sites.
nlohmann::ordered_json json_report(const TruthFile& truth, const DetectedFile& detected, const Evaluation& ev);

}  // namespace roadwork::eval
