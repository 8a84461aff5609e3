#include "driven_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <roadwork/geometry.h>

namespace roadwork::aggregation {

void DrivenPath::add(const Pose2& pose) {
  const Vec2 p = pose.position();
  if (has_pose_) odometer_ += (p - pose_.position()).norm();
  pose_ = pose;
  has_pose_ = true;
  // The last trail point follows the vehicle; a new one is fixed every `spacing_` metres.
  if (points_.size() < 2 || odometer_ - odo_[odo_.size() - 2] >= spacing_) {
    points_.push_back(p);
    odo_.push_back(odometer_);
  } else {
    points_.back() = p;
    odo_.back() = odometer_;
  }
  if (points_.size() > max_points_) {
    const size_t drop = points_.size() / 4;  // amortised: erase in chunks
    points_.erase(points_.begin(), points_.begin() + static_cast<long>(drop));
    odo_.erase(odo_.begin(), odo_.begin() + static_cast<long>(drop));
    chunk_boxes_.clear();
  }
}

size_t DrivenPath::first_index(double odometer_from) const {
  auto it = std::upper_bound(odo_.begin(), odo_.end(), odometer_from);
  size_t i = static_cast<size_t>(it - odo_.begin());
  if (i > 0) --i;
  if (points_.size() >= 2 && i + 2 > points_.size()) i = points_.size() - 2;
  return i;
}

bool DrivenPath::driving_frame(double odometer_from, const Polyline& pts, Vec2* point, Vec2* heading) const {
  if (points_.size() < 2 || pts.empty()) return false;
  Vec2 c(0, 0);
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  const size_t first = first_index(odometer_from);
  const size_t segments = points_.size() - 1;
  // Chunk k holds segments [k kChunk, (k + 1) kChunk), i.e. points up to (k + 1) kChunk; it is
  // closed once its last point is not the one that follows the vehicle.
  const size_t closed = points_.size() >= 2 ? (points_.size() - 2) / kChunk : 0;
  while (chunk_boxes_.size() < closed) {
    const size_t a = chunk_boxes_.size() * kChunk;
    chunk_boxes_.push_back(geometry::bounding_box(Polyline(points_.begin() + static_cast<long>(a),
                                                           points_.begin() + static_cast<long>(a + kChunk + 1))));
  }
  // Chunks nearest first (by the distance to their box; the open last chunk has none and goes
  // first), so the nearest segment is found early and most chunks are skipped by their box. Ties
  // go to the earlier segment, as geometry::driving_frame's scan in trail order gives them.
  order_.clear();
  for (size_t k = first / kChunk; k * kChunk < segments; ++k) {
    double bound = 0.0;
    if (k < chunk_boxes_.size()) {
      const Box& b = chunk_boxes_[k];
      const double dx = std::max({b.x0 - c.x(), 0.0, c.x() - b.x1});
      const double dy = std::max({b.y0 - c.y(), 0.0, c.y() - b.y1});
      bound = dx * dx + dy * dy;
    }
    order_.emplace_back(bound, k);
  }
  std::sort(order_.begin(), order_.end());
  double best = std::numeric_limits<double>::infinity();
  size_t best_i = 0;
  for (const auto& [bound, k] : order_) {
    if (bound > best) break;  // this and every later chunk: no segment can be as near
    const size_t end = std::min(segments, (k + 1) * kChunk);
    for (size_t i = std::max(first, k * kChunk); i < end; ++i) {
      if ((points_[i + 1] - points_[i]).squaredNorm() <= 0) continue;
      const Vec2 q = geometry::closest_point_on_segment(c, points_[i], points_[i + 1]);
      const double d = (q - c).squaredNorm();
      if (d < best || (d == best && i < best_i)) {
        best = d;
        best_i = i;
        *point = q;
        *heading = (points_[i + 1] - points_[i]).normalized();
      }
    }
  }
  return std::isfinite(best);
}

void DrivenPath::prune_before(double odometer_value) {
  auto it = std::upper_bound(odo_.begin(), odo_.end(), odometer_value);
  size_t n = static_cast<size_t>(it - odo_.begin());
  if (n > 0) --n;  // keep the point just before, so the slice still covers the value
  if (points_.size() - n < 2) n = points_.size() >= 2 ? points_.size() - 2 : 0;
  if (n < 64) return;  // amortised
  points_.erase(points_.begin(), points_.begin() + static_cast<long>(n));
  odo_.erase(odo_.begin(), odo_.begin() + static_cast<long>(n));
  chunk_boxes_.clear();
}

RoadPoint RoadModel::locate(const Vec2& p) const {
  RoadPoint r;
  const Vec2 q = pose_.to_vehicle(p);
  if (q.x() >= 0.0 || !path_ || path_->points().size() < 2) {
    // Ahead: arc of curvature k tangent to the vehicle heading, centre at (0, 1/k) in the
    // vehicle frame. theta: heading change along the arc to the point's foot.
    const double k = curvature_;
    const double theta = std::atan2(k * q.x(), 1.0 - k * q.y());
    const double dist = std::hypot(k * q.x(), 1.0 - k * q.y());
    r.lateral = std::abs(k) > 1e-9 ? (1.0 - dist) / k : q.y();
    if (std::abs(k) > 1e-9 && 1.0 - k * q.y() < 0) r.lateral = q.y();  // beyond the centre: give up
    const double yaw = pose_.yaw + theta;
    r.tangent = Vec2(std::cos(yaw), std::sin(yaw));
    return r;
  }
  // Behind or beside: nearest trail segment, searched from the newest end back.
  const Polyline& pts = path_->points();
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = pts.size() - 1; i > 0; --i) {
    const Vec2 a = pts[i - 1], b = pts[i];
    if ((b - a).squaredNorm() <= 0) continue;
    const double d2 = (geometry::closest_point_on_segment(p, a, b) - p).squaredNorm();
    if (d2 < best) {
      best = d2;
      r.tangent = (b - a).normalized();
      r.lateral = geometry::cross(r.tangent, p - a);
    }
    // Once the trail is far behind the point, older points cannot be nearer by much.
    if (path_->odometers().back() - path_->odometers()[i - 1] > std::sqrt(best) + 200.0) break;
  }
  return r;
}

}  // namespace roadwork::aggregation
