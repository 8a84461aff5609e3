#include "contour_projection.h"

#include <algorithm>
#include <cmath>

#include <roadwork/geometry.h>

namespace roadwork::projection {

std::vector<Vec3> clip_polyline(const std::vector<Vec3>& line, const std::vector<ClipPlane>& planes,
                                bool* clipped) {
  std::vector<Vec3> cur = line;
  std::vector<Vec3> next;
  for (const ClipPlane& plane : planes) {
    if (cur.empty()) break;
    next.clear();
    if (cur.size() == 1) {
      if (plane.eval(cur[0]) >= 0) next.push_back(cur[0]);
      else *clipped = true;
    } else {
      for (size_t i = 0; i < cur.size(); ++i) {
        const double di = plane.eval(cur[i]);
        if (di >= 0) next.push_back(cur[i]);
        else *clipped = true;
        if (i + 1 < cur.size()) {
          const double dj = plane.eval(cur[i + 1]);
          if ((di >= 0) != (dj >= 0) && di != dj) {
            const double t = di / (di - dj);
            const Vec3 q = cur[i] + t * (cur[i + 1] - cur[i]);
            // Avoid duplicating an endpoint lying on the plane.
            if ((q - cur[i]).squaredNorm() > 1e-18 && (q - cur[i + 1]).squaredNorm() > 1e-18) {
              next.push_back(q);
              *clipped = true;
            }
          }
        }
      }
    }
    std::swap(cur, next);
  }
  return cur;
}

ContourProjector::ContourProjector(const CameraInfo& info, const ProjectionParams& params)
    : camera_(info), params_(params) {
  // Field-of-view edges in normalized (undistorted) coordinates through the principal point.
  const Vec3 left = camera_.ray_camera(Vec2(0.0, info.cy));
  const Vec3 right = camera_.ray_camera(Vec2(static_cast<double>(info.width), info.cy));
  const Vec3 bottom = camera_.ray_camera(Vec2(info.cx, static_cast<double>(info.height)));
  const double xl = left.x() / left.z(), xr = right.x() / right.z(), yb = bottom.y() / bottom.z();
  planes_.push_back(ClipPlane{Vec3(0, 0, 1), -params.near_plane});
  planes_.push_back(ClipPlane{Vec3(1, 0, -xl), 0.0});   // x / z >= xl
  planes_.push_back(ClipPlane{Vec3(-1, 0, xr), 0.0});   // x / z <= xr
  planes_.push_back(ClipPlane{Vec3(0, -1, yb), 0.0});   // y / z <= yb (below the image)
  up_camera_ = camera_.to_camera(Vec3(0, 0, 1)) - camera_.to_camera(Vec3(0, 0, 0));
}

void ContourProjector::project(const Polyline& contour_vehicle, ContourBox* out) const {
  out->bottom_px.clear();
  out->top_px.clear();
  out->box = Box{};
  out->bottom_y = 0.0;
  out->in_image = false;
  out->clipped = false;
  if (contour_vehicle.empty()) return;

  std::vector<Vec3> line;
  line.reserve(contour_vehicle.size());
  for (const Vec2& p : contour_vehicle)
    line.push_back(camera_.to_camera(Vec3(p.x(), p.y(), params_.ground_height)));
  bool clipped = false;
  const std::vector<Vec3> inside = clip_polyline(line, planes_, &clipped);
  out->clipped = clipped;
  if (inside.empty()) return;

  const double w = camera_.width(), h = camera_.height();
  bool top_leaves_view = false;
  double sum_y = 0.0;
  out->bottom_px.reserve(inside.size());
  out->top_px.reserve(inside.size());
  for (const Vec3& pc : inside) {
    const Vec2 b = camera_.project_camera(pc);
    out->bottom_px.push_back(b);
    sum_y += b.y();
    const Vec3 top = pc + params_.assumed_height * up_camera_;
    if (top.z() >= params_.near_plane) out->top_px.push_back(camera_.project_camera(top));
    else top_leaves_view = true;  // the vertical edge runs out of the top of the view
  }
  out->bottom_y = sum_y / static_cast<double>(inside.size());

  Polyline all = out->bottom_px;
  all.insert(all.end(), out->top_px.begin(), out->top_px.end());
  Box box = geometry::bounding_box(all);
  if (top_leaves_view) box.y0 = 0.0;
  if (params_.box_margin > 0) {
    double depth = 0.0;
    for (const Vec3& pc : inside) depth += pc.z();
    depth /= static_cast<double>(inside.size());
    const double m = camera_.info().fx * params_.box_margin / std::max(depth, params_.near_plane);
    box.x0 -= m;
    box.x1 += m;
  }
  box = geometry::clip(box, w, h);
  // A contour seen edge-on projects to a vertical line: give it a pixel of width so IoU works.
  if (box.x1 - box.x0 < 1.0) {
    const double cx = 0.5 * (box.x0 + box.x1);
    box.x0 = std::max(0.0, cx - 0.5);
    box.x1 = std::min(w, cx + 0.5);
  }
  out->box = box;
  out->in_image = box.valid();
}

ContourBoxes project_scan(const LidarObjects& scan, const Pose2& pose_lidar,
                          const std::optional<Pose2>& pose_image, const ContourProjector* projector,
                          Timestamp camera_stamp) {
  ContourBoxes out;
  out.camera_stamp = camera_stamp;
  out.vehicle_pose = pose_lidar;
  if (projector) {
    out.image_width = projector->camera().width();
    out.image_height = projector->camera().height();
  }
  out.boxes.reserve(scan.objects.size());
  Polyline in_image_frame;
  for (const LidarObject& obj : scan.objects) {
    ContourBox box;
    box.lidar_id = obj.id;
    box.height = obj.height;
    box.contour_vehicle = obj.contour;
    box.contour_world.reserve(obj.contour.size());
    for (const Vec2& p : obj.contour) box.contour_world.push_back(pose_lidar.to_world(p));
    box.distance = geometry::point_polyline_distance(Vec2(0, 0), obj.contour);
    if (!std::isfinite(box.distance)) box.distance = 0.0;
    if (projector) {
      if (pose_image) {
        in_image_frame.clear();
        for (const Vec2& q : box.contour_world) in_image_frame.push_back(pose_image->to_vehicle(q));
        projector->project(in_image_frame, &box);
      } else {
        projector->project(obj.contour, &box);
      }
    }
    out.boxes.push_back(std::move(box));
  }
  return out;
}

}  // namespace roadwork::projection
