// roadwork-eval-detector's metrics: confusion matrix with background, ignore regions, per-class
// precision/recall/F1/accuracy, threshold filtering.
#include <gtest/gtest.h>

#include "detector_metrics.h"

namespace roadwork::evaldet {
namespace {

Detection det(int c, float score, Box b) {
  Detection d;
  d.class_id = c;
  d.score = score;
  d.box = b;
  return d;
}

TEST(EvalMetrics, ConfusionMatrixWithBackground) {
  GroundTruth gt;
  gt.objects = {{kBarrier, Box{0, 0, 100, 50}}, {kPanelPassLeft, Box{200, 0, 220, 80}}, {kPanelPassRight, Box{400, 0, 420, 80}}};
  const std::vector<Detection> preds = {
      det(kBarrier, 0.9f, Box{2, 1, 101, 50}),          // true positive
      det(kPanelPassRight, 0.8f, Box{200, 2, 221, 80}),  // right place, wrong class
      det(kTrafficCone, 0.7f, Box{600, 0, 630, 40}),     // false positive (background)
  };                                                     // pass_right at 400 missed
  Matrix m{};
  accumulate(preds, gt, 0.5, &m);
  EXPECT_EQ(m[kBarrier][kBarrier], 1);
  EXPECT_EQ(m[kPanelPassRight][kPanelPassLeft], 1);
  EXPECT_EQ(m[kTrafficCone][kBackground], 1);
  EXPECT_EQ(m[kBackground][kPanelPassRight], 1);
  const auto r = metrics(m);
  EXPECT_DOUBLE_EQ(r[kBarrier].precision, 1.0);
  EXPECT_DOUBLE_EQ(r[kBarrier].recall, 1.0);
  EXPECT_DOUBLE_EQ(r[kPanelPassLeft].recall, 0.0);
  EXPECT_EQ(r[kPanelPassRight].fp, 1);
  EXPECT_EQ(r[kPanelPassRight].fn, 1);
  EXPECT_DOUBLE_EQ(r[kPanelPassRight].precision, 0.0);
  EXPECT_DOUBLE_EQ(r[kTrafficCone].precision, 0.0);
  EXPECT_DOUBLE_EQ(r[kTrafficCone].recall, kUndefined);  // no cone in the truth
  EXPECT_DOUBLE_EQ(r[kTrafficCone].f1, kUndefined);
  // 4 events; for barrier: TP 1, TN 3 (the other three involve no barrier)
  EXPECT_EQ(r[kBarrier].tn, 3);
  EXPECT_DOUBLE_EQ(r[kBarrier].accuracy, 1.0);
  EXPECT_DOUBLE_EQ(r[kPanelPassLeft].accuracy, 3.0 / 4.0);
}

TEST(EvalMetrics, EachTruthMatchesOnePredictionBestIoUFirst) {
  GroundTruth gt;
  gt.objects = {{kBarrier, Box{0, 0, 100, 50}}};
  const std::vector<Detection> preds = {det(kBarrier, 0.6f, Box{0, 0, 100, 50}), det(kBarrier, 0.9f, Box{5, 0, 100, 50})};
  Matrix m{};
  accumulate(preds, gt, 0.5, &m);
  EXPECT_EQ(m[kBarrier][kBarrier], 1);     // the exact box wins although it scores lower
  EXPECT_EQ(m[kBarrier][kBackground], 1);  // the duplicate is a false positive
}

TEST(EvalMetrics, IgnoredObjectsAreNeitherHitNorFalsePositive) {
  GroundTruth gt;
  gt.ignore = {Box{500, 100, 506, 130}};  // a panel 60 m away: not labelled
  Matrix m{};
  accumulate({det(kPanelPassLeft, 0.8f, Box{500, 101, 506, 131})}, gt, 0.5, &m);
  for (const auto& row : m)
    for (long v : row) EXPECT_EQ(v, 0);
  accumulate({det(kPanelPassLeft, 0.8f, Box{700, 100, 706, 130})}, gt, 0.5, &m);
  EXPECT_EQ(m[kPanelPassLeft][kBackground], 1);
}

TEST(EvalMetrics, ThresholdsPerClass) {
  const std::vector<Detection> preds = {det(kBarrier, 0.74f, Box{0, 0, 1, 1}), det(kBarrier, 0.76f, Box{0, 0, 1, 1}),
                                        det(kTrafficCone, 0.70f, Box{0, 0, 1, 1})};
  const auto kept = above(preds, {0.75f, 0.70f, 0.70f, 0.70f});
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_FLOAT_EQ(kept[0].score, 0.76f);
  EXPECT_EQ(kept[1].class_id, kTrafficCone);
}

TEST(EvalMetrics, RecallByDistanceCountsHitsOfTheRightClassPerBand) {
  GroundTruth gt;
  gt.objects = {{kBarrier, Box{0, 0, 100, 50}},        // 8 m, found
                {kBarrier, Box{200, 0, 210, 10}},       // 10 m exactly: still the first band, missed
                {kPanelPassLeft, Box{300, 0, 306, 30}},  // 45 m, found as pass-right: not a hit
                {kPanelPassLeft, Box{400, 0, 406, 30}},  // 49 m, found
                {kBarrier, Box{500, 0, 510, 10}},       // 70 m: beyond the last band, not counted
                {kBarrier, Box{600, 0, 610, 10}}};      // distance unknown: not counted
  gt.distance_m = {8.0, 10.0, 45.0, 49.0, 70.0, -1.0};
  const std::vector<Detection> preds = {det(kBarrier, 0.9f, Box{0, 0, 100, 50}), det(kPanelPassRight, 0.9f, Box{300, 0, 306, 30}),
                                        det(kPanelPassLeft, 0.9f, Box{400, 0, 406, 30}), det(kBarrier, 0.9f, Box{600, 0, 610, 10})};
  Matrix m{};
  std::vector<int> matched;
  accumulate(preds, gt, 0.5, &m, &matched);
  EXPECT_EQ(matched, (std::vector<int>{kBarrier, -1, kPanelPassRight, kPanelPassLeft, -1, kBarrier}));
  DistanceBands bands({10, 20, 30, 40, 50});
  bands.add(gt, matched);
  EXPECT_EQ(bands.truths[0][kBarrier], 2);
  EXPECT_EQ(bands.hits[0][kBarrier], 1);
  EXPECT_EQ(bands.truths[4][kPanelPassLeft], 2);
  EXPECT_EQ(bands.hits[4][kPanelPassLeft], 1);
  long all = 0;
  for (const auto& row : bands.truths)
    for (long n : row) all += n;
  EXPECT_EQ(all, 4) << "70 m and unknown distances fall outside the bands";
}

}  // namespace
}  // namespace roadwork::evaldet
