// detector.oracle: miss rate, false positives, confusion, jitter and determinism of the noise
// model, and the node's firing through the harness.
#include <gtest/gtest.h>

#include <cmath>

#include <roadwork/testing.h>

#include "oracle.h"

namespace roadwork::test {
namespace {

using oracle::OracleConfig;
using oracle::oracle_detect;

TruthBox truth_box(std::uint32_t id, int cls, double x, double distance, const std::string& kind = "panel") {
  TruthBox t;
  t.object_id = id;
  t.class_id = cls;
  t.kind = kind;
  t.box = Box{x, 400, x + 40, 520};
  t.distance = distance;
  t.visible_fraction = 1.0;
  return t;
}

TruthBoxes frame(std::vector<TruthBox> items) {
  TruthBoxes f;
  f.image_width = 1820;
  f.image_height = 940;
  f.items = std::move(items);
  return f;
}

OracleConfig quiet() {
  OracleConfig c;
  c.miss_rate = c.far_miss_rate = 0.0;
  c.false_positive_rate = c.distractor_fp_rate = c.confusion_rate = 0.0;
  c.jitter_px = 0.0;
  return c;
}

TEST(Oracle, NoNoiseReproducesTheTruth) {
  const auto f = frame({truth_box(1, kBarrier, 100, 10), truth_box(2, kPanelPassLeft, 400, 20)});
  const Detections d = oracle_detect(f, quiet(), 1);
  ASSERT_EQ(d.items.size(), 2u);
  for (const auto& x : d.items) {
    const auto& t = x.class_id == kBarrier ? f.items[0] : f.items[1];
    EXPECT_DOUBLE_EQ(x.box.x0, t.box.x0);
    EXPECT_DOUBLE_EQ(x.box.y1, t.box.y1);
    EXPECT_EQ(x.label, class_name(x.class_id));
    EXPECT_GE(x.score, 0.76f);
    EXPECT_LE(x.score, 0.98f);
  }
  EXPECT_EQ(d.image_width, 1820);
}

TEST(Oracle, MissRateMatchesTheOption) {
  OracleConfig c = quiet();
  c.miss_rate = c.far_miss_rate = 0.2;
  int seen = 0, total = 0;
  for (std::uint64_t s = 0; s < 2000; ++s) {
    const auto f = frame({truth_box(1, kBarrier, 100, 10), truth_box(2, kPanelPassRight, 400, 30),
                          truth_box(3, kTrafficCone, 800, 5)});
    seen += static_cast<int>(oracle_detect(f, c, oracle::mix_seed(7, s)).items.size());
    total += 3;
  }
  const double miss = 1.0 - static_cast<double>(seen) / total;
  EXPECT_NEAR(miss, 0.2, 0.02);  // 6000 draws: SD ~0.005
}

TEST(Oracle, MissesGrowWithDistanceAndNothingBeyondMaxDistance) {
  OracleConfig c = quiet();
  c.miss_rate = 0.0;
  c.far_miss_rate = 0.5;
  c.max_distance = 60.0;
  int near = 0, far = 0;
  for (std::uint64_t s = 0; s < 2000; ++s) {
    const auto d = oracle_detect(frame({truth_box(1, kBarrier, 100, 1.0), truth_box(2, kBarrier, 900, 54.0),
                                        truth_box(3, kBarrier, 1500, 61.0)}),
                                 c, oracle::mix_seed(3, s));
    for (const auto& x : d.items) {
      if (x.box.x0 < 500) ++near;
      else if (x.box.x0 < 1200) ++far;
      else ADD_FAILURE() << "object beyond max_distance reported";
    }
  }
  EXPECT_GT(near, 1950);
  EXPECT_NEAR(far / 2000.0, 1.0 - 0.45, 0.04);  // miss 0.5 * 54/60
}

TEST(Oracle, InvisibleAndTinyObjectsAreNotReported) {
  auto hidden = truth_box(1, kBarrier, 100, 10);
  hidden.visible_fraction = 0.1;
  auto tiny = truth_box(2, kBarrier, 300, 10);
  tiny.box = Box{300, 400, 302, 440};
  EXPECT_TRUE(oracle_detect(frame({hidden, tiny}), quiet(), 1).items.empty());
}

TEST(Oracle, FalsePositivesAndConfusionAtTheirRates) {
  OracleConfig c = quiet();
  c.false_positive_rate = 0.5;
  c.distractor_fp_rate = 0.1;
  c.confusion_rate = 0.25;
  int random_fp = 0, distractor_fp = 0, swapped = 0, panels = 0;
  const int n = 3000;
  for (int s = 0; s < n; ++s) {
    const auto f = frame({truth_box(1, kPanelPassLeft, 100, 10), truth_box(9, -1, 1200, 15, "post")});
    for (const auto& x : oracle_detect(f, c, oracle::mix_seed(11, s)).items) {
      EXPECT_GE(x.class_id, 0);
      if (std::abs(x.box.x0 - 100) < 1e-9) {
        ++panels;
        if (x.class_id == kPanelPassRight) ++swapped;
        else EXPECT_EQ(x.class_id, kPanelPassLeft);
      } else if (std::abs(x.box.x0 - 1200) < 1e-9) {
        ++distractor_fp;
        EXPECT_LE(x.score, 0.85f);
      } else {
        ++random_fp;
        EXPECT_GE(x.score, 0.70f);
        EXPECT_LE(x.score, 0.85f);
      }
    }
  }
  EXPECT_EQ(panels, n);
  EXPECT_NEAR(swapped / static_cast<double>(n), 0.25, 0.03);
  EXPECT_NEAR(distractor_fp / static_cast<double>(n), 0.1, 0.02);
  EXPECT_NEAR(random_fp / static_cast<double>(n), 0.5, 0.05);
}

TEST(Oracle, JitterHasTheConfiguredSpread) {
  OracleConfig c = quiet();
  c.jitter_px = 3.0;  // box 40x120: sqrt(area)/100 = 0.69 -> SD 2.08
  double sum = 0, sum2 = 0;
  const int n = 4000;
  for (int s = 0; s < n; ++s) {
    const auto d = oracle_detect(frame({truth_box(1, kBarrier, 500, 10)}), c, oracle::mix_seed(5, s));
    ASSERT_EQ(d.items.size(), 1u);
    const double e = d.items[0].box.x0 - 500;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.15);
  EXPECT_NEAR(sd, 3.0 * std::sqrt(40.0 * 120.0) / 100.0, 0.12);
}

TEST(Oracle, DeterministicBySeed) {
  OracleConfig c;  // defaults: every kind of noise on
  c.false_positive_rate = 2.0;
  const auto f = frame({truth_box(1, kBarrier, 100, 30), truth_box(2, kPanelPassLeft, 400, 45), truth_box(3, -1, 900, 20, "bin")});
  const auto a = oracle_detect(f, c, 42), b = oracle_detect(f, c, 42), other = oracle_detect(f, c, 43);
  ASSERT_EQ(a.items.size(), b.items.size());
  for (std::size_t i = 0; i < a.items.size(); ++i) {
    EXPECT_EQ(a.items[i].class_id, b.items[i].class_id);
    EXPECT_EQ(a.items[i].score, b.items[i].score);
    EXPECT_EQ(a.items[i].box.x0, b.items[i].box.x0);
    EXPECT_EQ(a.items[i].box.y1, b.items[i].box.y1);
  }
  bool differs = a.items.size() != other.items.size();
  for (std::size_t i = 0; !differs && i < a.items.size(); ++i) differs = a.items[i].box.x0 != other.items[i].box.x0;
  EXPECT_TRUE(differs);
}

// ------------------------------------------------------------------------------- the node

TEST(OracleNode, OnePacketPerTriggerStampedAtTheTriggerWithTheTruthTime) {
  auto r = testing::NodeRunner::from_type("detector.oracle", {{"seed", "3"}, {"miss_rate", "0"}, {"far_miss_rate", "0"},
                                                              {"false_positive_rate", "0"}, {"distractor_fp_rate", "0"},
                                                              {"confusion_rate", "0"}});
  r.push("TRIGGER", from_seconds(0.02), LidarObjects{});  // before any truth frame
  r.push("TRUTH", from_seconds(0.05), frame({truth_box(1, kBarrier, 100, 10)}));
  r.push("TRIGGER", from_seconds(0.08), LidarObjects{});
  r.push("TRIGGER", from_seconds(0.16), LidarObjects{});
  ASSERT_TRUE(r.run().is_ok());
  const auto& out = r.outputs("DETECTIONS");
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].timestamp(), from_seconds(0.02));
  EXPECT_TRUE(out[0].get<Detections>()->items.empty());
  EXPECT_EQ(out[1].timestamp(), from_seconds(0.08));
  EXPECT_EQ(out[2].timestamp(), from_seconds(0.16));
  const auto* a = out[1].get<Detections>();
  const auto* b = out[2].get<Detections>();
  EXPECT_EQ(a->image_stamp, from_seconds(0.05));
  ASSERT_EQ(a->items.size(), 1u);
  // the same truth frame sampled twice gives the same boxes
  EXPECT_EQ(a->items[0].box.x0, b->items[0].box.x0);
  EXPECT_EQ(a->items[0].score, b->items[0].score);
}

TEST(OracleNode, RejectsInvertedScoreRange) {
  auto r = testing::NodeRunner::from_type("detector.oracle", {{"score_min", "0.9"}, {"score_max", "0.8"}});
  r.push("TRIGGER", 1, LidarObjects{});
  const Status s = r.run();
  EXPECT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("score_min"), std::string::npos) << s.to_string();
}

}  // namespace
}  // namespace roadwork::test
