// The fleet over DDS: the map service graph (graphs/fleet/map_service.yaml, real time) subscribes
// to three vehicles, each a graphs/fleet/vehicle.yaml drive publishing in its own partition, on
// loopback and a domain of this test's own. The map it writes must be the one `roadwork map
// ingest` makes of the same three drives' files (tests/map/fleet_test.cpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <roadwork_map/store.h>

#include "map_test_support.h"
#include "run_command.h"

namespace {

using namespace roadwork::map;

TEST(FleetOverDds, TheMapServiceMergesThreeVehiclesLive) {
  maptest::TempDir dir;
  const std::string bin = ROADWORK_BINARY_DIR "/bin/roadwork";
  // 201-230: no other test uses these domains.
  const std::string domain = std::to_string(201 + getpid() % 30);
  const std::string common = " --set domain=" + domain + " --set transport=loopback";
  std::string cmd = "timeout 240 " + bin + " run --realtime graphs/fleet/map_service.yaml --out " + dir.file("map") +
                    common + " --set wait_s=600";  // each vehicle may take that long to appear
  for (const char* v : {"a", "b", "c"}) {
    const int d = v[0] - 'a' + 1;
    cmd += " --set car_" + std::string(v) + "_start=2026-05-0" + std::to_string(d) + "T08:00:00Z";
  }
  cmd += " > " + dir.file("service.log") + " 2>&1 & svc=$!; ";
  for (const char* v : {"a", "b", "c"}) {
    const int d = v[0] - 'a' + 1;
    cmd += "timeout 120 " + bin + " run graphs/fleet/vehicle.yaml --out " + dir.file(std::string("car-") + v) +
           common + " --set vehicle=car-" + v + " --set scenario=tests/map/scenarios/fleet_day" +
           std::to_string(d) + ".yaml --set drive_start_utc=2026-05-0" + std::to_string(d) +
           "T08:00:00Z || { kill $svc; exit 1; }; ";
  }
  cmd += "wait $svc; rc=$?; cat " + dir.file("service.log") + "; exit $rc";
  const auto run = rwtest::run_command(cmd, dir.file("test.log"));
  ASSERT_EQ(run.code, 0) << run.output;

  auto store = open_geopackage(dir.file("map/map.gpkg"), false);
  const auto sites = store->all_sites();
  ASSERT_EQ(sites.size(), 2u) << run.output;
  std::map<SiteState, int> states;
  for (const auto& s : sites) ++states[s.state];
  EXPECT_EQ(states[SiteState::kConfirmed], 1);
  EXPECT_EQ(states[SiteState::kGone], 1);
  EXPECT_EQ(store->observation_count(), 5u);
  EXPECT_EQ(store->tracks().size(), 3u);
  for (const auto& s : sites) {
    if (s.state == SiteState::kConfirmed) {
      EXPECT_EQ(s.drive_count, 3);
      EXPECT_NEAR(s.length_m, 80.0, 2.0);
    } else {
      ASSERT_TRUE(s.gone_since.has_value());
      EXPECT_EQ(format_utc(*s.gone_since).substr(0, 10), "2026-05-03");
    }
  }
}

}  // namespace
