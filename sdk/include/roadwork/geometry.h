// Geometry helpers shared by plugins: boxes, polylines and polygons in the plane.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/QR>

#include "roadwork/messages.h"

namespace roadwork::geometry {

// ------------------------------------------------------------------ boxes
inline double intersection_area(const Box& a, const Box& b) {
  const double w = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const double h = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  return (w > 0 && h > 0) ? w * h : 0.0;
}

// Intersection over union of two boxes; 0 when either is empty.
inline double iou(const Box& a, const Box& b) {
  const double inter = intersection_area(a, b);
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

// Width-only IoU (Autoware's iou_x): overlap of the horizontal extents, heights ignored.
inline double iou_x(const Box& a, const Box& b) {
  const double inter = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const double uni = std::max(a.x1, b.x1) - std::min(a.x0, b.x0);
  return (inter > 0 && uni > 0) ? inter / uni : 0.0;
}

// Smallest box around a set of points; invalid (all zero) for an empty set.
inline Box bounding_box(const Polyline& pts) {
  if (pts.empty()) return Box{};
  Box b{pts[0].x(), pts[0].y(), pts[0].x(), pts[0].y()};
  for (const auto& p : pts) {
    b.x0 = std::min(b.x0, p.x());
    b.y0 = std::min(b.y0, p.y());
    b.x1 = std::max(b.x1, p.x());
    b.y1 = std::max(b.y1, p.y());
  }
  return b;
}

inline Box clip(const Box& b, double width, double height) {
  return Box{std::clamp(b.x0, 0.0, width), std::clamp(b.y0, 0.0, height), std::clamp(b.x1, 0.0, width),
             std::clamp(b.y1, 0.0, height)};
}

// ------------------------------------------------------------------ points and segments
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Closest point on segment [a, b] to p.
inline Vec2 closest_point_on_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

inline double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  return (p - closest_point_on_segment(p, a, b)).norm();
}

// Whether segments [a, b] and [c, d] intersect (touching counts).
inline bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on_seg = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    return std::min(p.x(), q.x()) <= r.x() + 1e-12 && r.x() <= std::max(p.x(), q.x()) + 1e-12 &&
           std::min(p.y(), q.y()) <= r.y() + 1e-12 && r.y() <= std::max(p.y(), q.y()) + 1e-12;
  };
  if (d1 == 0 && on_seg(a, b, c)) return true;
  if (d2 == 0 && on_seg(a, b, d)) return true;
  if (d3 == 0 && on_seg(c, d, a)) return true;
  if (d4 == 0 && on_seg(c, d, b)) return true;
  return false;
}

// Distance between two segments.
inline double segment_segment_distance(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  if (segments_intersect(a, b, c, d)) return 0.0;
  return std::min({point_segment_distance(a, c, d), point_segment_distance(b, c, d),
                   point_segment_distance(c, a, b), point_segment_distance(d, a, b)});
}

// Distance from p to a polyline (a single point counts as a degenerate polyline).
inline double point_polyline_distance(const Vec2& p, const Polyline& line) {
  if (line.empty()) return std::numeric_limits<double>::infinity();
  if (line.size() == 1) return (p - line[0]).norm();
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < line.size(); ++i) best = std::min(best, point_segment_distance(p, line[i], line[i + 1]));
  return best;
}

// Closest pair of points between two polylines (points or chains). Returns false if either is empty.
inline bool closest_points(const Polyline& a, const Polyline& b, Vec2* pa, Vec2* pb) {
  if (a.empty() || b.empty()) return false;
  double best = std::numeric_limits<double>::infinity();
  auto consider = [&](const Vec2& p, const Vec2& q) {
    const double d = (p - q).squaredNorm();
    if (d < best) { best = d; *pa = p; *pb = q; }
  };
  auto segs = [](const Polyline& l, size_t i) { return std::make_pair(l[i], l[std::min(i + 1, l.size() - 1)]); };
  const size_t na = a.size() == 1 ? 1 : a.size() - 1, nb = b.size() == 1 ? 1 : b.size() - 1;
  for (size_t i = 0; i < na; ++i) {
    const auto [a0, a1] = segs(a, i);
    for (size_t j = 0; j < nb; ++j) {
      const auto [b0, b1] = segs(b, j);
      if (segments_intersect(a0, a1, b0, b1)) {
        // Any shared point will do; take the intersection-nearest endpoint projection.
        const Vec2 q = closest_point_on_segment(a0, b0, b1);
        *pa = q; *pb = q; return true;
      }
      consider(a0, closest_point_on_segment(a0, b0, b1));
      consider(a1, closest_point_on_segment(a1, b0, b1));
      consider(closest_point_on_segment(b0, a0, a1), b0);
      consider(closest_point_on_segment(b1, a0, a1), b1);
    }
  }
  return true;
}

// ------------------------------------------------------------------ polygons
// Signed area (counter-clockwise positive) of a polygon given without the closing point.
inline double signed_area(const Polyline& poly) {
  double a = 0.0;
  for (size_t i = 0, n = poly.size(); i < n; ++i) a += cross(poly[i], poly[(i + 1) % n]);
  return 0.5 * a;
}
inline double area(const Polyline& poly) { return std::abs(signed_area(poly)); }

// Convex hull (Andrew's monotone chain), counter-clockwise, no repeated closing point.
// Collinear points are dropped. Fewer than three distinct points are returned as they are.
inline Polyline convex_hull(Polyline pts) {
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) { return a == b; }), pts.end());
  if (pts.size() < 3) return pts;
  Polyline hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 1] - hull[k - 2], pts[i] - hull[k - 2]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 1] - hull[k - 2], pts[i - 1] - hull[k - 2]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// Smallest-area rectangle around a point set (rotating the hull's edges): centre, size (length
// >= width) and the orientation of its long side in (-pi/2, pi/2]. One point: zero size; two:
// zero width along their segment.
inline void min_area_box(const Polyline& pts, Vec2* center, Vec2* size, double* yaw) {
  auto fold = [](double a) {
    while (a > M_PI / 2) a -= M_PI;
    while (a <= -M_PI / 2) a += M_PI;
    return a;
  };
  const Polyline hull = convex_hull(pts);
  *center = hull.empty() ? Vec2(0, 0) : hull[0];
  *size = Vec2(0, 0);
  *yaw = 0.0;
  if (hull.size() < 2) return;
  if (hull.size() == 2) {
    const Vec2 d = hull[1] - hull[0];
    *center = 0.5 * (hull[0] + hull[1]);
    *size = Vec2(d.norm(), 0.0);
    *yaw = fold(std::atan2(d.y(), d.x()));
    return;
  }
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vec2 u = (hull[(i + 1) % hull.size()] - hull[i]).normalized();
    const Vec2 v(-u.y(), u.x());
    double a0 = 1e18, a1 = -1e18, b0 = 1e18, b1 = -1e18;
    for (const auto& p : hull) {
      a0 = std::min(a0, p.dot(u)); a1 = std::max(a1, p.dot(u));
      b0 = std::min(b0, p.dot(v)); b1 = std::max(b1, p.dot(v));
    }
    const double area = (a1 - a0) * (b1 - b0);
    if (area < best - 1e-12) {
      best = area;
      *center = u * (0.5 * (a0 + a1)) + v * (0.5 * (b0 + b1));
      if (a1 - a0 >= b1 - b0) { *size = Vec2(a1 - a0, b1 - b0); *yaw = std::atan2(u.y(), u.x()); }
      else { *size = Vec2(b1 - b0, a1 - a0); *yaw = std::atan2(v.y(), v.x()); }
    }
  }
  *yaw = fold(*yaw);
}

// Point in polygon (even-odd rule); points on the boundary count as inside.
inline bool point_in_polygon(const Vec2& p, const Polyline& poly) {
  const size_t n = poly.size();
  if (n == 0) return false;
  if (n < 3) return point_polyline_distance(p, poly) < 1e-9;
  bool inside = false;
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    if (point_segment_distance(p, poly[j], poly[i]) < 1e-9) return true;
    const Vec2 &a = poly[i], &b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

// Whether every point of `inner` lies inside (or on) polygon `outer`.
inline bool polygon_contains(const Polyline& outer, const Polyline& inner) {
  if (inner.empty()) return false;
  for (const auto& p : inner)
    if (!point_in_polygon(p, outer)) return false;
  return true;
}

// Whether two polygons overlap (share area or touch).
inline bool polygons_overlap(const Polyline& a, const Polyline& b) {
  if (a.empty() || b.empty()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j)
      if (segments_intersect(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) return true;
  return point_in_polygon(a[0], b) || point_in_polygon(b[0], a);
}

// Intersection of two convex polygons (Sutherland-Hodgman), counter-clockwise inputs.
inline Polyline convex_intersection(const Polyline& subject, const Polyline& clip_poly) {
  Polyline out = subject;
  const size_t n = clip_poly.size();
  for (size_t i = 0; i < n && !out.empty(); ++i) {
    const Vec2 a = clip_poly[i], b = clip_poly[(i + 1) % n];
    Polyline in = std::move(out);
    out.clear();
    for (size_t j = 0; j < in.size(); ++j) {
      const Vec2 p = in[j], q = in[(j + 1) % in.size()];
      const double sp = cross(b - a, p - a), sq = cross(b - a, q - a);
      if (sp >= 0) out.push_back(p);
      if ((sp >= 0) != (sq >= 0)) {
        const double t = sp / (sp - sq);
        out.push_back(p + t * (q - p));
      }
    }
  }
  return out;
}

// ------------------------------------------------------------------ site measures
// The paper's site dimensions: length = max distance from the first point to all others;
// depth = max orthogonal distance of any point from the axis first point -> farthest point.
struct SiteMeasure {
  double length = 0.0;
  double depth = 0.0;
  size_t far_index = 0;     // farthest point from the first (end of the length axis)
  size_t depth_index = 0;   // point of maximum depth
};

inline SiteMeasure measure_site(const Polyline& pts) {
  SiteMeasure m;
  if (pts.empty()) return m;
  double best = 0.0;  // squared: one root at the end, not one per point
  for (size_t i = 1; i < pts.size(); ++i) {
    const double d2 = (pts[i] - pts[0]).squaredNorm();
    if (d2 > best) { best = d2; m.far_index = i; }
  }
  m.length = std::sqrt(best);
  if (m.length <= 0.0) return m;
  const Vec2 axis = (pts[m.far_index] - pts[0]) / m.length;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double d = std::abs(cross(axis, pts[i] - pts[0]));
    if (d > m.depth) { m.depth = d; m.depth_index = i; }
  }
  return m;
}

// Reference points of a site for localization error (the paper measures start, end and the most
// distant corner). Defined on the site's points in the driving frame at the site: s along the
// driving direction `heading` (unit), d the lateral offset from the driven line through
// `path_point`. With a small preference weight so that ties between points of equal s or equal
// depth break the same way for truth and detection:
//   start = argmin  s + kLateralWeight * |d|      (first point, nearest the road)
//   end   = argmax  s - kLateralWeight * |d|      (last point, nearest the road)
//   far   = argmax  depth(start->end axis) - kFrontWeight * s   (deepest, the front one on ties)
// The far corner is sought on the convex hull (where a maximum over the points lies). A sharp
// hull corner is taken as it is. On a smooth stretch (a barrier row along a bend) the maximum of
// depth has no corner to sit on: the best vertex is wherever the points happen to be sampled, a
// few metres apart and differently for truth and detection, so there the peak of a parabola
// fitted to the hull vertices near the top is taken instead (detail::refine_smooth_maximum).
struct ReferencePoints {
  Vec2 start{0, 0};
  Vec2 end{0, 0};
  Vec2 far_corner{0, 0};
};

namespace detail {

// Turn at b of the path a -> b -> c, radians in [0, pi] (0: straight on).
inline double turn_angle(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = b - a, v = c - b;
  if (u.squaredNorm() <= 0 || v.squaredNorm() <= 0) return 0.0;
  return std::abs(std::atan2(cross(u, v), u.dot(v)));
}

// Least squares y ~ c0 f0(x) + c1 f1(x) + c2 f2(x) over the samples (`basis` writes f0..f2);
// false when the basis is rank-deficient on them. `rss` receives the residual sum of squares.
template <class Basis>
bool least_squares3(const std::vector<double>& xs, const std::vector<double>& ys, Basis basis, Eigen::Vector3d* c,
                    double* rss) {
  Eigen::Matrix<double, Eigen::Dynamic, 3> a(static_cast<Eigen::Index>(xs.size()), 3);
  const Eigen::Map<const Eigen::VectorXd> y(ys.data(), static_cast<Eigen::Index>(ys.size()));
  for (size_t i = 0; i < xs.size(); ++i) {
    double f[3];
    basis(xs[i], f);
    a.row(static_cast<Eigen::Index>(i)) << f[0], f[1], f[2];
  }
  const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, 3>> qr(a);
  if (qr.rank() < 3) return false;
  *c = qr.solve(y);
  *rss = (a * *c - y).squaredNorm();
  return true;
}

// Maximum of the linear function value(p) = g . p (|g| = 1) over the convex polygon `hull`
// (counter-clockwise), whose best vertex is hull[k]. The hull vertices within kCapDepth of the
// top (the walk stops at a sharp corner) are described two ways, as a value(t) over t, the
// coordinate across g: a parabola (a curve) and two straight runs meeting at one of them (a
// corner: a taper meeting a row, at however mild an angle). Only where the parabola fits clearly
// better is the top a curve's, and then its peak is taken, kept between hull[k]'s neighbours and
// on the fitted curve. Otherwise, and at a sharp vertex or with too few vertices, hull[k].
inline Vec2 refine_smooth_maximum(const Polyline& hull, size_t k, const Vec2& g) {
  constexpr double kSharpTurn = 30.0 * 3.14159265358979323846 / 180.0;  // a corner at a glance
  constexpr double kCapDepth = 1.0;     // m below the top: a cap of about +-15 m on a 120 m radius
  constexpr int kMinSideVertices = 2;   // smooth vertices needed either side of the top
  constexpr double kCurveWins = 0.25;   // the parabola's residual must be below this share of the corner's
  const size_t n = hull.size();
  if (n < 5) return hull[k];
  auto at = [&](size_t i) -> const Vec2& { return hull[i % n]; };
  if (turn_angle(at(k + n - 1), at(k), at(k + 1)) >= kSharpTurn) return hull[k];
  const Vec2 e(-g.y(), g.x());
  const double top = g.dot(hull[k]);
  std::vector<size_t> cap{k};
  for (int dir : {1, -1}) {
    int smooth = 0;  // vertices of this side that are not the corner ending the curve
    for (size_t step = 1; step < n / 2; ++step) {
      const size_t i = dir > 0 ? (k + step) % n : (k + n - step) % n;
      if (g.dot(hull[i]) < top - kCapDepth) break;
      cap.push_back(i);
      if (turn_angle(at(i + n - 1), at(i), at(i + 1)) >= kSharpTurn) break;  // the curve ends here
      ++smooth;
    }
    if (smooth < kMinSideVertices) return hull[k];  // too few samples to tell a curve from a corner
  }
  const double t0 = e.dot(hull[k]);
  std::vector<double> ts, vs;
  for (size_t i : cap) {
    ts.push_back(e.dot(hull[i]) - t0);
    vs.push_back(g.dot(hull[i]) - top);
  }
  Eigen::Vector3d curve;
  double curve_rss = 0.0;
  if (!least_squares3(ts, vs, [](double t, double* f) { f[0] = t * t; f[1] = t; f[2] = 1.0; }, &curve, &curve_rss))
    return hull[k];
  if (curve[0] >= 0) return hull[k];
  double corner_rss = std::numeric_limits<double>::infinity();
  for (double knot : ts) {
    Eigen::Vector3d c;
    double rss = 0.0;
    const auto runs = [knot](double t, double* f) {
      f[0] = std::min(t - knot, 0.0);
      f[1] = std::max(t - knot, 0.0);
      f[2] = 1.0;
    };
    if (least_squares3(ts, vs, runs, &c, &rss)) corner_rss = std::min(corner_rss, rss);
  }
  if (!(curve_rss < kCurveWins * corner_rss)) return hull[k];
  const double a = curve[0], b = curve[1], c0 = curve[2];
  const double tp = e.dot(at(k + n - 1)) - t0, tn = e.dot(at(k + 1)) - t0;
  const double t_star = std::clamp(-b / (2 * a), std::min(tp, tn), std::max(tp, tn));
  return hull[k] + e * t_star + g * (a * t_star * t_star + b * t_star + c0);
}

}  // namespace detail

// `hull` must be convex_hull(pts): for a caller that has it already.
inline ReferencePoints reference_points(const Polyline& pts, const Polyline& hull, const Vec2& path_point,
                                        const Vec2& heading) {
  constexpr double kLateralWeight = 0.5;
  constexpr double kFrontWeight = 0.1;
  ReferencePoints r;
  if (pts.empty()) return r;
  const Vec2 h = heading.normalized();
  const Vec2 n(-h.y(), h.x());
  double best_start = std::numeric_limits<double>::infinity();
  double best_end = -std::numeric_limits<double>::infinity();
  for (const auto& p : pts) {
    const double s = (p - path_point).dot(h), d = std::abs((p - path_point).dot(n));
    if (s + kLateralWeight * d < best_start) { best_start = s + kLateralWeight * d; r.start = p; }
    if (s - kLateralWeight * d > best_end) { best_end = s - kLateralWeight * d; r.end = p; }
  }
  const Vec2 axis = r.end - r.start;
  const double len = axis.norm();
  r.far_corner = r.end;
  if (len <= 1e-9) return r;
  const Vec2 u = axis / len;
  auto far_score = [&](const Vec2& p) {
    return std::abs(cross(u, p - r.start)) - kFrontWeight * (p - path_point).dot(h);
  };
  const Polyline& candidates = hull.size() >= 3 ? hull : pts;
  size_t best = 0;
  for (size_t i = 1; i < candidates.size(); ++i)
    if (far_score(candidates[i]) > far_score(candidates[best])) best = i;
  r.far_corner = candidates[best];
  if (hull.size() >= 3) {
    // On the best vertex's side of the axis the score is the linear function g . p + const.
    const double side = cross(u, hull[best] - r.start) >= 0 ? 1.0 : -1.0;
    const Vec2 g = side * Vec2(-u.y(), u.x()) - kFrontWeight * h;
    r.far_corner = detail::refine_smooth_maximum(hull, best, g.normalized());
  }
  return r;
}

inline ReferencePoints reference_points(const Polyline& pts, const Vec2& path_point, const Vec2& heading) {
  return reference_points(pts, convex_hull(pts), path_point, heading);
}

// Driving frame at a site: the point of a driven path (polyline of vehicle positions) nearest to
// the centroid of `pts`, and the path's direction there. Returns false for a path of < 2 points.
inline bool driving_frame(const Polyline& path, const Polyline& pts, Vec2* point, Vec2* heading) {
  if (path.size() < 2 || pts.empty()) return false;
  Vec2 c(0, 0);
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    if ((path[i + 1] - path[i]).squaredNorm() <= 0) continue;
    const Vec2 q = closest_point_on_segment(c, path[i], path[i + 1]);
    const double d = (q - c).squaredNorm();
    if (d < best) { best = d; *point = q; *heading = (path[i + 1] - path[i]).normalized(); }
  }
  return std::isfinite(best);
}

}  // namespace roadwork::geometry
