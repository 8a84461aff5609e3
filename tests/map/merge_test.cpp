// The map's model and fleet merge on a GeoPackage store: UTC text, matching by overlap, the
// site states (new, confirmed, changed, gone), idempotent re-ingest and bad reports.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <roadwork_map/drive_files.h>
#include <roadwork_map/merge.h>
#include <roadwork_map/store.h>

#include "map_test_support.h"

namespace {

using namespace roadwork::map;
using maptest::day;
using maptest::report;
using maptest::track;

TEST(Utc, FormatsAndParsesRfc3339) {
  UtcMicros t = 0;
  ASSERT_TRUE(parse_utc("2026-12-22T14:06:24Z", &t));
  EXPECT_EQ(format_utc(t), "2026-12-22T14:06:24Z");
  ASSERT_TRUE(parse_utc("2026-12-22T15:06:24.5+01:00", &t));
  EXPECT_EQ(format_utc(t), "2026-12-22T14:06:24.500000Z");
  ASSERT_TRUE(parse_utc("2024-02-29", &t));
  EXPECT_EQ(format_utc(t), "2024-02-29T00:00:00Z");
  ASSERT_TRUE(parse_utc("1969-12-31T23:59:59.25Z", &t));
  EXPECT_EQ(t, -750000);
  EXPECT_EQ(format_utc(t), "1969-12-31T23:59:59.250000Z");
  for (const char* bad : {"", "2026-13-01", "2023-02-29", "2026-12-22T14:06:24", "2026-12-22T25:00:00Z",
                          "2026-12-22T14:06:24Zx", "yesterday", "2026-12-22T14:06:24.Z"})
    EXPECT_FALSE(parse_utc(bad, &t)) << bad;
}

class Merge : public ::testing::Test {
 protected:
  void SetUp() override { store_ = open_geopackage(dir_.file("map.gpkg"), true); }

  IngestSummary drive(const std::string& vehicle, int d, std::vector<Report> reports,
                      std::optional<Track> t = std::nullopt) {
    DriveReport dr;
    dr.vehicle = vehicle;
    dr.drive = "day" + std::to_string(d);
    dr.reports = std::move(reports);
    dr.track = std::move(t);
    return ingest_drive(*store_, dr);
  }

  Site site(std::int64_t id) {
    for (const auto& s : store_->all_sites())
      if (s.id == id) return s;
    ADD_FAILURE() << "no site " << id;
    return {};
  }

  maptest::TempDir dir_;
  std::unique_ptr<Store> store_;
};

TEST_F(Merge, ASecondDriveConfirmsAndAGrownOutlineIsChanged) {
  auto a = drive("car-a", 1, {report("car-a", "day1", 1, 100, 40, day(1)), report("car-a", "day1", 2, 300, 20, day(1))});
  EXPECT_EQ(a.new_sites, 2);
  ASSERT_EQ(a.site_ids.size(), 2u);
  EXPECT_EQ(site(a.site_ids[0]).state, SiteState::kNew);

  // 0.4 m off (a different car's noise), and the first site grown from 40 to 80 m.
  auto b = drive("car-b", 2, {report("car-b", "day2", 7, 100.4, 80, day(2)), report("car-b", "day2", 8, 300.3, 20, day(2))});
  EXPECT_EQ(b.new_sites, 0);
  EXPECT_EQ(b.changed, 1);
  EXPECT_EQ(b.confirmed, 1);
  const Site grown = site(a.site_ids[0]);
  EXPECT_EQ(grown.state, SiteState::kChanged);
  EXPECT_NEAR(grown.length_m, 80, 1e-9);
  EXPECT_EQ(grown.first_seen, day(1));
  EXPECT_EQ(grown.last_seen, day(2) + 5 * kMicrosPerSecond);
  EXPECT_EQ(grown.drive_count, 2);
  EXPECT_EQ(grown.last_vehicle, "car-b");
  EXPECT_EQ(site(a.site_ids[1]).state, SiteState::kConfirmed);
  EXPECT_EQ(store_->observations(a.site_ids[0]).size(), 2u);

  // The grown outline seen again: confirmed.
  auto c = drive("car-c", 3, {report("car-c", "day3", 1, 99.8, 80, day(3))});
  EXPECT_EQ(c.confirmed, 1);
  EXPECT_EQ(site(a.site_ids[0]).state, SiteState::kConfirmed);
  EXPECT_EQ(store_->site_count(), 2u);
}

TEST_F(Merge, APassWithoutAReportMakesASiteGoneAndOnlyThen) {
  auto a = drive("car-a", 1, {report("car-a", "day1", 1, 100, 40, day(1)), report("car-a", "day1", 2, 300, 20, day(1))},
                 track("car-a", "day1", 0, 400, day(1)));
  ASSERT_EQ(a.new_sites, 2);
  // Day 2 drives only the first 200 m: the site at 300 m was not passed, so it stays.
  auto b = drive("car-b", 2, {report("car-b", "day2", 1, 100, 40, day(2))}, track("car-b", "day2", 0, 200, day(2)));
  EXPECT_EQ(b.gone, 0);
  EXPECT_EQ(site(a.site_ids[1]).state, SiteState::kNew);
  // Day 3 drives all of it and reports only the first site: the second one is gone.
  auto c = drive("car-c", 3, {report("car-c", "day3", 1, 100, 40, day(3))}, track("car-c", "day3", 0, 400, day(3)));
  EXPECT_EQ(c.gone, 1);
  const Site gone = site(a.site_ids[1]);
  EXPECT_EQ(gone.state, SiteState::kGone);
  ASSERT_TRUE(gone.gone_since.has_value());
  EXPECT_GT(*gone.gone_since, day(3));
  EXPECT_LT(*gone.gone_since, day(3) + 60 * kMicrosPerSecond);
  ASSERT_EQ(store_->passes(a.site_ids[1]).size(), 1u);
  EXPECT_EQ(store_->passes(a.site_ids[1])[0].vehicle, "car-c");
  EXPECT_EQ(site(a.site_ids[0]).state, SiteState::kConfirmed);
  EXPECT_EQ(store_->tracks().size(), 3u);
  // Seen again later: no longer gone.
  drive("car-a", 4, {report("car-a", "day4", 5, 300, 20, day(4))});
  EXPECT_EQ(site(a.site_ids[1]).state, SiteState::kConfirmed);
  EXPECT_FALSE(site(a.site_ids[1]).gone_since.has_value());
}

TEST_F(Merge, AnOlderDriveIngestedLateDoesNotOverwriteTheCurrentOutline) {
  auto b = drive("car-b", 2, {report("car-b", "day2", 1, 100, 80, day(2))});
  auto a = drive("car-a", 1, {report("car-a", "day1", 1, 100, 40, day(1))});
  EXPECT_EQ(a.new_sites, 0);
  const Site s = site(b.site_ids[0]);
  EXPECT_NEAR(s.length_m, 80, 1e-9);
  EXPECT_EQ(s.first_seen, day(1));
  EXPECT_EQ(s.state, SiteState::kNew);  // the older outline differs, so it does not confirm
  EXPECT_EQ(s.observation_count, 2);
}

TEST_F(Merge, ADriveUploadedAfterTheSiteWasFoundGoneDoesNotBringItBack) {
  auto a = drive("car-a", 1, {report("car-a", "day1", 1, 300, 20, day(1))});
  drive("car-c", 3, {}, track("car-c", "day3", 0, 400, day(3)));
  ASSERT_EQ(site(a.site_ids[0]).state, SiteState::kGone);
  // Day 2's drive reaches the map only now.
  drive("car-b", 2, {report("car-b", "day2", 1, 300, 20, day(2))});
  const Site s = site(a.site_ids[0]);
  EXPECT_EQ(s.state, SiteState::kGone);
  ASSERT_TRUE(s.gone_since.has_value());
  EXPECT_EQ(s.observation_count, 2);  // kept as history
  EXPECT_EQ(s.last_seen, day(2) + 5 * kMicrosPerSecond);
}

TEST_F(Merge, NamesThatAreNotUtf8AndTimesInTheFutureAreRefused) {
  Report r = report("car\xff", "day1", 1, 100, 40, day(1));
  EXPECT_NE(report_problem(r).find("not UTF-8"), std::string::npos);
  r = report("caf\xc3\xa9-1", "day1", 1, 100, 40, day(1));  // "café-1"
  EXPECT_EQ(report_problem(r), "");
  r = report("car-a", "day1", 1, 100, 40, utc_now() + 3 * 86400 * kMicrosPerSecond);
  EXPECT_NE(report_problem(r).find("future"), std::string::npos);
  Track t = track("car-a", "day1", 0, 100, day(1));
  std::swap(t.times[3], t.times[4]);
  EXPECT_THROW(drive("car-a", 1, {}, t), MapError);
}

TEST_F(Merge, TheMapIsTheSameWhicheverOrderTheDrivesArriveIn) {
  // Day 3 (the closure seen at 80 m, the excavation gone) arrives first, then day 2, then day 1.
  drive("car-c", 3, {report("car-c", "day3", 1, 100, 80, day(3))}, track("car-c", "day3", 0, 400, day(3)));
  drive("car-b", 2, {report("car-b", "day2", 1, 100.3, 80, day(2)), report("car-b", "day2", 2, 300, 20, day(2))},
        track("car-b", "day2", 0, 400, day(2)));
  drive("car-a", 1, {report("car-a", "day1", 1, 100, 40, day(1)), report("car-a", "day1", 2, 300, 20, day(1))},
        track("car-a", "day1", 0, 400, day(1)));
  const auto sites = store_->all_sites();
  ASSERT_EQ(sites.size(), 2u);
  EXPECT_EQ(sites[0].state, SiteState::kConfirmed);
  EXPECT_NEAR(sites[0].length_m, 80, 1e-9);
  EXPECT_EQ(sites[0].drive_count, 3);
  EXPECT_EQ(sites[1].state, SiteState::kGone);  // day 3's stored track passed it after day 2
  ASSERT_TRUE(sites[1].gone_since.has_value());
  EXPECT_GT(*sites[1].gone_since, day(3));
}

TEST_F(Merge, IngestingADriveTwiceAddsNothing) {
  const std::vector<Report> r = {report("car-a", "day1", 1, 100, 40, day(1))};
  drive("car-a", 1, r, track("car-a", "day1", 0, 200, day(1)));
  auto again = drive("car-a", 1, r, track("car-a", "day1", 0, 200, day(1)));
  EXPECT_EQ(again.duplicates, 1);
  EXPECT_EQ(again.new_sites, 0);
  EXPECT_EQ(store_->site_count(), 1u);
  EXPECT_EQ(store_->observation_count(), 1u);
  EXPECT_EQ(store_->tracks().size(), 1u);
  EXPECT_EQ(site(1).state, SiteState::kNew);
}

TEST_F(Merge, SitesFarApartStaySeparateAndAThinRowStillMatches) {
  // Two barrier rows 0.2 m deep, 0.5 m apart across: no overlap without the buffer.
  Report a = report("car-a", "day1", 1, 100, 30, day(1));
  a.outline = maptest::rect(100, -3.0, 30, 0.2);
  Report b = report("car-b", "day2", 1, 100, 30, day(2));
  b.outline = maptest::rect(100, -3.7, 30, 0.2);
  drive("car-a", 1, {a, report("car-a", "day1", 2, 160, 20, day(1))});
  auto s = drive("car-b", 2, {b});
  EXPECT_EQ(s.new_sites, 0);
  EXPECT_EQ(store_->site_count(), 2u);
}

TEST_F(Merge, ABadReportIsRefusedBeforeAnythingIsWritten) {
  Report good = report("car-a", "day1", 1, 100, 40, day(1));
  Report bowtie = report("car-a", "day1", 2, 200, 20, day(1));
  std::swap(bowtie.outline[1], bowtie.outline[2]);  // self-intersecting
  try {
    drive("car-a", 1, {good, bowtie});
    FAIL() << "a self-intersecting outline was accepted";
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("car-a/day1#2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("intersects itself"), std::string::npos) << e.what();
  }
  EXPECT_EQ(store_->site_count(), 0u);

  Report relative = report("car-a", "day1", 3, 100, 40, 12 * kMicrosPerSecond);  // seconds since a run's start
  EXPECT_NE(report_problem(relative).find("not absolute UTC"), std::string::npos);
  Report two_points = good;
  two_points.outline.resize(2);
  EXPECT_NE(report_problem(two_points).find("2 points"), std::string::npos);
  Report nan = good;
  nan.outline[0].lon = std::nan("");
  EXPECT_NE(report_problem(nan).find("not a finite"), std::string::npos);
}

TEST(Stores, AStoreOpenForReadingDoesNotBlockAnotherOnesCommit) {
  // Several output.map nodes of one fleet graph open the same GeoPackage; an idle one must hold
  // no SQLite lock, or the others' commits fail after the busy timeout.
  maptest::TempDir dir;
  auto a = open_geopackage(dir.file("map.gpkg"), true);
  auto b = open_geopackage(dir.file("map.gpkg"), false);
  DriveReport d1{"car-a", "day1", {report("car-a", "day1", 1, 100, 40, day(1))}, std::nullopt};
  ingest_drive(*a, d1);
  EXPECT_EQ(b->all_sites().size(), 1u);
  EXPECT_TRUE(b->has_observation("car-a", "day1", 1));
  EXPECT_EQ(b->observations(1).size(), 1u);
  EXPECT_EQ(b->site_count(), 1u);
  DriveReport d2{"car-b", "day2", {report("car-b", "day2", 1, 300, 20, day(2))}, track("car-b", "day2", 0, 400, day(2))};
  ingest_drive(*a, d2);  // a lock held by b makes this throw "database is locked"
  EXPECT_EQ(b->all_sites().size(), 2u);
  EXPECT_EQ(b->tracks().size(), 1u);
  ingest_drive(*b, DriveReport{"car-c", "day3", {report("car-c", "day3", 1, 500, 20, day(3))}, std::nullopt});
  EXPECT_EQ(a->site_count(), 3u);
}

TEST(Stores, ACorruptGeoPackageIsNamedAndNotWritten) {
  maptest::TempDir dir;
  {
    auto s = open_geopackage(dir.file("map.gpkg"), true);
    ingest_drive(*s, DriveReport{"car-a", "day1", {report("car-a", "day1", 1, 100, 40, day(1))}, std::nullopt});
  }
  // Its first 8 KiB only, as a disk that filled up or a copy cut short leaves it.
  {
    std::ifstream in(dir.file("map.gpkg"), std::ios::binary);
    std::string head(8192, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    std::ofstream(dir.file("cut.gpkg"), std::ios::binary) << head;
  }
  try {
    open_store(dir.file("cut.gpkg"), true);
    FAIL() << "a cut GeoPackage was opened";
  } catch (const MapError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cut.gpkg: not a readable GeoPackage"), std::string::npos) << what;
    EXPECT_LT(what.size(), 300u) << "the cause, not GDAL's whole statement: " << what;
  }
  EXPECT_EQ(std::filesystem::file_size(dir.file("cut.gpkg")), 8192u);
}

// Findings of tests/map/drive_file_fuzz.cpp, kept (also in tests/map/fuzz_corpus/regression_*).
TEST(DriveFiles, ANumberBeyondADoubleIsBadJsonNotACrash) {
  try {
    parse_drive(R"({"type":"FeatureCollection","features":[],"x":13.4e4639})", "up.geojson", std::nullopt, "");
    FAIL() << "accepted";
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("up.geojson: not valid JSON"), std::string::npos) << e.what();
  }
}

TEST(Stores, LocationsThatAreNoStoreAreNamed) {
  maptest::TempDir dir;
  for (const std::string loc : {std::string("map.shp"), std::string("")}) {
    try {
      open_store(loc, true);
      FAIL() << loc;
    } catch (const MapError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + loc + "'"), std::string::npos) << e.what();
    }
  }
  try {
    open_store(dir.file("missing.gpkg"), false);
    FAIL();
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.gpkg: no such file"), std::string::npos) << e.what();
  }
}

}  // namespace
