// Grouping rules: whether two roadwork objects belong to the same site (DESIGN §4.6).
//
// Both rules take the gap between the two objects (closest pair of their points) apart into a
// longitudinal and a lateral part and compare them with the class-pair thresholds: panel-panel
// 12 m, barrier-barrier 2 m, barrier-other 6 m, lateral 1.5 m.
//   paper        the parts along and across the vehicle's current heading. In a bend this
//                lines up panels on opposite sides of the road (the paper's named limitation).
//   curve_aware  the parts along and across the road at the gap, the road following the driven
//                trail behind the vehicle and an arc of the current curvature (yaw rate / speed)
//                ahead; and vertical panels of opposite pass direction are never grouped with each
//                other directly (they stand on opposite sides of the traffic they guide). They
//                may still share a site through another object, e.g. a barrier between them.
#pragma once

#include <memory>
#include <string>

#include <roadwork/messages.h>

#include "driven_path.h"

namespace roadwork::aggregation {

struct GapParams {
  double panel_panel = 12.0;      // m, longitudinal, vertical panel to vertical panel
  double barrier_barrier = 2.0;   // m, longitudinal, barrier to barrier
  double barrier_other = 6.0;     // m, longitudinal, barrier to any other object
  double other = 12.0;            // m, longitudinal, pairs the paper does not name (cones)
  double lateral = 1.5;           // m, lateral, any pair

  double longitudinal(int class_a, int class_b) const;
};

// What a rule sees of one object.
struct ObjectView {
  int class_id = -1;
  const Polyline* points = nullptr;  // averaged contour points, local world frame
};

// The state of the drive at this firing.
struct FrameContext {
  Timestamp t = 0;
  Pose2 pose;
  double speed = 0.0;     // m/s
  double yaw_rate = 0.0;  // rad/s
  const DrivenPath* path = nullptr;
};

struct Gap {
  double longitudinal = 0.0;
  double lateral = 0.0;
};

class GroupingRule {
 public:
  virtual ~GroupingRule() = default;
  virtual const char* name() const = 0;
  virtual void begin_frame(const FrameContext& frame) = 0;
  // The gap between two objects in the rule's frame.
  virtual Gap gap(const ObjectView& a, const ObjectView& b) const = 0;
  // Whether a and b may be in one site.
  virtual bool compatible(const ObjectView& a, const ObjectView& b) const;

 protected:
  explicit GroupingRule(const GapParams& gaps) : gaps_(gaps) {}
  GapParams gaps_;
};

struct CurveParams {
  double curvature_time_constant_s = 0.5;  // smoothing of yaw rate / speed
  double min_speed = 1.0;                  // m/s; below it the curvature is held
  double max_curvature = 0.1;              // 1/m (10 m radius)
  bool panel_direction = true;             // opposite pass directions never group directly
};

std::unique_ptr<GroupingRule> make_paper_rule(const GapParams& gaps);
std::unique_ptr<GroupingRule> make_curve_aware_rule(const GapParams& gaps, const CurveParams& curve);

// Closest pair of points between two point sets; false if either is empty.
bool closest_pair(const Polyline& a, const Polyline& b, Vec2* pa, Vec2* pb);

}  // namespace roadwork::aggregation
