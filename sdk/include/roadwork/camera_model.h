// Pinhole camera with Brown-Conrady distortion, mounted in the vehicle frame (CameraInfo).
// One implementation for everyone who projects: the simulator's renderer, contour projection,
// annotated output.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <optional>

#include "roadwork/messages.h"

namespace roadwork {

class CameraModel {
 public:
  CameraModel() = default;
  explicit CameraModel(const CameraInfo& info) : info_(info) {
    // Base rotation: camera z (optical axis) = vehicle x, camera x (right) = vehicle -y,
    // camera y (down) = vehicle -z. The mount rotates that: yaw about vehicle z (left positive),
    // pitch about vehicle y (positive tilts the axis down), roll about the optical axis.
    Eigen::Matrix3d base;
    base << 0, 0, 1,   //
        -1, 0, 0,      //
        0, -1, 0;
    const Eigen::Matrix3d mount = (Eigen::AngleAxisd(info.yaw, Vec3::UnitZ()) *
                                   Eigen::AngleAxisd(info.pitch, Vec3::UnitY()))
                                      .toRotationMatrix();
    vehicle_from_camera_ = mount * base * Eigen::AngleAxisd(info.roll, Vec3::UnitZ()).toRotationMatrix();
    camera_from_vehicle_ = vehicle_from_camera_.transpose();
  }

  const CameraInfo& info() const { return info_; }
  int width() const { return info_.width; }
  int height() const { return info_.height; }

  // Vehicle frame -> camera frame.
  Vec3 to_camera(const Vec3& p_vehicle) const { return camera_from_vehicle_ * (p_vehicle - info_.position); }
  // Camera frame -> vehicle frame.
  Vec3 to_vehicle(const Vec3& p_camera) const { return vehicle_from_camera_ * p_camera + info_.position; }
  Vec3 camera_position() const { return info_.position; }
  // Direction of the optical axis in the vehicle frame.
  Vec3 optical_axis() const { return vehicle_from_camera_.col(2); }

  // Camera-frame point -> pixel (with distortion). Caller ensures z > 0.
  Vec2 project_camera(const Vec3& pc) const {
    const double x = pc.x() / pc.z(), y = pc.y() / pc.z();
    double xd = x, yd = y;
    distort(x, y, &xd, &yd);
    return Vec2(info_.fx * xd + info_.cx, info_.fy * yd + info_.cy);
  }

  // Vehicle-frame point -> pixel; empty when the point is behind the near plane.
  std::optional<Vec2> project(const Vec3& p_vehicle, double near = 0.1) const {
    const Vec3 pc = to_camera(p_vehicle);
    if (pc.z() < near) return std::nullopt;
    return project_camera(pc);
  }

  bool in_image(const Vec2& px) const {
    return px.x() >= 0 && px.y() >= 0 && px.x() < info_.width && px.y() < info_.height;
  }

  // Pixel -> unit ray in the camera frame (undistorted iteratively).
  Vec3 ray_camera(const Vec2& px) const {
    const double xd = (px.x() - info_.cx) / info_.fx, yd = (px.y() - info_.cy) / info_.fy;
    double x = xd, y = yd;
    if (has_distortion()) {
      for (int it = 0; it < 20; ++it) {
        double ex, ey;
        distort(x, y, &ex, &ey);
        x -= ex - xd;
        y -= ey - yd;
      }
    }
    return Vec3(x, y, 1.0).normalized();
  }
  Vec3 ray_vehicle(const Vec2& px) const { return vehicle_from_camera_ * ray_camera(px); }

  bool has_distortion() const {
    for (double k : info_.distortion)
      if (k != 0.0) return true;
    return false;
  }

 private:
  void distort(double x, double y, double* xd, double* yd) const {
    const auto& k = info_.distortion;
    const double r2 = x * x + y * y;
    const double radial = 1 + k[0] * r2 + k[1] * r2 * r2 + k[4] * r2 * r2 * r2;
    *xd = x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x);
    *yd = y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y;
  }

  CameraInfo info_;
  Eigen::Matrix3d vehicle_from_camera_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d camera_from_vehicle_ = Eigen::Matrix3d::Identity();
};

}  // namespace roadwork
