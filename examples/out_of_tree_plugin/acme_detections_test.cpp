// Unit test of the ScoreFilter node with the SDK's NodeRunner.
#include <gtest/gtest.h>

#include <roadwork/testing.h>

#include "acme_detections.h"

using roadwork::Detection;
using roadwork::Detections;

TEST(ScoreFilter, KeepsDetectionsAboveTheirClassThreshold) {
  auto runner = roadwork::testing::NodeRunner::of<acme::ScoreFilter>("acme.score_filter",
                                                                      {{"min_score", "[0.9, 0.5, 0.5, 0.5]"}});
  Detections in;
  in.items.push_back(Detection{roadwork::kBarrier, "barrier", 0.8f, {0, 0, 10, 10}});
  in.items.push_back(Detection{roadwork::kTrafficCone, "traffic_cone", 0.6f, {0, 0, 5, 5}});
  runner.push("IN", 100, in);
  ASSERT_TRUE(runner.run().is_ok());
  auto out = runner.outputs_as<Detections>("OUT");
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out[0]->items.size(), 1u);
  EXPECT_EQ(out[0]->items[0].label, "traffic_cone");
}

TEST(ScoreFilter, RejectsWrongNumberOfThresholds) {
  auto runner = roadwork::testing::NodeRunner::of<acme::ScoreFilter>("acme.score_filter", {{"min_score", "[0.9]"}});
  runner.push("IN", 1, Detections{});
  EXPECT_FALSE(runner.run().is_ok());
}
