// A hand-built drive for aggregator tests: static objects in the local world, an ego route, and
// the TRACKED_OBJECTS a tracker would report frame by frame (objects in LiDAR range, confirmed
// once the vehicle is close enough, detected while ahead in view), with optional contour noise.
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::testdrive {

struct WorldObject {
  std::uint32_t id = 0;
  int class_id = kPanelPassLeft;
  Polyline contour;              // what the ECU reports, local world frame
  double confirm_range = 40.0;   // confirmed once it is this close ahead (m)
  double lidar_behind = 15.0;    // the LiDAR keeps it until this far behind (m)
  std::uint32_t id_after = 0;    // if set, the ECU re-identifies it under this id ...
  double id_switch_s = 1e9;      // ... from this route position on (m)
};

// Routes: pose at arc length s.
inline Pose2 straight_route(double s) { return Pose2{s, 0.0, 0.0}; }

// Straight for `straight` m, a left arc of radius r turning by `angle` rad, then straight again.
inline std::function<Pose2(double)> bend_route(double straight, double r, double angle = M_PI / 2) {
  return [=](double s) {
    if (s <= straight) return Pose2{s, 0.0, 0.0};
    const double a = std::min((s - straight) / r, angle);
    Pose2 p{straight + r * std::sin(a), r * (1.0 - std::cos(a)), a};
    const double rest = s - straight - r * a;
    if (rest > 0) {
      p.x += rest * std::cos(angle);
      p.y += rest * std::sin(angle);
    }
    return p;
  };
}

class SyntheticDrive {
 public:
  explicit SyntheticDrive(std::function<Pose2(double)> route = straight_route, double noise_m = 0.0,
                          std::uint32_t seed = 1)
      : route_(std::move(route)), noise_(noise_m), rng_(seed) {}

  void add(WorldObject o) { objects_.push_back(std::move(o)); }
  std::vector<WorldObject>& objects() { return objects_; }

  // A panel: a 0.3 m board across the driving direction at (x, y).
  static Polyline board(double x, double y) { return {Vec2(x, y + 0.15), Vec2(x, y - 0.15)}; }
  // A barrier element along the driving direction from x0 to x1 at y.
  static Polyline row(double x0, double x1, double y) { return {Vec2(x0, y), Vec2(0.5 * (x0 + x1), y), Vec2(x1, y)}; }

  // The tracker's report with the vehicle at route position s, time t.
  TrackedObjects frame(double s, double speed, double yaw_rate = 0.0) {
    TrackedObjects out;
    out.vehicle_pose = route_(s);
    out.speed = speed;
    out.threshold = 3;
    std::normal_distribution<double> n(0.0, noise_);
    for (const WorldObject& w : objects_) {
      double ahead = 1e9;
      for (const Vec2& p : w.contour) ahead = std::min(ahead, out.vehicle_pose.to_vehicle(p).x());
      double behind = -1e9;
      for (const Vec2& p : w.contour) behind = std::max(behind, out.vehicle_pose.to_vehicle(p).x());
      if (ahead > 60.0 || behind < -w.lidar_behind) continue;
      TrackedObject o;
      o.lidar_id = (w.id_after != 0 && s >= w.id_switch_s) ? w.id_after : w.id;
      o.class_id = w.class_id;
      o.detected_now = ahead > 2.0 && ahead < 50.0;
      if (ahead < w.confirm_range) confirmed_.insert(o.lidar_id);
      o.confirmed = confirmed_.count(o.lidar_id) != 0;
      o.detections = o.confirmed ? 5 : 1;
      for (const Vec2& p : w.contour)
        o.contour_world.push_back(noise_ > 0 ? Vec2(p.x() + n(rng_), p.y() + n(rng_)) : p);
      out.objects.push_back(std::move(o));
    }
    return out;
  }

  Pose2 pose(double s) const { return route_(s); }

 private:
  struct IdSet {
    std::vector<std::uint32_t> v;
    void insert(std::uint32_t x) {
      for (auto y : v)
        if (y == x) return;
      v.push_back(x);
    }
    size_t count(std::uint32_t x) const {
      for (auto y : v)
        if (y == x) return 1;
      return 0;
    }
  };
  std::function<Pose2(double)> route_;
  double noise_;
  std::mt19937 rng_;
  std::vector<WorldObject> objects_;
  IdSet confirmed_;
};

}  // namespace roadwork::testdrive
