// Ego motion along the route: the speed profile (piecewise linear in station) integrated exactly,
// so time <-> distance is analytic and the same at every rate the sensors sample it.
#pragma once

#include <vector>

#include <roadwork/messages.h>
#include <roadwork/packet.h>

#include "roadwork_sim/world.h"

namespace roadwork::sim {

struct EgoState {
  double t = 0.0;         // s since the start of the drive
  double distance = 0.0;  // m driven
  Pose2 pose;             // rear-axle pose, local frame
  double speed = 0.0;     // m/s
  double yaw_rate = 0.0;  // rad/s
};

class Trajectory {
 public:
  explicit Trajectory(const Route& route);

  double duration() const { return duration_; }
  double distance() const { return route_->distance; }
  EgoState at(double t) const;
  EgoState at(Timestamp t) const { return at(to_seconds(t)); }
  // Time at which `q` metres have been driven.
  double time_at(double q) const;

 private:
  struct Piece {
    double q0, q1, v0, v1, t0, t1;
  };
  double speed_at_station(double u) const;
  double distance_at(double t, double* v) const;

  const Route* route_;
  std::vector<Piece> pieces_;
  double duration_ = 0.0;
};

}  // namespace roadwork::sim
