#include "roadwork_sim/renderer.h"

#include <opencv2/imgproc.hpp>

#include <roadwork/geometry.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "roadwork_sim/random.h"

namespace roadwork::sim {

CameraInfo camera_info(const Rig& rig, bool distortion, const CameraJitter& jitter) {
  const CameraRig& c = rig.camera;
  CameraInfo info;
  info.width = c.width;
  info.height = c.height;
  info.fx = c.fx;
  info.fy = c.fy;
  info.cx = c.cx;
  info.cy = c.cy;
  if (distortion) info.distortion = c.distortion;
  info.position = c.position;
  info.yaw = c.yaw_deg * kDegToRad;
  info.pitch = c.pitch_deg * kDegToRad;
  info.roll = c.roll_deg * kDegToRad;
  if (!jitter.identity()) {
    info.fx = c.fx * jitter.focal_scale;
    info.fy = c.fy * jitter.focal_scale;
    info.position.z() = c.position.z() * jitter.height_scale;
    info.pitch = (c.pitch_deg + jitter.pitch_deg) * kDegToRad;
  }
  return info;
}

namespace {

constexpr int kShift = 4;  // sub-pixel bits for fillConvexPoly
constexpr double kFixed = 1 << kShift;

double distance_to_polygon(const Vec2& p, const Polyline& poly) {
  if (geometry::point_in_polygon(p, poly)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < poly.size(); ++i)
    best = std::min(best, geometry::point_segment_distance(p, poly[i], poly[(i + 1) % poly.size()]));
  return best;
}

cv::Scalar bgr(const Rgb& c) { return cv::Scalar(c.b, c.g, c.r); }

Rgb mix(const Rgb& a, const Rgb& b, double f) {
  f = std::clamp(f, 0.0, 1.0);
  return Rgb{static_cast<std::uint8_t>(a.r + (b.r - a.r) * f), static_cast<std::uint8_t>(a.g + (b.g - a.g) * f),
             static_cast<std::uint8_t>(a.b + (b.b - a.b) * f)};
}

// Retroreflective sheeting: `gain` scaled by how squarely the face looks at the camera (`facing`,
// the cosine between its normal and the direction to the camera): all of it within 20 degrees,
// none beyond 35.
Rgb retro_lit(const Rgb& c, double gain, double facing) {
  if (gain <= 1.0) return c;
  static const double lo = std::cos(35.0 * kDegToRad), hi = std::cos(20.0 * kDegToRad);
  const double w = std::clamp((facing - lo) / (hi - lo), 0.0, 1.0);
  if (w <= 0.0) return c;
  const double k = 1.0 + (gain - 1.0) * w;
  auto f = [&](std::uint8_t v) { return static_cast<std::uint8_t>(std::min(255.0, std::round(v * k))); };
  return Rgb{f(c.r), f(c.g), f(c.b)};
}

bool has_retro(const Face& f) {
  if (f.retro > 1.0) return true;
  for (const auto& d : f.decals)
    if (d.retro > 1.0) return true;
  return false;
}

}  // namespace

Renderer::Renderer(const World& world, const RenderOptions& options)
    : world_(world), opt_(options), info_(camera_info(world.rig, options.distortion, options.camera)), model_(info_) {
  distorted_ = model_.has_distortion();
  build_distortion_maps();
  const double tl = -ccx_ / info_.fx, tr = (canvas_w_ - ccx_) / info_.fx;
  const double tt = -ccy_ / info_.fy, tb = (canvas_h_ - ccy_) / info_.fy;
  frustum_normals_ = {Vec3(-1, 0, tr).normalized(), Vec3(1, 0, -tl).normalized(), Vec3(0, -1, tb).normalized(),
                      Vec3(0, 1, -tt).normalized()};
  build_background();
  canvas_.create(canvas_h_, canvas_w_, CV_8UC3);
  ids_.create((canvas_h_ + 1) / 2, (canvas_w_ + 1) / 2, CV_32SC1);
  solo_.create(ids_.size(), CV_8UC1);
  solo_.setTo(0);
  // Sensor noise: a fixed random texture sampled at a per-frame offset.
  const int pad = 32;
  cv::Mat noise(info_.height + pad, info_.width + pad, CV_16SC3);
  cv::RNG rng(hash_combine(world.seed, static_cast<std::uint64_t>(Stream::kCamera)));
  rng.fill(noise, cv::RNG::NORMAL, 0.0, std::max(0.0, world.lighting.noise));
  cv::Mat pos, neg;
  cv::max(noise, 0, pos);
  cv::max(-noise, 0, neg);
  pos.convertTo(noise_pos_, CV_8UC3);
  neg.convertTo(noise_neg_, CV_8UC3);
  Rng phases(world.seed, Stream::kCamera, 0xffff);
  phase1_ = phases.uniform(0, 2 * M_PI);
  phase2_ = phases.uniform(0, 2 * M_PI);
}

void Renderer::build_distortion_maps() {
  const int w = info_.width, h = info_.height;
  if (!distorted_) {
    canvas_w_ = w;
    canvas_h_ = h;
    ccx_ = info_.cx;
    ccy_ = info_.cy;
    return;
  }
  // Undistorted (pinhole) coordinates of each image pixel, computed on a coarse grid and
  // interpolated: the distortion field is smooth.
  const int step = 8;
  const int gw = w / step + 2, gh = h / step + 2;
  std::vector<Vec2> grid(static_cast<size_t>(gw * gh));
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (int j = 0; j < gh; ++j)
    for (int i = 0; i < gw; ++i) {
      const Vec3 r = model_.ray_camera(Vec2(i * step, j * step));
      const Vec2 n(r.x() / r.z(), r.y() / r.z());
      grid[static_cast<size_t>(j * gw + i)] = n;
      if (i * step <= w && j * step <= h) {
        xmin = std::min(xmin, n.x());
        xmax = std::max(xmax, n.x());
        ymin = std::min(ymin, n.y());
        ymax = std::max(ymax, n.y());
      }
    }
  const double left = std::floor(info_.fx * xmin + info_.cx) - 2, right = std::ceil(info_.fx * xmax + info_.cx) + 2;
  const double top = std::floor(info_.fy * ymin + info_.cy) - 2, bottom = std::ceil(info_.fy * ymax + info_.cy) + 2;
  canvas_w_ = static_cast<int>(right - left);
  canvas_h_ = static_cast<int>(bottom - top);
  ccx_ = info_.cx - left;
  ccy_ = info_.cy - top;
  cv::Mat map(h, w, CV_32FC2);
  for (int v = 0; v < h; ++v) {
    const int j = v / step;
    const double fy = (v - j * step) / static_cast<double>(step);
    auto* row = map.ptr<cv::Vec2f>(v);
    for (int u = 0; u < w; ++u) {
      const int i = u / step;
      const double fx = (u - i * step) / static_cast<double>(step);
      const Vec2& a = grid[static_cast<size_t>(j * gw + i)];
      const Vec2& b = grid[static_cast<size_t>(j * gw + i + 1)];
      const Vec2& c = grid[static_cast<size_t>((j + 1) * gw + i)];
      const Vec2& d = grid[static_cast<size_t>((j + 1) * gw + i + 1)];
      const Vec2 n = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
      row[u] = cv::Vec2f(static_cast<float>(info_.fx * n.x() + ccx_), static_cast<float>(info_.fy * n.y() + ccy_));
    }
  }
  cv::convertMaps(map, cv::noArray(), map1_, map2_, CV_16SC2);
}

void Renderer::build_background() {
  background_.create(canvas_h_, canvas_w_, CV_8UC3);
  // Horizon: images of two horizontal directions at infinity.
  const Vec3 c0 = model_.to_camera(Vec3::Zero());
  auto dir_px = [&](double a) {
    const Vec3 d = model_.to_camera(Vec3(std::cos(a), std::sin(a), 0.0)) - c0;
    return Vec2(info_.fx * d.x() / d.z() + ccx_, info_.fy * d.y() / d.z() + ccy_);
  };
  const double yaw = info_.yaw;
  const Vec2 p1 = dir_px(yaw - 0.4), p2 = dir_px(yaw + 0.4);
  Vec2 dir = (p2 - p1).normalized();
  if (dir.x() < 0) dir = -dir;
  const Vec2 down(-dir.y(), dir.x());  // image "down" side of the horizon
  const Rgb haze = mix(world_.ground_color, world_.sky_horizon, 0.55);
  for (int y = 0; y < canvas_h_; ++y) {
    auto* row = background_.ptr<cv::Vec3b>(y);
    for (int x = 0; x < canvas_w_; ++x) {
      const double dist = (Vec2(x, y) - p1).dot(down);
      Rgb c;
      if (dist < 0)
        c = mix(world_.sky_horizon, world_.sky_top, -dist / (0.55 * canvas_h_));
      else
        c = mix(haze, world_.ground_color, std::sqrt(dist / (0.12 * canvas_h_)));
      row[x] = cv::Vec3b(c.b, c.g, c.r);
    }
  }
}

double Renderer::brightness(double t) const {
  const auto& l = world_.lighting;
  const double drift = 0.6 * std::sin(2 * M_PI * t / 23.0 + phase1_) + 0.4 * std::sin(2 * M_PI * t / 7.1 + phase2_);
  return l.brightness * (1.0 + l.variation * drift);
}

Renderer::Xform Renderer::world_to_camera(const Pose2& v) const {
  const Vec3 c0 = model_.to_camera(Vec3::Zero());
  Eigen::Matrix3d c;
  for (int j = 0; j < 3; ++j) c.col(j) = model_.to_camera(Vec3::Unit(j)) - c0;
  Eigen::Matrix3d rz;
  const double cs = std::cos(v.yaw), sn = std::sin(v.yaw);
  rz << cs, sn, 0, -sn, cs, 0, 0, 0, 1;  // world -> vehicle rotation
  Xform x;
  x.r = c * rz;
  x.t = -x.r * Vec3(v.x, v.y, 0.0) + c0;
  return x;
}

bool Renderer::visible_sphere(const Vec3& c, double r) const {
  if (c.z() + r < opt_.near_m) return false;
  for (const auto& n : frustum_normals_)
    if (n.dot(c) < -r) return false;
  return true;
}

bool Renderer::project(const std::vector<Vec3>& pts, const Xform& x, double scale, std::vector<cv::Point>* out,
                       Box* bounds) const {
  thread_local std::vector<Vec3> cam, clipped;
  cam.clear();
  bool any_front = false, all_front = true;
  for (const auto& p : pts) {
    cam.push_back(x.apply(p));
    const bool front = cam.back().z() >= opt_.near_m;
    any_front = any_front || front;
    all_front = all_front && front;
  }
  if (!any_front) return false;
  const std::vector<Vec3>* poly = &cam;
  if (!all_front) {
    clipped.clear();
    const size_t n = cam.size();
    for (size_t i = 0; i < n; ++i) {
      const Vec3& a = cam[i];
      const Vec3& b = cam[(i + 1) % n];
      const bool fa = a.z() >= opt_.near_m, fb = b.z() >= opt_.near_m;
      if (fa) clipped.push_back(a);
      if (fa != fb) {
        const double t = (opt_.near_m - a.z()) / (b.z() - a.z());
        clipped.push_back(a + t * (b - a));
      }
    }
    if (clipped.size() < 3) return false;
    poly = &clipped;
  }
  out->clear();
  const double k = scale * kFixed;
  for (const auto& p : *poly) {
    const double u = std::clamp(info_.fx * p.x() / p.z() + ccx_, -4e6, 4e6);
    const double v = std::clamp(info_.fy * p.y() / p.z() + ccy_, -4e6, 4e6);
    out->emplace_back(static_cast<int>(std::lround(u * k)), static_cast<int>(std::lround(v * k)));
    if (bounds) {
      bounds->x0 = std::min(bounds->x0, u);
      bounds->y0 = std::min(bounds->y0, v);
      bounds->x1 = std::max(bounds->x1, u);
      bounds->y1 = std::max(bounds->y1, v);
    }
  }
  return true;
}

void Renderer::build_nearest_map() {
  // The remap's fixed-point map holds the integer canvas position and its fraction in
  // 1/INTER_TAB_SIZE steps; rounding the fraction gives the nearest canvas pixel.
  nearest_map_.create(map1_.size(), CV_16SC2);
  for (int v = 0; v < map1_.rows; ++v) {
    const auto* p = map1_.ptr<cv::Vec2s>(v);
    const auto* fr = map2_.ptr<std::uint16_t>(v);
    auto* out = nearest_map_.ptr<cv::Vec2s>(v);
    for (int u = 0; u < map1_.cols; ++u) {
      const int fx = fr[u] % cv::INTER_TAB_SIZE, fy = fr[u] / cv::INTER_TAB_SIZE;
      out[u] = cv::Vec2s(static_cast<short>(p[u][0] + (fx >= cv::INTER_TAB_SIZE / 2)),
                         static_cast<short>(p[u][1] + (fy >= cv::INTER_TAB_SIZE / 2)));
    }
  }
}

Vec2 Renderer::canvas_to_image(const Vec2& c) const {
  if (!distorted_) return c;
  return model_.project_camera(Vec3((c.x() - ccx_) / info_.fx, (c.y() - ccy_) / info_.fy, 1.0));
}

Box Renderer::canvas_box_to_image(const Box& b) const {
  if (!distorted_) return b;
  Box out{1e18, 1e18, -1e18, -1e18};
  const double xs[] = {b.x0, 0.5 * (b.x0 + b.x1), b.x1}, ys[] = {b.y0, 0.5 * (b.y0 + b.y1), b.y1};
  for (double x : xs)
    for (double y : ys) {
      if (x != xs[1] || y != ys[1]) {
        const Vec2 p = canvas_to_image(Vec2(x, y));
        out.x0 = std::min(out.x0, p.x());
        out.y0 = std::min(out.y0, p.y());
        out.x1 = std::max(out.x1, p.x());
        out.y1 = std::max(out.y1, p.y());
      }
    }
  return out;
}

void Renderer::render(const Pose2& vehicle, double t, std::uint64_t frame, cv::Mat* image, TruthBoxes* truth,
                      cv::Mat* ids) {
  const Xform x = world_to_camera(vehicle);
  const Vec2 cam2 = vehicle.to_world(info_.position.head<2>());
  const Vec3 cam3(cam2.x(), cam2.y(), info_.position.z());
  const bool color = image != nullptr;
  const bool want_truth = truth != nullptr;
  const bool want_ids = ids != nullptr;
  if (color && (image->rows != info_.height || image->cols != info_.width || image->type() != CV_8UC3))
    image->create(info_.height, info_.width, CV_8UC3);
  cv::Mat target = color ? (distorted_ ? canvas_ : *image) : cv::Mat();
  cv::Mat id_target;
  if (want_ids) {
    ids->create(info_.height, info_.width, CV_32SC1);
    if (distorted_) id_canvas_.create(canvas_h_, canvas_w_, CV_32SC1);
    id_target = distorted_ ? id_canvas_ : *ids;
    id_target.setTo(0);
  }
  std::vector<cv::Point> pts;

  if (color) {
    background_.copyTo(target);
    world_.ground_index.query(cam2, opt_.ground_range_m, &near_);
    for (int gi : near_) {
      const GroundPatch& g = world_.ground[static_cast<size_t>(gi)];
      thread_local std::vector<Vec3> poly;
      poly.clear();
      for (const auto& p : g.polygon) poly.emplace_back(p.x(), p.y(), 0.0);
      if (project(poly, x, 1.0, &pts, nullptr))
        cv::fillConvexPoly(target, pts.data(), static_cast<int>(pts.size()), bgr(g.color), cv::LINE_8, kShift);
    }
  }

  // Objects in view, far to near.
  std::vector<Drawn> drawn;
  world_.object_index.query(cam2, std::max(opt_.scenery_range_m, opt_.object_range_m), &near_);
  for (int oi : near_) {
    const WorldObject& o = world_.objects[static_cast<size_t>(oi)];
    const double range = o.scenery() ? opt_.scenery_range_m : opt_.object_range_m;
    if ((o.center - cam2).norm() - o.radius > range) continue;
    const double h = o.model.height;
    const Vec3 c = x.apply(Vec3(o.center.x(), o.center.y(), h / 2));
    const double r = std::sqrt(o.radius * o.radius + h * h / 4);
    if (!visible_sphere(c, r)) continue;
    drawn.push_back(Drawn{oi, c.norm()});
  }
  std::sort(drawn.begin(), drawn.end(), [](const Drawn& a, const Drawn& b) {
    return a.depth != b.depth ? a.depth > b.depth : a.object < b.object;
  });

  if (want_truth) ids_.setTo(0);
  const int aa = opt_.antialias ? cv::LINE_AA : cv::LINE_8;
  std::vector<Box> amodal(drawn.size(), Box{1e18, 1e18, -1e18, -1e18});
  std::vector<std::vector<std::vector<cv::Point>>> half_polys(drawn.size());
  struct FaceRef {
    const Face* face;
    double depth;
    double facing;  // cosine between the normal and the direction to the camera (sheeting only)
  };
  std::vector<FaceRef> faces;
  for (size_t k = 0; k < drawn.size(); ++k) {
    const WorldObject& o = world_.objects[static_cast<size_t>(drawn[k].object)];
    faces.clear();
    for (const auto& f : o.model.faces) {
      if (!f.two_sided && f.normal.dot(cam3 - f.points[0]) <= 0) continue;
      Vec3 centroid = Vec3::Zero();
      for (const auto& p : f.points) centroid += p;
      centroid /= static_cast<double>(f.points.size());
      double facing = 0.0;
      if (color && has_retro(f)) {
        const double c = f.normal.dot((cam3 - centroid).normalized());
        facing = f.two_sided ? std::abs(c) : c;
      }
      faces.push_back(FaceRef{&f, x.apply(centroid).norm(), facing});
    }
    std::stable_sort(faces.begin(), faces.end(), [](const FaceRef& a, const FaceRef& b) { return a.depth > b.depth; });
    const bool track = want_truth;
    for (const auto& fr : faces) {
      Box* bounds = (want_truth && !o.scenery()) ? &amodal[k] : nullptr;
      if (!project(fr.face->points, x, 1.0, &pts, bounds)) continue;
      if (color) {
        const Rgb fc = retro_lit(fr.face->color, fr.face->retro, fr.facing);
        cv::fillConvexPoly(target, pts.data(), static_cast<int>(pts.size()), bgr(fc), aa, kShift);
        std::vector<cv::Point> dp;
        for (const auto& d : fr.face->decals)
          if (project(d.points, x, 1.0, &dp, nullptr))
            cv::fillConvexPoly(target, dp.data(), static_cast<int>(dp.size()), bgr(retro_lit(d.color, d.retro, fr.facing)),
                               aa, kShift);
      }
      if (want_ids)
        cv::fillConvexPoly(id_target, pts.data(), static_cast<int>(pts.size()), cv::Scalar(drawn[k].object + 1), cv::LINE_8,
                           kShift);
      if (track) {
        std::vector<cv::Point> hp(pts.size());
        for (size_t i = 0; i < pts.size(); ++i) hp[i] = cv::Point(pts[i].x / 2, pts[i].y / 2);
        cv::fillConvexPoly(ids_, hp.data(), static_cast<int>(hp.size()), cv::Scalar(drawn[k].object + 1), cv::LINE_8, kShift);
        if (!o.scenery()) half_polys[k].push_back(std::move(hp));
      }
    }
  }

  if (want_ids && distorted_) {
    if (nearest_map_.empty()) build_nearest_map();
    cv::remap(id_canvas_, *ids, nearest_map_, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
  }

  if (color) {
    if (distorted_) cv::remap(canvas_, *image, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    const double b = brightness(t);
    if (std::abs(b - 1.0) > 1e-6) image->convertTo(*image, -1, b, 0.0);
    if (world_.lighting.noise > 0) {
      Rng rng(world_.seed, Stream::kCamera, frame);
      const int ox = rng.below(32), oy = rng.below(32);
      const cv::Rect roi(ox, oy, info_.width, info_.height);
      cv::add(*image, noise_pos_(roi), *image);
      cv::subtract(*image, noise_neg_(roi), *image);
    }
  }

  if (!want_truth) return;
  truth->image_width = info_.width;
  truth->image_height = info_.height;
  truth->items.clear();
  // Visible pixels and their bounds per object.
  const size_t n_obj = world_.objects.size() + 1;
  thread_local std::vector<int> count, bx0, by0, bx1, by1;
  if (count.size() < n_obj) {
    count.assign(n_obj, 0);
    bx0.assign(n_obj, 0); by0.assign(n_obj, 0); bx1.assign(n_obj, 0); by1.assign(n_obj, 0);
  }
  for (const auto& d : drawn) {
    const size_t id = static_cast<size_t>(d.object + 1);
    count[id] = 0;
    bx0[id] = by0[id] = std::numeric_limits<int>::max();
    bx1[id] = by1[id] = -1;
  }
  for (int yy = 0; yy < ids_.rows; ++yy) {
    const int* row = ids_.ptr<int>(yy);
    for (int xx = 0; xx < ids_.cols; ++xx) {
      const int v = row[xx];
      if (!v) continue;
      const size_t id = static_cast<size_t>(v);
      ++count[id];
      if (xx < bx0[id]) bx0[id] = xx;
      if (xx > bx1[id]) bx1[id] = xx;
      if (yy < by0[id]) by0[id] = yy;
      if (yy > by1[id]) by1[id] = yy;
    }
  }
  const double iw = info_.width, ih = info_.height;
  for (size_t k = 0; k < drawn.size(); ++k) {
    const WorldObject& o = world_.objects[static_cast<size_t>(drawn[k].object)];
    if (o.scenery() || half_polys[k].empty()) continue;
    const size_t id = static_cast<size_t>(drawn[k].object + 1);
    if (count[id] == 0) continue;
    // Distance from the camera to the object's closest point.
    double dist = std::numeric_limits<double>::infinity();
    for (const auto& s : o.model.solids) {
      const double dxy = distance_to_polygon(cam2, s.footprint);
      const double dz = std::clamp(cam3.z(), s.z0, s.z1) - cam3.z();
      dist = std::min(dist, std::sqrt(dxy * dxy + dz * dz));
    }
    if (dist > opt_.truth_range_m) continue;
    // The object's own area, alone, on the half-resolution canvas.
    const Box& a = amodal[k];
    const cv::Rect roi = cv::Rect(cv::Point(static_cast<int>(std::floor(a.x0 / 2)) - 1, static_cast<int>(std::floor(a.y0 / 2)) - 1),
                                  cv::Point(static_cast<int>(std::ceil(a.x1 / 2)) + 2, static_cast<int>(std::ceil(a.y1 / 2)) + 2)) &
                         cv::Rect(0, 0, solo_.cols, solo_.rows);
    if (roi.empty()) continue;
    cv::Mat solo = solo_(roi);
    solo.setTo(0);
    for (const auto& hp : half_polys[k])
      cv::fillConvexPoly(solo_, hp.data(), static_cast<int>(hp.size()), cv::Scalar(255), cv::LINE_8, kShift);
    const int own = cv::countNonZero(solo);
    solo.setTo(0);
    if (own <= 0) continue;
    TruthBox tb;
    tb.object_id = o.id;
    tb.class_id = o.class_id;
    tb.kind = object_kind_name(o.kind);
    tb.distance = dist;
    tb.visible_fraction = std::min(1.0, static_cast<double>(count[id]) / own);
    // Visible box: the exact projected box where a side is unoccluded, the visible pixels' extent
    // where something covers that side.
    const Box vis{2.0 * bx0[id], 2.0 * by0[id], 2.0 * (bx1[id] + 1), 2.0 * (by1[id] + 1)};
    const double tol = 3.0;
    Box c = a;
    if (vis.x0 > a.x0 + tol) c.x0 = vis.x0;
    if (vis.y0 > a.y0 + tol) c.y0 = vis.y0;
    if (vis.x1 < a.x1 - tol) c.x1 = vis.x1;
    if (vis.y1 < a.y1 - tol) c.y1 = vis.y1;
    c = geometry::clip(c, canvas_w_, canvas_h_);
    tb.box = geometry::clip(canvas_box_to_image(c), iw, ih);
    if (!tb.box.valid()) continue;
    truth->items.push_back(std::move(tb));
  }
  std::sort(truth->items.begin(), truth->items.end(),
            [](const TruthBox& p, const TruthBox& q) { return p.object_id < q.object_id; });
}

}  // namespace roadwork::sim
