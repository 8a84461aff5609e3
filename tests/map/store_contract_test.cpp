// The Store contract (store.h), checked the same way against both stores: the GeoPackage in a
// fresh temporary folder and PostGIS in a fresh schema of the test cluster (ROADWORK_TEST_PG,
// set by the CTest fixture `postgis`; see tests/map/postgis.cmake). Every field written comes
// back exactly, spatial queries return exactly the sites whose bounding box meets the area,
// transactions are all or nothing, and every bad location is an error naming it.
// PostGIS-only cases at the end: a wrong server or database, a server that never answers, a
// connection killed in the middle of a write, a role with only the rights to read and write
// rows, the grid-cell and site-row write locks, and lock waits that give up.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <libpq-fe.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "roadwork_map/geometry.h"
#include "roadwork_map/merge.h"
#include "roadwork_map/store.h"

#include "map_test_support.h"

namespace {

using roadwork::Vec2;
using namespace roadwork::map;

// ---------------------------------------------------------------------------------------------
// Where the stores live.

using maptest::TempDir;

// The test cluster's conninfo; empty (and the test fails saying why) when it is not set.
std::string test_pg() {
  const char* v = std::getenv("ROADWORK_TEST_PG");
  return v ? v : "";
}

const char* kNoCluster =
    "ROADWORK_TEST_PG is not set: run these tests through ctest (the fixture `postgis` starts a "
    "cluster), or start one with tests/map/pg_cluster.sh start DIR and export what it prints";

// An administrative connection to the test database, for what the Store interface does not do.
class PgAdmin {
 public:
  explicit PgAdmin(const std::string& conninfo) : conn_(PQconnectdb(conninfo.c_str())) {
    PQsetNoticeProcessor(
        conn_, [](void*, const char*) {}, nullptr);  // DROP ... CASCADE lists what it drops
  }
  ~PgAdmin() { PQfinish(conn_); }
  bool ok() const { return PQstatus(conn_) == CONNECTION_OK; }
  std::string error() const { return PQerrorMessage(conn_); }
  // Runs `sql`; the empty string on success, else the server's message.
  std::string exec(const std::string& sql) {
    PGresult* r = PQexec(conn_, sql.c_str());
    const ExecStatusType st = PQresultStatus(r);
    std::string err = st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK ? "" : PQresultErrorMessage(r);
    PQclear(r);
    return err;
  }
  // The first column of the first row `sql` returns; "" for none or an error.
  std::string value(const std::string& sql) {
    PGresult* r = PQexec(conn_, sql.c_str());
    std::string v = PQresultStatus(r) == PGRES_TUPLES_OK && PQntuples(r) > 0 ? PQgetvalue(r, 0, 0) : "";
    PQclear(r);
    return v;
  }

 private:
  PGconn* conn_;
};

// A schema of its own per test case, so that cases (and the processes ctest runs in parallel)
// never see each other's tables. Dropped afterwards.
class PgSchema {
 public:
  PgSchema() : name_("roadwork_case_" + std::to_string(::getpid()) + "_" + std::to_string(++counter_)) {
    // The extension goes into public once, so that every case's schema finds PostGIS through its
    // search_path (a schema created first would otherwise hold it, and take it along when dropped).
    static const bool extension_ready = [] {
      open_postgis(test_pg(), true);
      return true;
    }();
    (void)extension_ready;
    PgAdmin admin(test_pg());
    if (!admin.ok()) {
      error_ = admin.error();
      return;
    }
    error_ = admin.exec("CREATE SCHEMA " + name_);
  }
  ~PgSchema() {
    PgAdmin admin(test_pg());
    if (admin.ok()) admin.exec("DROP SCHEMA IF EXISTS " + name_ + " CASCADE");
  }
  const std::string& error() const { return error_; }
  const std::string& name() const { return name_; }
  // Tables go to, and are found in, this schema; the application name finds the session.
  // `settings` are more server options ("-clock_timeout=200").
  std::string conninfo(const std::string& settings = "") const {
    return test_pg() + " options='-csearch_path=" + name_ + ",public" + (settings.empty() ? "" : " " + settings) +
           "' application_name=" + name_;
  }

 private:
  static inline int counter_ = 0;
  std::string name_;
  std::string error_;
};

// ---------------------------------------------------------------------------------------------
// Test data: sites near 52.5N 13.3E with every field set to something distinct.

const LonLat kOrigin{13.3, 52.5};
constexpr UtcMicros kT0 = 1'780'000'000'123'456LL;  // 2026-05-28, with microseconds

// A rectangle of w x h metres with its south-west corner `east`/`north` metres from the origin,
// counter-clockwise.
Ring rectangle(double east, double north, double w = 30.0, double h = 8.0) {
  const MetricFrame f(kOrigin);
  return {f.to_lonlat(Vec2(east, north)), f.to_lonlat(Vec2(east + w, north)), f.to_lonlat(Vec2(east + w, north + h)),
          f.to_lonlat(Vec2(east, north + h))};
}

Site make_site(double east, double north, int salt) {
  Site s;
  s.state = static_cast<SiteState>(salt % 4);
  s.outline = rectangle(east, north);
  // Doubles that need all 17 digits.
  s.start = {s.outline[0].lon + 1e-9 / 3, s.outline[0].lat - 1e-10 / 7};
  s.end = {s.outline[1].lon + 0.1 / 3, s.outline[1].lat};
  s.far_corner = {s.outline[2].lon, s.outline[2].lat + 2.0 / 3e7};
  s.length_m = 30.000000000000004 + salt;
  s.depth_m = 8.0 / 3.0;
  s.objects = {{salt, 2 * salt + 1, 3, 40000 + salt}};
  s.first_seen = kT0 + salt;
  s.last_seen = kT0 + 86'400'000'000LL * 3 + 999'999 + salt;
  if (salt % 2) s.gone_since = s.last_seen + 1;
  s.observation_count = 7 + salt;
  s.drive_count = 5 + salt;
  s.last_vehicle = "van-" + std::to_string(salt) + " 'quoted' \"too\" ü";
  return s;
}

Report make_report(const std::string& vehicle, const std::string& drive, std::int64_t rw_id, double east) {
  Report r;
  r.vehicle = vehicle;
  r.drive = drive;
  r.roadwork_id = rw_id;
  r.first_seen = kT0 + 17;
  r.last_seen = kT0 + 60'000'001;
  r.outline = rectangle(east, 3.5, 41.25, 6.5);
  r.outline.insert(r.outline.begin() + 2, MetricFrame(kOrigin).to_lonlat(Vec2(east + 45.0, 7.0)));  // five vertices
  r.start = r.outline[0];
  r.end = r.outline[1];
  r.far_corner = r.outline[3];
  r.length_m = 41.25;
  r.depth_m = 1.0 / 3.0;
  r.objects = {{11, 0, 2, 1}};
  r.source = "runs/" + drive + "/roadworks.geojson#roadwork-" + std::to_string(rw_id) + " 'q' \"dq\" é";
  return r;
}

Track make_track(const std::string& vehicle, const std::string& drive, int n, double north) {
  const MetricFrame f(kOrigin);
  Track t;
  t.vehicle = vehicle;
  t.drive = drive;
  for (int i = 0; i < n; ++i) {
    t.points.push_back(f.to_lonlat(Vec2(-100.0 + 7.1 * i, north + 0.3 * i)));
    t.times.push_back(kT0 + 100'000LL * i + 1);
  }
  return t;
}

// The area that covers the whole test region.
BBox region() { return expand(BBox{kOrigin.lon, kOrigin.lat, kOrigin.lon, kOrigin.lat}, 2000.0); }

void expect_same_ring(const Ring& a, const Ring& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].lon, b[i].lon) << "vertex " << i;
    EXPECT_EQ(a[i].lat, b[i].lat) << "vertex " << i;
  }
}

void expect_same_point(const LonLat& a, const LonLat& b, const char* what) {
  EXPECT_EQ(a.lon, b.lon) << what;
  EXPECT_EQ(a.lat, b.lat) << what;
}

void expect_same_site(const Site& want, const Site& got) {
  SCOPED_TRACE("site " + std::to_string(want.id));
  EXPECT_EQ(want.id, got.id);
  EXPECT_EQ(want.state, got.state);
  expect_same_ring(want.outline, got.outline);
  expect_same_point(want.start, got.start, "start");
  expect_same_point(want.end, got.end, "end");
  expect_same_point(want.far_corner, got.far_corner, "far_corner");
  EXPECT_EQ(want.length_m, got.length_m);
  EXPECT_EQ(want.depth_m, got.depth_m);
  EXPECT_EQ(want.objects, got.objects);
  EXPECT_EQ(want.first_seen, got.first_seen);
  EXPECT_EQ(want.last_seen, got.last_seen);
  EXPECT_EQ(want.gone_since, got.gone_since);
  EXPECT_EQ(want.observation_count, got.observation_count);
  EXPECT_EQ(want.drive_count, got.drive_count);
  EXPECT_EQ(want.last_vehicle, got.last_vehicle);
}

void expect_same_report(const Report& want, const Report& got) {
  EXPECT_EQ(want.vehicle, got.vehicle);
  EXPECT_EQ(want.drive, got.drive);
  EXPECT_EQ(want.roadwork_id, got.roadwork_id);
  EXPECT_EQ(want.first_seen, got.first_seen);
  EXPECT_EQ(want.last_seen, got.last_seen);
  expect_same_ring(want.outline, got.outline);
  expect_same_point(want.start, got.start, "start");
  expect_same_point(want.end, got.end, "end");
  expect_same_point(want.far_corner, got.far_corner, "far_corner");
  EXPECT_EQ(want.length_m, got.length_m);
  EXPECT_EQ(want.depth_m, got.depth_m);
  EXPECT_EQ(want.objects, got.objects);
  EXPECT_EQ(want.source, got.source);
}

void expect_same_track(const Track& want, const Track& got) {
  SCOPED_TRACE("track " + want.vehicle + " " + want.drive);
  EXPECT_EQ(want.vehicle, got.vehicle);
  EXPECT_EQ(want.drive, got.drive);
  expect_same_ring(want.points, got.points);
  EXPECT_EQ(want.times, got.times);
}

std::vector<Track> sorted_tracks(std::vector<Track> t) {
  std::sort(t.begin(), t.end(),
            [](const Track& a, const Track& b) { return std::tie(a.vehicle, a.drive) < std::tie(b.vehicle, b.drive); });
  return t;
}

std::set<std::int64_t> ids_of(const std::vector<Site>& sites) {
  std::set<std::int64_t> ids;
  for (const auto& s : sites) ids.insert(s.id);
  return ids;
}

// Runs `f` and returns the MapError's message, or "" when it threw none.
template <typename F>
std::string map_error_of(F&& f) {
  try {
    f();
  } catch (const MapError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// ---------------------------------------------------------------------------------------------
// The contract, per store.

class StoreContract : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "PostGIS") {
      ASSERT_FALSE(test_pg().empty()) << kNoCluster;
      schema_ = std::make_unique<PgSchema>();
      ASSERT_EQ(schema_->error(), "") << "cannot make a schema for the test";
      location_ = schema_->conninfo();
    } else {
      location_ = dir_.file("map.gpkg");
    }
  }

  std::unique_ptr<Store> open(bool create) {
    return GetParam() == "PostGIS" ? open_postgis(location_, create) : open_geopackage(location_, create);
  }

  TempDir dir_;
  std::unique_ptr<PgSchema> schema_;
  std::string location_;
};

TEST_P(StoreContract, EverySiteFieldReadsBackExactly) {
  auto store = open(true);
  std::vector<Site> sites = {make_site(0, 0, 0), make_site(100, 20, 1), make_site(-300, -40, 2), make_site(50, 400, 3)};
  WriteTransaction txn(*store, region());
  std::set<std::int64_t> ids;
  for (auto& s : sites) {
    s.id = store->insert_site(s);
    ids.insert(s.id);
  }
  txn.commit();
  EXPECT_EQ(ids.size(), sites.size()) << "ids are not distinct";
  EXPECT_EQ(store->site_count(), sites.size());
  const auto got = store->all_sites();
  ASSERT_EQ(got.size(), sites.size());
  for (size_t i = 0; i < sites.size(); ++i) expect_same_site(sites[i], got[i]);  // in id order
}

TEST_P(StoreContract, UpdateRewritesEverySiteField) {
  auto store = open(true);
  Site s = make_site(0, 0, 1);  // gone, with gone_since
  {
    WriteTransaction txn(*store, region());
    s.id = store->insert_site(s);
    txn.commit();
  }
  Site changed = make_site(12.5, -3.25, 2);  // not gone: gone_since back to none
  changed.id = s.id;
  changed.outline.push_back(MetricFrame(kOrigin).to_lonlat(Vec2(5.0, 20.0)));
  {
    WriteTransaction txn(*store, region());
    store->update_site(changed);
    txn.commit();
  }
  const auto got = store->all_sites();
  ASSERT_EQ(got.size(), 1u);
  expect_same_site(changed, got[0]);
}

TEST_P(StoreContract, ObservationsAndPassesReadBackExactly) {
  auto store = open(true);
  WriteTransaction txn(*store, region());
  Site s = make_site(0, 0, 0);
  s.id = store->insert_site(s);
  const Site other = [&] {
    Site o = make_site(500, 0, 1);
    o.id = store->insert_site(o);
    return o;
  }();
  Report late = make_report("van-1", "2026-12-21T08:00:00Z", 3, 0);
  late.first_seen += 5'000'000;
  late.last_seen += 5'000'000;
  const Report early = make_report("van-2", "drive 'b'", 7, 2.5);
  const std::int64_t late_id = store->insert_observation(s.id, late);
  const std::int64_t early_id = store->insert_observation(s.id, early);
  store->insert_observation(other.id, make_report("van-1", "2026-12-21T08:00:00Z", 4, 500));
  const Pass p2{s.id, "van-3", "d2", kT0 + 2'000'001};
  const Pass p1{s.id, "van-4", "d1 \"x\"", kT0 + 1'000'001};
  store->insert_pass(p2);
  store->insert_pass(p1);
  store->insert_pass(Pass{other.id, "van-3", "d2", kT0});
  txn.commit();

  EXPECT_EQ(store->observation_count(), 3u);
  const auto obs = store->observations(s.id);
  ASSERT_EQ(obs.size(), 2u);
  // Oldest first (store.h's readers, the history page and the merge, rely on it).
  EXPECT_EQ(obs[0].id, early_id);
  EXPECT_EQ(obs[1].id, late_id);
  for (const auto& o : obs) EXPECT_EQ(o.site_id, s.id);
  expect_same_report(early, obs[0].report);
  expect_same_report(late, obs[1].report);

  const auto passes = store->passes(s.id);
  ASSERT_EQ(passes.size(), 2u);
  const Pass* want[] = {&p1, &p2};  // by time
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(passes[i].site_id, want[i]->site_id);
    EXPECT_EQ(passes[i].vehicle, want[i]->vehicle);
    EXPECT_EQ(passes[i].drive, want[i]->drive);
    EXPECT_EQ(passes[i].time, want[i]->time);
  }
  EXPECT_EQ(store->passes(other.id).size(), 1u);
  EXPECT_TRUE(store->passes(other.id + s.id + 1000).empty());
}

TEST_P(StoreContract, TracksReadBackAndASecondPutReplaces) {
  auto store = open(true);
  const Track a = make_track("van-1", "d1", 40, 0.0);
  const Track single = make_track("van-2", "d1", 1, 10.0);
  Track b = make_track("van-1", "d2", 3, 20.0);
  {
    WriteTransaction txn(*store, region());
    store->put_track(a);
    store->put_track(single);
    store->put_track(b);
    txn.commit();
  }
  b = make_track("van-1", "d2", 5, -20.0);  // the same drive again, other points
  b.times.back() += 123;
  {
    WriteTransaction txn(*store, region());
    store->put_track(b);
    txn.commit();
  }
  const auto got = sorted_tracks(store->tracks());
  ASSERT_EQ(got.size(), 3u);
  expect_same_track(a, got[0]);
  expect_same_track(b, got[1]);
  expect_same_track(single, got[2]);
}

TEST_P(StoreContract, SitesInReturnsExactlyTheSitesWhoseBoxMeetsTheArea) {
  auto store = open(true);
  const MetricFrame f(kOrigin);
  std::vector<Site> sites;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) sites.push_back(make_site(-150.0 + 60.0 * i, -150.0 + 45.0 * j, i + j));
  // A thin diagonal site beyond the area's north-east corner (x + y = 670 m, the corner is at
  // 255 + 357 = 612): its bounding box reaches into the area, the polygon does not.
  sites.push_back(make_site(0, 0, 0));
  sites.back().outline = {f.to_lonlat(Vec2(320, 350)), f.to_lonlat(Vec2(322, 352)), f.to_lonlat(Vec2(252, 422)),
                          f.to_lonlat(Vec2(250, 420))};
  {
    WriteTransaction txn(*store, region());
    for (auto& s : sites) s.id = store->insert_site(s);
    txn.commit();
  }
  const Site diagonal = sites.back();
  BBox area;
  area.min_lon = f.to_lonlat(Vec2(-40, 0)).lon;
  area.max_lon = f.to_lonlat(Vec2(255, 0)).lon;
  area.min_lat = f.to_lonlat(Vec2(0, -100)).lat;
  area.max_lat = f.to_lonlat(Vec2(0, 357)).lat;
  // A site whose box only touches the area's western edge counts as meeting it.
  Site touching = make_site(-400, 0, 3);
  const double w = touching.outline[1].lon - touching.outline[0].lon;
  for (auto& p : touching.outline) p.lon += area.min_lon - touching.outline[1].lon;
  ASSERT_GT(w, 0);
  {
    WriteTransaction txn(*store, region());
    touching.id = store->insert_site(touching);
    txn.commit();
  }
  sites.push_back(touching);

  std::set<std::int64_t> want;
  for (const auto& s : sites)
    if (bbox_of(s.outline).intersects(area)) want.insert(s.id);
  ASSERT_GT(want.size(), 5u);
  ASSERT_LT(want.size(), sites.size() - 5);
  ASSERT_TRUE(want.count(diagonal.id)) << "the test's diagonal site should meet the area by its box";
  ASSERT_TRUE(want.count(touching.id));

  const auto got = store->sites_in(area);
  EXPECT_EQ(ids_of(got), want);
  for (const auto& g : got) {
    const auto it = std::find_if(sites.begin(), sites.end(), [&](const Site& s) { return s.id == g.id; });
    ASSERT_NE(it, sites.end());
    expect_same_site(*it, g);
  }
  // Far away: nothing.
  EXPECT_TRUE(store->sites_in(BBox{-70.1, -33.5, -70.0, -33.4}).empty());
}

TEST_P(StoreContract, RollbackLeavesNothing) {
  auto store = open(true);
  Site kept = make_site(0, 0, 0);
  {
    WriteTransaction txn(*store, region());
    kept.id = store->insert_site(kept);
    txn.commit();
  }
  store->begin_write(region());
  const std::int64_t id = store->insert_site(make_site(100, 0, 1));
  store->insert_observation(id, make_report("van-1", "d1", 1, 100));
  store->insert_pass(Pass{kept.id, "van-1", "d1", kT0});
  store->put_track(make_track("van-1", "d1", 5, 0));
  Site changed = kept;
  changed.state = SiteState::kGone;
  store->update_site(changed);
  store->rollback();

  {
    // Destroying the store in the middle of a write undoes it too.
    auto other = open(false);
    WriteTransaction txn(*other, region());
    other->insert_site(make_site(200, 0, 2));
    other->put_track(make_track("van-2", "d1", 5, 0));
  }

  EXPECT_EQ(store->site_count(), 1u);
  EXPECT_EQ(store->observation_count(), 0u);
  EXPECT_TRUE(store->passes(kept.id).empty());
  EXPECT_TRUE(store->tracks().empty());
  EXPECT_FALSE(store->has_observation("van-1", "d1", 1));
  const auto sites = store->all_sites();
  ASSERT_EQ(sites.size(), 1u);
  expect_same_site(kept, sites[0]);
}

TEST_P(StoreContract, HasObservationFindsExactlyTheStoredReport) {
  auto store = open(true);
  EXPECT_FALSE(store->has_observation("van-1", "d1", 1));
  {
    WriteTransaction txn(*store, region());
    const std::int64_t id = store->insert_site(make_site(0, 0, 0));
    store->insert_observation(id, make_report("van-1", "d1", 1, 0));
    txn.commit();
  }
  EXPECT_TRUE(store->has_observation("van-1", "d1", 1));
  EXPECT_FALSE(store->has_observation("van-1", "d1", 2));
  EXPECT_FALSE(store->has_observation("van-1", "d2", 1));
  EXPECT_FALSE(store->has_observation("van-2", "d1", 1));
  EXPECT_FALSE(store->has_observation("van-1' OR '1'='1", "d1", 1));
}

TEST_P(StoreContract, TheSameReportTwiceIsAnError) {
  auto store = open(true);
  WriteTransaction txn(*store, region());
  const std::int64_t id = store->insert_site(make_site(0, 0, 0));
  store->insert_observation(id, make_report("van-1", "d1", 1, 0));
  const std::string err = map_error_of([&] { store->insert_observation(id, make_report("van-1", "d1", 1, 0)); });
  EXPECT_NE(err, "") << "a second (vehicle, drive, roadwork_id) was stored";
  EXPECT_TRUE(contains(err, store->describe().substr(0, 8))) << err;
}

TEST_P(StoreContract, WritesOutsideATransactionAreRefused) {
  auto store = open(true);
  EXPECT_NE(map_error_of([&] { store->insert_site(make_site(0, 0, 0)); }), "");
  EXPECT_NE(map_error_of([&] { store->put_track(make_track("v", "d", 3, 0)); }), "");
  EXPECT_NE(map_error_of([&] { store->commit(); }), "");
  EXPECT_EQ(store->site_count(), 0u);
}

TEST_P(StoreContract, ReadersSeeNothingOfAnOpenWrite) {
  auto writer = open(true);
  auto reader = open(false);
  writer->begin_write(region());
  const std::int64_t id = writer->insert_site(make_site(0, 0, 0));
  writer->insert_observation(id, make_report("van-1", "d1", 1, 0));
  EXPECT_EQ(reader->site_count(), 0u);
  EXPECT_EQ(reader->observation_count(), 0u);
  EXPECT_TRUE(reader->sites_in(region()).empty());
  writer->commit();
  EXPECT_EQ(reader->site_count(), 1u);
  EXPECT_EQ(reader->observation_count(), 1u);
}

TEST_P(StoreContract, ReopeningSeesTheData) {
  Site s = make_site(0, 0, 1);
  const Report r = make_report("van-1", "d1", 9, 0);
  const Track t = make_track("van-1", "d1", 12, 0);
  {
    auto store = open(true);
    WriteTransaction txn(*store, region());
    s.id = store->insert_site(s);
    store->insert_observation(s.id, r);
    store->put_track(t);
    txn.commit();
  }
  auto store = open(false);
  const auto sites = store->all_sites();
  ASSERT_EQ(sites.size(), 1u);
  expect_same_site(s, sites[0]);
  const auto obs = store->observations(s.id);
  ASSERT_EQ(obs.size(), 1u);
  expect_same_report(r, obs[0].report);
  const auto tracks = store->tracks();
  ASSERT_EQ(tracks.size(), 1u);
  expect_same_track(t, tracks[0]);
  // Opening with create again keeps what is there.
  EXPECT_EQ(open(true)->site_count(), 1u);
}

TEST_P(StoreContract, AMissingStoreWithoutCreateIsAnErrorNamingIt) {
  const std::string err = map_error_of([&] { open(false); });
  ASSERT_NE(err, "") << "opened a map that does not exist";
  if (GetParam() == "PostGIS") {
    EXPECT_TRUE(contains(err, "PostGIS")) << err;
    EXPECT_TRUE(contains(err, "dbname=roadwork_test")) << err;
    EXPECT_TRUE(contains(err, "roadwork_sites")) << err;
  } else {
    EXPECT_TRUE(contains(err, location_)) << err;
    EXPECT_FALSE(std::filesystem::exists(location_)) << "opening without create made the file";
  }
}

INSTANTIATE_TEST_SUITE_P(Stores, StoreContract, ::testing::Values("GeoPackage", "PostGIS"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

// ---------------------------------------------------------------------------------------------
// GeoPackage only.

TEST(GeoPackageStore, AFileThatIsNotAGeoPackageIsAnErrorNamingIt) {
  TempDir dir;
  const std::string path = dir.file("x.gpkg");
  std::ofstream(path) << "not a GeoPackage, just text\n";
  for (bool create : {false, true}) {
    const std::string err = map_error_of([&] { open_store(path, create); });
    EXPECT_TRUE(contains(err, path)) << "create=" << create << ": " << err;
  }
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "not a GeoPackage, just text") << "the file was changed";
}

// ---------------------------------------------------------------------------------------------
// PostGIS only.

TEST(PostgisStore, AnUnreachableServerIsAnErrorNamingItWithoutThePassword) {
  const std::string dead = "host=/nonexistent/roadwork-socket port=5432 dbname=roadwork_test user=postgres";
  std::string err = map_error_of([&] { open_postgis(dead + " password=s3cret", false); });
  EXPECT_TRUE(contains(err, "PostGIS host=/nonexistent/roadwork-socket")) << err;
  EXPECT_TRUE(contains(err, "/nonexistent/roadwork-socket/.s.PGSQL.5432")) << "libpq's reason: " << err;
  EXPECT_FALSE(contains(err, "s3cret")) << err;

  err = map_error_of(
      [&] { open_store("postgresql://postgres:s3cret@/roadwork_test?host=/nonexistent/x&password=s3cret", true); });
  EXPECT_TRUE(contains(err, "PostGIS postgresql://postgres@/roadwork_test?host=/nonexistent/x")) << err;
  EXPECT_FALSE(contains(err, "s3cret")) << err;

  err = map_error_of([&] { open_store("postgres:host=/nonexistent/y password = 's3 cret' dbname=m", true); });
  EXPECT_TRUE(contains(err, "PostGIS host=/nonexistent/y dbname=m")) << err;
  EXPECT_FALSE(contains(err, "s3")) << err;

  err = map_error_of([&] { open_postgis("host=/tmp dbname", false); });
  EXPECT_TRUE(contains(err, "PostGIS host=/tmp dbname")) << err;
}

TEST(PostgisStore, AWrongDatabaseIsAnErrorNamingIt) {
  ASSERT_FALSE(test_pg().empty()) << kNoCluster;
  const std::string err = map_error_of([&] { open_postgis(test_pg() + " dbname=no_such_map", true); });
  EXPECT_TRUE(contains(err, "PostGIS ")) << err;
  EXPECT_TRUE(contains(err, "dbname=no_such_map")) << err;
  EXPECT_TRUE(contains(err, "database \"no_such_map\" does not exist")) << err;
}

TEST(PostgisStore, ADatabaseWithoutTheMapIsAnErrorSayingSo) {
  ASSERT_FALSE(test_pg().empty()) << kNoCluster;
  // The cluster's `postgres` database has neither PostGIS nor the tables.
  const std::string err = map_error_of([&] { open_postgis(test_pg() + " dbname=postgres", false); });
  EXPECT_TRUE(contains(err, "dbname=postgres")) << err;
  EXPECT_TRUE(contains(err, "not a roadwork map")) << err;
  EXPECT_TRUE(contains(err, "roadwork_sites")) << err;
}

TEST(PostgisStore, ADatabaseWithoutPostgisThatCannotGetItIsAnErrorSayingSo) {
  ASSERT_FALSE(test_pg().empty()) << kNoCluster;
  // A database without the extension, and a user who may not add it (only superusers may).
  const std::string db = "roadwork_nopostgis_" + std::to_string(::getpid());
  PgAdmin admin(test_pg());
  ASSERT_TRUE(admin.ok()) << admin.error();
  ASSERT_EQ(admin.exec("DO $$ BEGIN CREATE ROLE roadwork_plain LOGIN; EXCEPTION WHEN duplicate_object THEN NULL; END $$"),
            "");
  admin.exec("DROP DATABASE IF EXISTS " + db);
  ASSERT_EQ(admin.exec("CREATE DATABASE " + db + " OWNER roadwork_plain"), "");
  const std::string err =
      map_error_of([&] { open_postgis(test_pg() + " dbname=" + db + " user=roadwork_plain", true); });
  EXPECT_TRUE(contains(err, "PostGIS ")) << err;
  EXPECT_TRUE(contains(err, "dbname=" + db)) << err;
  EXPECT_TRUE(contains(err, "lacks PostGIS")) << err;
  EXPECT_TRUE(contains(err, "postgis")) << "libpq's reason: " << err;
  EXPECT_EQ(admin.exec("DROP DATABASE " + db), "");
}

TEST(PostgisStore, AConnectionKilledInAWriteLeavesNothingAndTheStoreRecovers) {
  ASSERT_FALSE(test_pg().empty()) << kNoCluster;
  PgSchema schema;
  ASSERT_EQ(schema.error(), "");
  auto store = open_postgis(schema.conninfo(), true);
  store->begin_write(region());
  const std::int64_t id = store->insert_site(make_site(0, 0, 0));
  store->insert_observation(id, make_report("van-1", "d1", 1, 0));

  PgAdmin admin(test_pg());
  ASSERT_TRUE(admin.ok()) << admin.error();
  ASSERT_EQ(admin.exec("SELECT pg_terminate_backend(pid, 10000) FROM pg_stat_activity WHERE application_name = '" +
                       schema.name() + "'"),
            "");
  const std::string err = map_error_of([&] {
    store->insert_observation(id, make_report("van-1", "d1", 2, 0));
    store->commit();
  });
  EXPECT_TRUE(contains(err, "PostGIS host=")) << err;
  EXPECT_NO_THROW(store->rollback());

  auto fresh = open_postgis(schema.conninfo(), false);
  EXPECT_EQ(fresh->site_count(), 0u);
  EXPECT_EQ(fresh->observation_count(), 0u);
  // The killed store connects again for its next write.
  {
    WriteTransaction txn(*store, region());
    store->insert_site(make_site(0, 0, 0));
    txn.commit();
  }
  EXPECT_EQ(fresh->site_count(), 1u);
}

// How a second writer's begin_write went while `first` held a write.
enum class SecondWriter {
  kAlongside,        // it got its locks while `first` still held its own
  kWaitedForFirst,   // it waited for a lock (the server says so) and got through once `first` rolled back
  kNeitherInAMinute  // a hang: it neither got through nor was seen waiting
};

std::ostream& operator<<(std::ostream& os, SecondWriter w) {
  return os << (w == SecondWriter::kAlongside ? "alongside" : w == SecondWriter::kWaitedForFirst ? "waited" : "hung");
}

// Runs begin_write(b) on `second` while `first` holds a write, and says which way it went. The
// order of events decides, not how long anything took: a writer that gets through is asked
// whether `first` had let go by then, and a waiting one is seen in pg_stat_activity before
// `first` lets go. The minute is only a guard against a hang. `app` is both stores'
// application_name; of the two, only `second` can be waiting.
SecondWriter second_writer(Store& second, const BBox& b, Store& first, const std::string& app) {
  PgAdmin admin(test_pg());
  std::atomic<bool> first_released{false}, second_through{false};
  auto done = std::async(std::launch::async, [&] {
    second.begin_write(b);
    const bool after_first = first_released.load();
    second_through = true;
    second.rollback();
    return after_first;
  });
  bool seen_waiting = false;
  const auto guard = std::chrono::steady_clock::now() + std::chrono::minutes(1);
  while (!second_through && !seen_waiting && std::chrono::steady_clock::now() < guard) {
    seen_waiting = admin.value("SELECT count(*) FROM pg_stat_activity WHERE application_name = '" + app +
                               "' AND wait_event_type = 'Lock'") == "1";
    if (!seen_waiting) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  first_released = true;
  first.rollback();  // lets a waiting second writer go on
  const bool through_after_first = done.get();
  if (!through_after_first) return SecondWriter::kAlongside;
  return seen_waiting ? SecondWriter::kWaitedForFirst : SecondWriter::kNeitherInAMinute;
}

TEST(PostgisStore, WritersLockTheGridCellsOfTheirArea) {
  ASSERT_FALSE(test_pg().empty()) << kNoCluster;
  PgSchema schema;
  ASSERT_EQ(schema.error(), "");
  auto a = open_postgis(schema.conninfo(), true);
  auto b = open_postgis(schema.conninfo(), false);
  const BBox here{13.301, 52.501, 13.302, 52.502};
  const BBox overlapping{13.3015, 52.5015, 13.31, 52.51};
  const BBox same_cell{13.305, 52.505, 13.306, 52.506};  // apart, but in the same 0.01° cell
  const BBox elsewhere{13.35, 52.55, 13.36, 52.56};
  const BBox whole_country{5.0, 47.0, 15.0, 55.0};  // too many cells: the whole map

  a->begin_write(here);
  EXPECT_EQ(second_writer(*b, elsewhere, *a, schema.name()), SecondWriter::kAlongside) << "a writer elsewhere waited";
  a->begin_write(here);
  EXPECT_EQ(second_writer(*b, overlapping, *a, schema.name()), SecondWriter::kWaitedForFirst)
      << "two writers on overlapping areas ran at once";
  a->begin_write(here);
  EXPECT_EQ(second_writer(*b, same_cell, *a, schema.name()), SecondWriter::kWaitedForFirst);
  a->begin_write(here);
  EXPECT_EQ(second_writer(*b, whole_country, *a, schema.name()), SecondWriter::kWaitedForFirst);
  a->begin_write(whole_country);
  EXPECT_EQ(second_writer(*b, elsewhere, *a, schema.name()), SecondWriter::kWaitedForFirst);
}

// A site 400 m long across the meridian 13.31°E, a boundary of the 0.01° lock cells, and an
// area in each of the two cells that it reaches into.
struct StraddlingSite {
  Site site;
  BBox west, east;
};

StraddlingSite straddling_site() {
  const MetricFrame f({13.31, 52.505});
  StraddlingSite s;
  s.site = make_site(0, 0, 0);
  s.site.outline = {f.to_lonlat(Vec2(-200, 0)), f.to_lonlat(Vec2(200, 0)), f.to_lonlat(Vec2(200, 8)),
                    f.to_lonlat(Vec2(-200, 8))};
  const LonLat w0 = f.to_lonlat(Vec2(-190, -20)), w1 = f.to_lonlat(Vec2(-100, 20));
  const LonLat e0 = f.to_lonlat(Vec2(100, -20)), e1 = f.to_lonlat(Vec2(190, 20));
  s.west = {w0.lon, w0.lat, w1.lon, w1.lat};
  s.east = {e0.lon, e0.lat, e1.lon, e1.lat};
  return s;
}

TEST(PostgisStore, WritersInDifferentCellsQueueForASiteThatReachesIntoBoth) {
  ASSERT_FALSE(test_pg().empty()) << kNoCluster;
  PgSchema schema;
  ASSERT_EQ(schema.error(), "");
  auto a = open_postgis(schema.conninfo(), true);
  auto b = open_postgis(schema.conninfo(), false);
  StraddlingSite st = straddling_site();
  const BBox other_site_area{13.35, 52.55, 13.36, 52.56};
  Site other = make_site(0, 0, 1);
  {
    const MetricFrame f({13.355, 52.555});
    other.outline = {f.to_lonlat(Vec2(0, 0)), f.to_lonlat(Vec2(30, 0)), f.to_lonlat(Vec2(30, 8))};
    WriteTransaction txn(*a, region());
    st.site.id = a->insert_site(st.site);
    other.id = a->insert_site(other);
    txn.commit();
  }

  // The cells differ, the site does not: the second writer waits for the site's row.
  a->begin_write(st.west);
  EXPECT_EQ(second_writer(*b, st.east, *a, schema.name()), SecondWriter::kWaitedForFirst);
  // Without a site between them, the same two areas are written at once.
  {
    PgAdmin admin(test_pg());
    ASSERT_EQ(admin.exec("DELETE FROM " + schema.name() + ".roadwork_sites WHERE id = " + std::to_string(st.site.id)),
              "");
  }
  a->begin_write(st.west);
  EXPECT_EQ(second_writer(*b, st.east, *a, schema.name()), SecondWriter::kAlongside);

  // A site read by sites_in in a write is locked even outside the write's area.
  a->begin_write(st.west);
  const auto found = a->sites_in(other_site_area);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].id, other.id);
  EXPECT_EQ(second_writer(*b, other_site_area, *a, schema.name()), SecondWriter::kWaitedForFirst);

  // Readers never wait for a writer's row locks.
  a->begin_write(other_site_area);
  auto reader = open_postgis(schema.conninfo(), false);
  auto read = std::async(std::launch::async, [&] { return reader->sites_in(other_site_area).size(); });
  EXPECT_EQ(read.wait_for(std::chrono::minutes(1)), std::future_status::ready) << "a reader waited for a writer";
  a->rollback();
  EXPECT_EQ(read.get(), 1u);
}

TEST(PostgisStore, ALockWaitPastLockTimeoutIsAnErrorSayingWhatItWaitedFor) {
  ASSERT_FALSE(test_pg().empty()) << kNoCluster;
  PgSchema schema;
  ASSERT_EQ(schema.error(), "");
  auto a = open_postgis(schema.conninfo(), true);
  // A session with its own lock_timeout keeps it; the store's default (120 s) is for sessions
  // without one.
  auto impatient = open_postgis(schema.conninfo("-clock_timeout=200"), false);
  StraddlingSite st = straddling_site();
  {
    WriteTransaction txn(*a, region());
    st.site.id = a->insert_site(st.site);
    txn.commit();
  }

  // Another writer holds the cells.
  a->begin_write(st.west);
  std::string err = map_error_of([&] { impatient->begin_write(st.west); });
  EXPECT_TRUE(contains(err, impatient->describe())) << err;
  EXPECT_TRUE(contains(err, "lock the area")) << err;
  EXPECT_TRUE(contains(err, "lock_timeout (200ms)")) << err;
  EXPECT_TRUE(contains(err, "another writer")) << err;

  // Another writer holds the site's row: the cells are free, the row is not.
  err = map_error_of([&] { impatient->begin_write(st.east); });
  EXPECT_TRUE(contains(err, "lock the sites of the area")) << err;
  EXPECT_TRUE(contains(err, "lock_timeout (200ms)")) << err;
  a->rollback();

  // Both gave up cleanly: the impatient store writes once the way is free.
  {
    WriteTransaction txn(*impatient, st.east);
    const auto sites = impatient->sites_in(st.east);
    ASSERT_EQ(sites.size(), 1u);
    Site s = sites[0];
    s.observation_count += 1;
    impatient->update_site(s);
    txn.commit();
  }
  EXPECT_EQ(a->all_sites().at(0).observation_count, st.site.observation_count + 1);
}

// A loopback TCP port that takes connections (the kernel completes them) and never answers:
// a server that hangs.
class SilentServer {
 public:
  SilentServer() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof addr;
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), len) != 0 || ::listen(fd_, 8) != 0 ||
        ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0)
      return;
    port_ = ntohs(addr.sin_port);
  }
  ~SilentServer() { close(); }
  int port() const { return port_; }
  // Closing refuses the connections waiting to be taken: a client still waiting gets an error.
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
  int port_ = 0;
};

// Opens `conninfo` in the background; the MapError's message, or "" when it opened, or
// "still waiting after a minute" (after which `server` is closed to end the wait).
std::string open_error_within_a_minute(const std::string& conninfo, SilentServer& server) {
  auto opened = std::async(std::launch::async, [&] { return map_error_of([&] { open_postgis(conninfo, false); }); });
  if (opened.wait_for(std::chrono::minutes(1)) != std::future_status::ready) {
    server.close();
    opened.get();
    return "still waiting after a minute";
  }
  return opened.get();
}

TEST(PostgisStore, AServerThatNeverAnswersIsAnErrorAfterConnectTimeout) {
  SilentServer server;
  ASSERT_GT(server.port(), 0) << "cannot listen on a loopback port";
  ::unsetenv("PGCONNECT_TIMEOUT");  // the default applies where neither conninfo nor environment sets one
  const std::string conninfo = "host=127.0.0.1 port=" + std::to_string(server.port()) + " dbname=roadwork_test";

  std::string err = open_error_within_a_minute(conninfo + " sslmode=disable", server);
  EXPECT_TRUE(contains(err, "PostGIS host=127.0.0.1")) << err;
  EXPECT_TRUE(contains(err, "did not answer within connect_timeout (10 s)")) << err;

  // The conninfo's own timeout wins over the default.
  err = open_error_within_a_minute(conninfo + " connect_timeout=2", server);
  EXPECT_TRUE(contains(err, "did not answer within connect_timeout (2 s)")) << err;
}

TEST(PostgisStore, ARoleWithOnlyRowRightsOnAnExistingMapCanIngestAndRead) {
  ASSERT_FALSE(test_pg().empty()) << kNoCluster;
  PgSchema schema;
  ASSERT_EQ(schema.error(), "");
  open_postgis(schema.conninfo(), true);  // the owner makes the map

  // A role that may read and write the tables' rows (and draw ids), and nothing else: no CREATE
  // on any schema (PostgreSQL 15 gives none on public), owner of nothing.
  const std::string role = "roadwork_writer_" + std::to_string(::getpid());
  PgAdmin admin(test_pg());
  ASSERT_TRUE(admin.ok()) << admin.error();
  struct DropRole {
    PgAdmin& admin;
    std::string role;
    ~DropRole() {
      admin.exec("DROP OWNED BY " + role);
      admin.exec("DROP ROLE IF EXISTS " + role);
    }
  } drop_role{admin, role};
  admin.exec("DROP OWNED BY " + role);
  admin.exec("DROP ROLE IF EXISTS " + role);
  ASSERT_EQ(admin.exec("CREATE ROLE " + role + " LOGIN"), "");
  for (const std::string& grant : {"GRANT USAGE ON SCHEMA " + schema.name() + " TO " + role,
                                   "GRANT SELECT, INSERT, UPDATE, DELETE ON ALL TABLES IN SCHEMA " + schema.name() +
                                       " TO " + role,
                                   "GRANT USAGE, SELECT ON ALL SEQUENCES IN SCHEMA " + schema.name() + " TO " + role})
    ASSERT_EQ(admin.exec(grant), "") << grant;
  const std::string as_role = schema.conninfo() + " user=" + role;
  {
    // The role really cannot create anything here, or the test would prove nothing.
    PgAdmin probe(as_role);
    ASSERT_TRUE(probe.ok()) << probe.error();
    EXPECT_NE(probe.exec("CREATE TABLE " + schema.name() + ".probe (x integer)"), "");
    EXPECT_NE(probe.exec("CREATE INDEX IF NOT EXISTS roadwork_sites_geom_idx ON " + schema.name() +
                         ".roadwork_sites USING gist (geom)"),
              "")
        << "the server skips an existing index without checking ownership: the test needs another probe";
  }

  // Writers open with create, as `roadwork map ingest` does.
  DriveReport first;
  first.vehicle = "van-1";
  first.drive = "d1";
  first.reports.push_back(make_report("van-1", "d1", 1, 0));
  first.track = make_track("van-1", "d1", 40, 0.0);
  DriveReport second = first;
  second.vehicle = second.reports[0].vehicle = second.track->vehicle = "van-2";
  for (auto& r : second.reports) {
    r.first_seen += 86'400'000'000LL;
    r.last_seen += 86'400'000'000LL;
  }
  for (auto& t : second.track->times) t += 86'400'000'000LL;
  {
    auto store = open_postgis(as_role, true);
    EXPECT_EQ(ingest_drive(*store, first).new_sites, 1);
    EXPECT_EQ(ingest_drive(*store, second).confirmed, 1);
    EXPECT_EQ(ingest_drive(*store, second).duplicates, 1);  // the same drive again adds nothing
    first.track->times.back() += 1;
    WriteTransaction txn(*store, region());
    store->put_track(*first.track);  // a second put replaces
    txn.commit();
  }
  auto store = open_postgis(as_role, false);
  const auto sites = store->all_sites();
  ASSERT_EQ(sites.size(), 1u);
  EXPECT_EQ(sites[0].state, SiteState::kConfirmed);
  EXPECT_EQ(sites[0].observation_count, 2);
  EXPECT_EQ(sites[0].drive_count, 2);
  EXPECT_EQ(store->observations(sites[0].id).size(), 2u);
  const auto tracks = sorted_tracks(store->tracks());
  ASSERT_EQ(tracks.size(), 2u);
  expect_same_track(*first.track, tracks[0]);
}

}  // namespace
