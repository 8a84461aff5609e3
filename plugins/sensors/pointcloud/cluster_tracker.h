// Stable ids for clusters across scans, as an ECU keeps them: clusters are associated with last
// scan's objects in the local world frame (the odometry pose removes the car's own motion), an
// object keeps its id while it is seen and for a few scans of coasting, and a lost one comes back
// with a new id. When an object splits or two merge, the id stays with the larger shared part.
#pragma once

#include <cstdint>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::pointcloud {

struct TrackerParams {
  double gate_m = 0.8;   // a cluster continues an object when some point of it lies this close
  int coast_scans = 3;   // scans an unseen object keeps its id
};

struct TrackedCluster {
  std::uint32_t id = 0;
  std::uint32_t age = 0;     // scans since first seen
  Vec2 velocity{0, 0};       // local world frame (m/s)
};

class ClusterTracker {
 public:
  explicit ClusterTracker(TrackerParams p = {}) : p_(p) {}
  // Footprints (points of each cluster, a few dozen suffice) in the vehicle frame; `pose` is the
  // vehicle in the local world frame at the scan,
  // `dt` the time since the previous scan. One entry per footprint, in the same order.
  std::vector<TrackedCluster> update(const std::vector<Polyline>& footprints, const Pose2& pose, double dt);
  std::size_t tracks() const { return tracks_.size(); }

 private:
  struct Track {
    std::uint32_t id = 0;
    std::uint32_t age = 0;
    int missed = 0;
    std::vector<Vec2> points;  // world frame, subsampled
    Vec2 center{0, 0};
    double radius = 0.0;
    Vec2 velocity{0, 0};
  };
  TrackerParams p_;
  std::vector<Track> tracks_;
  std::uint32_t next_id_ = 1;
};

}  // namespace roadwork::pointcloud
