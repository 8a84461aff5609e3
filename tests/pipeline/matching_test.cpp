// Matchers: IoU gate, bottom-line tie-break, size exclusion, range, the Hungarian assignment,
// and what the 1.60 m assumed height does to cones under full and width-only IoU.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include <roadwork/geometry.h>

#include "box_matching.h"
#include "contour_projection.h"
#include "hungarian.h"

namespace m = roadwork::matching;
using roadwork::Box;
using roadwork::ContourBox;
using roadwork::ContourBoxes;
using roadwork::Detection;
using roadwork::Detections;
using roadwork::Vec2;

namespace {

Detection det(int cls, Box b, float score = 0.9f) {
  Detection d;
  d.class_id = cls;
  d.score = score;
  d.box = b;
  return d;
}

ContourBox contour(std::uint32_t id, Box b, double distance = 20.0) {
  ContourBox c;
  c.lidar_id = id;
  c.in_image = true;
  c.box = b;
  c.bottom_y = b.y1;
  c.distance = distance;
  return c;
}

}  // namespace

TEST(PaperMatcher, NeedsIouAboveThreshold) {
  Detections d;
  d.items = {det(roadwork::kPanelPassLeft, {100, 100, 200, 300})};
  ContourBoxes c;
  // Same width, contour box taller: IoU = 200 / 400 = 0.5 exactly -> not above 0.5.
  c.boxes = {contour(1, {100, 100, 200, 500})};
  EXPECT_TRUE(m::match_paper(d, c, m::MatchParams{}).items.empty());
  c.boxes = {contour(1, {100, 100, 200, 480})};  // IoU 200 / 380
  const auto r = m::match_paper(d, c, m::MatchParams{});
  ASSERT_EQ(r.items.size(), 1u);
  EXPECT_EQ(r.items[0].lidar_id, 1u);
  EXPECT_NEAR(r.items[0].iou, 200.0 / 380.0, 1e-12);
  EXPECT_EQ(r.unmatched_detections, 0);
}

TEST(PaperMatcher, PicksTheBottomLineClosestToTheCnnBoxNotTheHighestIou) {
  Detections d;
  d.items = {det(roadwork::kBarrier, {100, 100, 300, 300})};
  ContourBoxes c;
  ContourBox tight = contour(1, {100, 100, 300, 310});  // IoU 0.95, bottom 10 px off
  tight.bottom_y = 330;                                  // its ground line lies lower
  ContourBox loose = contour(2, {100, 80, 300, 320});   // IoU 0.83, ground line 2 px off
  loose.bottom_y = 302;
  c.boxes = {tight, loose};
  auto r = m::match_paper(d, c, m::MatchParams{});
  ASSERT_EQ(r.items.size(), 1u);
  EXPECT_EQ(r.items[0].lidar_id, 2u);
  EXPECT_EQ(r.items[0].box_index, 1);
  m::MatchParams highest;
  highest.choice = m::CandidateChoice::kHighestIou;
  r = m::match_paper(d, c, highest);
  ASSERT_EQ(r.items.size(), 1u);
  EXPECT_EQ(r.items[0].lidar_id, 1u);
}

TEST(PaperMatcher, ExcludesOversizedContoursForPanelsAndConesButNotBarriers) {
  m::MatchParams p;
  p.iou_kind = m::IouKind::kWidth;
  p.iou_threshold = 0.3;  // so the size rule, not the IoU gate, decides
  ContourBoxes c;
  c.boxes = {contour(1, {100, 100, 350, 300})};  // 2.5x the CNN box's width: a wall
  for (int cls : {roadwork::kPanelPassLeft, roadwork::kPanelPassRight, roadwork::kTrafficCone}) {
    Detections d;
    d.items = {det(cls, {100, 100, 200, 300})};
    const auto r = m::match_paper(d, c, p);
    EXPECT_TRUE(r.items.empty()) << roadwork::class_name(cls);
    EXPECT_EQ(r.unmatched_detections, 1);
  }
  Detections d;
  d.items = {det(roadwork::kBarrier, {100, 100, 200, 300})};
  EXPECT_EQ(m::match_paper(d, c, p).items.size(), 1u);
  // Just under twice the width is allowed.
  c.boxes = {contour(1, {100, 100, 299, 300})};
  d.items = {det(roadwork::kPanelPassLeft, {100, 100, 200, 300})};
  EXPECT_EQ(m::match_paper(d, c, p).items.size(), 1u);
  // Measured by area, the same contour box is more than twice as large.
  p.size_measure = m::SizeMeasure::kArea;
  c.boxes = {contour(1, {100, 0, 299, 300})};
  EXPECT_TRUE(m::match_paper(d, c, p).items.empty());
}

TEST(PaperMatcher, WidthIouNeedsTheGroundLineAtTheBoxBottom) {
  m::MatchParams p;
  p.iou_kind = m::IouKind::kWidth;
  Detections d;
  d.items = {det(roadwork::kBarrier, {100, 100, 200, 300})};  // 200 px high
  ContourBoxes c;
  // Same columns, ground line 60 px above the box's bottom: an object behind the barrier.
  ContourBox behind = contour(1, {95, 80, 205, 240});
  behind.bottom_px = {Vec2(95, 240), Vec2(205, 240)};
  c.boxes = {behind};
  EXPECT_TRUE(m::match_paper(d, c, p).items.empty());
  // 40 px off: within 0.25 of the box height.
  c.boxes[0].bottom_px = {Vec2(95, 260), Vec2(205, 260)};
  EXPECT_EQ(m::match_paper(d, c, p).items.size(), 1u);
  p.bottom_tolerance = 0.0;  // off
  c.boxes[0].bottom_px = {Vec2(95, 240), Vec2(205, 240)};
  EXPECT_EQ(m::match_paper(d, c, p).items.size(), 1u);
}

TEST(PaperMatcher, IgnoresObjectsBeyondMaxDistanceAndOutOfView) {
  Detections d;
  d.items = {det(roadwork::kPanelPassLeft, {100, 100, 200, 300})};
  ContourBoxes c;
  c.boxes = {contour(1, {100, 100, 200, 300}, 50.5), contour(2, {100, 100, 200, 300}, 49.5)};
  auto r = m::match_paper(d, c, m::MatchParams{});
  ASSERT_EQ(r.items.size(), 1u);
  EXPECT_EQ(r.items[0].lidar_id, 2u);
  c.boxes[1].in_image = false;
  r = m::match_paper(d, c, m::MatchParams{});
  EXPECT_TRUE(r.items.empty());
  EXPECT_EQ(r.unmatched_detections, 1);
}

TEST(PaperMatcher, SeveralCnnBoxesMayMatchOneLongContour) {
  Detections d;
  d.items = {det(roadwork::kBarrier, {100, 100, 300, 300}), det(roadwork::kBarrier, {110, 100, 310, 300})};
  ContourBoxes c;
  c.boxes = {contour(4, {100, 90, 305, 305})};
  const auto r = m::match_paper(d, c, m::MatchParams{});
  ASSERT_EQ(r.items.size(), 2u);
  EXPECT_EQ(r.items[0].detection_index, 0);
  EXPECT_EQ(r.items[1].detection_index, 1);
  EXPECT_EQ(r.items[0].lidar_id, 4u);
  EXPECT_EQ(r.items[1].lidar_id, 4u);
}

TEST(HungarianMatcher, AssignsOneToOneMaximisingMatches) {
  m::MatchParams p;
  p.iou_kind = m::IouKind::kWidth;
  Detections d;
  // D0 overlaps C0 (0.9) and C1 (0.6); D1 overlaps only C0 (0.7). Greedy on IoU would give D0 C0
  // and leave D1 unmatched; the assignment gives D0 C1, D1 C0.
  d.items = {det(roadwork::kPanelPassLeft, {0, 0, 100, 100}), det(roadwork::kPanelPassLeft, {30, 0, 100, 100})};
  ContourBoxes c;
  c.boxes = {contour(10, {0, 0, 90, 100}), contour(11, {0, 0, 160, 100})};
  // iou_x(D0, C0) = 0.9, iou_x(D0, C1) = 100/160 = 0.625, iou_x(D1, C0) = 60/100, iou_x(D1, C1) = 70/160
  const auto r = m::match_hungarian(d, c, p);
  ASSERT_EQ(r.items.size(), 2u);
  EXPECT_EQ(r.items[0].lidar_id, 11u);
  EXPECT_EQ(r.items[1].lidar_id, 10u);
  EXPECT_EQ(r.unmatched_detections, 0);
  // The paper's matcher lets both boxes take a contour each by its own rule.
  const auto paper = m::match_paper(d, c, p);
  EXPECT_EQ(paper.items.size(), 2u);
}

TEST(HungarianMatcher, NeverGivesOneContourToTwoDetections) {
  m::MatchParams p;
  p.iou_kind = m::IouKind::kWidth;
  Detections d;
  d.items = {det(roadwork::kBarrier, {100, 100, 300, 300}), det(roadwork::kBarrier, {110, 100, 310, 300})};
  ContourBoxes c;
  c.boxes = {contour(4, {100, 90, 305, 305})};
  const auto r = m::match_hungarian(d, c, p);
  ASSERT_EQ(r.items.size(), 1u);
  EXPECT_EQ(r.unmatched_detections, 1);
}

TEST(Assignment, MatchesBruteForceOnRandomMatrices) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 5), cols = 1 + static_cast<int>(rng() % 5);
    std::vector<double> cost(static_cast<size_t>(rows) * cols);
    for (double& v : cost) v = u(rng);
    const auto a = m::solve_assignment(cost, rows, cols);
    double got = 0.0;
    std::vector<int> used(cols, 0);
    int assigned = 0;
    for (int r = 0; r < rows; ++r)
      if (a[r] >= 0) {
        ASSERT_LT(a[r], cols);
        ASSERT_EQ(used[a[r]]++, 0);
        got += cost[static_cast<size_t>(r) * cols + a[r]];
        ++assigned;
      }
    ASSERT_EQ(assigned, std::min(rows, cols));
    // Brute force over column permutations (rows <= cols) or row permutations.
    double best = std::numeric_limits<double>::infinity();
    const int n = std::max(rows, cols), k = std::min(rows, cols);
    std::vector<int> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    do {
      double s = 0.0;
      for (int i = 0; i < k; ++i)
        s += rows <= cols ? cost[static_cast<size_t>(i) * cols + perm[i]] : cost[static_cast<size_t>(perm[i]) * cols + i];
      best = std::min(best, s);
    } while (std::next_permutation(perm.begin(), perm.end()));
    EXPECT_NEAR(got, best, 1e-9) << rows << "x" << cols;
  }
}

// DESIGN §4.4: with equal widths and aligned bottoms the IoU is object height / 1.60 m. A 0.75 m
// cone's true box against its contour box at the assumed 1.60 m stays below the 0.5 gate with
// full IoU whatever the distance; width-only IoU matches it. A 1.3 m panel matches either way.
TEST(AssumedHeight, FullIouCanNeverMatchAConeWidthIouDoes) {
  roadwork::CameraInfo cam;
  cam.width = 1820;
  cam.height = 940;
  cam.fx = cam.fy = 1580.0;
  cam.cx = 910.0;
  cam.cy = 470.0;
  cam.position = roadwork::Vec3(1.5, 0.0, 1.4);
  namespace proj = roadwork::projection;
  const proj::ContourProjector assumed(cam, proj::ProjectionParams{});  // 1.60 m
  for (double x : {8.0, 15.0, 25.0, 40.0}) {
    const roadwork::Polyline footprint = {roadwork::Vec2(x, -2.0), roadwork::Vec2(x, -2.4)};
    for (auto [cls, height] : {std::pair{int(roadwork::kTrafficCone), 0.75}, {int(roadwork::kPanelPassLeft), 1.3}}) {
      proj::ProjectionParams truth_params;
      truth_params.assumed_height = height;  // the object's real extent: what the CNN boxes
      const proj::ContourProjector truth(cam, truth_params);
      ContourBox real, box;
      truth.project(footprint, &real);
      assumed.project(footprint, &box);
      box.lidar_id = 1;
      box.distance = x;
      Detections d;
      d.items = {det(cls, real.box)};
      ContourBoxes c;
      c.boxes = {box};
      const double full = roadwork::geometry::iou(real.box, box.box);
      m::MatchParams full_iou;  // the paper's defaults
      m::MatchParams width_iou;
      width_iou.iou_kind = m::IouKind::kWidth;
      if (cls == roadwork::kTrafficCone) {
        EXPECT_NEAR(full, 0.75 / 1.60, 0.01) << "at " << x << " m";
        EXPECT_TRUE(m::match_paper(d, c, full_iou).items.empty()) << "at " << x << " m";
      } else {
        EXPECT_NEAR(full, 1.3 / 1.60, 0.01);
        EXPECT_EQ(m::match_paper(d, c, full_iou).items.size(), 1u);
      }
      EXPECT_EQ(m::match_paper(d, c, width_iou).items.size(), 1u) << roadwork::class_name(cls) << " at " << x;
    }
  }
}

namespace {

m::MatchParams width_params() {
  m::MatchParams p;
  p.iou_kind = m::IouKind::kWidth;
  return p;
}

}  // namespace

// A point-cloud LiDAR measures heights: a barrier box matches no 2 m wall, an object without a
// measured height (an ECU's lists) is matched as before, and a 1 m object is a barrier.
TEST(PaperMatcher, AMeasuredHeightRulesOutObjectsTooTallForTheClass) {
  Detections d;
  d.items = {det(roadwork::kBarrier, {100, 200, 300, 300})};
  for (const auto& [height, matches] : {std::pair<double, size_t>{2.0, 0}, {0.0, 1}, {1.0, 1}}) {
    ContourBoxes c;
    c.boxes = {contour(1, {100, 180, 300, 300})};
    c.boxes[0].height = height;
    EXPECT_EQ(m::match_paper(d, c, width_params()).items.size(), matches) << "height " << height;
  }
  Detections panel;
  panel.items = {det(roadwork::kPanelPassLeft, {100, 200, 130, 300})};
  ContourBoxes c;
  c.boxes = {contour(1, {100, 180, 130, 300})};
  c.boxes[0].height = 1.6;  // a panel with its light
  EXPECT_EQ(m::match_paper(panel, c, width_params()).items.size(), 1u);
}

// Three barrier boxes on one long contour, none matching it alone: the group matches when its
// union reaches group_iou and every box's bottom is on the contour's ground line.
TEST(PaperMatcher, BarrierGroupsNeedAUnionIouOfGroupIouAndTheirGroundLine) {
  Detections d;
  d.items = {det(roadwork::kBarrier, {100, 200, 300, 300}), det(roadwork::kBarrier, {300, 200, 500, 300}),
             det(roadwork::kBarrier, {500, 200, 700, 300})};
  auto run = [&](Box contour_box, double bottom, double group_iou) {
    ContourBoxes c;
    c.boxes = {contour(1, contour_box)};
    c.boxes[0].bottom_y = bottom;
    m::MatchParams p = width_params();
    p.group_iou = group_iou;
    return m::match_paper(d, c, p).items.size();
  };
  EXPECT_EQ(run({100, 150, 700, 300}, 300, 0.7), 3u);   // the row: union IoU 1
  EXPECT_EQ(run({100, 150, 1100, 300}, 300, 0.7), 0u);  // a wall running on past the row: 0.6
  EXPECT_EQ(run({100, 150, 1100, 300}, 300, 0.5), 3u);  // ... which the looser gate took
  EXPECT_EQ(run({100, 150, 700, 300}, 250, 0.7), 0u);   // ground line 50 px above the boxes' bottoms
}
