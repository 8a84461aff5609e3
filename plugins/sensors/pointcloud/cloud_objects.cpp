#include "cloud_objects.h"

#include <roadwork/geometry.h>

#include <algorithm>
#include <chrono>

namespace roadwork::pointcloud {

CloudObjects::CloudObjects(ObjectParams p) : p_(std::move(p)), tracker_(p_.tracker) {
  p_.contour.sensor = p_.segment.sensor.head<2>();
}

LidarObjects CloudObjects::process(const PointCloud& cloud, const Pose2& pose, double dt, ScanStats* stats) {
  Segmentation seg;
  std::size_t dropped = 0;
  segment(cloud.points, p_.segment, &seg, &dropped);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Polyline> outlines;
  std::vector<std::size_t> source;
  std::vector<double> heights;
  outlines.reserve(seg.clusters.size());
  for (std::size_t i = 0; i < seg.clusters.size(); ++i) {
    const auto& c = seg.clusters[i];
    double top = -1e9;  // highest cell (mean height above the ground)
    for (const Vec3& q : c) top = std::max(top, q.z());
    if (top < p_.min_height_m) continue;
    Polyline outline = footprint_contour(c, p_.contour);
    if (outline.empty()) continue;
    outlines.push_back(std::move(outline));
    source.push_back(i);
    heights.push_back(top);
  }
  // Ids follow the clusters' returns, not their outlines: an outline of two points shifts by
  // metres as the visible face of an object changes, its returns do not.
  std::vector<Polyline> footprints(outlines.size());
  for (std::size_t k = 0; k < outlines.size(); ++k) {
    const auto& c = seg.clusters[source[k]];
    const std::size_t n = std::min<std::size_t>(c.size(), 64);
    for (std::size_t i = 0; i < n; ++i) footprints[k].push_back(c[n > 1 ? i * (c.size() - 1) / (n - 1) : 0].head<2>());
  }
  const std::vector<TrackedCluster> ids = tracker_.update(footprints, pose, dt);

  LidarObjects out;
  out.frame_id = cloud.frame_id;
  out.scan_number = cloud.scan_number;
  const double c0 = std::cos(pose.yaw), s0 = std::sin(pose.yaw);
  for (std::size_t k = 0; k < outlines.size(); ++k) {
    LidarObject obj;
    obj.id = ids[k].id;
    obj.height = heights[k];
    obj.age = ids[k].age;
    obj.contour = outlines[k];
    // The box of the whole cluster, not only of the visible outline; its cells stand for its
    // returns (within half a cell) at a fraction of the cost.
    Polyline footprint;
    footprint.reserve(seg.cells[source[k]].size());
    for (const Vec3& q : seg.cells[source[k]]) footprint.push_back(q.head<2>());
    Vec2 center, size;
    double yaw;
    geometry::min_area_box(footprint, &center, &size, &yaw);
    obj.reference = center;
    obj.size = size;
    obj.yaw = yaw;
    const Vec2& v = ids[k].velocity;
    obj.velocity = Vec2(c0 * v.x() + s0 * v.y(), -s0 * v.x() + c0 * v.y());
    obj.classification = ecu_class_by_size(size);
    out.objects.push_back(std::move(obj));
  }
  std::sort(out.objects.begin(), out.objects.end(),
            [](const LidarObject& a, const LidarObject& b) { return a.id < b.id; });
  if (stats) {
    stats->input = seg.input;
    stats->kept = seg.kept;
    stats->voxels = seg.voxels;
    stats->ground = seg.ground_points;
    stats->clusters = seg.clusters.size();
    stats->objects = out.objects.size();
    stats->dropped_nonfinite = dropped;
    stats->ground_found = seg.ground_found;
    stats->us_crop = seg.us_crop;
    stats->us_voxel = seg.us_voxel;
    stats->us_ground = seg.us_ground;
    stats->us_cluster = seg.us_cluster;
    stats->us_objects = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  }
  return out;
}

}  // namespace roadwork::pointcloud
