// The contour of one static roadwork object, averaged over its repeated LiDAR observations.
//
// The ECU's contour points carry ~10 cm noise per frame. The object keeps its last `window`
// observations (local world frame). Its averaged contour takes the latest observation as the
// template; every kept observed point within `merge_radius` joins its nearest template point,
// which moves to the mean of what joined it (a few passes, k-means style, so it settles on the
// true point rather than on the noisy template, and the two ends of a small board stay apart). A template point found in fewer than `min_support` observations (a
// spurious return) is left out. Every point returned is a mean of observed points: no geometry
// is made up, and what the sensor no longer sees leaves the estimate with the window.
#pragma once

#include <deque>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::aggregation {

struct PointParams {
  double merge_radius = 0.35;  // m: observed points this close to a template point average into it
  int window = 32;             // observations kept per object
  int min_support = 3;         // observations a point must be found in (fewer kept: all of them)
  int max_points = 256;        // points kept per observation (memory bound for long walls)
};

class ObjectPoints {
 public:
  explicit ObjectPoints(const PointParams& p = PointParams()) : params_(p) {}

  // One observation of the object's contour (ordered as the ECU gives it).
  void add(const Polyline& contour);
  // Averaged points, in the latest observation's order.
  const Polyline& points() const;
  Vec2 centroid() const;
  int observations() const { return observations_; }
  bool empty() const { return history_.empty(); }
  // Takes over another object's observations (the same physical object seen under two ids).
  void absorb(const ObjectPoints& other);

 private:
  PointParams params_;
  std::deque<Polyline> history_;  // oldest first
  int observations_ = 0;
  mutable Polyline cache_;
  mutable Polyline previous_;  // the last estimate, to start the next one from
  mutable Polyline centre_, sum_, obs_sum_;  // scratch
  mutable std::vector<int> found_, in_obs_;
  mutable bool dirty_ = true;
};

}  // namespace roadwork::aggregation
