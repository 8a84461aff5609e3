// pointcloud.objects: a point-cloud LiDAR's scans -> LiDAR objects with ECU-style ids, classes
// and ordered contours, so a car without an ECU feeds the same fusion graph (docs/lidar.md).
#include <roadwork/plugin.h>

#include <string>

#include "cloud_objects.h"
#include "pose_history.h"

namespace {

using roadwork::Context;
using roadwork::Contract;
using roadwork::OpenContext;
using roadwork::Status;
namespace pc = roadwork::pointcloud;

class PointCloudObjects : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<roadwork::PointCloud>("CLOUD").sync().describe("one revolution per packet, vehicle frame");
    c.input<roadwork::Odometry>("ODOM").sample().optional_port().describe(
        "vehicle pose: ids follow objects across scans in the world frame; unconnected, the car is "
        "taken to stand still");
    c.output<roadwork::LidarObjects>("OBJECTS").describe("objects with stable ids, classes and ordered contours");
    const pc::ObjectParams d;
    c.option_doubles("sensor_position", {d.segment.sensor.x(), d.segment.sensor.y(), d.segment.sensor.z()})
        .describe("LiDAR position in the vehicle frame (m): ranges and outlines are seen from there");
    c.option_double("max_range_m", d.segment.max_range_m).range(1.0, 500.0).describe(
        "points farther from the sensor (horizontally) are ignored");
    c.option_doubles("z_band_m", {d.segment.min_z_m, d.segment.max_z_m}).describe(
        "vehicle-frame z kept before the ground is fitted: min, max (m); widen it on slopes, where the "
        "ground lies off z = 0");
    c.option_double("max_height_m", d.segment.max_height_m).range(0.1, 20.0).describe(
        "returns higher above the fitted ground are left out: tree canopies, signs, gantries");
    c.option_double("voxel_m", d.segment.voxel_m).range(0.0, 2.0).describe("voxel grid leaf (m); 0: no voxel filter");
    c.option_double("ground_threshold_m", d.segment.ground_threshold_m).range(0.0, 2.0).describe(
        "points this close to the fitted ground plane (or below it) are ground");
    c.option_double("ground_max_tilt_deg", d.segment.ground_max_tilt_deg).range(0.0, 45.0).describe(
        "the ground plane's normal may lean this far from vertical");
    c.option_double("cluster_tolerance_m", d.segment.cluster_tolerance_m).range(0.01, 10.0).describe(
        "Euclidean clustering: points closer than this belong to one object");
    c.option_int("min_cluster_points", d.segment.min_cluster_points).range(1, 1000000).describe(
        "smaller clusters are dropped");
    c.option_double("min_height_m", d.min_height_m).range(0.0, 10.0).describe(
        "a cluster whose top is lower above the ground is no object (kerbs, debris)");
    c.option_double("contour_bin_deg", d.contour.bin_deg).range(0.01, 10.0).describe(
        "azimuth bin of the outline: one point per bin, at the median range of the bin's front face");
    c.option_double("azimuth_step_deg", d.contour.azimuth_step_deg).range(0.0, 10.0).describe(
        "the sensor's horizontal step: an outline's ends are widened by half of it; 0: not widened");
    c.option_double("contour_tolerance_m", d.contour.tolerance_m).range(0.0, 5.0).describe(
        "outline simplification tolerance (m)");
    c.option_int("max_contour_points", d.contour.max_points).range(2, 4096).describe(
        "the tolerance grows until an outline has at most this many points");
    c.option_double("track_gate_m", d.tracker.gate_m).range(0.0, 20.0).describe(
        "a cluster continues an object when a point of it lies this close to the object's last outline");
    c.option_int("coast_scans", d.tracker.coast_scans).range(0, 1000).describe("scans an unseen object keeps its id");
    c.queue(4, roadwork::DropPolicy::kDropOldest);
  }

  Status open(OpenContext& ctx) override {
    const roadwork::Options& o = ctx.options();
    pc::ObjectParams p;
    const auto s = o.get_doubles("sensor_position");
    if (s.size() != 3) return Status::invalid("sensor_position needs x, y, z (3 numbers), got " + std::to_string(s.size()));
    p.segment.sensor = roadwork::Vec3(s[0], s[1], s[2]);
    const auto z = o.get_doubles("z_band_m");
    if (z.size() != 2 || !(z[0] < z[1]))
      return Status::invalid("z_band_m needs min < max (2 numbers)");
    p.segment.min_z_m = z[0];
    p.segment.max_z_m = z[1];
    p.segment.max_height_m = o.get_double("max_height_m");
    p.segment.max_range_m = o.get_double("max_range_m");
    p.segment.voxel_m = o.get_double("voxel_m");
    p.segment.ground_threshold_m = o.get_double("ground_threshold_m");
    p.segment.ground_max_tilt_deg = o.get_double("ground_max_tilt_deg");
    p.segment.cluster_tolerance_m = o.get_double("cluster_tolerance_m");
    p.segment.min_cluster_points = static_cast<int>(o.get_int("min_cluster_points"));
    if (p.segment.voxel_m > p.segment.cluster_tolerance_m)
      return Status::invalid("voxel_m (" + std::to_string(p.segment.voxel_m) + ") must not exceed cluster_tolerance_m (" +
                             std::to_string(p.segment.cluster_tolerance_m) + "): neighbouring voxels would never join");
    if (p.segment.voxel_m > 0) {
      // PCL's voxel grid indexes its cells with 32-bit ints, and its layout holds one per cell.
      const double side = 2.0 * p.segment.max_range_m / p.segment.voxel_m;
      if (side * side > 2.5e8)
        return Status::invalid("voxel_m " + std::to_string(p.segment.voxel_m) + " over max_range_m " +
                               std::to_string(p.segment.max_range_m) + " needs " + std::to_string(side * side) +
                               " grid cells (at most 2.5e8): raise voxel_m or lower max_range_m");
    }
    p.min_height_m = o.get_double("min_height_m");
    p.contour.bin_deg = o.get_double("contour_bin_deg");
    p.contour.azimuth_step_deg = o.get_double("azimuth_step_deg");
    p.contour.tolerance_m = o.get_double("contour_tolerance_m");
    p.contour.max_points = static_cast<int>(o.get_int("max_contour_points"));
    p.tracker.gate_m = o.get_double("track_gate_m");
    p.tracker.coast_scans = static_cast<int>(o.get_int("coast_scans"));
    objects_ = std::make_unique<pc::CloudObjects>(p);
    return Status::ok();
  }

  Status process(Context& ctx) override {
    const auto* cloud = ctx.get<roadwork::PointCloud>("CLOUD");
    if (!cloud) return Status::precondition("no POINT_CLOUD packet at this time", "CLOUD");
    roadwork::Pose2 pose;
    if (const roadwork::Packet* p = ctx.input("ODOM")) {
      if (const auto* odom = p->get<roadwork::Odometry>()) {
        // Carried to the scan's time on speed and yaw rate: odometry comes at its own rate, and
        // 20 ms at 100 km/h is half a metre of association error.
        pose = roadwork::projection::propagate(odom->pose, odom->speed, odom->yaw_rate,
                                               roadwork::to_seconds(ctx.timestamp() - p->timestamp()));
      }
    }
    const double dt = scans_ ? roadwork::to_seconds(ctx.timestamp() - last_) : 0.0;
    last_ = ctx.timestamp();
    ++scans_;
    pc::ScanStats st;
    roadwork::LidarObjects out = objects_->process(*cloud, pose, dt, &st);
    nonfinite_ += st.dropped_nonfinite;
    if (!st.ground_found && st.kept > 0) ++no_ground_;
    if (cloud->points.empty()) ++empty_;
    ctx.emit("OBJECTS", ctx.timestamp(), std::move(out));
    return Status::ok();
  }

  Status close(Context& ctx) override {
    std::string line = std::to_string(scans_) + " scans";
    if (empty_) line += ", " + std::to_string(empty_) + " empty";
    if (no_ground_) line += ", " + std::to_string(no_ground_) + " without a ground plane (heights taken from z)";
    if (nonfinite_) line += ", " + std::to_string(nonfinite_) + " non-finite points dropped";
    ctx.log(empty_ || no_ground_ || nonfinite_ ? roadwork::LogLevel::kWarning : roadwork::LogLevel::kInfo, line);
    return Status::ok();
  }

 private:
  std::unique_ptr<pc::CloudObjects> objects_;
  roadwork::Timestamp last_ = 0;
  std::uint64_t scans_ = 0, empty_ = 0, no_ground_ = 0, nonfinite_ = 0;
};

}  // namespace

ROADWORK_PLUGIN("roadwork_pointcloud", "1.0.0",
                roadwork::node_type<PointCloudObjects>(
                    "pointcloud.objects", roadwork::kind::kSensor,
                    "Point-cloud LiDAR -> LiDAR objects on PCL: voxel grid, ground plane, Euclidean clusters, "
                    "ordered outlines, stable ids"))
