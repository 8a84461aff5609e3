#include "pose_history.h"

#include <algorithm>
#include <cmath>

namespace roadwork::projection {

double angle_diff(double a, double b) {
  double d = std::fmod(b - a, 2.0 * M_PI);
  if (d <= -M_PI) d += 2.0 * M_PI;
  if (d > M_PI) d -= 2.0 * M_PI;
  return d;
}

Pose2 propagate(const Pose2& pose, double speed, double yaw_rate, double dt) {
  Pose2 out = pose;
  const double dyaw = yaw_rate * dt;
  if (std::abs(dyaw) < 1e-9) {
    out.x += speed * dt * std::cos(pose.yaw);
    out.y += speed * dt * std::sin(pose.yaw);
  } else {
    // Exact arc of radius speed / yaw_rate.
    const double r = speed / yaw_rate;
    out.x += r * (std::sin(pose.yaw + dyaw) - std::sin(pose.yaw));
    out.y += r * (-std::cos(pose.yaw + dyaw) + std::cos(pose.yaw));
  }
  out.yaw = pose.yaw + dyaw;
  return out;
}

void PoseHistory::add(const PoseSample& s) {
  if (!samples_.empty() && s.t < samples_.back().t) return;
  if (!samples_.empty() && s.t == samples_.back().t) {
    samples_.back() = s;
  } else {
    samples_.push_back(s);
  }
  while (samples_.size() > 2 && samples_.front().t < s.t - keep_) samples_.pop_front();
}

std::optional<Pose2> PoseHistory::pose_at(Timestamp t) const {
  if (samples_.empty()) return std::nullopt;
  const PoseSample& first = samples_.front();
  const PoseSample& last = samples_.back();
  if (t >= last.t) {
    if (t - last.t > max_extrapolation_) return std::nullopt;
    return propagate(last.pose, last.speed, last.yaw_rate, to_seconds(t - last.t));
  }
  if (t <= first.t) {
    if (first.t - t > max_extrapolation_) return std::nullopt;
    return propagate(first.pose, first.speed, first.yaw_rate, -to_seconds(first.t - t));
  }
  // First sample with time > t; its predecessor has time <= t.
  auto hi = std::upper_bound(samples_.begin(), samples_.end(), t,
                             [](Timestamp v, const PoseSample& s) { return v < s.t; });
  auto lo = hi - 1;
  const double span = static_cast<double>(hi->t - lo->t);
  const double a = span > 0 ? static_cast<double>(t - lo->t) / span : 0.0;
  Pose2 p;
  p.x = lo->pose.x + a * (hi->pose.x - lo->pose.x);
  p.y = lo->pose.y + a * (hi->pose.y - lo->pose.y);
  p.yaw = lo->pose.yaw + a * angle_diff(lo->pose.yaw, hi->pose.yaw);
  return p;
}

}  // namespace roadwork::projection
