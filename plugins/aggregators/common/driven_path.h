// The ego path: a bounded trail of vehicle positions with their odometer readings, and a local
// road frame (direction, lateral offset) that follows the trail behind the vehicle and a
// constant-curvature arc ahead of it.
#pragma once

#include <utility>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::aggregation {

class DrivenPath {
 public:
  // `spacing`: a new trail point after this many metres; `max_points`: hard bound on memory.
  explicit DrivenPath(double spacing = 0.5, size_t max_points = 8192)
      : spacing_(spacing), max_points_(max_points) {}

  // A vehicle pose; the odometer advances by the distance to the previous pose.
  void add(const Pose2& pose);
  double odometer() const { return odometer_; }
  const Pose2& pose() const { return pose_; }
  bool has_pose() const { return has_pose_; }
  // Trail points (oldest first) and their odometer readings. The last point is the latest pose.
  const Polyline& points() const { return points_; }
  const std::vector<double>& odometers() const { return odo_; }
  // geometry::driving_frame on the trail from the point at or just before `odometer_from` on,
  // with the same answer, but without copying the trail and visiting only the stretches of it
  // (kChunk segments each, with their bounding boxes) that can hold the nearest segment: the
  // cost of a site's frame stays flat as the site and its trail grow.
  bool driving_frame(double odometer_from, const Polyline& pts, Vec2* point, Vec2* heading) const;
  // Drops trail points older than `odometer_value` (at least two points stay).
  void prune_before(double odometer_value);

 private:
  double spacing_;
  size_t max_points_;
  Polyline points_;
  std::vector<double> odo_;
  Pose2 pose_;
  bool has_pose_ = false;
  double odometer_ = 0.0;
  static constexpr size_t kChunk = 32;
  mutable std::vector<Box> chunk_boxes_;  // boxes of the closed chunks (points fixed), from the front
  mutable std::vector<std::pair<double, size_t>> order_;  // scratch: chunks by distance
  size_t first_index(double odometer_from) const;
};

// Where a point lies relative to the road: the road's unit direction there, and the point's
// signed lateral offset from the driven line (positive to the left of the driving direction).
struct RoadPoint {
  Vec2 tangent{1, 0};
  double lateral = 0.0;
};

// Road frame for one firing: the trail for what is behind or beside the vehicle, an arc of the
// current curvature (yaw rate / speed) for what is ahead.
class RoadModel {
 public:
  void set(const DrivenPath* path, const Pose2& pose, double curvature) {
    path_ = path;
    pose_ = pose;
    curvature_ = curvature;
  }
  double curvature() const { return curvature_; }
  RoadPoint locate(const Vec2& p) const;

 private:
  const DrivenPath* path_ = nullptr;
  Pose2 pose_;
  double curvature_ = 0.0;
};

}  // namespace roadwork::aggregation
