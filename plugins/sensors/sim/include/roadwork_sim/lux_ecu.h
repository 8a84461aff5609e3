// The LUX ECU as the paper's vehicle has it: six 8-layer scanners ray-cast against the world's
// solids (first hit per beam, so hidden parts stay unseen), ground echoes and echoes below the
// ground filter dropped, the echoes of all scanners fused and clustered into objects (abutting
// barriers and walls become one long object), ordered contour points with noise, and tracking
// that keeps an id while an object stays seen (a few scans of coasting) and gives a new id after
// it was lost. Small low objects (cones) are reported only near: see docs/simulator.md.
#pragma once

#include <cstdint>
#include <vector>

#include <roadwork/messages.h>

#include "roadwork_sim/world.h"

namespace roadwork::sim {

// One echo, for tests and diagnostics. `object` is the simulator id of what was hit: the ECU
// model never looks at it.
struct LidarEcho {
  Vec2 world{0, 0};
  Vec2 vehicle{0, 0};
  double z = 0.0;
  double range = 0.0;  // horizontal distance from the scanner
  int sensor = 0, layer = 0, column = 0;
  std::uint32_t object = 0;
};

class LuxEcu {
 public:
  LuxEcu(const World& world, const EcuParams& params, std::uint64_t seed);

  // One ECU cycle: scan number `n` with the vehicle at `pose`. Scans must come in order.
  LidarObjects scan(std::uint32_t n, const Pose2& pose);

  const EcuParams& params() const { return p_; }
  // Last cycle's echoes that passed the ground filter (before clustering).
  const std::vector<LidarEcho>& echoes() const { return echoes_; }
  // Last cycle's contours before noise, parallel to the reported objects.
  const std::vector<Polyline>& clean_contours() const { return clean_; }

 private:
  struct Hit {
    double t_in, t_out;
    double z0, z1;
    std::uint32_t object;
  };
  struct Cluster {
    std::vector<Vec2> points;  // vehicle frame, deduplicated per beam column
    std::vector<double> ranges;
    int echoes = 0;
    double z_max = 0.0;
  };
  struct Track {
    std::uint32_t id = 0;
    std::vector<Vec2> points_world;  // last seen, subsampled, for association
    Vec2 center_world{0, 0};
    Vec2 velocity_world{0, 0};
    std::uint32_t age = 0;
    int missed = 0;
    double radius = 0.0;
  };

  void cast(const Pose2& pose);
  void cluster(std::vector<Cluster>* out) const;
  struct TrackState {
    std::uint32_t id = 0;
    std::uint32_t age = 0;
    Vec2 velocity_world{0, 0};
  };
  void track(const Pose2& pose, std::vector<Cluster>& clusters, std::vector<TrackState>* state);

  const World& world_;
  EcuParams p_;
  std::uint64_t seed_;
  std::vector<LidarEcho> echoes_;
  std::vector<Polyline> clean_;
  std::vector<Track> tracks_;
  std::uint32_t next_id_ = 1;
  double dt_ = 0.08;
  std::vector<std::vector<Hit>> columns_;
  std::vector<int> near_;
};

// Ordered, simplified contour of a set of points seen from the vehicle origin.
Polyline order_contour(const std::vector<Vec2>& points, double tolerance, int max_points);

}  // namespace roadwork::sim
