// ObjectPoints: the averaging of one object's contour points over its LiDAR frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include <roadwork/geometry.h>

#include "object_points.h"

namespace {

using roadwork::Polyline;
using roadwork::Vec2;
using roadwork::aggregation::ObjectPoints;

// The observed points: each true point with Gaussian noise, in a random order per frame.
Polyline observe(const Polyline& truth, double sd, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, sd);
  Polyline out;
  for (const Vec2& p : truth) out.push_back(p + Vec2(noise(rng), noise(rng)));
  std::shuffle(out.begin(), out.end(), rng);
  return out;
}

// Distance from `p` to the nearest of `pts`.
double nearest(const Vec2& p, const Polyline& pts) {
  double best = 1e9;
  for (const Vec2& q : pts) best = std::min(best, (p - q).norm());
  return best;
}

TEST(ObjectPoints, TheTwoEndsOfABoardStayApartUnderNoise) {
  // A 0.3 m board under 10 cm noise, closer than the merge radius: matching each frame's points
  // one by one to the nearest would swap the ends and pull both to the middle.
  const Polyline board = {Vec2(20.0, -3.0), Vec2(20.0, -3.3)};
  std::mt19937 rng(3);
  ObjectPoints obj;
  for (int i = 0; i < 300; ++i) obj.add(observe(board, 0.10, rng));
  const Polyline& pts = obj.points();
  ASSERT_EQ(pts.size(), 2u);
  for (const Vec2& end : board) EXPECT_LT(nearest(end, pts), 0.06);
}

TEST(ObjectPoints, AveragingBeatsTheNoiseOfOneScan) {
  // A cone's four footprint corners, 10 cm noise per scan: the averaged corners lie well within
  // a single scan's error.
  const Polyline cone = {Vec2(5.0, 2.0), Vec2(5.3, 2.0), Vec2(5.3, 2.3), Vec2(5.0, 2.3)};
  std::mt19937 rng(11);
  ObjectPoints obj;
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    obj.add(observe(cone, 0.10, rng));
    if (i < 40) continue;  // let the window fill
    for (const Vec2& c : cone) worst = std::max(worst, nearest(c, obj.points()));
  }
  EXPECT_LT(worst, 0.08);
  EXPECT_EQ(obj.points().size(), 4u);
}

TEST(ObjectPoints, ABoardSeenEdgeOnKeepsBothEnds) {
  // Passing the board, the sensor sees it edge-on and reports one point: the other end, seen in
  // the frames before, must stay.
  const Polyline board = {Vec2(20.0, -3.0), Vec2(20.0, -3.3)};
  std::mt19937 rng(5);
  ObjectPoints obj;
  for (int i = 0; i < 40; ++i) obj.add(observe(board, 0.05, rng));
  for (int i = 0; i < 5; ++i) obj.add(observe({board[0]}, 0.05, rng));
  const Polyline& pts = obj.points();
  ASSERT_EQ(pts.size(), 2u);
  for (const Vec2& end : board) EXPECT_LT(nearest(end, pts), 0.08);
}

TEST(ObjectPoints, AStrayReturnNeverBecomesAPoint) {
  const Polyline cone = {Vec2(5.0, 2.0), Vec2(5.3, 2.3)};
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> stray(-0.6, 0.6);
  ObjectPoints obj;
  for (int i = 0; i < 100; ++i) {
    Polyline frame = observe(cone, 0.05, rng);
    // Every tenth frame one return lands somewhere else near the cone, never twice in a place.
    // (Not in the object's first frame: a stray there starts a slot as real as the others.)
    if (i % 10 == 5) frame.push_back(Vec2(5.15 + stray(rng), 2.15 + stray(rng)));
    obj.add(frame);
  }
  EXPECT_EQ(obj.points().size(), 2u);
}

// The 10 m of a barrier row at y = -3 that the sensor sees in frame i, as the car drives along
// it at 1 m a frame (points every 0.5 m).
Polyline row_stretch(int i) {
  Polyline seen;
  for (double x = i; x <= i + 10.0; x += 0.5) seen.push_back(Vec2(x, -3.0));
  return seen;
}

// Every point on the row's line, the first before x `start_below`, the last beyond `end_above`.
void expect_row(const Polyline& pts, double start_below, double end_above) {
  double x0 = 1e9, x1 = -1e9;
  for (const Vec2& p : pts) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    EXPECT_NEAR(p.y(), -3.0, 0.1);
  }
  EXPECT_LT(x0, start_below);
  EXPECT_GT(x1, end_above);
}

TEST(ObjectPoints, ALongRowKeepsWhatTheSensorSawEarlier) {
  // A barrier row seen in a stretch that slides along it as the car drives: every part seen in
  // min_support (3) frames stays, from x = 2 (frames 0-2) to x = 67 (frames 57-59).
  std::mt19937 rng(23);
  ObjectPoints obj;
  for (int i = 0; i < 60; ++i) obj.add(observe(row_stretch(i), 0.05, rng));
  expect_row(obj.points(), 2.3, 66.7);
}

TEST(ObjectPoints, AOneKilometreRowSettlesWhatTheCarHasPassed) {
  // The same sliding stretch along 1 km of row: the points still matched stay those near the
  // stretch in view, the passed part settles with both ends of the row kept, and the settled
  // hull is the hull of the settled points.
  std::mt19937 rng(31);
  ObjectPoints obj;
  size_t most_matched = 0;
  for (int i = 0; i < 1000; ++i) {
    obj.add(observe(row_stretch(i), 0.05, rng));
    most_matched = std::max(most_matched, obj.size());
  }
  EXPECT_LT(most_matched, 150u);  // 32 frames of 1 m and the 10 m in view, at 0.5 m spacing
  EXPECT_GT(obj.settled_size(), 1500u);
  const Polyline pts = obj.points();
  expect_row(pts, 2.3, 1006.7);
  const Polyline settled(pts.begin(), pts.begin() + static_cast<long>(obj.settled_size()));
  const Polyline hull = roadwork::geometry::convex_hull(settled), kept = obj.settled_hull();
  ASSERT_EQ(kept.size(), hull.size());
  for (const Vec2& v : hull) EXPECT_LT(nearest(v, kept), 1e-9);
  // A glimpse of the passed part again adds no point there.
  const size_t before = pts.size();
  obj.add(observe({Vec2(100.0, -3.0), Vec2(100.5, -3.0), Vec2(101.0, -3.0)}, 0.05, rng));
  EXPECT_EQ(obj.points().size(), before);
}

TEST(ObjectPoints, AbsorbingAPieceKeepsBothPiecesPoints) {
  // Two pieces of one barrier row under two ids, fused into one object.
  std::mt19937 rng(29);
  ObjectPoints a, b;
  const Polyline left = {Vec2(0.0, 0.0), Vec2(2.0, 0.0)}, right = {Vec2(2.6, 0.0), Vec2(4.6, 0.0)};
  for (int i = 0; i < 20; ++i) {
    a.add(observe(left, 0.03, rng));
    b.add(observe(right, 0.03, rng));
  }
  a.absorb(b);
  EXPECT_EQ(a.observations(), 40);
  for (const Vec2& p : {left[0], left[1], right[0], right[1]}) EXPECT_LT(nearest(p, a.points()), 0.06);
}

}  // namespace
