#include "roadwork_sim/topdown.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace roadwork::sim {

namespace {

cv::Scalar class_color(ObjectKind k) {
  switch (k) {
    case ObjectKind::kBarrier: return {40, 40, 220};
    case ObjectKind::kTrafficCone: return {0, 140, 255};
    case ObjectKind::kPanelPassLeft: return {200, 40, 200};
    case ObjectKind::kPanelPassRight: return {220, 120, 20};
    case ObjectKind::kWall: return {90, 90, 90};
    case ObjectKind::kParkedCar: return {140, 110, 80};
    case ObjectKind::kPole: return {60, 60, 60};
    case ObjectKind::kPost: return {120, 120, 200};
    case ObjectKind::kBin: return {60, 160, 230};
    case ObjectKind::kBuilding: return {200, 200, 205};
    case ObjectKind::kTree: return {60, 130, 60};
    default: return {0, 0, 0};
  }
}

}  // namespace

cv::Mat render_topdown(const World& world, const GroundTruth* truth, const TopdownOptions& opt) {
  // Bounds: the driven path (one lap) and every scenario object.
  Vec2 lo(1e18, 1e18), hi(-1e18, -1e18);
  auto grow = [&](const Vec2& p) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); };
  const Polyline route = world.route.polyline(2.0);
  for (const auto& p : route) grow(p);
  for (const auto& o : world.objects)
    if (!o.scenery()) grow(o.center);
  lo -= Vec2(opt.margin_m, opt.margin_m);
  hi += Vec2(opt.margin_m, opt.margin_m);
  Vec2 span = hi - lo;
  const double scale = opt.max_size / std::max(span.x(), span.y());
  // Thin scenes get room above and below so that the legend fits.
  const double min_h = (opt.legend ? 300.0 : 200.0) / scale;
  for (int axis = 0; axis < 2; ++axis)
    if (span[axis] < min_h) {
      lo[axis] -= 0.5 * (min_h - span[axis]);
      hi[axis] += 0.5 * (min_h - span[axis]);
    }
  span = hi - lo;
  const int w = std::max(200, static_cast<int>(span.x() * scale)), h = std::max(200, static_cast<int>(span.y() * scale));
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(world.ground_color.b, world.ground_color.g, world.ground_color.r));
  auto px = [&](const Vec2& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() - lo.x()) * scale * 16)),
                     static_cast<int>(std::lround((hi.y() - p.y()) * scale * 16)));
  };
  auto pxi = [&](const Vec2& p) { const cv::Point q = px(p); return cv::Point(q.x / 16, q.y / 16); };
  auto fill = [&](const Polyline& poly, const cv::Scalar& c) {
    std::vector<cv::Point> pts;
    for (const auto& p : poly) pts.push_back(px(p));
    if (pts.size() >= 3) cv::fillConvexPoly(img, pts.data(), static_cast<int>(pts.size()), c, cv::LINE_AA, 4);
  };
  for (const auto& g : world.ground) fill(g.polygon, cv::Scalar(g.color.b, g.color.g, g.color.r));
  for (const auto& o : world.objects) {
    if (o.scenery() && !opt.scenery) continue;
    const cv::Scalar c = class_color(o.kind);
    if (o.kind == ObjectKind::kTree) {
      cv::circle(img, pxi(o.center), std::max(2, static_cast<int>(o.model.width / 2 * scale)), c, -1, cv::LINE_AA);
      continue;
    }
    fill(o.model.footprint, c);
    // Small objects get a marker so they stay visible at any scale.
    if (o.model.footprint.size() >= 3 && o.radius * scale < 3 && !o.scenery())
      cv::circle(img, pxi(o.center), 3, c, -1, cv::LINE_AA);
  }
  // Ego path with direction ticks.
  for (size_t i = 0; i + 1 < route.size(); ++i)
    cv::line(img, px(route[i]), px(route[i + 1]), cv::Scalar(255, 160, 40), 2, cv::LINE_AA, 4);
  for (size_t i = 10; i < route.size(); i += 25) {
    const Vec2 d = (route[i] - route[i - 1]).normalized();
    cv::arrowedLine(img, pxi(route[i] - 3 * d), pxi(route[i] + 3 * d), cv::Scalar(255, 160, 40), 2, cv::LINE_AA, 0, 0.6);
  }
  cv::circle(img, pxi(route.front()), 6, cv::Scalar(255, 160, 40), -1, cv::LINE_AA);
  if (truth) {
    for (const auto& s : truth->sites) {
      if (s.hull.size() >= 3) {
        std::vector<cv::Point> pts;
        for (const auto& p : s.hull) pts.push_back(px(p));
        cv::polylines(img, pts, true, cv::Scalar(0, 230, 255), 2, cv::LINE_AA, 4);
      }
      for (const auto& v : s.visible_vertices) cv::circle(img, pxi(v), 2, cv::Scalar(255, 255, 255), -1, cv::LINE_AA);
      if (s.visible_vertices.empty()) continue;
      cv::circle(img, pxi(s.reference.start), 7, cv::Scalar(0, 200, 0), 2, cv::LINE_AA);
      cv::circle(img, pxi(s.reference.end), 7, cv::Scalar(0, 0, 230), 2, cv::LINE_AA);
      cv::circle(img, pxi(s.reference.far_corner), 7, cv::Scalar(230, 230, 0), 2, cv::LINE_AA);
      Vec2 top = s.hull.empty() ? s.reference.start : s.hull[0];
      for (const auto& p : s.hull) if (p.y() > top.y()) top = p;
      cv::putText(img, "#" + std::to_string(s.site_id) + " " + s.name, pxi(top) + cv::Point(4, -8),
                  cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
      cv::putText(img, "#" + std::to_string(s.site_id) + " " + s.name, pxi(top) + cv::Point(4, -8),
                  cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 230, 255), 1, cv::LINE_AA);
    }
  }
  // Scale bar and legend.
  double bar = 10.0;
  while (bar * scale < 60) bar *= 2;
  cv::line(img, cv::Point(20, h - 20), cv::Point(20 + static_cast<int>(bar * scale), h - 20), cv::Scalar(255, 255, 255), 3);
  cv::putText(img, std::to_string(static_cast<int>(bar)) + " m", cv::Point(20, h - 28), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  if (opt.legend) {
    const ObjectKind kinds[] = {ObjectKind::kBarrier, ObjectKind::kTrafficCone, ObjectKind::kPanelPassLeft,
                                ObjectKind::kPanelPassRight, ObjectKind::kWall, ObjectKind::kParkedCar,
                                ObjectKind::kPole, ObjectKind::kPost, ObjectKind::kBin};
    int y = 18;
    cv::rectangle(img, cv::Rect(8, 4, 190, 20 * 13 + 10), cv::Scalar(30, 30, 30), -1);
    cv::putText(img, world.name, cv::Point(14, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    for (auto k : kinds) {
      y += 20;
      cv::rectangle(img, cv::Rect(14, y - 10, 14, 12), class_color(k), -1);
      cv::putText(img, object_kind_name(k), cv::Point(34, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    }
    y += 20;
    cv::line(img, cv::Point(14, y - 4), cv::Point(28, y - 4), cv::Scalar(255, 160, 40), 2);
    cv::putText(img, "ego path", cv::Point(34, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    y += 20;
    cv::line(img, cv::Point(14, y - 4), cv::Point(28, y - 4), cv::Scalar(0, 230, 255), 2);
    cv::putText(img, "site outline", cv::Point(34, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    y += 20;
    cv::circle(img, cv::Point(21, y - 4), 5, cv::Scalar(0, 200, 0), 2);
    cv::circle(img, cv::Point(41, y - 4), 5, cv::Scalar(0, 0, 230), 2);
    cv::circle(img, cv::Point(61, y - 4), 5, cv::Scalar(230, 230, 0), 2);
    cv::putText(img, "start/end/far", cv::Point(72, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  return img;
}

}  // namespace roadwork::sim
