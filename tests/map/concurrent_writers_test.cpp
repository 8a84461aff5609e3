// Writer processes at once, each forking off, opening its own store and ingesting its
// vehicle's drives through ingest_drive while the others do the same.
//
// - Four writers whose drives all report the same ten sites with small offsets: afterwards the
//   map must hold exactly ten sites and every report once: nothing lost to a write that
//   overtook another, no site created twice by two writers that both found nothing there. Run
//   against PostGIS (a fresh schema of ROADWORK_TEST_PG) and against the GeoPackage.
// - Two PostGIS writers in adjacent 0.01° lock cells, reporting the two opposite ends of two
//   long sites that straddle the cells' boundary: their cell locks never meet, so only the
//   store's row locks keep one writer from overwriting the other's tallies of a site it read
//   before the other committed. They report the sites in opposite orders, so locks taken site
//   by site would also deadlock.
#include <gtest/gtest.h>
#include <libpq-fe.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "roadwork_map/geometry.h"
#include "roadwork_map/merge.h"
#include "roadwork_map/store.h"

namespace {

using roadwork::Vec2;
using namespace roadwork::map;

constexpr int kWriters = 4;
constexpr int kDrivesPerWriter = 25;
constexpr int kSites = 10;
const LonLat kOrigin{13.3, 52.5};
constexpr UtcMicros kT0 = 1'780'000'000'000'000LL;  // 2026-05-28: well in the past, whatever the test machine's clock
constexpr UtcMicros kHour = 3600LL * kMicrosPerSecond;

// Site k: a 40 m x 8 m zone beside the road, 150 m after site k-1, moved by up to 1.5 m per
// report (how far two drives' outlines of one site differ).
Report report_of(int writer, int drive, int site, std::mt19937* rng) {
  std::uniform_real_distribution<double> jitter(-1.5, 1.5);
  const MetricFrame f(kOrigin);
  const double e = 150.0 * site + jitter(*rng), n = 4.0 + jitter(*rng);
  Report r;
  r.vehicle = "van-" + std::to_string(writer);
  r.drive = "drive-" + std::to_string(drive);
  r.roadwork_id = site + 1;
  r.first_seen = kT0 + drive * kHour + writer * 300 * kMicrosPerSecond + site * 10 * kMicrosPerSecond;
  r.last_seen = r.first_seen + 8 * kMicrosPerSecond;
  r.outline = {f.to_lonlat(Vec2(e, n)), f.to_lonlat(Vec2(e + 40, n)), f.to_lonlat(Vec2(e + 40, n + 8)),
               f.to_lonlat(Vec2(e, n + 8))};
  r.start = r.outline[0];
  r.end = r.outline[1];
  r.far_corner = r.outline[2];
  r.length_m = 40.0;
  r.depth_m = 8.0;
  r.objects = {{6, 4, 1, 0}};
  r.source = "writer " + std::to_string(writer) + " drive " + std::to_string(drive) + "#roadwork-" +
             std::to_string(r.roadwork_id);
  return r;
}

DriveReport drive_of(int writer, int drive) {
  std::mt19937 rng(static_cast<unsigned>(1000 * writer + drive));
  DriveReport d;
  d.vehicle = "van-" + std::to_string(writer);
  d.drive = "drive-" + std::to_string(drive);
  for (int s = 0; s < kSites; ++s) d.reports.push_back(report_of(writer, drive, s, &rng));
  // Along the road past every site: the merge checks each for "gone", and finds each reported.
  const MetricFrame f(kOrigin);
  Track t;
  t.vehicle = d.vehicle;
  t.drive = d.drive;
  for (double x = -50.0; x <= 150.0 * kSites + 50.0; x += 25.0) {
    t.points.push_back(f.to_lonlat(Vec2(x, 0.0)));
    t.times.push_back(d.reports.front().first_seen + static_cast<UtcMicros>((x + 50.0) / 14.0 * kMicrosPerSecond));
  }
  d.track = t;
  return d;
}

// Runs `writers` processes, writer w ingesting drive_of(w, 0..drives-1) into `location`, all
// released at once. Returns their failures ("writer 2: ..."), empty when all succeeded.
std::vector<std::string> run_writers(const std::string& location, int writers, int drives,
                                     const std::function<DriveReport(int, int)>& drive_of) {
  int gate[2];
  if (::pipe(gate) != 0) return {"pipe failed"};
  std::fflush(nullptr);  // nothing buffered twice in the children
  std::vector<pid_t> children;
  for (int w = 0; w < writers; ++w) {
    const pid_t pid = ::fork();
    if (pid < 0) return {"fork failed"};
    if (pid == 0) {
      ::close(gate[1]);
      int code = 0;
      try {
        auto store = open_store(location, false);
        std::vector<DriveReport> mine;
        for (int d = 0; d < drives; ++d) mine.push_back(drive_of(w, d));
        char go;
        if (::read(gate[0], &go, 1) < 0) ::_exit(4);  // returns 0 once the parent closes the gate
        for (const auto& d : mine) ingest_drive(*store, d);
      } catch (const MapError& e) {
        std::fprintf(stderr, "writer %d: %s\n", w, e.what());
        code = 1;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "writer %d: unexpected: %s\n", w, e.what());
        code = 2;
      }
      std::fflush(stderr);
      ::_exit(code);  // not exit(): the parent's gtest state and atexit handlers are not ours
    }
    children.push_back(pid);
  }
  ::close(gate[0]);
  ::close(gate[1]);  // go
  std::vector<std::string> failures;
  for (size_t w = 0; w < children.size(); ++w) {
    int status = 0;
    ::waitpid(children[w], &status, 0);
    if (!WIFEXITED(status))
      failures.push_back("writer " + std::to_string(w) + " died of signal " + std::to_string(WTERMSIG(status)));
    else if (WEXITSTATUS(status) != 0)
      failures.push_back("writer " + std::to_string(w) + " exited with " + std::to_string(WEXITSTATUS(status)) +
                         " (its message is on stderr)");
  }
  return failures;
}

void expect_every_report_once(Store& store) {
  const int reports = kWriters * kDrivesPerWriter * kSites;
  const auto sites = store.all_sites();
  EXPECT_EQ(sites.size(), static_cast<size_t>(kSites)) << "a site was created twice (or merged away)";
  EXPECT_EQ(store.observation_count(), static_cast<size_t>(reports)) << "an observation was lost";
  std::set<std::tuple<std::string, std::string, std::int64_t>> seen;
  size_t total = 0;
  for (const auto& s : sites) {
    const auto obs = store.observations(s.id);
    total += obs.size();
    std::set<std::int64_t> roadwork_ids;
    for (const auto& o : obs) {
      EXPECT_TRUE(seen.insert({o.report.vehicle, o.report.drive, o.report.roadwork_id}).second)
          << "duplicate " << o.report.vehicle << " " << o.report.drive << " " << o.report.roadwork_id;
      roadwork_ids.insert(o.report.roadwork_id);
    }
    EXPECT_EQ(roadwork_ids.size(), 1u) << "site " << s.id << " mixes reports of different sites";
    // The site's own tallies were read, changed and written by all four writers: a lost update
    // shows here even when every observation row made it.
    EXPECT_EQ(s.observation_count, kWriters * kDrivesPerWriter) << "site " << s.id;
    EXPECT_EQ(s.drive_count, kWriters * kDrivesPerWriter) << "site " << s.id;
    EXPECT_NE(s.state, SiteState::kGone) << "site " << s.id;
  }
  EXPECT_EQ(total, static_cast<size_t>(reports));
  EXPECT_EQ(store.tracks().size(), static_cast<size_t>(kWriters * kDrivesPerWriter));
}

// A fresh schema of the test cluster (ROADWORK_TEST_PG) holding an empty map, dropped afterwards.
class PgTestSchema {
 public:
  explicit PgTestSchema(const std::string& tag) : name_("roadwork_" + tag + "_" + std::to_string(::getpid())) {
    const char* pg = std::getenv("ROADWORK_TEST_PG");
    if (!pg) {
      error_ = "ROADWORK_TEST_PG is not set: run through ctest (fixture `postgis`) or start "
               "tests/map/pg_cluster.sh start DIR and export what it prints";
      return;
    }
    admin_ = PQconnectdb(pg);
    if (PQstatus(admin_) != CONNECTION_OK) {
      error_ = PQerrorMessage(admin_);
      return;
    }
    PQsetNoticeProcessor(
        admin_, [](void*, const char*) {}, nullptr);
    open_postgis(pg, true);  // PostGIS into public, where every schema's search_path finds it
    exec("DROP SCHEMA IF EXISTS " + name_ + " CASCADE");
    error_ = exec("CREATE SCHEMA " + name_);
    location_ = "postgres:" + std::string(pg) + " options='-csearch_path=" + name_ + ",public'";
    if (error_.empty()) open_store(location_, true);  // the tables, before the writers race to them
  }
  ~PgTestSchema() {
    if (PQstatus(admin_) == CONNECTION_OK) exec("DROP SCHEMA IF EXISTS " + name_ + " CASCADE");
    PQfinish(admin_);
  }
  const std::string& error() const { return error_; }
  const std::string& location() const { return location_; }

 private:
  std::string exec(const std::string& sql) {
    PGresult* r = PQexec(admin_, sql.c_str());
    std::string err = PQresultStatus(r) == PGRES_COMMAND_OK ? "" : PQresultErrorMessage(r);
    PQclear(r);
    return err;
  }
  std::string name_;
  std::string error_;
  std::string location_;
  PGconn* admin_ = nullptr;
};

TEST(ConcurrentWriters, FourPostgisWritersLoseNothingAndDuplicateNothing) {
  PgTestSchema schema("writers");
  ASSERT_EQ(schema.error(), "");
  const auto failures = run_writers(schema.location(), kWriters, kDrivesPerWriter, drive_of);
  for (const auto& f : failures) ADD_FAILURE() << f;
  if (failures.empty()) expect_every_report_once(*open_store(schema.location(), false));
}

TEST(ConcurrentWriters, FourGeoPackageWritersLoseNothingAndDuplicateNothing) {
  std::string dir = (std::filesystem::temp_directory_path() / "roadwork_writers_XXXXXX").string();
  ASSERT_NE(::mkdtemp(dir.data()), nullptr);
  const std::string location = dir + "/map.gpkg";
  open_store(location, true);

  const auto failures = run_writers(location, kWriters, kDrivesPerWriter, drive_of);
  for (const auto& f : failures) ADD_FAILURE() << f;
  if (failures.empty()) expect_every_report_once(*open_store(location, false));

  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

// ---------------------------------------------------------------------------------------------
// Two long sites across the boundary of two lock cells.

// x = 0 m is the meridian 13.31°E, a boundary between two 0.01° cells of the PostGIS store's
// write locks.
const LonLat kBoundary{13.31, 52.505};
constexpr double kLockCellDeg = 0.01;  // postgis_store.cpp's cell size
constexpr int kEndWriters = 2;         // writer 0 reports the sites' western ends, writer 1 the eastern
constexpr int kEndDrives = 40;
constexpr double kHalfLengthM = 200.0;        // the sites run from x = -200 m to +200 m
constexpr double kEndPieceM = 140.0;          // of which each end's writer sees this much
constexpr double kSiteNorthM[2] = {4.0, 40.0};  // two sites side by side, 28 m apart
// The survey that mapped both sites in full is newer than every end report, so the end reports
// only add to the sites' tallies and history; the outlines stay the survey's, and both ends
// keep matching them.
constexpr UtcMicros kSurveyTime = kT0;
constexpr UtcMicros kEndT0 = kT0 - 1000 * kHour;  // the end drives: 40 hours, six weeks earlier

Report strip_report(const std::string& vehicle, const std::string& drive, int roadwork_id, double west_m,
                    double east_m, double north_m, UtcMicros t) {
  const MetricFrame f(kBoundary);
  Report r;
  r.vehicle = vehicle;
  r.drive = drive;
  r.roadwork_id = roadwork_id;
  r.first_seen = t;
  r.last_seen = t + 20 * kMicrosPerSecond;
  r.outline = {f.to_lonlat(Vec2(west_m, north_m)), f.to_lonlat(Vec2(east_m, north_m)),
               f.to_lonlat(Vec2(east_m, north_m + 8)), f.to_lonlat(Vec2(west_m, north_m + 8))};
  r.start = r.outline[0];
  r.end = r.outline[1];
  r.far_corner = r.outline[2];
  r.length_m = east_m - west_m;
  r.depth_m = 8.0;
  r.objects = {{20, 2, 0, 1}};
  r.source = vehicle + " " + drive + "#roadwork-" + std::to_string(roadwork_id);
  return r;
}

DriveReport survey_drive(int sites) {
  DriveReport d;
  d.vehicle = "survey";
  d.drive = "survey-1";
  for (int s = 0; s < sites; ++s)
    d.reports.push_back(
        strip_report(d.vehicle, d.drive, s + 1, -kHalfLengthM, kHalfLengthM, kSiteNorthM[s], kSurveyTime));
  return d;
}

// Writer 0's drives see the western ends of `sites` (1 or 2) sites, site 0 first; writer 1's the
// eastern ends, site 1 first: in opposite orders, so that two writers locking site by site
// would each hold the site the other waits for.
DriveReport end_drive(int sites, int writer, int drive) {
  DriveReport d;
  d.vehicle = writer == 0 ? "west-van" : "east-van";
  d.drive = "drive-" + std::to_string(drive);
  const double west = writer == 0 ? -kHalfLengthM : kHalfLengthM - kEndPieceM;
  const UtcMicros t = kEndT0 + drive * kHour + writer * 60 * kMicrosPerSecond;
  for (int k = 0; k < sites; ++k) {
    const int site = writer == 0 ? k : sites - 1 - k;
    d.reports.push_back(strip_report(d.vehicle, d.drive, site + 1, west, west + kEndPieceM, kSiteNorthM[site],
                                     t + k * 30 * kMicrosPerSecond));
  }
  return d;
}

// The area ingest_drive locks for a drive, as 0.01° cell columns [first, last].
std::pair<std::int64_t, std::int64_t> locked_columns(const DriveReport& d) {
  std::vector<LonLat> pts;
  for (const auto& r : d.reports) pts.insert(pts.end(), r.outline.begin(), r.outline.end());
  const MergeOptions o;
  const BBox a = expand(bbox_of(pts), o.match_buffer_m + o.pass_range_m);
  return {static_cast<std::int64_t>(std::floor(a.min_lon / kLockCellDeg)),
          static_cast<std::int64_t>(std::floor(a.max_lon / kLockCellDeg))};
}

// Ingests the survey of `sites` long sites, then runs both end writers at once, and checks that
// every end report reached its site's history and tallies.
void expect_no_update_lost_across_the_boundary(int sites) {
  // The test means something only if the two writers' cell locks never meet.
  const auto west_cells = locked_columns(end_drive(sites, 0, 0));
  const auto east_cells = locked_columns(end_drive(sites, 1, 0));
  ASSERT_EQ(west_cells.first, west_cells.second) << "the western drives' area spans two lock cells";
  ASSERT_EQ(east_cells.first, east_cells.second) << "the eastern drives' area spans two lock cells";
  ASSERT_EQ(west_cells.second + 1, east_cells.first) << "the writers are not in adjacent lock cells";

  PgTestSchema schema("straddle");
  ASSERT_EQ(schema.error(), "");
  {
    auto store = open_store(schema.location(), false);
    const auto sum = ingest_drive(*store, survey_drive(sites));
    ASSERT_EQ(sum.new_sites, sites);
  }

  const auto failures = run_writers(schema.location(), kEndWriters, kEndDrives,
                                    [sites](int writer, int drive) { return end_drive(sites, writer, drive); });
  for (const auto& f : failures) ADD_FAILURE() << f;
  ASSERT_TRUE(failures.empty());

  auto store = open_store(schema.location(), false);
  const auto all = store->all_sites();
  ASSERT_EQ(all.size(), static_cast<size_t>(sites)) << "an end report made a site of its own";
  const int reports_per_site = 1 + kEndWriters * kEndDrives;  // the survey's and one per end drive
  EXPECT_EQ(store->observation_count(), static_cast<size_t>(sites * reports_per_site));
  for (const auto& s : all) {
    SCOPED_TRACE("site " + std::to_string(s.id));
    const auto obs = store->observations(s.id);
    EXPECT_EQ(obs.size(), static_cast<size_t>(reports_per_site)) << "an observation went to the wrong site";
    std::map<std::string, int> per_vehicle;
    UtcMicros earliest = kSurveyTime;
    for (const auto& o : obs) {
      ++per_vehicle[o.report.vehicle];
      earliest = std::min(earliest, o.report.first_seen);
    }
    EXPECT_EQ(per_vehicle["west-van"], kEndDrives);
    EXPECT_EQ(per_vehicle["east-van"], kEndDrives);
    // Every end drive read the site, added one to its tallies and wrote it back: a write based
    // on a read from before the other writer's commit loses that writer's increment.
    EXPECT_EQ(s.observation_count, reports_per_site) << "an update of the site's tallies was lost";
    EXPECT_EQ(s.drive_count, reports_per_site) << "an update of the site's tallies was lost";
    EXPECT_EQ(s.first_seen, earliest) << "the earliest sighting was lost";
    EXPECT_LT(earliest, kEndT0 + kHour);
    EXPECT_EQ(s.last_seen, kSurveyTime + 20 * kMicrosPerSecond);
    EXPECT_DOUBLE_EQ(s.length_m, 2 * kHalfLengthM) << "the survey's outline was replaced";
  }
}

TEST(ConcurrentWriters, PostgisWritersInAdjacentCellsLoseNoUpdateOfASiteAcrossTheBoundary) {
  expect_no_update_lost_across_the_boundary(1);
}

TEST(ConcurrentWriters, PostgisWritersInAdjacentCellsShareTwoSitesWithoutDeadlock) {
  expect_no_update_lost_across_the_boundary(2);
}

}  // namespace
