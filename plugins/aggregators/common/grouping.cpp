#include "grouping.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <roadwork/geometry.h>

namespace roadwork::aggregation {

double GapParams::longitudinal(int a, int b) const {
  if (a == kBarrier && b == kBarrier) return barrier_barrier;
  if (a == kBarrier || b == kBarrier) return barrier_other;
  if (is_panel(a) && is_panel(b)) return panel_panel;
  return other;
}

bool closest_pair(const Polyline& a, const Polyline& b, Vec2* pa, Vec2* pb) {
  if (a.empty() || b.empty()) return false;
  double best = std::numeric_limits<double>::infinity();
  for (const Vec2& p : a)
    for (const Vec2& q : b) {
      const double d2 = (p - q).squaredNorm();
      if (d2 < best) { best = d2; *pa = p; *pb = q; }
    }
  return true;
}

bool GroupingRule::compatible(const ObjectView& a, const ObjectView& b) const {
  if (!a.points || !b.points || a.points->empty() || b.points->empty()) return false;
  const Gap g = gap(a, b);
  return g.longitudinal <= gaps_.longitudinal(a.class_id, b.class_id) && g.lateral <= gaps_.lateral;
}

namespace {

Gap split(const Vec2& delta, const Vec2& direction) {
  return Gap{std::abs(delta.dot(direction)), std::abs(geometry::cross(direction, delta))};
}

class PaperRule final : public GroupingRule {
 public:
  explicit PaperRule(const GapParams& g) : GroupingRule(g) {}
  const char* name() const override { return "paper"; }
  void begin_frame(const FrameContext& frame) override { heading_ = frame.pose.heading(); }
  Gap gap(const ObjectView& a, const ObjectView& b) const override {
    Vec2 pa, pb;
    if (!closest_pair(*a.points, *b.points, &pa, &pb)) return Gap{1e9, 1e9};
    return split(pb - pa, heading_);
  }

 private:
  Vec2 heading_{1, 0};
};

class CurveAwareRule final : public GroupingRule {
 public:
  CurveAwareRule(const GapParams& g, const CurveParams& c) : GroupingRule(g), curve_(c) {}
  const char* name() const override { return "curve_aware"; }

  void begin_frame(const FrameContext& frame) override {
    if (frame.speed >= curve_.min_speed) {
      const double k = std::clamp(frame.yaw_rate / frame.speed, -curve_.max_curvature, curve_.max_curvature);
      if (!has_curvature_) {
        curvature_ = k;
        has_curvature_ = true;
      } else {
        // First-order low-pass in time, so the estimate does not depend on the frame rate.
        const double dt = std::max(0.0, to_seconds(frame.t - last_t_));
        const double alpha = curve_.curvature_time_constant_s > 0
                                 ? 1.0 - std::exp(-dt / curve_.curvature_time_constant_s)
                                 : 1.0;
        curvature_ += alpha * (k - curvature_);
      }
    }
    last_t_ = frame.t;
    road_.set(frame.path, frame.pose, curvature_);
  }

  Gap gap(const ObjectView& a, const ObjectView& b) const override {
    Vec2 pa, pb;
    if (!closest_pair(*a.points, *b.points, &pa, &pb)) return Gap{1e9, 1e9};
    const RoadPoint rp = road_.locate(0.5 * (pa + pb));
    return split(pb - pa, rp.tangent);
  }

  bool compatible(const ObjectView& a, const ObjectView& b) const override {
    if (curve_.panel_direction && is_panel(a.class_id) && is_panel(b.class_id) && a.class_id != b.class_id)
      return false;
    return GroupingRule::compatible(a, b);
  }

  double curvature() const { return curvature_; }

 private:
  CurveParams curve_;
  RoadModel road_;
  double curvature_ = 0.0;
  bool has_curvature_ = false;
  Timestamp last_t_ = 0;
};

}  // namespace

std::unique_ptr<GroupingRule> make_paper_rule(const GapParams& gaps) { return std::make_unique<PaperRule>(gaps); }

std::unique_ptr<GroupingRule> make_curve_aware_rule(const GapParams& gaps, const CurveParams& curve) {
  return std::make_unique<CurveAwareRule>(gaps, curve);
}

}  // namespace roadwork::aggregation
