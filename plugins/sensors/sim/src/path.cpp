#include "roadwork_sim/path.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roadwork::sim {

double wrap_angle(double a) {
  constexpr double kTwoPi = 6.283185307179586;
  a = std::fmod(a + M_PI, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a - M_PI;
}

Path::Path(const Pose2& start, std::vector<PathPiece> pieces) : start_(start), pieces_(std::move(pieces)) {
  Pose2 p = start_;
  double s = 0.0;
  for (const auto& piece : pieces_) {
    segments_.push_back(Segment{s, piece, p});
    p = advance(p, piece.curvature, piece.length);
    s += piece.length;
  }
  length_ = s;
}

Pose2 Path::advance(const Pose2& p, double k, double ds) {
  Pose2 q;
  if (std::abs(k) < 1e-12) {
    q.x = p.x + ds * std::cos(p.yaw);
    q.y = p.y + ds * std::sin(p.yaw);
    q.yaw = p.yaw;
  } else {
    const double dyaw = k * ds;
    // Chord form keeps precision for tiny arcs.
    q.x = p.x + (std::sin(p.yaw + dyaw) - std::sin(p.yaw)) / k;
    q.y = p.y - (std::cos(p.yaw + dyaw) - std::cos(p.yaw)) / k;
    q.yaw = p.yaw + dyaw;
  }
  return q;
}

size_t Path::segment_index(double s) const {
  if (segments_.empty()) return 0;
  auto it = std::upper_bound(segments_.begin(), segments_.end(), s,
                             [](double v, const Segment& seg) { return v < seg.s0; });
  if (it == segments_.begin()) return 0;
  return static_cast<size_t>(it - segments_.begin()) - 1;
}

Pose2 Path::pose(double s) const {
  if (segments_.empty()) return Pose2{start_.x + s * std::cos(start_.yaw), start_.y + s * std::sin(start_.yaw), start_.yaw};
  if (s <= 0.0) return advance(start_, 0.0, s);
  if (s >= length_) {
    const Segment& last = segments_.back();
    const Pose2 end = advance(last.start, last.piece.curvature, last.piece.length);
    return advance(end, 0.0, s - length_);
  }
  const Segment& seg = segments_[segment_index(s)];
  return advance(seg.start, seg.piece.curvature, s - seg.s0);
}

Vec2 Path::point(double s, double d) const {
  const Pose2 p = pose(s);
  return Vec2(p.x - d * std::sin(p.yaw), p.y + d * std::cos(p.yaw));
}

double Path::curvature(double s) const {
  if (segments_.empty() || s < 0.0 || s > length_) return 0.0;
  return segments_[segment_index(s)].piece.curvature;
}

Path Path::offset(double d) const {
  std::vector<PathPiece> out;
  out.reserve(pieces_.size());
  for (const auto& p : pieces_) {
    const double scale = 1.0 - p.curvature * d;
    PathPiece q;
    q.length = p.length * scale;
    q.curvature = std::abs(scale) < 1e-12 ? 0.0 : p.curvature / scale;
    out.push_back(q);
  }
  const Vec2 o = point(0.0, d);
  return Path(Pose2{o.x(), o.y(), start_.yaw}, std::move(out));
}

double Path::offset_station(double s, double d) const {
  if (segments_.empty() || s <= 0.0) return s;
  double u = 0.0;
  for (const auto& seg : segments_) {
    const double scale = 1.0 - seg.piece.curvature * d;
    if (s <= seg.s0 + seg.piece.length) return u + (s - seg.s0) * scale;
    u += seg.piece.length * scale;
  }
  return u + (s - length_);
}

double Path::project(const Vec2& p, double* s_out, double* d_out) const {
  double best = std::numeric_limits<double>::infinity();
  double best_s = 0.0, best_d = 0.0;
  for (const auto& seg : segments_) {
    const double k = seg.piece.curvature;
    double t;  // station within the segment
    if (std::abs(k) < 1e-12) {
      const Vec2 h = seg.start.heading();
      t = std::clamp((p - seg.start.position()).dot(h), 0.0, seg.piece.length);
    } else {
      // Centre of the arc, then the angle of p around it measured in the travel direction.
      const double r = 1.0 / k;
      const Vec2 c(seg.start.x - r * std::sin(seg.start.yaw), seg.start.y + r * std::cos(seg.start.yaw));
      const Vec2 a0 = seg.start.position() - c;
      const Vec2 ap = p - c;
      double ang = std::atan2(a0.x() * ap.y() - a0.y() * ap.x(), a0.dot(ap));  // from a0 to ap, ccw
      if (k < 0) ang = -ang;
      const double sweep = std::abs(k) * seg.piece.length;
      if (ang < 0 && sweep > M_PI && ang + 2 * M_PI <= sweep) ang += 2 * M_PI;
      if (ang >= 0 && ang <= sweep) {
        t = ang / std::abs(k);
      } else {
        const Vec2 e = advance(seg.start, k, seg.piece.length).position();
        t = (e - p).squaredNorm() < (seg.start.position() - p).squaredNorm() ? seg.piece.length : 0.0;
      }
    }
    const Pose2 q = advance(seg.start, k, t);
    const double dist2 = (p - q.position()).squaredNorm();
    if (dist2 < best) {
      best = dist2;
      best_s = seg.s0 + t;
      const Vec2 n(-std::sin(q.yaw), std::cos(q.yaw));
      best_d = (p - q.position()).dot(n);
    }
  }
  if (s_out) *s_out = best_s;
  if (d_out) *d_out = best_d;
  return best;
}

Polyline Path::sample(double step, double from, double to, double d) const {
  if (to < 0) to = length_;
  Polyline out;
  if (to < from) return out;
  const int n = std::max(1, static_cast<int>(std::ceil((to - from) / step - 1e-9)));
  out.reserve(static_cast<size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) out.push_back(point(from + (to - from) * i / n, d));
  return out;
}

bool Path::closed(double tolerance) const {
  if (segments_.empty()) return false;
  const Pose2 end = pose(length_);
  return (end.position() - start_.position()).norm() < tolerance &&
         std::abs(wrap_angle(end.yaw - start_.yaw)) < 1e-3;
}

}  // namespace roadwork::sim
