// projector.contour: LiDAR objects -> contour boxes in the image and contours in the local world.
#include <memory>
#include <optional>
#include <string>

#include <roadwork/plugin.h>

#include "contour_projection.h"
#include "pose_history.h"

namespace {

using roadwork::CameraInfo;
using roadwork::Context;
using roadwork::Contract;
using roadwork::OpenContext;
using roadwork::Status;
namespace proj = roadwork::projection;

bool same_camera(const CameraInfo& a, const CameraInfo& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx &&
         a.cy == b.cy && a.distortion == b.distortion && a.position == b.position && a.yaw == b.yaw &&
         a.pitch == b.pitch && a.roll == b.roll;
}

class ContourProjectorNode : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<roadwork::LidarObjects>("OBJECTS").trigger().describe("ECU objects with ground contours (vehicle frame)");
    c.input<roadwork::Odometry>("ODOM").trigger().optional_port().describe(
        "vehicle poses, kept as a history to interpolate the pose at the LiDAR and camera times");
    c.input<CameraInfo>("INFO").sample().describe("camera calibration; its packet time is the image time");
    c.output<roadwork::ContourBoxes>("CONTOURS").describe(
        "one packet per OBJECTS packet, stamped with the LiDAR time; every object of the scan");
    c.option_double("assumed_height", 1.60).range(0.1, 5.0).describe(
        "height of the assumed upper contour above the ground (m); paper: 1.3 m panel + 0.3 m light");
    c.option_double("ground_height", 0.0).range(-2.0, 2.0).describe(
        "z of the contour points in the vehicle frame (m)");
    c.option_double("near_plane", 0.3).range(0.01, 10.0).describe(
        "camera depth below which contours are cut, with a point interpolated there (m)");
    c.option_double("box_margin", 0.0).range(0.0, 2.0).describe(
        "widen contour boxes by this at the object's depth on both sides (m): contour noise and low "
        "parts (panel feet) the CNN box includes; 0 = the paper's box");
    c.option_bool("compensate_motion", true).describe(
        "move contours from the LiDAR time to the image time using the odometry history");
    c.option_double("history_s", 2.0).range(0.1, 60.0).describe("odometry history kept (s)");
    c.option_double("max_extrapolation_s", 0.25).range(0.0, 5.0).describe(
        "how far past the newest odometry sample a pose may be extrapolated (s)");
  }

  Status open(OpenContext& ctx) override {
    const auto& o = ctx.options();
    params_.assumed_height = o.get_double("assumed_height");
    params_.ground_height = o.get_double("ground_height");
    params_.near_plane = o.get_double("near_plane");
    params_.box_margin = o.get_double("box_margin");
    compensate_ = o.get_bool("compensate_motion");
    history_ = proj::PoseHistory(o.get_double("history_s"), o.get_double("max_extrapolation_s"));
    return Status::ok();
  }

  Status process(Context& ctx) override {
    if (ctx.fired("ODOM")) {
      const auto* odom = ctx.get<roadwork::Odometry>("ODOM");
      if (!odom) return Status::invalid("packet is not ODOMETRY", "ODOM");
      history_.add(proj::PoseSample{ctx.timestamp(), odom->pose, odom->speed, odom->yaw_rate});
    }
    if (!ctx.fired("OBJECTS")) return Status::ok();
    const auto* scan = ctx.get<roadwork::LidarObjects>("OBJECTS");
    if (!scan) return Status::invalid("packet is not LIDAR_OBJECTS", "OBJECTS");
    const roadwork::Timestamp t_lidar = ctx.timestamp();

    roadwork::Pose2 pose_lidar;
    if (auto p = history_.pose_at(t_lidar)) {
      pose_lidar = *p;
    } else if (!history_.empty()) {
      pose_lidar = history_.latest().pose;
      warn_once(ctx, "no odometry near the LiDAR time; using the latest pose");
    }

    const roadwork::Packet* info_packet = ctx.input("INFO");
    const CameraInfo* info = info_packet ? info_packet->get<CameraInfo>() : nullptr;
    roadwork::Timestamp t_image = 0;
    std::optional<roadwork::Pose2> pose_image;
    if (info) {
      if (info->width <= 0 || info->height <= 0 || info->fx <= 0 || info->fy <= 0)
        return Status::invalid("camera info without a valid image size or focal length", "INFO");
      if (!projector_ || !same_camera(*info, projector_->camera().info()))
        projector_ = std::make_unique<proj::ContourProjector>(*info, params_);
      t_image = info_packet->timestamp();
      if (compensate_ && !history_.empty()) {
        pose_image = history_.pose_at(t_image);
        if (!pose_image) warn_once(ctx, "no odometry near the image time; contours not motion compensated");
      }
    }
    ctx.emit("CONTOURS", t_lidar,
             proj::project_scan(*scan, pose_lidar, pose_image, info ? projector_.get() : nullptr, t_image));
    return Status::ok();
  }

 private:
  void warn_once(Context& ctx, const std::string& msg) {
    if (warned_) return;
    warned_ = true;
    ctx.log(roadwork::LogLevel::kWarning, msg);
  }

  proj::ProjectionParams params_;
  bool compensate_ = true;
  bool warned_ = false;
  proj::PoseHistory history_;
  std::unique_ptr<proj::ContourProjector> projector_;
};

}  // namespace

ROADWORK_PLUGIN("roadwork_projectors", "1.0.0",
                roadwork::node_type<ContourProjectorNode>(
                    "projector.contour", roadwork::kind::kProjector,
                    "Projects LiDAR contours into the camera image as contour boxes (assumed height)"))
