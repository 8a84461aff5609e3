#include "annotate.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include <roadwork/camera_model.h>

#include "ground_projection.h"

namespace roadwork::outputs {
namespace {

constexpr int kShift = 4;  // sub-pixel bits for polygon drawing
constexpr double kSub = 1 << kShift;

const cv::Scalar kContourColor(80, 220, 80);
const cv::Scalar kSiteColor(0, 165, 255);
const cv::Scalar kGhostColor(235, 235, 235);

std::vector<cv::Point> to_points(const Polyline& px, double s) {
  std::vector<cv::Point> out;
  out.reserve(px.size());
  for (const auto& p : px) out.emplace_back(cvRound(p.x() * s * kSub), cvRound(p.y() * s * kSub));
  return out;
}

void dashed_line(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& color, int thickness, double dash) {
  const cv::Point2d d = b - a;
  const double len = std::hypot(d.x, d.y);
  if (len < 1e-6) return;
  for (double t = 0; t < len; t += 2 * dash) {
    const double t1 = std::min(len, t + dash);
    const cv::Point2d p = a + d * (t / len), q = a + d * (t1 / len);
    cv::line(img, cv::Point(cvRound(p.x * kSub), cvRound(p.y * kSub)), cv::Point(cvRound(q.x * kSub), cvRound(q.y * kSub)),
             color, thickness, cv::LINE_AA, kShift);
  }
}

void dashed_polyline(cv::Mat& img, const Polyline& px, double s, bool closed, const cv::Scalar& color, int thickness,
                     double dash) {
  const size_t n = px.size();
  if (n < 2) return;
  const size_t edges = closed ? n : n - 1;
  for (size_t i = 0; i < edges; ++i) {
    const Vec2& a = px[i];
    const Vec2& b = px[(i + 1) % n];
    dashed_line(img, {a.x() * s, a.y() * s}, {b.x() * s, b.y() * s}, color, thickness, dash);
  }
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Text with a dark backing box for legibility over any scene.
void label(cv::Mat& img, const std::string& text, cv::Point org, double font, const cv::Scalar& color) {
  int base = 0;
  const int thick = font >= 0.6 ? 2 : 1;
  const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, font, thick, &base);
  org.y = std::max(org.y, sz.height + 2);
  cv::rectangle(img, cv::Rect(org.x - 1, org.y - sz.height - 2, sz.width + 2, sz.height + base + 3), cv::Scalar(0, 0, 0),
                cv::FILLED);
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, font, color, thick, cv::LINE_AA);
}

void draw_detections(cv::Mat& img, const Detections& d, double font, double fallback_scale) {
  const double s = d.image_width > 0 ? static_cast<double>(img.cols) / d.image_width : fallback_scale;
  const int thick = std::max(1, cvRound(2 * s * 1.5));
  for (const auto& det : d.items) {
    const cv::Scalar c = class_color(det.class_id);
    const cv::Point p0(cvRound(det.box.x0 * s), cvRound(det.box.y0 * s)), p1(cvRound(det.box.x1 * s), cvRound(det.box.y1 * s));
    cv::rectangle(img, p0, p1, c, thick, cv::LINE_AA);
    const std::string name = det.label.empty() ? std::string(class_name(det.class_id)) : det.label;
    label(img, name + " " + fixed(det.score, 2), cv::Point(p0.x, p0.y - 3), font, c);
  }
}

void draw_contours(cv::Mat& img, const ContourBoxes& cb, double fallback_scale) {
  const double s = cb.image_width > 0 ? static_cast<double>(img.cols) / cb.image_width : fallback_scale;
  for (const auto& b : cb.boxes) {
    if (!b.in_image) continue;
    const auto bottom = to_points(b.bottom_px, s), top = to_points(b.top_px, s);
    if (bottom.size() >= 2) cv::polylines(img, bottom, false, kContourColor, 2, cv::LINE_AA, kShift);
    if (top.size() >= 2) cv::polylines(img, top, false, kContourColor, 1, cv::LINE_AA, kShift);
    // Verticals at both ends close the contour box.
    if (!bottom.empty() && !top.empty()) {
      cv::line(img, bottom.front(), top.front(), kContourColor, 1, cv::LINE_AA, kShift);
      cv::line(img, bottom.back(), top.back(), kContourColor, 1, cv::LINE_AA, kShift);
    }
  }
}

void draw_roadworks(cv::Mat& img, const Roadworks& rws, const CameraInfo& info, const Pose2& pose,
                    const AnnotateOptions& o) {
  const CameraModel camera(info);
  const GroundProjector proj(camera, pose, o.near_m);
  const double s = info.width > 0 ? static_cast<double>(img.cols) / info.width : 1.0;
  std::vector<std::pair<Polyline, const Roadwork*>> areas;
  cv::Rect fill_box;
  for (const auto& rw : rws.sites) {
    const Polyline& area = rw.hull_world.size() >= 3 ? rw.hull_world : rw.outline_world;
    Polyline px = proj.polygon(area);
    if (px.size() >= 3) {
      std::vector<cv::Point2f> scaled;
      for (const auto& p : px) scaled.emplace_back(static_cast<float>(p.x() * s), static_cast<float>(p.y() * s));
      fill_box |= cv::boundingRect(scaled);
    }
    areas.emplace_back(std::move(px), &rw);
  }
  // Translucent fill, blended only where the areas are.
  fill_box = (fill_box + cv::Size(2, 2)) & cv::Rect(0, 0, img.cols, img.rows);
  if (fill_box.area() > 0) {
    cv::Mat roi = img(fill_box);
    cv::Mat overlay = roi.clone();
    for (const auto& [px, rw] : areas) {
      if (px.size() < 3) continue;
      Polyline shifted;
      for (const auto& p : px) shifted.emplace_back(p.x() - fill_box.x / s, p.y() - fill_box.y / s);
      cv::fillPoly(overlay, std::vector<std::vector<cv::Point>>{to_points(shifted, s)}, kSiteColor, cv::LINE_AA, kShift);
    }
    cv::addWeighted(overlay, o.fill_alpha, roi, 1.0 - o.fill_alpha, 0.0, roi);
  }

  const double font = std::max(0.4, 0.55 * img.cols / 1280.0);
  for (const auto& [px, rw] : areas) {
    if (px.size() >= 3) cv::polylines(img, to_points(px, s), true, kSiteColor, 2, cv::LINE_AA, kShift);
    for (const auto& piece : proj.polyline(rw->outline_world))
      cv::polylines(img, to_points(piece, s), false, kSiteColor, 1, cv::LINE_AA, kShift);
    // Objects: solid markers for measured ones, dashed rings and links for ghosts.
    const RoadworkObject* prev = nullptr;
    for (const auto& obj : rw->objects) {
      if (obj.points_world.empty()) continue;
      Vec2 p;
      const Vec2 anchor = obj.points_world.back();
      if (obj.ghost) {
        if (prev) {
          for (const auto& piece : proj.polyline({prev->points_world.back(), anchor}))
            dashed_polyline(img, piece, s, false, kGhostColor, 1, 8.0 * std::max(0.5, s));
        }
        if (proj.point(anchor, &p)) {
          const cv::Point2d c(p.x() * s, p.y() * s);
          const double r = 6.0;
          for (int k = 0; k < 8; k += 2)
            cv::ellipse(img, cv::Point(cvRound(c.x * kSub), cvRound(c.y * kSub)), cv::Size(cvRound(r * kSub), cvRound(r * kSub)),
                        0, k * 45, k * 45 + 45, kGhostColor, 1, cv::LINE_AA, kShift);
        }
      } else if (proj.point(anchor, &p)) {
        cv::circle(img, cv::Point(cvRound(p.x() * s * kSub), cvRound(p.y() * s * kSub)), cvRound(4 * kSub),
                   class_color(obj.class_id), cv::FILLED, cv::LINE_AA, kShift);
      }
      prev = &obj;
    }
    if (px.size() >= 3) {
      // Label at the area's lowest pixel: the part nearest the car.
      Vec2 low = px[0];
      for (const auto& q : px)
        if (q.y() > low.y()) low = q;
      const cv::Point at(std::clamp(cvRound(low.x() * s), 0, std::max(0, img.cols - 140)),
                         std::clamp(cvRound(low.y() * s), 20, img.rows - 4));
      label(img, "#" + std::to_string(rw->id) + " " + fixed(rw->length_m, 1) + " x " + fixed(rw->depth_m, 1) + " m", at,
            font, kSiteColor);
    }
  }
}

}  // namespace

cv::Scalar class_color(int class_id) {
  switch (class_id) {
    case kBarrier: return cv::Scalar(60, 60, 235);
    case kTrafficCone: return cv::Scalar(0, 140, 255);
    case kPanelPassLeft: return cv::Scalar(235, 200, 0);
    case kPanelPassRight: return cv::Scalar(220, 80, 220);
    default: return cv::Scalar(160, 160, 160);
  }
}

std::string status_text(const FrameLayers& l) {
  std::string t = "t=" + fixed(to_seconds(l.time), 2) + "s";
  if (l.odometry) t += "  v=" + fixed(l.odometry->speed * 3.6, 1) + " km/h";
  if (l.active) {
    t += "  roadworks=" + std::to_string(l.active->sites.size());
    for (const auto& rw : l.active->sites)
      t += "  #" + std::to_string(rw.id) + " L=" + fixed(rw.length_m, 1) + "m D=" + fixed(rw.depth_m, 1) + "m";
  }
  if (l.detections) t += "  boxes=" + std::to_string(l.detections->items.size());
  return t;
}

void annotate(cv::Mat& canvas, const FrameLayers& l, const AnnotateOptions& o) {
  const double font = std::max(0.4, 0.55 * canvas.cols / 1280.0);
  if (o.roadworks && l.active && l.camera && l.camera->width > 0) {
    const Pose2 pose = l.odometry ? l.odometry->pose : l.active->vehicle_pose;
    draw_roadworks(canvas, *l.active, *l.camera, pose, o);
  }
  // Packets that do not say which image size their pixels refer to are taken as the camera's.
  const double fallback = l.camera && l.camera->width > 0 ? static_cast<double>(canvas.cols) / l.camera->width : 1.0;
  if (o.contours && l.contours) draw_contours(canvas, *l.contours, fallback);
  if (o.detections && l.detections) draw_detections(canvas, *l.detections, font, fallback);
  if (o.status_bar) {
    const int h = std::max(18, cvRound(30 * font / 0.55));
    cv::Mat bar = canvas(cv::Rect(0, 0, canvas.cols, std::min(h, canvas.rows)));
    bar *= 0.35;  // darkened rather than opaque so the scene stays visible
    cv::putText(canvas, status_text(l), cv::Point(6, std::min(h, canvas.rows) - cvRound(8 * font / 0.55)),
                cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
}

}  // namespace roadwork::outputs
