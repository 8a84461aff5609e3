#include "eval_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <roadwork/messages.h>

namespace roadwork::eval {
namespace {

constexpr int kPanel = 520;   // panel width and height of the drawing area (px)
constexpr int kTitle = 30;    // title strip above each panel (px)
constexpr int kColumns = 3;
constexpr double kLaneWidthM = 3.5;

const cv::Scalar kBackground(246, 246, 242);
const cv::Scalar kRoad(205, 205, 205);
const cv::Scalar kTruth(200, 90, 20);       // blue
const cv::Scalar kHull(40, 40, 220);        // red
const cv::Scalar kRaw(0, 140, 255);         // orange
const cv::Scalar kUncovered(200, 0, 200);    // magenta: true outline the hull misses
const cv::Scalar kDistractor(120, 120, 120);
const cv::Scalar kText(30, 30, 30);

struct Extent {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  void add(const Vec2& p) {
    x0 = std::min(x0, p.x()); y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x()); y1 = std::max(y1, p.y());
  }
  void add(const Polyline& ps) { for (const auto& p : ps) add(p); }
  bool empty() const { return x0 > x1; }
};

// World (UTM) -> panel pixels, north up, square metres.
class View {
 public:
  View(const Extent& e, double margin_fraction, double min_margin_m, double min_side_m) {
    const double w = std::max(e.x1 - e.x0, 1.0), h = std::max(e.y1 - e.y0, 1.0);
    const double side = std::max(min_side_m, std::max(w, h) * (1 + 2 * margin_fraction) + 2 * min_margin_m);
    cx_ = 0.5 * (e.x0 + e.x1);
    cy_ = 0.5 * (e.y0 + e.y1);
    m_per_px_ = side / kPanel;
  }
  cv::Point2d px(const Vec2& p) const { return {(p.x() - cx_) / m_per_px_ + kPanel / 2.0, kPanel / 2.0 - (p.y() - cy_) / m_per_px_}; }
  double m_per_px() const { return m_per_px_; }

 private:
  double cx_ = 0, cy_ = 0, m_per_px_ = 1;
};

constexpr int kShift = 3;
cv::Point fixed_point(const cv::Point2d& p) { return {cvRound(p.x * (1 << kShift)), cvRound(p.y * (1 << kShift))}; }

std::vector<cv::Point> points(const Polyline& ps, const View& v) {
  std::vector<cv::Point> out;
  for (const auto& p : ps) out.push_back(fixed_point(v.px(p)));
  return out;
}

void poly(cv::Mat& img, const Polyline& ps, const View& v, bool closed, const cv::Scalar& c, int thick) {
  if (ps.size() < 2) return;
  cv::polylines(img, points(ps, v), closed, c, thick, cv::LINE_AA, kShift);
}

void fill(cv::Mat& img, const Polyline& ps, const View& v, const cv::Scalar& c) {
  if (ps.size() < 3) return;
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{points(ps, v)}, c, cv::LINE_AA, kShift);
}

std::string fixed(double v, int d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", d, v);
  return buf;
}

cv::Scalar object_color(const std::string& cls) {
  const int c = class_from_name(cls);
  switch (c) {
    case kBarrier: return cv::Scalar(90, 90, 230);
    case kTrafficCone: return cv::Scalar(40, 150, 255);
    case kPanelPassLeft:
    case kPanelPassRight: return cv::Scalar(120, 120, 250);
    default: return kDistractor;
  }
}

void draw_road(cv::Mat& img, const TruthFile& truth, const View& v) {
  const int lane = std::max(3, cvRound(kLaneWidthM / v.m_per_px()));
  for (const auto& r : truth.routes) poly(img, r, v, false, kRoad, lane);
  for (const auto& r : truth.routes) poly(img, r, v, false, cv::Scalar(255, 255, 255), 1);
  for (const auto& o : truth.objects) {
    fill(img, o.footprint, v, object_color(o.class_name));
    poly(img, o.footprint, v, true, cv::Scalar(60, 60, 60), 1);
  }
}

void cross(cv::Mat& img, const cv::Point2d& p, const cv::Scalar& c, double r) {
  cv::line(img, fixed_point(p + cv::Point2d(-r, -r)), fixed_point(p + cv::Point2d(r, r)), c, 2, cv::LINE_AA, kShift);
  cv::line(img, fixed_point(p + cv::Point2d(-r, r)), fixed_point(p + cv::Point2d(r, -r)), c, 2, cv::LINE_AA, kShift);
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.42, const cv::Scalar& c = kText) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

void reference_points(cv::Mat& img, const ReferencePoints& t, const ReferencePoints* d, const View& v) {
  const Vec2 tp[3] = {t.start, t.end, t.far_corner};
  for (int k = 0; k < 3; ++k) {
    const cv::Point2d a = v.px(tp[k]);
    if (d) {
      const Vec2 dp[3] = {d->start, d->end, d->far_corner};
      const cv::Point2d b = v.px(dp[k]);
      cv::line(img, fixed_point(a), fixed_point(b), cv::Scalar(0, 0, 0), 1, cv::LINE_AA, kShift);
      cross(img, b, kHull, 4);
      text(img, fixed((tp[k] - dp[k]).norm(), 2) + " m", cv::Point(cvRound(b.x) + 6, cvRound(b.y) - 6), 0.38);
    }
    cv::circle(img, fixed_point(a), 4 << kShift, kTruth, cv::FILLED, cv::LINE_AA, kShift);
  }
}

void scale_bar(cv::Mat& img, const View& v) {
  const double target = kPanel / 5.0 * v.m_per_px();
  const double steps[] = {0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000};
  double len = steps[0];
  for (double s : steps)
    if (s <= target) len = s;
  const int px = cvRound(len / v.m_per_px());
  const cv::Point a(12, kPanel - 14), b(12 + px, kPanel - 14);
  cv::line(img, a, b, kText, 2);
  cv::line(img, a + cv::Point(0, -4), a + cv::Point(0, 4), kText, 1);
  cv::line(img, b + cv::Point(0, -4), b + cv::Point(0, 4), kText, 1);
  text(img, (len >= 1 ? fixed(len, 0) : fixed(len, 1)) + " m", cv::Point(16 + px, kPanel - 10));
}

void legend(cv::Mat& img) {
  const int x = kPanel - 196, y = kPanel - 112;
  cv::rectangle(img, cv::Rect(x - 8, y - 16, 198, 120), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, cv::Rect(x - 8, y - 16, 198, 120), cv::Scalar(180, 180, 180), 1);
  cv::line(img, {x, y}, {x + 24, y}, kTruth, 2, cv::LINE_AA);
  text(img, "true outline", {x + 32, y + 4});
  cv::line(img, {x, y + 20}, {x + 24, y + 20}, kHull, 2, cv::LINE_AA);
  text(img, "detected hull", {x + 32, y + 24});
  cv::line(img, {x, y + 40}, {x + 24, y + 40}, kRaw, 1, cv::LINE_AA);
  text(img, "detected raw", {x + 32, y + 44});
  cv::circle(img, {x + 6, y + 60}, 4, kTruth, cv::FILLED, cv::LINE_AA);
  cross(img, cv::Point2d(x + 18, y + 60), kHull, 4);
  text(img, "true / detected points", {x + 32, y + 64});
  cv::line(img, {x, y + 80}, {x + 24, y + 80}, kUncovered, 4, cv::LINE_AA);
  text(img, "outline not covered", {x + 32, y + 84});
}

// The parts of a true outline farther than the tolerance from its hull, drawn over it.
void uncovered(cv::Mat& img, const OutlineResult& o, const View& v) {
  for (const auto& [a, b] : o.uncovered)
    cv::line(img, fixed_point(v.px(a)), fixed_point(v.px(b)), kUncovered, 4, cv::LINE_AA, kShift);
}

struct Panel {
  std::string title;
  Extent extent;
  bool overview = false;
};

}  // namespace

bool write_map(const std::string& png_path, const TruthFile& truth, const DetectedFile& detected, const Evaluation& ev,
               std::string* error) {
  std::vector<int> match_of_truth(truth.sites.size(), -1);
  for (size_t i = 0; i < ev.matched.size(); ++i) match_of_truth[ev.matched[i].truth] = static_cast<int>(i);

  std::vector<Panel> panels;
  Panel overview;
  overview.overview = true;
  overview.title = "overview: " + std::to_string(ev.matched.size()) + "/" + std::to_string(truth.sites.size()) +
                   " sites found, " + std::to_string(ev.false_sites.size()) + " false" +
                   (ev.overall.points ? ", mean " + fixed(ev.overall.mean, 2) + " m, max " + fixed(ev.overall.max, 2) + " m"
                                      : std::string());
  for (const auto& r : truth.routes) overview.extent.add(r);
  for (const auto& s : truth.sites) overview.extent.add(s.outline);
  for (const auto& d : detected.sites) overview.extent.add(d.hull);
  panels.push_back(overview);
  for (size_t t = 0; t < truth.sites.size(); ++t) {
    Panel p;
    const auto& s = truth.sites[t];
    p.extent.add(s.outline);
    p.title = "site " + std::to_string(s.site_id) + (s.name.empty() ? "" : " " + s.name);
    if (match_of_truth[t] >= 0) {
      const auto& m = ev.matched[static_cast<size_t>(match_of_truth[t])];
      p.extent.add(detected.sites[m.detected].hull);
      p.title += ": #" + std::to_string(detected.sites[m.detected].roadwork_id) + ", mean " +
                 fixed((m.errors[0] + m.errors[1] + m.errors[2]) / 3, 2) + " m, outline " + fixed(m.outline.coverage, 2);
    } else {
      p.title += ": MISSED";
    }
    panels.push_back(p);
  }
  for (const auto& f : ev.false_sites) {
    Panel p;
    const auto& d = detected.sites[f.detected];
    p.extent.add(d.hull);
    p.extent.add(d.raw);
    p.title = "false roadwork #" + std::to_string(d.roadwork_id) + (f.duplicate_of ? " (duplicate)" : "");
    panels.push_back(p);
  }

  const int cols = std::min<int>(kColumns, static_cast<int>(panels.size()));
  const int rows = (static_cast<int>(panels.size()) + cols - 1) / cols;
  cv::Mat map(rows * (kPanel + kTitle), cols * kPanel, CV_8UC3, cv::Scalar(255, 255, 255));

  for (size_t i = 0; i < panels.size(); ++i) {
    const Panel& p = panels[i];
    const int col = static_cast<int>(i) % cols, row = static_cast<int>(i) / cols;
    cv::Mat title = map(cv::Rect(col * kPanel, row * (kPanel + kTitle), kPanel, kTitle));
    text(title, p.title, cv::Point(8, 20), 0.5);
    cv::Mat img = map(cv::Rect(col * kPanel, row * (kPanel + kTitle) + kTitle, kPanel, kPanel));
    img.setTo(kBackground);
    if (p.extent.empty()) {
      text(img, "nothing to draw", cv::Point(kPanel / 2 - 60, kPanel / 2));
    } else {
      // Site panels show at least 30 m, so a small detection keeps the road around it.
      const View v = p.overview ? View(p.extent, 0.05, 10.0, 50.0) : View(p.extent, 0.15, 5.0, 30.0);
      draw_road(img, truth, v);
      for (const auto& s : truth.sites) poly(img, s.outline, v, true, kTruth, 2);
      for (const auto& d : detected.sites) {
        poly(img, d.raw, v, true, kRaw, 1);
        poly(img, d.hull, v, true, kHull, 2);
      }
      for (const auto& m : ev.matched) uncovered(img, m.outline, v);
      if (!p.overview)
        for (size_t t = 0; t < truth.sites.size(); ++t) {
          const ReferencePoints* dref = nullptr;
          if (match_of_truth[t] >= 0) dref = &detected.sites[ev.matched[static_cast<size_t>(match_of_truth[t])].detected].ref;
          reference_points(img, truth.sites[t].ref, dref, v);
        }
      if (p.overview) {
        for (const auto& s : truth.sites) {
          Extent e;
          e.add(s.outline);
          text(img, std::to_string(s.site_id), cv::Point(cvRound(v.px(Vec2(e.x1, e.y1)).x) + 4, cvRound(v.px(Vec2(e.x1, e.y1)).y)),
               0.45, kTruth);
        }
        legend(img);
      }
      scale_bar(img, v);
    }
    cv::rectangle(img, cv::Rect(0, 0, kPanel, kPanel), cv::Scalar(190, 190, 190), 1);
  }
  try {
    if (!cv::imwrite(png_path, map)) {
      *error = "cannot write map " + png_path;
      return false;
    }
  } catch (const cv::Exception& e) {
    *error = "cannot write map " + png_path + ": " + e.what();
    return false;
  }
  return true;
}

}  // namespace roadwork::eval
