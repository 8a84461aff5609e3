#include "box_matching.h"

#include <cmath>
#include <limits>
#include <vector>

#include <roadwork/geometry.h>

#include "hungarian.h"

namespace roadwork::matching {

bool parse_iou_kind(const std::string& s, IouKind* out) {
  if (s == "full") { *out = IouKind::kFull; return true; }
  if (s == "width") { *out = IouKind::kWidth; return true; }
  return false;
}

bool parse_size_measure(const std::string& s, SizeMeasure* out) {
  if (s == "width") { *out = SizeMeasure::kWidth; return true; }
  if (s == "area") { *out = SizeMeasure::kArea; return true; }
  return false;
}

bool parse_candidate_choice(const std::string& s, CandidateChoice* out) {
  if (s == "bottom_line") { *out = CandidateChoice::kBottomLine; return true; }
  if (s == "highest_iou") { *out = CandidateChoice::kHighestIou; return true; }
  return false;
}

double box_iou(const Box& a, const Box& b, IouKind kind) {
  return kind == IouKind::kWidth ? geometry::iou_x(a, b) : geometry::iou(a, b);
}

bool size_ok(const Detection& det, const ContourBox& contour, const MatchParams& p) {
  if (det.class_id == kBarrier) return true;  // barriers join into long contours
  const double det_size = p.size_measure == SizeMeasure::kWidth ? det.box.width() : det.box.area();
  const double contour_size = p.size_measure == SizeMeasure::kWidth ? contour.box.width() : contour.box.area();
  if (det_size <= 0) return false;
  return contour_size <= p.max_size_ratio * det_size;
}

bool too_tall(const Detection& det, const ContourBox& contour, const MatchParams& p) {
  return contour.height > 0 && det.class_id >= 0 && det.class_id < kNumClasses &&
         contour.height > p.max_height[static_cast<size_t>(det.class_id)];
}

namespace {

// With width-only IoU, a contour whose ground line lies farther than the tolerance from the box's
// bottom stands behind (or before) the detected object.
bool ground_line_ok(const Detection& det, double gap, const MatchParams& p) {
  return p.iou_kind != IouKind::kWidth || p.bottom_tolerance <= 0 || gap <= p.bottom_tolerance * det.box.height();
}

}  // namespace

bool is_candidate(const Detection& det, const ContourBox& contour, const MatchParams& p, double* iou) {
  if (!contour.in_image || !det.box.valid()) return false;
  if (too_tall(det, contour, p)) return false;
  if (contour.distance > p.max_distance) return false;
  const double v = box_iou(det.box, contour.box, p.iou_kind);
  if (iou) *iou = v;
  if (!(v > p.iou_threshold)) return false;
  if (p.iou_kind == IouKind::kWidth && p.bottom_tolerance > 0 &&
      !ground_line_ok(det, ground_line_gap(contour, 0.5 * (det.box.x0 + det.box.x1), det.box.y1), p))
    return false;
  return size_ok(det, contour, p);
}

namespace {

Match make_match(const Detection& det, const ContourBox& contour, int di, int ci, double iou) {
  Match m;
  m.lidar_id = contour.lidar_id;
  m.class_id = det.class_id;
  m.label = det.label.empty() ? class_name(det.class_id) : det.label;
  m.score = det.score;
  m.detection_index = di;
  m.box_index = ci;
  m.iou = iou;
  return m;
}

}  // namespace

double ground_line_gap(const ContourBox& c, double x, double y) {
  const Polyline& line = c.bottom_px;
  if (line.empty()) return std::abs(c.bottom_y - y);
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec2 a = line[i], b = line[i + 1];
    const double lo = std::min(a.x(), b.x()), hi = std::max(a.x(), b.x());
    if (x < lo || x > hi || hi - lo <= 0) continue;
    const double t = (x - a.x()) / (b.x() - a.x());
    best = std::min(best, std::abs(a.y() + t * (b.y() - a.y()) - y));
  }
  if (std::isfinite(best)) return best;
  // Beyond the line: its end nearest in x.
  const Vec2* end = &line.front();
  for (const Vec2& q : line)
    if (std::abs(q.x() - x) < std::abs(end->x() - x)) end = &q;
  return std::abs(end->y() - y);
}

void group_barrier_boxes(const Detections& dets, const ContourBoxes& contours, const MatchParams& p,
                         std::vector<char>* matched, Matches* out) {
  const size_t nd = dets.items.size();
  std::vector<int> home(nd, -1);
  for (size_t di = 0; di < nd; ++di) {
    const Detection& d = dets.items[di];
    if ((*matched)[di] || d.class_id != kBarrier || !d.box.valid()) continue;
    double best = std::numeric_limits<double>::infinity();
    for (size_t ci = 0; ci < contours.boxes.size(); ++ci) {
      const ContourBox& c = contours.boxes[ci];
      if (!c.in_image || c.distance > p.max_distance || too_tall(d, c, p)) continue;
      const double overlap = std::min(d.box.x1, c.box.x1) - std::max(d.box.x0, c.box.x0);
      if (overlap < p.group_overlap * d.box.width()) continue;
      const double gap = ground_line_gap(c, 0.5 * (d.box.x0 + d.box.x1), d.box.y1);
      // As for single matches (a facade seen over a row from a roof-mounted LiDAR stands behind it).
      if (!ground_line_ok(d, gap, p)) continue;
      if (gap < best) { best = gap; home[di] = static_cast<int>(ci); }
    }
  }
  for (size_t ci = 0; ci < contours.boxes.size(); ++ci) {
    Box u;
    int members = 0;
    for (size_t di = 0; di < nd; ++di) {
      if (home[di] != static_cast<int>(ci)) continue;
      const Box& b = dets.items[di].box;
      u = members == 0 ? b : Box{std::min(u.x0, b.x0), std::min(u.y0, b.y0), std::max(u.x1, b.x1), std::max(u.y1, b.y1)};
      ++members;
    }
    if (members < 2) continue;
    const double iou = box_iou(u, contours.boxes[ci].box, p.iou_kind);
    if (!(iou > p.group_iou)) continue;
    for (size_t di = 0; di < nd; ++di) {
      if (home[di] != static_cast<int>(ci)) continue;
      out->items.push_back(make_match(dets.items[di], contours.boxes[ci], static_cast<int>(di), static_cast<int>(ci), iou));
      (*matched)[di] = 1;
      --out->unmatched_detections;
    }
  }
}

Matches match_paper(const Detections& dets, const ContourBoxes& contours, const MatchParams& p) {
  Matches out;
  out.items.reserve(dets.items.size());
  std::vector<char> matched(dets.items.size(), 0);
  for (size_t di = 0; di < dets.items.size(); ++di) {
    const Detection& det = dets.items[di];
    int best = -1;
    double best_key = std::numeric_limits<double>::infinity(), best_iou = 0.0;
    for (size_t ci = 0; ci < contours.boxes.size(); ++ci) {
      double iou = 0.0;
      if (!is_candidate(det, contours.boxes[ci], p, &iou)) continue;
      const double key = p.choice == CandidateChoice::kBottomLine
                             ? std::abs(contours.boxes[ci].bottom_y - det.box.y1)
                             : -iou;
      // Ties (equal key) keep the earlier contour, so the result does not depend on float noise
      // beyond the key itself.
      if (key < best_key) { best_key = key; best = static_cast<int>(ci); best_iou = iou; }
    }
    if (best < 0) {
      ++out.unmatched_detections;
      continue;
    }
    out.items.push_back(make_match(det, contours.boxes[best], static_cast<int>(di), best, best_iou));
    matched[di] = 1;
  }
  if (p.group_barriers) group_barrier_boxes(dets, contours, p, &matched, &out);
  return out;
}

Matches match_hungarian(const Detections& dets, const ContourBoxes& contours, const MatchParams& p) {
  // One-to-one by construction: no barrier groups here.
  Matches out;
  const int nd = static_cast<int>(dets.items.size());
  const int nall = static_cast<int>(contours.boxes.size());
  // IoU of every feasible pair (negative: not a candidate).
  std::vector<double> iou_of(static_cast<size_t>(nd) * nall, -1.0);
  std::vector<char> keep(nall, 0);
  for (int di = 0; di < nd; ++di) {
    for (int ci = 0; ci < nall; ++ci) {
      double iou = 0.0;
      if (is_candidate(dets.items[di], contours.boxes[ci], p, &iou)) {
        iou_of[static_cast<size_t>(di) * nall + ci] = iou;
        keep[ci] = 1;
      }
    }
  }
  // Only contours that are a candidate for some detection take part: keeps the matrix small.
  std::vector<int> cols;
  for (int ci = 0; ci < nall; ++ci)
    if (keep[ci]) cols.push_back(ci);
  const int nc = static_cast<int>(cols.size());
  if (nd == 0 || nc == 0) {
    out.unmatched_detections = nd;
    return out;
  }
  // Infeasible pairs cost more than any set of feasible ones, so the assignment first uses as
  // many feasible pairs as possible, then maximises their summed IoU.
  const double infeasible = 2.0 * (nd + nc) + 1.0;
  std::vector<double> cost(static_cast<size_t>(nd) * nc);
  for (int di = 0; di < nd; ++di)
    for (int k = 0; k < nc; ++k) {
      const double iou = iou_of[static_cast<size_t>(di) * nall + cols[k]];
      cost[static_cast<size_t>(di) * nc + k] = iou >= 0 ? 1.0 - iou : infeasible;
    }
  const std::vector<int> assign = solve_assignment(cost, nd, nc);
  for (int di = 0; di < nd; ++di) {
    const int k = assign[di];
    const double iou = k < 0 ? -1.0 : iou_of[static_cast<size_t>(di) * nall + cols[k]];
    if (iou < 0) {
      ++out.unmatched_detections;
      continue;
    }
    out.items.push_back(make_match(dets.items[di], contours.boxes[cols[k]], di, cols[k], iou));
  }
  return out;
}

}  // namespace roadwork::matching
