// Tracker: T(v) values and edge cases, confirmation after T(v) detections, LiDAR-only reports
// after confirmation, class votes, range limit, forgetting.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "object_tracker.h"

namespace tr = roadwork::tracking;
using roadwork::from_seconds;

namespace {

double kmh(double v) { return v / 3.6; }

roadwork::ContourBoxes scan(std::initializer_list<std::uint32_t> ids, double distance = 20.0) {
  roadwork::ContourBoxes c;
  for (std::uint32_t id : ids) {
    roadwork::ContourBox b;
    b.lidar_id = id;
    b.in_image = true;
    b.distance = distance;
    b.contour_world = {roadwork::Vec2(id, 0.0)};
    c.boxes.push_back(b);
  }
  return c;
}

roadwork::Matches matched(const roadwork::ContourBoxes& c, std::initializer_list<std::uint32_t> ids, int cls = 2) {
  roadwork::Matches m;
  for (std::uint32_t id : ids)
    for (size_t i = 0; i < c.boxes.size(); ++i)
      if (c.boxes[i].lidar_id == id) {
        roadwork::Match x;
        x.lidar_id = id;
        x.class_id = cls;
        x.box_index = static_cast<int>(i);
        m.items.push_back(x);
      }
  return m;
}

const roadwork::TrackedObject* find(const roadwork::TrackedObjects& t, std::uint32_t id) {
  for (const auto& o : t.objects)
    if (o.lidar_id == id) return &o;
  return nullptr;
}

}  // namespace

TEST(DetectionThreshold, PaperValues) {
  const tr::ThresholdParams p;
  EXPECT_EQ(tr::detection_threshold(kmh(50), p), 5);
  EXPECT_EQ(tr::detection_threshold(kmh(80), p), 3);
  EXPECT_EQ(tr::detection_threshold(kmh(100), p), 2);
  EXPECT_EQ(tr::detection_threshold(kmh(30), p), 5);   // clamped from above
  EXPECT_EQ(tr::detection_threshold(kmh(150), p), 2);  // clamped from below
  // The unclamped formula at 80 km/h: 5 ln(50 / 22.2 * 10 / 12.5) = 2.94 -> 3.
  EXPECT_NEAR(5.0 * std::log(50.0 / kmh(80) * 10.0 / 12.5), 2.94, 0.01);
}

TEST(DetectionThreshold, StandstillAndOddSpeedsAreSafe) {
  const tr::ThresholdParams p;
  EXPECT_EQ(tr::detection_threshold(0.0, p), 5);
  EXPECT_EQ(tr::detection_threshold(1e-12, p), 5);
  EXPECT_EQ(tr::detection_threshold(-kmh(100), p), 2);  // reversing: |v|
  EXPECT_EQ(tr::detection_threshold(std::numeric_limits<double>::quiet_NaN(), p), 5);
  EXPECT_EQ(tr::detection_threshold(std::numeric_limits<double>::infinity(), p), 5);
  EXPECT_EQ(tr::detection_threshold(1e300, p), 2);
  for (double v = 0.0; v < 60.0; v += 0.37) {
    const int t = tr::detection_threshold(v, p);
    EXPECT_GE(t, 2);
    EXPECT_LE(t, 5);
  }
}

TEST(ObjectTracker, ConfirmsAfterThresholdDetectionsAndKeepsReportingWhenMissed) {
  tr::ObjectTracker tracker;
  const double v = kmh(80);  // T = 3
  const auto c = scan({1, 2});
  for (int f = 0; f < 2; ++f) {
    const auto out = tracker.update(from_seconds(0.1 * f), matched(c, {1}), c, v);
    EXPECT_EQ(out.threshold, 3);
    ASSERT_NE(find(out, 1), nullptr);
    EXPECT_FALSE(find(out, 1)->confirmed);
    EXPECT_EQ(find(out, 2), nullptr);  // never matched: not in the dictionary
  }
  auto out = tracker.update(from_seconds(0.2), matched(c, {1}), c, v);
  ASSERT_NE(find(out, 1), nullptr);
  EXPECT_TRUE(find(out, 1)->confirmed);
  EXPECT_TRUE(find(out, 1)->detected_now);
  EXPECT_EQ(find(out, 1)->detections, 3);
  // The CNN misses it (occlusion); the LiDAR still tracks it: it is still reported, confirmed.
  out = tracker.update(from_seconds(0.3), roadwork::Matches{}, c, v);
  ASSERT_NE(find(out, 1), nullptr);
  EXPECT_TRUE(find(out, 1)->confirmed);
  EXPECT_FALSE(find(out, 1)->detected_now);
  EXPECT_EQ(find(out, 1)->detections, 3);
  EXPECT_EQ(find(out, 1)->first_seen, 0);
}

TEST(ObjectTracker, CountsOncePerFrameAndVotesTheClass) {
  tr::ObjectTracker tracker;
  const auto c = scan({5});
  roadwork::Matches twice = matched(c, {5}, roadwork::kBarrier);
  twice.items.push_back(twice.items[0]);  // two CNN boxes on one long contour
  auto out = tracker.update(0, twice, c, 0.0);
  EXPECT_EQ(find(out, 5)->detections, 1);
  out = tracker.update(from_seconds(0.1), matched(c, {5}, roadwork::kPanelPassLeft), c, 0.0);
  out = tracker.update(from_seconds(0.2), matched(c, {5}, roadwork::kPanelPassLeft), c, 0.0);
  EXPECT_EQ(find(out, 5)->class_id, roadwork::kPanelPassLeft);  // 2 votes to 1
  out = tracker.update(from_seconds(0.3), matched(c, {5}, roadwork::kBarrier), c, 0.0);
  EXPECT_EQ(find(out, 5)->class_id, roadwork::kBarrier);  // 2 to 2: the latest wins the tie
  EXPECT_FALSE(find(out, 5)->confirmed);
  out = tracker.update(from_seconds(0.4), matched(c, {5}, roadwork::kBarrier), c, 0.0);
  EXPECT_EQ(find(out, 5)->detections, 5);
  EXPECT_TRUE(find(out, 5)->confirmed);  // standstill: T = 5
}

TEST(ObjectTracker, IgnoresMatchesBeyondRangeAndForgetsVanishedIds) {
  tr::TrackerParams p;
  p.forget_after_s = 0.5;
  tr::ObjectTracker tracker(p);
  const auto far = scan({9}, 60.0);
  auto out = tracker.update(0, matched(far, {9}), far, 10.0);
  EXPECT_TRUE(out.objects.empty());
  EXPECT_EQ(tracker.size(), 0u);
  const auto c = scan({3});
  tracker.update(from_seconds(0.1), matched(c, {3}), c, 10.0);
  EXPECT_EQ(tracker.size(), 1u);
  tracker.update(from_seconds(0.5), roadwork::Matches{}, scan({}), 10.0);
  EXPECT_EQ(tracker.size(), 1u);
  tracker.update(from_seconds(0.7), roadwork::Matches{}, scan({}), 10.0);
  EXPECT_EQ(tracker.size(), 0u);
  // It comes back: counting starts again.
  out = tracker.update(from_seconds(0.8), matched(c, {3}), c, 10.0);
  EXPECT_EQ(find(out, 3)->detections, 1);
}

TEST(ObjectTracker, AnObjectTheCnnOnlySometimesReportsIsNotConfirmed) {
  // Matched in one frame of ten, in view in all: after 100 frames 10 detections, above T = 5,
  // but never 5 within 25 frames (T / 0.2).
  for (double ratio : {0.2, 0.0}) {
    tr::TrackerParams p;
    p.min_hit_ratio = ratio;
    tr::ObjectTracker tracker(p);
    auto c = scan({7});
    bool confirmed = false;
    for (int f = 0; f < 100; ++f) {
      const auto out = tracker.update(from_seconds(0.08 * f), f % 10 == 0 ? matched(c, {7}) : roadwork::Matches{}, c, 0.0);
      if (const auto* o = find(out, 7)) confirmed = confirmed || o->confirmed;
    }
    EXPECT_EQ(confirmed, ratio == 0.0) << "min_hit_ratio " << ratio;
  }
}

TEST(ObjectTracker, AnObjectHiddenFirstIsConfirmedOnceTheCnnSeesIt) {
  // In view for 60 frames but occluded for the CNN, then detected in 5 frames running.
  tr::ObjectTracker tracker;
  auto c = scan({8});
  roadwork::TrackedObjects out;
  for (int f = 0; f < 60; ++f) tracker.update(from_seconds(0.08 * f), f == 0 ? matched(c, {8}) : roadwork::Matches{}, c, 0.0);
  for (int f = 60; f < 64; ++f) {
    out = tracker.update(from_seconds(0.08 * f), matched(c, {8}), c, 0.0);
    EXPECT_FALSE(find(out, 8)->confirmed);
  }
  out = tracker.update(from_seconds(0.08 * 64), matched(c, {8}), c, 0.0);
  EXPECT_TRUE(find(out, 8)->confirmed);  // 5 of the last 17 frames in view
}
