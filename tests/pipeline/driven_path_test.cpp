// DrivenPath: the ego trail, and the driving frame of a site found on it without copying it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <roadwork/geometry.h>

#include "driven_path.h"

namespace {

using roadwork::Polyline;
using roadwork::Pose2;
using roadwork::Vec2;
using roadwork::aggregation::DrivenPath;

// The trail from `odometer_from` on, as the aggregator once sliced it before each driving frame.
Polyline slice(const DrivenPath& path, double odometer_from) {
  const auto& odo = path.odometers();
  size_t i = static_cast<size_t>(std::upper_bound(odo.begin(), odo.end(), odometer_from) - odo.begin());
  if (i > 0) --i;
  if (path.points().size() >= 2 && i + 2 > path.points().size()) i = path.points().size() - 2;
  return Polyline(path.points().begin() + static_cast<long>(i), path.points().end());
}

TEST(DrivenPath, DrivingFrameIsTheSdkFunctionOnTheTrailSlice) {
  // A winding drive of 3 km with a loop back past itself, sites' points anywhere near it, and
  // trail pruning on the way: every answer equals geometry::driving_frame on the copied slice.
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> off(-30.0, 30.0), u(0.0, 1.0);
  DrivenPath path;
  Pose2 pose{0.0, 0.0, 0.0};
  size_t checked = 0;
  for (int step = 0; step < 4000; ++step) {
    const double curvature = 0.02 * std::sin(step / 150.0);
    pose.yaw += curvature * 0.8;
    pose.x += 0.8 * std::cos(pose.yaw);
    pose.y += 0.8 * std::sin(pose.yaw);
    path.add(pose);
    if (step % 500 == 499) path.prune_before(path.odometer() - 600.0);
    if (step % 7 != 0) continue;
    Polyline pts;
    const int n = 1 + static_cast<int>(u(rng) * 20);
    for (int i = 0; i < n; ++i) pts.push_back(pose.position() + Vec2(off(rng), off(rng)) * (1 + 10 * u(rng)));
    const double from = path.odometer() - u(rng) * 800.0;
    Vec2 p1(0, 0), h1(1, 0), p2(0, 0), h2(1, 0);
    const bool a = path.driving_frame(from, pts, &p1, &h1);
    const bool b = roadwork::geometry::driving_frame(slice(path, from), pts, &p2, &h2);
    ASSERT_EQ(a, b);
    EXPECT_EQ(p1, p2) << "step " << step;
    EXPECT_EQ(h1, h2) << "step " << step;
    ++checked;
  }
  EXPECT_GT(checked, 500u);
}

}  // namespace
