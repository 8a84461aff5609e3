#include "eval_match.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <roadwork/geometry.h>

namespace roadwork::eval {
namespace {

// Hull relative to `origin`, for the clipper (see shifted).
Polyline shifted_hull(const Polyline& pts, const Vec2& origin) {
  return geometry::convex_hull(shifted(pts, origin));
}

}  // namespace

ErrorStats error_stats(const std::vector<double>& errors) {
  ErrorStats s;
  s.points = errors.size();
  if (errors.empty()) return s;
  double sum = 0.0;
  for (double e : errors) {
    sum += e;
    s.max = std::max(s.max, e);
  }
  s.mean = sum / static_cast<double>(errors.size());
  if (errors.size() > 1) {
    double ss = 0.0;
    for (double e : errors) ss += (e - s.mean) * (e - s.mean);
    s.sd = std::sqrt(ss / static_cast<double>(errors.size() - 1));
  }
  return s;
}

double convex_overlap_area(const Polyline& a, const Polyline& b) {
  if (a.size() < 3 || b.size() < 3) return 0.0;
  const Vec2 origin = a[0];
  const Polyline ha = shifted_hull(a, origin), hb = shifted_hull(b, origin);
  if (ha.size() < 3 || hb.size() < 3) return 0.0;
  return geometry::area(geometry::convex_intersection(ha, hb));
}

Evaluation evaluate(const TruthFile& truth, const DetectedFile& detected, double outline_tolerance) {
  Evaluation ev;
  ev.sites_truth = truth.sites.size();
  ev.sites_detected = detected.sites.size();

  // Candidate pairs: (iou, overlap, truth, detected).
  std::vector<std::tuple<double, double, size_t, size_t>> pairs;
  std::vector<std::vector<size_t>> overlapping(detected.sites.size());
  for (size_t t = 0; t < truth.sites.size(); ++t) {
    const Polyline& outline = truth.sites[t].outline;
    const Vec2 origin = outline.empty() ? Vec2(0, 0) : outline[0];
    const double area_t = geometry::area(shifted_hull(outline, origin));
    for (size_t d = 0; d < detected.sites.size(); ++d) {
      const double inter = convex_overlap_area(outline, detected.sites[d].hull);
      if (inter <= 0.0) continue;
      const double area_d = geometry::area(shifted_hull(detected.sites[d].hull, origin));
      const double uni = area_t + area_d - inter;
      pairs.emplace_back(uni > 0 ? inter / uni : 0.0, inter, t, d);
      overlapping[d].push_back(t);
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const auto& x, const auto& y) {
    if (std::get<0>(x) != std::get<0>(y)) return std::get<0>(x) > std::get<0>(y);
    if (std::get<2>(x) != std::get<2>(y)) return std::get<2>(x) < std::get<2>(y);
    return std::get<3>(x) < std::get<3>(y);
  });

  std::vector<int> truth_match(truth.sites.size(), -1), det_match(detected.sites.size(), -1);
  for (const auto& [iou, inter, t, d] : pairs) {
    if (truth_match[t] >= 0 || det_match[d] >= 0) continue;
    truth_match[t] = static_cast<int>(ev.matched.size());
    det_match[d] = static_cast<int>(t);
    SiteResult r;
    r.truth = t;
    r.detected = d;
    r.iou = iou;
    r.overlap_m2 = inter;
    const auto& tr = truth.sites[t].ref;
    const auto& dr = detected.sites[d].ref;
    r.errors = {(tr.start - dr.start).norm(), (tr.end - dr.end).norm(), (tr.far_corner - dr.far_corner).norm()};
    r.outline = measure_outline(truth.sites[t].outline, detected.sites[d].hull, outline_tolerance);
    ev.matched.push_back(r);
  }
  std::sort(ev.matched.begin(), ev.matched.end(), [](const SiteResult& a, const SiteResult& b) { return a.truth < b.truth; });

  for (size_t t = 0; t < truth.sites.size(); ++t)
    if (truth_match[t] < 0) ev.missed.push_back(t);
  for (size_t d = 0; d < detected.sites.size(); ++d) {
    if (det_match[d] >= 0) continue;
    FalseSite f;
    f.detected = d;
    if (!overlapping[d].empty()) f.duplicate_of = overlapping[d].front();
    ev.false_sites.push_back(f);
  }

  std::vector<double> all;
  std::array<std::vector<double>, 3> per;
  for (const auto& m : ev.matched)
    for (size_t k = 0; k < 3; ++k) {
      all.push_back(m.errors[k]);
      per[k].push_back(m.errors[k]);
    }
  ev.overall = error_stats(all);
  for (size_t k = 0; k < 3; ++k) ev.by_point[k] = error_stats(per[k]);
  ev.outline_tolerance_m = outline_tolerance;
  double length = 0.0, covered = 0.0, hull_sum = 0.0;
  for (const auto& m : ev.matched) {
    length += m.outline.truth_length_m;
    covered += m.outline.covered_length_m;
    hull_sum += m.outline.hull_mean_m;
    ev.outline_coverage_min = std::min(ev.outline_coverage_min.value_or(1.0), m.outline.coverage);
    ev.hull_max_m = std::max(ev.hull_max_m.value_or(0.0), m.outline.hull_max_m);
  }
  if (!ev.matched.empty()) {
    ev.outline_coverage = length > 0 ? covered / length : 0.0;
    ev.hull_mean_m = hull_sum / static_cast<double>(ev.matched.size());
  }
  if (ev.sites_truth > 0) ev.recall = static_cast<double>(ev.matched.size()) / static_cast<double>(ev.sites_truth);
  if (ev.sites_detected > 0)
    ev.precision = static_cast<double>(ev.matched.size()) / static_cast<double>(ev.sites_detected);
  return ev;
}

}  // namespace roadwork::eval
