// The outline of a cluster as an ECU reports it: the side the sensor sees, as ordered points in
// the vehicle frame. Per azimuth bin the cluster's front surface (points within `front_depth_m`
// of the nearest) gives one point at its median range, which averages the range noise of every
// beam that hit that face. The two ends sit at the outermost returns' bearings, widened by half
// the sensor's azimuth step (the object's edge lies, on average, that far beyond the last beam
// that hit it). The chain is then simplified.
#pragma once

#include <vector>

#include <roadwork/messages.h>

namespace roadwork::pointcloud {

struct ContourParams {
  double bin_deg = 0.4;          // azimuth bin (about twice a spinning sensor's step)
  double azimuth_step_deg = 0.2; // the sensor's horizontal step; 0: ends not widened
  double front_depth_m = 0.3;    // points this far behind a bin's nearest still count as its face
  double tolerance_m = 0.05;     // simplification: no dropped point lies farther from the outline
  int max_points = 64;           // the tolerance grows until the outline has at most this many
  Vec2 sensor{1.2, 0.0};         // where the outline is seen from (vehicle frame)
};

Polyline footprint_contour(const std::vector<Vec3>& cluster, const ContourParams& p);

}  // namespace roadwork::pointcloud
