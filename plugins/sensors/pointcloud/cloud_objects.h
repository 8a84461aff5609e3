// Point cloud -> the LiDAR-object stream an ECU would deliver: segmentation (PCL), each cluster's
// visible outline, a box, an ECU-style class and ids that stay with an object across scans. The
// rest of the graph cannot tell it from a LUX ECU.
#pragma once

#include <cstdint>

#include <roadwork/messages.h>

#include "cloud_segmentation.h"
#include "cluster_tracker.h"
#include "footprint_contour.h"

namespace roadwork::pointcloud {

struct ObjectParams {
  SegmentParams segment;
  ContourParams contour;
  TrackerParams tracker;
  double min_height_m = 0.2;  // a cluster whose top is lower (kerb stones, road debris) is no object
};

struct ScanStats {
  std::size_t input = 0, kept = 0, voxels = 0, ground = 0, clusters = 0, objects = 0, dropped_nonfinite = 0;
  bool ground_found = false;
  double us_crop = 0, us_voxel = 0, us_ground = 0, us_cluster = 0, us_objects = 0;  // per stage
};

class CloudObjects {
 public:
  explicit CloudObjects(ObjectParams p);
  // One scan; `pose` is the vehicle in the local world frame (identity without odometry) and
  // `dt` the time since the previous scan.
  LidarObjects process(const PointCloud& cloud, const Pose2& pose, double dt, ScanStats* stats = nullptr);

 private:
  ObjectParams p_;
  ClusterTracker tracker_;
};

}  // namespace roadwork::pointcloud
