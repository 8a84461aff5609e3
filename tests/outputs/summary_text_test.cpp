// summary.txt lines and the final block (docs/formats.md).
#include <gtest/gtest.h>

#include "summary_text.h"

using namespace roadwork::outputs;

namespace {

roadwork::Roadwork site(std::uint64_t id, double length, double depth, std::array<int, 4> counts) {
  roadwork::Roadwork rw;
  rw.id = id;
  rw.length_m = length;
  rw.depth_m = depth;
  rw.class_counts = counts;
  rw.first_seen = roadwork::from_seconds(4.1);
  rw.last_seen = roadwork::from_seconds(13.94);
  return rw;
}

}  // namespace

TEST(SummaryText, FrameLineShowsPresenceCountLengthAndDepth) {
  roadwork::Roadworks none;
  EXPECT_EQ(frame_line(roadwork::from_seconds(1.5), none), "t=1.500s roadworks=0");
  roadwork::Roadworks two;
  two.sites = {site(1, 38.24, 3.06, {0, 0, 5, 0}), site(2, 4.0, 0.34, {2, 0, 0, 0})};
  EXPECT_EQ(frame_line(roadwork::from_seconds(12.3), two),
            "t=12.300s roadworks=2 [#1 length=38.2m depth=3.1m objects=5] [#2 length=4.0m depth=0.3m objects=2]");
}

TEST(SummaryText, ObjectCountFallsBackToNonGhostObjects) {
  roadwork::Roadwork rw = site(1, 1, 1, {0, 0, 0, 0});
  rw.objects.resize(3);
  rw.objects[2].ghost = true;
  EXPECT_EQ(object_count(rw), 2);
  rw.class_counts = {1, 1, 1, 1};
  EXPECT_EQ(object_count(rw), 4);
}

TEST(SummaryText, RoadworkLineListsClassesAndTimes) {
  EXPECT_EQ(roadwork_line(site(1, 61.0, 3.2, {0, 0, 7, 0})),
            "#1 length=61.0m depth=3.2m objects=7 (barrier 0, traffic_cone 0, panel_pass_left 7, panel_pass_right 0) "
            "first=4.1s last=13.9s");
}

TEST(SummaryText, FinishedNoticeIsOneLine) {
  roadwork::Roadwork rw = site(5, 12.0, 1.0, {3, 0, 0, 0});
  rw.close_reason = "end_of_drive";
  const std::string n = finished_notice(rw);
  EXPECT_EQ(n, "roadwork #5 finished (end_of_drive): length 12.0 m, depth 1.0 m, 3 objects");
}

TEST(SummaryText, FinalBlockCountsFramesAndListsFinishedOnce) {
  SummaryTally tally;
  roadwork::Roadworks none, one;
  one.sites = {site(1, 10, 1, {0, 0, 2, 0})};
  tally.frame(none);
  tally.frame(one);
  tally.frame(one);
  EXPECT_TRUE(tally.finished(site(1, 20, 2, {0, 0, 3, 0})));
  EXPECT_FALSE(tally.finished(site(1, 21, 2, {0, 0, 4, 0})));  // repeated id: replaced
  EXPECT_TRUE(tally.finished(site(2, 5, 1, {1, 0, 0, 0})));
  EXPECT_EQ(tally.final_block(),
            "== summary: 2 roadworks finished, 3 frames, 2 with roadworks, at most 1 at once\n"
            "#1 length=21.0m depth=2.0m objects=4 (barrier 0, traffic_cone 0, panel_pass_left 4, panel_pass_right 0) "
            "first=4.1s last=13.9s\n"
            "#2 length=5.0m depth=1.0m objects=1 (barrier 1, traffic_cone 0, panel_pass_left 0, panel_pass_right 0) "
            "first=4.1s last=13.9s\n");
}

TEST(SummaryText, WithoutFinishedInputTheLastActiveStatesAreListed) {
  SummaryTally tally(/*track_active=*/true);
  roadwork::Roadworks a, b;
  a.sites = {site(1, 10, 1, {0, 0, 2, 0})};
  b.sites = {site(1, 15, 1.5, {0, 0, 3, 0}), site(2, 2, 0.5, {1, 0, 0, 0})};
  tally.frame(a);
  tally.frame(b);
  const std::string block = tally.final_block();
  EXPECT_EQ(block.substr(0, block.find('\n')),
            "== summary: 2 roadworks seen (FINISHED not wired), 2 frames, 2 with roadworks, at most 2 at once");
  EXPECT_NE(block.find("#1 length=15.0m depth=1.5m objects=3"), std::string::npos) << block;
}
