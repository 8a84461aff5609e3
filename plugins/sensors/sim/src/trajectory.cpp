#include "roadwork_sim/trajectory.h"

#include <algorithm>
#include <cmath>

namespace roadwork::sim {

Trajectory::Trajectory(const Route& route) : route_(&route) {
  // Break the drive wherever the profile has a knot or a lap ends; v is linear in between.
  const double lap = route.lane_path.length();
  double q = 0.0, t = 0.0;
  while (q < route.distance - 1e-9) {
    const double u = route.station(q);
    double next_u = route.loop ? lap : 1e18;
    for (const auto& k : route.speed)
      if (k.first > u + 1e-9) { next_u = std::min(next_u, k.first); break; }
    double q1 = std::min(route.distance, q + (next_u - u));
    if (q1 <= q + 1e-9) q1 = std::min(route.distance, q + 1.0);
    Piece p;
    p.q0 = q;
    p.q1 = q1;
    p.v0 = speed_at_station(u);
    p.v1 = speed_at_station(u + (q1 - q));  // unwrapped: the lap's end keeps the last knot's speed
    const double dq = q1 - q;
    p.t0 = t;
    p.t1 = std::abs(p.v1 - p.v0) < 1e-9 ? t + dq / p.v0 : t + dq * std::log(p.v1 / p.v0) / (p.v1 - p.v0);
    pieces_.push_back(p);
    q = q1;
    t = p.t1;
  }
  duration_ = t;
}

double Trajectory::speed_at_station(double u) const {
  const auto& k = route_->speed;
  if (k.empty()) return 1.0;
  if (u <= k.front().first) return k.front().second;
  if (u >= k.back().first) return k.back().second;
  for (size_t i = 0; i + 1 < k.size(); ++i)
    if (u <= k[i + 1].first) {
      const double f = (u - k[i].first) / (k[i + 1].first - k[i].first);
      return k[i].second + f * (k[i + 1].second - k[i].second);
    }
  return k.back().second;
}

double Trajectory::distance_at(double t, double* v) const {
  if (pieces_.empty()) { *v = 0.0; return 0.0; }
  if (t <= 0.0) { *v = pieces_.front().v0; return 0.0; }
  if (t >= duration_) { *v = pieces_.back().v1; return route_->distance; }
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t, [](double x, const Piece& p) { return x < p.t1; });
  if (it == pieces_.end()) it = pieces_.end() - 1;
  const Piece& p = *it;
  const double tau = t - p.t0;
  if (std::abs(p.v1 - p.v0) < 1e-9) {
    *v = p.v0;
    return p.q0 + p.v0 * tau;
  }
  const double a = (p.v1 - p.v0) / (p.q1 - p.q0);  // dv/dq: v(tau) = v0 exp(a tau)
  *v = p.v0 * std::exp(a * tau);
  return std::min(p.q1, p.q0 + (*v - p.v0) / a);
}

EgoState Trajectory::at(double t) const {
  EgoState s;
  s.t = t;
  s.distance = distance_at(t, &s.speed);
  const double u = route_->station(s.distance);
  s.pose = route_->lane_path.pose(u);
  s.yaw_rate = route_->lane_path.curvature(u) * s.speed;
  return s;
}

double Trajectory::time_at(double q) const {
  if (q <= 0) return 0.0;
  for (const auto& p : pieces_) {
    if (q > p.q1) continue;
    const double dq = q - p.q0;
    if (std::abs(p.v1 - p.v0) < 1e-9) return p.t0 + dq / p.v0;
    const double a = (p.v1 - p.v0) / (p.q1 - p.q0);
    return p.t0 + std::log((p.v0 + a * dq) / p.v0) / a;
  }
  return duration_;
}

}  // namespace roadwork::sim
