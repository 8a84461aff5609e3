// The PCL half of turning a point cloud into objects: crop, ground plane removal (RANSAC), a voxel
// grid one cell high and Euclidean clustering in the plane. The only file of the project that
// includes PCL.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::pointcloud {

struct SegmentParams {
  double max_range_m = 60.0;     // horizontal distance from the sensor; farther points are dropped
  double min_z_m = -2.0;         // vehicle-frame band kept before the ground is known; on a
  double max_z_m = 2.2;          // slope widen it (the ground there lies off z = 0)
  double max_height_m = 2.2;     // above the fitted ground: tree canopies, signs, gantries are
                                 // higher (a panel with its light is 1.6 m)
  double voxel_m = 0.10;         // grid cell in the plane; 0: no voxel filter
  double ground_threshold_m = 0.15;  // points this close to the fitted ground plane are ground
  double ground_max_tilt_deg = 10.0; // the plane's normal may lean this far from vertical
  int ground_iterations = 100;   // RANSAC iterations
  double cluster_tolerance_m = 0.5;  // Euclidean clustering: neighbours closer than this join
  int min_cluster_points = 3;    // grid cells (points without the voxel filter)
  int max_cluster_points = 200000;
  Vec3 sensor{1.2, 0.0, 1.9};    // sensor position in the vehicle frame (range measured from it)
};

struct Segmentation {
  // The returns of each object candidate: x, y in the vehicle frame, z the height above the
  // ground plane.
  std::vector<std::vector<Vec3>> clusters;
  std::vector<std::vector<Vec3>> cells;  // the same clusters as grid cells (centroids): boxes, fast
  Eigen::Vector4d ground{0, 0, 1, 0};       // plane a x + b y + c z + d = 0 (c > 0)
  bool ground_found = false;
  std::size_t input = 0, kept = 0, ground_points = 0, voxels = 0;  // voxels: cells above the ground
  // Time per stage (microseconds), for benchmarks and tuning.
  double us_crop = 0, us_voxel = 0, us_ground = 0, us_cluster = 0;
};

// Bad clouds (NaN or infinite coordinates) have those points dropped and counted in `dropped`.
void segment(const std::vector<CloudPoint>& points, const SegmentParams& p, Segmentation* out,
             std::size_t* dropped);

// Douglas-Peucker-style simplification of an open polyline (PCL's approximatePolygon2D).
Polyline simplify_polyline(const Polyline& line, double tolerance);

}  // namespace roadwork::pointcloud
