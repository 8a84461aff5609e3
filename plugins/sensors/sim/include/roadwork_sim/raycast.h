// Horizontal ray casting shared by the simulator's LiDAR models: where a ray enters and leaves a
// solid's convex footprint, and which bearings a footprint spans seen from a sensor.
#pragma once

#include <roadwork/geometry.h>

#include "roadwork_sim/path.h"
#include <roadwork/messages.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace roadwork::sim {

// Entry and exit distances of the ray o + t*d (|d| = 1) through a convex counter-clockwise
// polygon; false when it misses.
inline bool ray_polygon(const Vec2& o, const Vec2& d, const Polyline& poly, double* t_in, double* t_out) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec2 e0 = poly[i], e1 = poly[(i + 1) % n];
    const Vec2 edge = e1 - e0;
    const double num = geometry::cross(edge, o - e0);
    const double den = geometry::cross(edge, d);
    if (std::abs(den) < 1e-15) {
      if (num < 0) return false;
      continue;
    }
    const double t = -num / den;
    if (den > 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t1 < t0) return false;
  }
  if (t1 - t0 < 1e-9) return false;
  *t_in = t0;
  *t_out = t1;
  return true;
}

// Bearings [lo, hi] (rad, relative to `axis`, unwrapped so that hi - lo is the true span) under
// which a sensor at `o` sees the footprint's corners.
inline void bearing_span(const Vec2& o, double axis, const Polyline& footprint, double* lo, double* hi) {
  *lo = 1e9;
  *hi = -1e9;
  double prev = 0.0;
  for (size_t k = 0; k < footprint.size(); ++k) {
    const Vec2 d = footprint[k] - o;
    double a = wrap_angle(std::atan2(d.y(), d.x()) - axis);
    if (k > 0) a = prev + wrap_angle(a - prev);
    prev = a;
    *lo = std::min(*lo, a);
    *hi = std::max(*hi, a);
  }
}

}  // namespace roadwork::sim
