#include "eval_report.h"

#include <algorithm>
#include <cstdio>

namespace roadwork::eval {
namespace {

using Json = nlohmann::ordered_json;

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string pad(std::string s, size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}

std::string site_label(const TruthSite& s) {
  return std::to_string(s.site_id) + (s.name.empty() ? std::string() : " '" + s.name + "'");
}

Json optional_number(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

Json stats_json(const ErrorStats& s) {
  Json j;
  j["points"] = s.points;
  j["mean_error_m"] = s.points ? Json(s.mean) : Json(nullptr);
  j["sd_error_m"] = s.points ? Json(s.sd) : Json(nullptr);
  j["max_error_m"] = s.points ? Json(s.max) : Json(nullptr);
  return j;
}

}  // namespace

std::string human_report(const TruthFile& truth, const DetectedFile& detected, const Evaluation& ev) {
  std::string out;
  out += "truth:    " + truth.path + " (" + std::to_string(truth.sites.size()) + " sites, UTM " + truth.utm_zone + ")\n";
  out += "detected: " + detected.path + " (" + std::to_string(detected.sites.size()) + " roadworks)\n\n";
  if (!ev.matched.empty()) {
    out += pad("site", 28) + pad("roadwork", 10) + pad("IoU", 7) + pad("start m", 9) + pad("end m", 9) + pad("far m", 9) +
           pad("length m (true)", 18) + pad("depth m (true)", 16) + pad("outline", 9) + "hull m mean/max\n";
    for (const auto& m : ev.matched) {
      const auto& t = truth.sites[m.truth];
      const auto& d = detected.sites[m.detected];
      out += pad(site_label(t), 28) + pad("#" + std::to_string(d.roadwork_id), 10) + pad(fixed(m.iou, 2), 7) +
             pad(fixed(m.errors[0], 3), 9) + pad(fixed(m.errors[1], 3), 9) + pad(fixed(m.errors[2], 3), 9) +
             pad(fixed(d.length_m, 1) + " (" + fixed(t.length_m, 1) + ")", 18) +
             pad(fixed(d.depth_m, 1) + " (" + fixed(t.depth_m, 1) + ")", 16) + pad(fixed(m.outline.coverage, 2), 9) +
             fixed(m.outline.hull_mean_m, 2) + "/" + fixed(m.outline.hull_max_m, 2) + "\n";
    }
    out += "\n";
  }
  for (size_t t : ev.missed) out += "missed: site " + site_label(truth.sites[t]) + "\n";
  for (const auto& f : ev.false_sites) {
    const auto& d = detected.sites[f.detected];
    out += "false:  roadwork #" + std::to_string(d.roadwork_id) + " (length " + fixed(d.length_m, 1) + " m, " +
           std::to_string(d.object_count) + " objects)" +
           (f.duplicate_of ? ", overlaps site " + site_label(truth.sites[*f.duplicate_of]) + " matched by another roadwork"
                           : ", overlaps no true site") +
           "\n";
  }
  if (!ev.missed.empty() || !ev.false_sites.empty()) out += "\n";
  if (ev.overall.points > 0) {
    out += "error over " + std::to_string(ev.overall.points) + " points: mean " + fixed(ev.overall.mean, 3) + " m, SD " +
           fixed(ev.overall.sd, 3) + " m, max " + fixed(ev.overall.max, 3) + " m\n";
    for (size_t k = 0; k < 3; ++k)
      out += "  " + pad(kReferenceNames[k], 11) + " mean " + fixed(ev.by_point[k].mean, 3) + " m, max " +
             fixed(ev.by_point[k].max, 3) + " m\n";
    out += "outline: " + fixed(*ev.outline_coverage, 3) + " of the true outlines within " +
           fixed(ev.outline_tolerance_m, 2) + " m of the hulls (worst site " + fixed(*ev.outline_coverage_min, 3) +
           "); hull to true outline mean " + fixed(*ev.hull_mean_m, 3) + " m, max " + fixed(*ev.hull_max_m, 3) + " m\n";
  } else {
    out += "error: no matched site, no points\n";
  }
  out += "sites: " + std::to_string(ev.sites_truth) + " true, " + std::to_string(ev.matched.size()) + " found, " +
         std::to_string(ev.missed.size()) + " missed, " + std::to_string(ev.false_sites.size()) + " false; recall " +
         (ev.recall ? fixed(*ev.recall, 2) : std::string("n/a")) + ", precision " +
         (ev.precision ? fixed(*ev.precision, 2) : std::string("n/a")) + "\n";
  return out;
}

Json json_report(const TruthFile& truth, const DetectedFile& detected, const Evaluation& ev) {
  Json j;
  j["truth_file"] = truth.path;
  j["detected_file"] = detected.path;
  j["utm_zone"] = truth.utm_zone;
  const Json overall = stats_json(ev.overall);
  j["mean_error_m"] = overall["mean_error_m"];
  j["sd_error_m"] = overall["sd_error_m"];
  j["max_error_m"] = overall["max_error_m"];
  j["points"] = ev.overall.points;
  j["sites_truth"] = ev.sites_truth;
  j["sites_detected"] = ev.sites_detected;
  j["sites_found"] = ev.matched.size();
  j["sites_missed"] = ev.missed.size();
  j["sites_false"] = ev.false_sites.size();
  j["recall"] = optional_number(ev.recall);
  j["precision"] = optional_number(ev.precision);
  Json by = Json::object();
  for (size_t k = 0; k < 3; ++k) by[kReferenceNames[k]] = stats_json(ev.by_point[k]);
  j["by_point"] = by;
  j["outline_tolerance_m"] = ev.outline_tolerance_m;
  j["outline_coverage"] = optional_number(ev.outline_coverage);
  j["outline_coverage_min"] = optional_number(ev.outline_coverage_min);
  j["hull_to_truth_mean_m"] = optional_number(ev.hull_mean_m);
  j["hull_to_truth_max_m"] = optional_number(ev.hull_max_m);

  Json sites = Json::array();
  for (const auto& m : ev.matched) {
    const auto& t = truth.sites[m.truth];
    const auto& d = detected.sites[m.detected];
    Json s;
    s["site_id"] = t.site_id;
    s["name"] = t.name;
    s["site_type"] = t.site_type;
    s["roadwork_id"] = d.roadwork_id;
    s["iou"] = m.iou;
    s["overlap_m2"] = m.overlap_m2;
    Json errors;
    for (size_t k = 0; k < 3; ++k) errors[kReferenceNames[k]] = m.errors[k];
    s["errors_m"] = errors;
    s["mean_error_m"] = (m.errors[0] + m.errors[1] + m.errors[2]) / 3.0;
    s["max_error_m"] = std::max({m.errors[0], m.errors[1], m.errors[2]});
    s["length_m"] = {{"truth", t.length_m}, {"detected", d.length_m}};
    s["depth_m"] = {{"truth", t.depth_m}, {"detected", d.depth_m}};
    s["outline"] = {{"coverage", m.outline.coverage},
                    {"truth_length_m", m.outline.truth_length_m},
                    {"covered_length_m", m.outline.covered_length_m},
                    {"hull_to_truth_mean_m", m.outline.hull_mean_m},
                    {"hull_to_truth_max_m", m.outline.hull_max_m}};
    sites.push_back(s);
  }
  j["sites"] = sites;

  Json missed = Json::array();
  for (size_t t : ev.missed) missed.push_back({{"site_id", truth.sites[t].site_id}, {"name", truth.sites[t].name}});
  j["missed_sites"] = missed;

  Json falses = Json::array();
  for (const auto& f : ev.false_sites) {
    const auto& d = detected.sites[f.detected];
    Json x;
    x["roadwork_id"] = d.roadwork_id;
    x["length_m"] = d.length_m;
    x["depth_m"] = d.depth_m;
    x["object_count"] = d.object_count;
    x["reason"] = f.duplicate_of ? "duplicate" : "no_overlap";
    x["duplicate_of_site"] = f.duplicate_of ? Json(truth.sites[*f.duplicate_of].site_id) : Json(nullptr);
    falses.push_back(x);
  }
  j["false_sites"] = falses;
  return j;
}

}  // namespace roadwork::eval
