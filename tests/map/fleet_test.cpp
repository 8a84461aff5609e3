// Graph-level fleet test: three simulated vehicles drive the same street on three days
// (tests/map/scenarios/fleet_day{1,2,3}.yaml) through graphs/sim_oracle.yaml; their output
// folders are merged into one GeoPackage map. The panel closure grows from 40 to 80 m between
// day 1 and day 2, and the excavation is removed before day 3, whose car enters the street 50 m
// later. Asserted: the states, the dates, and the sites' places against the simulator's truth.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include <roadwork_map/drive_files.h>
#include <roadwork_map/geometry.h>
#include <roadwork_map/merge.h>
#include <roadwork_map/store.h>

#include "map_test_support.h"
#include "run_command.h"

namespace {

using namespace roadwork::map;
using Json = nlohmann::json;

const std::string kBin = ROADWORK_BINARY_DIR "/bin/";

Json read_json(const std::string& path) {
  std::ifstream in(path);
  return Json::parse(in);
}

// The truth sites of a drive as lon/lat rings, by name.
std::map<std::string, Ring> truth_sites(const std::string& run_dir) {
  std::map<std::string, Ring> out;
  const Json truth = read_json(run_dir + "/truth.geojson");
  for (const auto& f : truth["features"]) {
    if (f["properties"]["kind"] != "site") continue;
    Ring r;
    for (const auto& c : f["geometry"]["coordinates"][0]) r.push_back({c[0].get<double>(), c[1].get<double>()});
    r.pop_back();
    out[f["properties"]["name"].get<std::string>()] = r;
  }
  return out;
}

class FleetDrives : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new maptest::TempDir();
    const char* vehicles[] = {"car-a", "car-b", "car-c"};
    for (int d = 1; d <= 3; ++d) {
      const std::string out = dir_->file("day" + std::to_string(d));
      const std::string cmd = kBin + "roadwork run graphs/sim_oracle.yaml --out " + out +
                              " --set scenario=tests/map/scenarios/fleet_day" + std::to_string(d) +
                              ".yaml --set render=false --set video= --set vehicle=" + vehicles[d - 1] +
                              " --set drive_start_utc=2026-05-0" + std::to_string(d) + "T08:00:00Z";
      const auto run = rwtest::run_command(cmd, out + ".log");
      ASSERT_EQ(run.code, 0) << cmd << "\n" << run.output;
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string run_dir(int d) { return dir_->file("day" + std::to_string(d)); }
  static maptest::TempDir* dir_;
};
maptest::TempDir* FleetDrives::dir_ = nullptr;

TEST_F(FleetDrives, OutputsCarryTheVehicleTheDriveAndUtcTimes) {
  const Json rw = read_json(run_dir(2) + "/roadworks.geojson");
  EXPECT_EQ(rw["roadwork"]["vehicle"], "car-b");
  EXPECT_EQ(rw["roadwork"]["drive_start_utc"], "2026-05-02T08:00:00Z");
  EXPECT_EQ(rw["roadwork"]["time_source"], "option");
  ASSERT_FALSE(rw["features"].empty());
  for (const auto& f : rw["features"]) {
    UtcMicros first = 0, start = 0;
    ASSERT_TRUE(parse_utc(f["properties"]["first_seen_utc"].get<std::string>(), &first));
    parse_utc("2026-05-02T08:00:00Z", &start);
    EXPECT_NEAR(static_cast<double>(first - start) * 1e-6, f["properties"]["first_seen_s"].get<double>(), 1e-6);
  }
  const Json track = read_json(run_dir(2) + "/track.geojson");
  ASSERT_EQ(track["features"].size(), 1u);
  const auto& coords = track["features"][0]["geometry"]["coordinates"];
  const auto& times = track["features"][0]["properties"]["times_s"];
  ASSERT_EQ(coords.size(), times.size());
  ASSERT_GT(coords.size(), 100u);  // 400 m at one point per 2 m
  for (size_t i = 1; i < times.size(); ++i) ASSERT_GE(times[i].get<double>(), times[i - 1].get<double>());
  EXPECT_NEAR(track["features"][0]["properties"]["length_m"].get<double>(), 400.0, 5.0);
}

TEST_F(FleetDrives, ThreeVehiclesKeepTheMapCurrent) {
  maptest::TempDir store_dir;
  auto store = open_geopackage(store_dir.file("fleet.gpkg"), true);
  const auto truth1 = truth_sites(run_dir(1));
  const auto truth2 = truth_sites(run_dir(2));

  const IngestSummary s1 = ingest_drive(*store, load_drive(run_dir(1)));
  EXPECT_EQ(s1.new_sites, 2);
  const IngestSummary s2 = ingest_drive(*store, load_drive(run_dir(2)));
  EXPECT_EQ(s2.new_sites, 0);
  EXPECT_EQ(s2.changed, 1);    // the closure grew
  EXPECT_EQ(s2.confirmed, 1);  // the excavation
  const IngestSummary s3 = ingest_drive(*store, load_drive(run_dir(3)));
  EXPECT_EQ(s3.new_sites, 0);
  EXPECT_EQ(s3.confirmed, 1);
  EXPECT_EQ(s3.gone, 1);

  auto sites = store->all_sites();
  ASSERT_EQ(sites.size(), 2u);
  // Which is which: the closure is the one nearer the truth closure.
  const LonLat closure_truth = centroid(truth2.at("closure"));
  if (distance_m(centroid(sites[0].outline), closure_truth) > distance_m(centroid(sites[1].outline), closure_truth))
    std::swap(sites[0], sites[1]);
  const Site& closure = sites[0];
  const Site& excavation = sites[1];

  EXPECT_EQ(closure.state, SiteState::kConfirmed);
  EXPECT_EQ(closure.observation_count, 3);
  EXPECT_EQ(closure.drive_count, 3);
  EXPECT_EQ(closure.last_vehicle, "car-c");
  EXPECT_LT(distance_m(centroid(closure.outline), closure_truth), 1.0);
  EXPECT_NEAR(closure.length_m, 80.0, 2.0);
  EXPECT_GE(buffered_overlap(closure.outline, truth2.at("closure"), 0.5).iou, 0.7);
  UtcMicros d1 = 0, d3 = 0;
  parse_utc("2026-05-01T08:00:00Z", &d1);
  parse_utc("2026-05-03T08:00:00Z", &d3);
  EXPECT_GT(closure.first_seen, d1);
  EXPECT_LT(closure.first_seen, d1 + 30 * kMicrosPerSecond);
  EXPECT_GT(closure.last_seen, d3);

  EXPECT_EQ(excavation.state, SiteState::kGone);
  EXPECT_EQ(excavation.drive_count, 2);
  EXPECT_LT(distance_m(centroid(excavation.outline), centroid(truth1.at("excavation"))), 1.0);
  ASSERT_TRUE(excavation.gone_since.has_value());
  EXPECT_GT(*excavation.gone_since, d3);
  EXPECT_LT(*excavation.gone_since, d3 + 60 * kMicrosPerSecond);
  const auto passes = store->passes(excavation.id);
  ASSERT_EQ(passes.size(), 1u);
  EXPECT_EQ(passes[0].vehicle, "car-c");

  EXPECT_EQ(store->observations(closure.id).size(), 3u);
  EXPECT_EQ(store->tracks().size(), 3u);

  // The same drives again (a vehicle that uploads twice): nothing changes.
  for (int d = 1; d <= 3; ++d) EXPECT_EQ(ingest_drive(*store, load_drive(run_dir(d))).duplicates, d == 3 ? 1 : 2);
  EXPECT_EQ(store->site_count(), 2u);
  EXPECT_EQ(store->observation_count(), 5u);
}

TEST_F(FleetDrives, TheCommandMergesRunFoldersAndRefusesBadOnes) {
  maptest::TempDir store_dir;
  const std::string store = store_dir.file("cli.gpkg");
  const auto ok = rwtest::run_command(kBin + "roadwork map ingest --map " + store + " " + run_dir(1) + " " +
                                          run_dir(2) + " " + run_dir(3),
                                      store_dir.file("ingest.log"));
  ASSERT_EQ(ok.code, 0) << ok.output;
  EXPECT_NE(ok.output.find("2 sites, 5 observations"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("1 sites gone"), std::string::npos) << ok.output;

  const auto sites = rwtest::run_command(kBin + "roadwork map sites --map " + store + " --json", store_dir.file("s.log"));
  ASSERT_EQ(sites.code, 0) << sites.output;
  const Json j = Json::parse(sites.output);
  ASSERT_EQ(j.size(), 2u);
  std::set<std::string> states = {j[0]["state"], j[1]["state"]};
  EXPECT_EQ(states, (std::set<std::string>{"confirmed", "gone"}));

  // The authority's feed of the fleet's map: the gone excavation is not in it; it validates
  // against the official WZDx 4.2 schemas. The drives are from May, so without --include-stale
  // a feed of today would leave the closure out too (nobody has seen it for 14 days).
  const std::string feed = store_dir.file("fleet_feed.geojson");
  const auto today = rwtest::run_command(kBin + "roadwork map wzdx --map " + store + " -o " + feed,
                                         store_dir.file("today.log"));
  ASSERT_EQ(today.code, 0) << today.output;
  EXPECT_EQ(read_json(feed)["features"].size(), 0u);
  const auto wzdx = rwtest::run_command(kBin + "roadwork map wzdx --include-stale --map " + store + " -o " + feed,
                                        store_dir.file("wzdx.log"));
  ASSERT_EQ(wzdx.code, 0) << wzdx.output;
  const Json f = read_json(feed);
  ASSERT_EQ(f["features"].size(), 1u);
  EXPECT_EQ(f["features"][0]["properties"]["core_details"]["event_type"], "work-zone");
  EXPECT_EQ(f["features"][0]["properties"]["start_date"].get<std::string>().substr(0, 10), "2026-05-01");
  const auto valid = rwtest::run_command(
      "/usr/bin/python3 tests/map/validate_wzdx.py --shared " ROADWORK_SOURCE_DIR "/../shared " + feed,
      store_dir.file("validate.log"));
  EXPECT_EQ(valid.code, 0) << valid.output;

  // A file written without the map's fields (an older run: no vehicle, times since the start).
  Json old = read_json(run_dir(1) + "/roadworks.geojson");
  for (const char* k : {"vehicle", "drive", "drive_start_utc", "time_source"}) old["roadwork"].erase(k);
  for (auto& f : old["features"]) {
    f["properties"].erase("first_seen_utc");
    f["properties"].erase("last_seen_utc");
  }
  const std::string old_path = store_dir.file("old.geojson");
  std::ofstream(old_path) << old.dump();
  const auto refused = rwtest::run_command(kBin + "roadwork map ingest --map " + store + " " + old_path,
                                           store_dir.file("old.log"));
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(refused.output.find("old.geojson: the file names no vehicle"), std::string::npos) << refused.output;
  const auto no_time = rwtest::run_command(
      kBin + "roadwork map ingest --map " + store + " --vehicle old-car " + old_path, store_dir.file("old2.log"));
  EXPECT_EQ(no_time.code, 2) << no_time.output;
  EXPECT_NE(no_time.output.find("--drive-start"), std::string::npos) << no_time.output;
  const auto given = rwtest::run_command(kBin + "roadwork map ingest --map " + store +
                                             " --vehicle old-car --drive-start 2026-04-30T08:00:00Z " + old_path,
                                         store_dir.file("old3.log"));
  EXPECT_EQ(given.code, 0) << given.output;
  EXPECT_NE(given.output.find("2 sites, 7 observations"), std::string::npos) << given.output;

  // One drive name for two drives would merge them.
  const auto two = rwtest::run_command(kBin + "roadwork map ingest --map " + store + " --drive X " + run_dir(1) + " " +
                                           run_dir(2),
                                       store_dir.file("two.log"));
  EXPECT_EQ(two.code, 2) << two.output;
  EXPECT_NE(two.output.find("give one input"), std::string::npos) << two.output;

  const std::string wrong_type = store_dir.file("type.geojson");
  std::ofstream(wrong_type) << "{\"type\": 5, \"features\": []}";
  const auto typed = rwtest::run_command(kBin + "roadwork map ingest --map " + store + " " + wrong_type,
                                         store_dir.file("type.log"));
  EXPECT_EQ(typed.code, 2) << typed.output;
  EXPECT_NE(typed.output.find("not a GeoJSON FeatureCollection"), std::string::npos) << typed.output;

  const std::string garbage = store_dir.file("garbage.geojson");
  std::ofstream(garbage) << "{\"type\": \"FeatureCollection\", \"features\": [ {";
  const auto bad = rwtest::run_command(kBin + "roadwork map ingest --map " + store + " " + garbage,
                                       store_dir.file("bad.log"));
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("garbage.geojson: not valid JSON"), std::string::npos) << bad.output;
}

}  // namespace
