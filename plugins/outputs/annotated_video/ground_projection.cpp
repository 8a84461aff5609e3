#include "ground_projection.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace roadwork::outputs {
namespace {

// Edges are cut into pieces no longer than this before projection, so distortion bends them
// and the near-plane cut happens close to where the camera stops seeing them.
constexpr double kMaxEdgeM = 1.0;

Polyline subdivide(const Polyline& pts, bool closed) {
  Polyline out;
  const size_t n = pts.size();
  if (n == 0) return out;
  const size_t edges = closed ? n : n - 1;
  for (size_t i = 0; i < edges; ++i) {
    const Vec2& a = pts[i];
    const Vec2& b = pts[(i + 1) % n];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kMaxEdgeM)));
    for (int k = 0; k < steps; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / steps));
  }
  if (!closed) out.push_back(pts.back());
  return out;
}

}  // namespace

GroundProjector::GroundProjector(const CameraModel& camera, const Pose2& vehicle_pose, double near_m)
    : camera_(camera), pose_(vehicle_pose), near_(near_m) {
  const auto& info = camera.info();
  tan_x_ = info.fx > 0 ? 2.0 * 0.5 * info.width / info.fx : 2.0;
  tan_y_ = info.fy > 0 ? 2.0 * 0.5 * info.height / info.fy : 2.0;
}

Vec3 GroundProjector::to_camera(const Vec2& world) const {
  const Vec2 v = pose_.to_vehicle(world);
  return camera_.to_camera(Vec3(v.x(), v.y(), 0.0));
}

// The view volume as half-spaces a·p >= b on camera-frame points.
static std::array<std::pair<Vec3, double>, 5> planes(double near, double tx, double ty) {
  return {{{Vec3(0, 0, 1), near},
           {Vec3(-1, 0, tx), 0.0},
           {Vec3(1, 0, tx), 0.0},
           {Vec3(0, -1, ty), 0.0},
           {Vec3(0, 1, ty), 0.0}}};
}

bool GroundProjector::inside(const Vec3& pc) const {
  for (const auto& [n, b] : planes(near_, tan_x_, tan_y_))
    if (n.dot(pc) < b) return false;
  return true;
}

Polyline GroundProjector::polygon(const Polyline& world) const {
  std::vector<Vec3> poly;
  for (const auto& p : subdivide(world, true)) poly.push_back(to_camera(p));
  // Sutherland-Hodgman against each plane of the view volume.
  for (const auto& [n, b] : planes(near_, tan_x_, tan_y_)) {
    if (poly.empty()) break;
    std::vector<Vec3> in = std::move(poly);
    poly.clear();
    for (size_t i = 0; i < in.size(); ++i) {
      const Vec3& p = in[i];
      const Vec3& q = in[(i + 1) % in.size()];
      const double sp = n.dot(p) - b, sq = n.dot(q) - b;
      if (sp >= 0) poly.push_back(p);
      if ((sp >= 0) != (sq >= 0)) poly.push_back(p + (q - p) * (sp / (sp - sq)));
    }
  }
  Polyline px;
  if (poly.size() < 3) return px;
  for (const auto& pc : poly) px.push_back(camera_.project_camera(pc));
  return px;
}

std::vector<Polyline> GroundProjector::polyline(const Polyline& world) const {
  std::vector<Polyline> pieces;
  const Polyline fine = subdivide(world, false);
  Polyline current;
  for (size_t i = 0; i + 1 < fine.size(); ++i) {
    Vec3 p = to_camera(fine[i]), q = to_camera(fine[i + 1]);
    // Clip the segment p-q to the volume (parametric, one plane at a time).
    double t0 = 0.0, t1 = 1.0;
    bool visible = true;
    for (const auto& [n, b] : planes(near_, tan_x_, tan_y_)) {
      const double sp = n.dot(p) - b, sq = n.dot(q) - b;
      if (sp < 0 && sq < 0) { visible = false; break; }
      if (sp < 0) t0 = std::max(t0, sp / (sp - sq));
      if (sq < 0) t1 = std::min(t1, sp / (sp - sq));
    }
    if (!visible || t0 > t1) {
      if (current.size() >= 2) pieces.push_back(std::move(current));
      current.clear();
      continue;
    }
    const Vec3 a = p + (q - p) * t0, c = p + (q - p) * t1;
    if (current.empty() || t0 > 0.0) {
      if (current.size() >= 2) pieces.push_back(std::move(current));
      current.clear();
      current.push_back(camera_.project_camera(a));
    }
    current.push_back(camera_.project_camera(c));
    if (t1 < 1.0) {
      pieces.push_back(std::move(current));
      current.clear();
    }
  }
  if (current.size() >= 2) pieces.push_back(std::move(current));
  return pieces;
}

bool GroundProjector::point(const Vec2& world, Vec2* px) const {
  const Vec3 pc = to_camera(world);
  if (!inside(pc)) return false;
  *px = camera_.project_camera(pc);
  return true;
}

}  // namespace roadwork::outputs
