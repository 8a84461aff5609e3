// Ground-plane shapes of the local world frame -> pixel polylines of the camera.
#pragma once

#include <vector>

#include <roadwork/camera_model.h>
#include <roadwork/messages.h>

namespace roadwork::outputs {

class GroundProjector {
 public:
  // `near_m`: points closer to the camera than this along the optical axis are cut away.
  // Shapes are also cut at twice the image's field of view, where lens distortion stops being
  // meaningful.
  GroundProjector(const CameraModel& camera, const Pose2& vehicle_pose, double near_m = 0.5);

  // A closed ground polygon (world frame, z = 0) as one pixel polygon, clipped to the view
  // volume; empty when nothing of it is in front of the camera.
  Polyline polygon(const Polyline& world) const;
  // An open ground polyline as the pixel pieces that survive clipping.
  std::vector<Polyline> polyline(const Polyline& world) const;
  // One ground point; false when it is outside the view volume.
  bool point(const Vec2& world, Vec2* px) const;

 private:
  Vec3 to_camera(const Vec2& world) const;
  bool inside(const Vec3& pc) const;

  const CameraModel& camera_;
  Pose2 pose_;
  double near_;
  double tan_x_, tan_y_;
};

}  // namespace roadwork::outputs
