// A simulated drive recorded as IDC (graphs/sim_record_idc.yaml) and replayed against the same
// simulated camera, odometry and truth with the LiDAR objects from the file
// (tests/ibeo/graphs/idc_replay.yaml): the same roadworks, their reference points and hull
// vertices within 1 cm (0x2280 carries floats), and the recording is what the ECU sent.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <roadwork/messages.h>
#include <roadwork/testing.h>

#include "ibeo_test_support.h"
#include "idc_file.h"

namespace {

using namespace ibeotest;
using roadwork::Roadwork;
using roadwork::Roadworks;
using roadwork::testing::GraphRunner;

constexpr double kTolerance = 0.01;  // m

std::vector<Roadwork> finished(const GraphRunner& g) {
  std::vector<Roadwork> out;
  for (const auto& r : g.packets_as<Roadworks>("roadworks/finished")) out.insert(out.end(), r->sites.begin(), r->sites.end());
  return out;
}

void expect_near(const roadwork::Vec2& a, const roadwork::Vec2& b, const std::string& what) {
  EXPECT_LT((a - b).norm(), kTolerance) << what << ": live (" << a.x() << ", " << a.y() << "), replay (" << b.x()
                                        << ", " << b.y() << ")";
}

class IdcRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(IdcRoundTrip, TheReplayFindsTheLiveRunsRoadworks) {
  const std::string scenario = std::string(ROADWORK_SOURCE_DIR) + "/scenarios/" + GetParam() + ".yaml";
  TempDir d(std::string("roundtrip_") + GetParam());
  GraphRunner live("graphs/sim_record_idc.yaml");
  live.set("scenario", scenario).set("render", "false").set("video", "\"\"").out_dir(d.file("live"));
  live.collect("roadworks/finished").collect("lidar/objects");
  ASSERT_TRUE(live.run().is_ok()) << live.errors();

  // The file holds every scan the ECU emitted, at its timestamp.
  const std::string idc = d.file("live/objects.idc");
  auto file = ibeo::IdcFile::open(idc);
  ASSERT_TRUE(file.ok()) << file.error.what;
  const auto& scans = live.packets("lidar/objects");
  ASSERT_EQ(file.value->index().size(), scans.size());
  for (size_t i = 0; i < scans.size(); i += 25)
    EXPECT_EQ(ibeo::unix_ns_of(file.value->index()[i].header.time), 1704067200000000000LL + scans[i].timestamp()) << i;

  GraphRunner replay("tests/ibeo/graphs/idc_replay.yaml");
  replay.set("idc", idc).set("scenario", scenario).out_dir(d.file("replay"));
  replay.collect("roadworks/finished").collect("lidar/objects");
  ASSERT_TRUE(replay.run().is_ok()) << replay.errors();
  ASSERT_EQ(replay.packets("lidar/objects").size(), scans.size());
  EXPECT_EQ(replay.packets("lidar/objects").back().timestamp(), scans.back().timestamp());

  const auto a = finished(live), b = finished(replay);
  ASSERT_FALSE(a.empty()) << GetParam() << ": the live run found no roadwork, so the comparison would prove nothing";
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("roadwork " + std::to_string(i));
    expect_near(a[i].start_world, b[i].start_world, "start");
    expect_near(a[i].end_world, b[i].end_world, "end");
    expect_near(a[i].far_corner_world, b[i].far_corner_world, "far corner");
    ASSERT_EQ(a[i].hull_world.size(), b[i].hull_world.size());
    for (size_t k = 0; k < a[i].hull_world.size(); ++k)
      expect_near(a[i].hull_world[k], b[i].hull_world[k], "hull vertex " + std::to_string(k));
    EXPECT_EQ(a[i].objects.size(), b[i].objects.size());
    EXPECT_EQ(a[i].close_reason, b[i].close_reason);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, IdcRoundTrip, ::testing::Values("urban_lane_closure", "multi_site_drive"));

}  // namespace
