// A bounded, time-ordered history of odometry poses with interpolation and short extrapolation.
// The projector needs the vehicle pose at the LiDAR time (to place contours in the local world)
// and at the camera time (to move contours into the image's vehicle frame).
#pragma once

#include <deque>
#include <optional>

#include <roadwork/messages.h>
#include <roadwork/packet.h>

namespace roadwork::projection {

struct PoseSample {
  Timestamp t = 0;
  Pose2 pose;
  double speed = 0.0;     // m/s
  double yaw_rate = 0.0;  // rad/s
};

class PoseHistory {
 public:
  // `keep_s`: samples older than the newest minus this are dropped.
  // `max_extrapolation_s`: how far before the first / after the last sample pose_at() answers.
  explicit PoseHistory(double keep_s = 2.0, double max_extrapolation_s = 0.25)
      : keep_(from_seconds(keep_s)), max_extrapolation_(from_seconds(max_extrapolation_s)) {}

  // Samples must arrive in non-decreasing time; an older one is ignored.
  void add(const PoseSample& s);
  bool empty() const { return samples_.empty(); }
  size_t size() const { return samples_.size(); }
  const PoseSample& latest() const { return samples_.back(); }

  // Pose at time t: interpolated between samples, extrapolated with constant speed and yaw rate
  // outside them (up to max_extrapolation_s); empty when there is no sample or t is too far out.
  std::optional<Pose2> pose_at(Timestamp t) const;

 private:
  std::deque<PoseSample> samples_;
  Timestamp keep_;
  Timestamp max_extrapolation_;
};

// Constant-turn-rate motion of `pose` over dt seconds (negative dt goes back in time).
Pose2 propagate(const Pose2& pose, double speed, double yaw_rate, double dt);

// Angle difference b - a wrapped to (-pi, pi].
double angle_diff(double a, double b);

}  // namespace roadwork::projection
