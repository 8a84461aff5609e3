// A spinning point-cloud LiDAR (the kind most cars carry instead of an ECU): `beams` lasers at
// fixed elevations, swept through 360 degrees in azimuth steps, ray-cast against the same solids
// the LUX model sees, plus the flat ground. Returns carry range noise along the beam; beams that
// hit nothing within range give no point. Every column is cast at the pose of the scan's start
// (no motion distortion), and the sensor does not see the ego car.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <roadwork/messages.h>

#include "roadwork_sim/world.h"

namespace roadwork::sim {

struct SpinningLidarParams {
  std::vector<double> elevations_deg;  // one per beam, lowest first (ring 0)
  double azimuth_step_deg = 0.2;
  double range_m = 120.0;              // slant range limit
  double range_noise_m = 0.03;         // SD along the beam
  double rate_hz = 10.0;
  Vec3 position{1.2, 0.0, 1.9};        // vehicle frame: on the roof above the front seats
  double yaw_deg = 0.0;                // azimuth 0 = vehicle forward

  // "64": 64 beams evenly from -24.8 to +2 degrees (HDL-64-like); "128": 128 beams from -25 to
  // +15 degrees with a 0.1-degree band around the horizon (the paper's reference unit's vertical
  // step). Unknown names: false.
  static bool preset(const std::string& name, SpinningLidarParams* out);
};

class SpinningLidar {
 public:
  SpinningLidar(const World& world, SpinningLidarParams params, std::uint64_t seed);

  // Scan `n` with the vehicle at `pose`. Points in the vehicle frame, ring and column order.
  PointCloud scan(std::uint32_t n, const Pose2& pose);

  const SpinningLidarParams& params() const { return p_; }
  // Simulator object id per point of the last scan (0: ground), for tests.
  const std::vector<std::uint32_t>& point_objects() const { return objects_; }

 private:
  struct Hit {
    double t_in, t_out, z0, z1;
    std::uint32_t object;
  };
  const World& world_;
  SpinningLidarParams p_;
  std::uint64_t seed_;
  std::vector<double> tan_el_;
  std::vector<std::vector<Hit>> columns_;
  std::vector<int> near_;
  std::vector<std::uint32_t> objects_;
};

}  // namespace roadwork::sim
