// How completely a detected hull covers a true site outline, which the reference points alone do
// not show: a hull can have its start, end and far corner right and still miss a corner of the
// site (the kerb-side end of a barrier row across the lane, say).
#pragma once

#include <utility>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::eval {

struct OutlineResult {
  double truth_length_m = 0.0;   // perimeter of the true outline
  double covered_length_m = 0.0; // of it, within the tolerance of the detected hull (inside counts)
  double coverage = 0.0;         // covered / truth length; 0 for an empty outline or hull
  double hull_mean_m = 0.0;      // distance from the hull's boundary to the true outline: mean
  double hull_max_m = 0.0;       // ... and max, over points every `step` along the boundary
  std::vector<std::pair<Vec2, Vec2>> uncovered;  // pieces of the true outline beyond the tolerance
};

// `truth` and `hull`: rings without the closing point, any common frame (UTM is fine: the maths
// runs relative to the outline's first point). `step`: sampling interval along both rings (m).
OutlineResult measure_outline(const Polyline& truth, const Polyline& hull, double tolerance, double step = 0.05);

// The points relative to `origin`: keeps cross products well conditioned at northings of
// several million metres.
Polyline shifted(const Polyline& pts, const Vec2& origin);

// Distance from `p` to the polygon `hull` (0 inside or on it) and to a closed ring's edges.
double distance_to_convex(const Vec2& p, const Polyline& hull);
double distance_to_ring(const Vec2& p, const Polyline& ring);

}  // namespace roadwork::eval
