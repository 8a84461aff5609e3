// roadwork map bench: how fast the stores take reports, answer bounding-box queries and feed
// the WZDx feed. Measures and prints (medians of --repeats); asserts nothing.
//
//   upserts/s       reports ingested per second through ingest_drive, one report per drive, by
//                   1 and by 4 writer processes at once, each with its own connection
//   bbox query      latency (p50, p99) of sites_in on a ~500 m box, --sites sites in the store
//   WZDx feed       reading --feed-sites sites (sites_in), wzdx_feed, and serializing it
//
// The bench writes into the store it is given: each measurement works in a 1° tile that held no
// site before, so the figures do not depend on what is already there, but the data stays.
// Point it at a throwaway store: a temporary GeoPackage by default, or a throwaway PostgreSQL
// cluster (tests/map/pg_cluster.sh).
#include <roadwork/output_file.h>
#include <roadwork/parse.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "map_cli.h"
#include "roadwork_map/geometry.h"
#include "roadwork_map/merge.h"
#include "roadwork_map/store.h"
#include "roadwork_map/wzdx.h"

namespace roadwork::map::cli {
namespace {

using Clock = std::chrono::steady_clock;
using Json = nlohmann::ordered_json;

void usage(FILE* f) {
  std::fprintf(f,
               "usage: roadwork map bench [--map STORE]... [options]\n"
               "\n"
               "Measures, per store (medians of the repeats):\n"
               "  upserts/s     reports ingested through the fleet merge, one report per drive, by 1 and by\n"
               "                N writer processes at once (each its own connection / file handle)\n"
               "  bbox query    p50 and p99 latency of a ~500 m bounding-box query with --sites sites stored\n"
               "  WZDx feed     time to read --feed-sites sites and build and serialize their feed\n"
               "\n"
               "The bench adds its data to the store (in 1 degree tiles no earlier run used): use a\n"
               "throwaway store. Without --map, a temporary GeoPackage that is removed afterwards.\n"
               "\n"
               "  --map STORE       a GeoPackage file or PostGIS database; repeat to bench several\n"
               "  --writers LIST    writer process counts, comma-separated (default 1,4)\n"
               "  --reports N       reports (= drives) per writer per repeat (default 200)\n"
               "  --apart           each writer reports sites of its own, 5 km from the others' (default:\n"
               "                    all writers report the same sites and queue for the same locks)\n"
               "  --sites N         sites bulk-loaded for the query and the feed (default 100000)\n"
               "  --queries N       bounding-box queries per repeat (default 1000)\n"
               "  --box M           query box side in metres (default 500)\n"
               "  --feed-sites N    sites in the feed (default 10000; at most --sites)\n"
               "  --repeats N       repeats of each measurement (default 3)\n"
               "  --json FILE       also write the figures as JSON\n"
               "\n"
               "A throwaway PostgreSQL cluster for it:\n"
               "  pg=$(tests/map/pg_cluster.sh start /tmp/roadwork-bench-pg)\n"
               "  roadwork map bench --map bench.gpkg --map \"postgres:$pg\"\n"
               "  tests/map/pg_cluster.sh stop /tmp/roadwork-bench-pg\n");
}

struct Options {
  std::vector<std::string> stores;
  std::vector<int> writers = {1, 4};
  int reports = 200;
  int sites = 100000;
  int queries = 1000;
  double box_m = 500.0;
  int feed_sites = 10000;
  int repeats = 3;
  bool apart = false;
  std::string json_path;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The q-quantile by the nearest-rank method (p99 of 1000 samples: the 990th smallest).
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size(), std::max<size_t>(rank, 1)) - 1];
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Where the bench works: 1° tiles at mid-European latitudes that hold no site yet, one per
// upsert measurement and one for the bulk-loaded sites, so that no measurement sees another's
// (or an earlier run's) sites.
struct Tile {
  double lon0 = 0, lat0 = 0;
  BBox box() const { return BBox{lon0, lat0, lon0 + 1.0, lat0 + 1.0}; }
  LonLat origin() const { return {lon0 + 0.05, lat0 + 0.05}; }  // where its sites start
};

std::vector<Tile> free_tiles(Store& store, int count) {
  std::vector<Tile> out;
  for (int k = 0; k < 400 && static_cast<int>(out.size()) < count; ++k) {
    Tile t;
    t.lon0 = -10.0 + (k % 40);
    t.lat0 = 40.0 + (k / 40);
    if (store.sites_in(t.box()).empty()) out.push_back(t);
  }
  if (static_cast<int>(out.size()) < count)
    throw MapError(store.describe() + ": fewer than " + std::to_string(count) +
                   " empty 1 degree tiles left for the bench in 10W-30E, 40-50N");
  return out;
}

// A rectangle `w` x `h` metres whose south-west corner is `e`, `n` metres from `frame`'s origin.
Ring rectangle(const MetricFrame& frame, double e, double n, double w, double h) {
  return {frame.to_lonlat(Vec2(e, n)), frame.to_lonlat(Vec2(e + w, n)), frame.to_lonlat(Vec2(e + w, n + h)),
          frame.to_lonlat(Vec2(e, n + h))};
}

// ---------------------------------------------------------------------------------------------
// Upserts.

// One writer's drives: one report each, of sites from a pool (so most reports add an
// observation to a known site) with a small offset per report. The pool is shared by all
// writers (they update the same sites and queue for the same write locks), or with `apart`
// each writer has its own, 5 km east of the previous writer's (their locks never meet).
std::vector<DriveReport> writer_drives(const LonLat& origin, const std::string& run, int writer, int reports, int pool,
                                       bool apart) {
  const MetricFrame frame(apart ? MetricFrame(origin).to_lonlat(Vec2(5000.0 * writer, 0.0)) : origin);
  std::mt19937 rng(static_cast<unsigned>(7919 * writer + reports));
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  const int columns = std::max(1, static_cast<int>(std::ceil(std::sqrt(pool))));
  const UtcMicros t0 = 1'767'225'600LL * kMicrosPerSecond;  // 2026-01-01: in the past (the merge refuses future times)
  std::vector<DriveReport> drives;
  for (int i = 0; i < reports; ++i) {
    const int site = (i * 7 + writer * 13) % pool;
    DriveReport d;
    d.vehicle = run + "-w" + std::to_string(writer);
    d.drive = "d" + std::to_string(i);
    Report r;
    r.vehicle = d.vehicle;
    r.drive = d.drive;
    r.roadwork_id = 1;
    r.first_seen = t0 + (static_cast<UtcMicros>(i) * 4 + writer) * 60 * kMicrosPerSecond;
    r.last_seen = r.first_seen + 5 * kMicrosPerSecond;
    const double e = 100.0 * (site % columns) + jitter(rng), n = 100.0 * (site / columns) + jitter(rng);
    r.outline = rectangle(frame, e, n, 30.0, 8.0);
    r.start = r.outline[0];
    r.end = r.outline[1];
    r.far_corner = r.outline[2];
    r.length_m = 30.0;
    r.depth_m = 8.0;
    r.objects = {{5, 3, 1, 1}};
    r.source = "bench " + d.vehicle + " " + d.drive;
    d.reports.push_back(std::move(r));
    drives.push_back(std::move(d));
  }
  return drives;
}

// Forks `writers` processes that each open the store and, once all are ready, ingest their
// drives. Returns the reports per second over all of them.
double measure_upserts(const std::string& location, const LonLat& origin, const std::string& run, int writers,
                       int reports, bool apart) {
  const int pool = std::max(1, reports * (apart ? 1 : writers) / 4);  // each site reported about four times
  int ready[2], gate[2];
  if (::pipe(ready) != 0 || ::pipe(gate) != 0) throw MapError("bench: pipe failed");
  std::fflush(nullptr);
  std::vector<pid_t> children;
  for (int w = 0; w < writers; ++w) {
    const pid_t pid = ::fork();
    if (pid < 0) throw MapError("bench: fork failed");
    if (pid == 0) {
      ::close(ready[0]);
      ::close(gate[1]);
      int code = 0;
      try {
        auto store = open_store(location, false);
        const auto drives = writer_drives(origin, run, w, reports, pool, apart);
        char c = 'r';
        if (::write(ready[1], &c, 1) != 1) ::_exit(3);
        if (::read(gate[0], &c, 1) < 0) ::_exit(3);  // 0 (end of file) when the parent opens the gate
        for (const auto& d : drives) ingest_drive(*store, d);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "roadwork map bench: writer %d: %s\n", w, e.what());
        code = 1;
      }
      std::fflush(stderr);
      ::_exit(code);
    }
    children.push_back(pid);
  }
  ::close(ready[1]);
  ::close(gate[0]);
  for (int w = 0; w < writers; ++w) {
    char c;
    if (::read(ready[0], &c, 1) != 1) break;  // a writer failed to open the store; reported below
  }
  ::close(ready[0]);
  const auto t0 = Clock::now();
  ::close(gate[1]);  // go
  bool failed = false;
  for (pid_t pid : children) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    failed |= !WIFEXITED(status) || WEXITSTATUS(status) != 0;
  }
  const double s = seconds_since(t0);
  if (failed) throw MapError("bench: a writer into " + location + " failed (its message is above)");
  return writers * reports / s;
}

// ---------------------------------------------------------------------------------------------
// Queries and the feed on bulk-loaded sites.

struct Grid {
  LonLat origin;
  int columns = 1;
  double spacing_m = 50.0;
};

// `n` sites 50 m apart on a square grid, in one transaction.
double bulk_load(Store& store, const Grid& g, int n) {
  const MetricFrame frame(g.origin);
  const UtcMicros t0 = 1'767'225'600LL * kMicrosPerSecond;
  const double side = g.spacing_m * g.columns;
  const BBox area = expand(bbox_of({g.origin, frame.to_lonlat(Vec2(side, side))}), 100.0);
  const auto start = Clock::now();
  WriteTransaction txn(store, area);
  for (int i = 0; i < n; ++i) {
    Site s;
    s.state = i % 3 ? SiteState::kConfirmed : SiteState::kNew;
    s.outline = rectangle(frame, g.spacing_m * (i % g.columns), g.spacing_m * (i / g.columns), 30.0, 8.0);
    s.start = s.outline[0];
    s.end = s.outline[1];
    s.far_corner = s.outline[2];
    s.length_m = 30.0;
    s.depth_m = 8.0;
    s.objects = {{6, 2, 1, 0}};
    s.first_seen = t0 + static_cast<UtcMicros>(i) * kMicrosPerSecond;
    s.last_seen = s.first_seen + 86'400LL * kMicrosPerSecond;
    s.observation_count = 2;
    s.drive_count = 2;
    s.last_vehicle = "bench";
    store.insert_site(s);
  }
  txn.commit();
  return seconds_since(start);
}

struct QueryFigures {
  double p50_ms = 0, p99_ms = 0, mean_sites = 0;
};

QueryFigures measure_queries(Store& store, const Grid& g, int queries, double box_m, unsigned seed) {
  const MetricFrame frame(g.origin);
  const double side = g.spacing_m * g.columns;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> where(0.0, std::max(0.0, side - box_m));
  std::vector<double> ms;
  double found = 0;
  for (int q = 0; q < queries; ++q) {
    const double e = where(rng), n = where(rng);
    const BBox box = bbox_of({frame.to_lonlat(Vec2(e, n)), frame.to_lonlat(Vec2(e + box_m, n + box_m))});
    const auto t0 = Clock::now();
    found += static_cast<double>(store.sites_in(box).size());
    ms.push_back(1000.0 * seconds_since(t0));
  }
  return {quantile(ms, 0.5), quantile(ms, 0.99), queries ? found / queries : 0.0};
}

struct FeedFigures {
  double read_ms = 0, build_ms = 0, serialize_ms = 0, total_ms = 0;
  size_t sites = 0, bytes = 0;
};

// The first `n` sites of the grid (a k x k corner of it, k = ceil(sqrt(n))), read, fed, dumped.
FeedFigures measure_feed(Store& store, const Grid& g, int n) {
  const MetricFrame frame(g.origin);
  const int k = std::max(1, static_cast<int>(std::ceil(std::sqrt(n))));
  const double edge = g.spacing_m * k - 5.0;  // ends between two grid columns / rows
  const BBox box = bbox_of({frame.to_lonlat(Vec2(-5.0, -5.0)), frame.to_lonlat(Vec2(edge, edge))});
  FeedFigures f;
  auto t0 = Clock::now();
  auto sites = store.sites_in(box);
  if (sites.size() > static_cast<size_t>(n)) sites.resize(n);
  f.read_ms = 1000.0 * seconds_since(t0);
  t0 = Clock::now();
  WzdxOptions o;
  o.include_stale = true;  // the bench's sites are dated in the past: publish them all
  o.publisher = "roadwork map bench";
  const Json feed = wzdx_feed(sites, o);
  f.build_ms = 1000.0 * seconds_since(t0);
  t0 = Clock::now();
  const std::string text = feed.dump();
  f.serialize_ms = 1000.0 * seconds_since(t0);
  f.total_ms = f.read_ms + f.build_ms + f.serialize_ms;
  f.sites = sites.size();
  f.bytes = text.size();
  return f;
}

// ---------------------------------------------------------------------------------------------

Json bench_store(const std::string& location, const Options& o) {
  std::string describe;
  std::vector<Tile> tiles;
  {
    auto store = open_store(location, true);
    describe = store->describe();
    tiles = free_tiles(*store, static_cast<int>(o.writers.size()) * o.repeats + 1);
  }
  std::printf("%s (medians of %d runs)\n", describe.c_str(), o.repeats);
  std::fflush(stdout);
  Json out;
  out["store"] = describe;

  const std::string run = "bench-" + std::to_string(::getpid());
  size_t next_tile = 1;
  for (int writers : o.writers) {
    std::vector<double> rates;
    try {
      for (int r = 0; r < o.repeats; ++r) {
        const Tile& t = tiles[next_tile++];
        rates.push_back(
            measure_upserts(location, t.origin(), run + "-" + std::to_string(next_tile), writers, o.reports, o.apart));
      }
    } catch (const MapError& e) {
      // The other measurements still say something; the exit status says this one failed.
      std::printf("  upserts, %2d writer%s FAILED: %s\n", writers, writers == 1 ? ": " : "s:", e.what());
      std::fflush(stdout);
      out["upserts"].push_back({{"writers", writers}, {"error", e.what()}});
      out["failed"] = true;
      continue;
    }
    const double rate = median(rates);
    std::printf("  upserts, %2d writer%s %8.0f reports/s  (%d reports per writer, %s sites; runs:", writers,
                writers == 1 ? ": " : "s:", rate, o.reports, o.apart ? "own" : "shared");
    for (double x : rates) std::printf(" %.0f", x);
    std::printf(")\n");
    std::fflush(stdout);
    Json u;
    u["writers"] = writers;
    u["reports_per_writer"] = o.reports;
    u["sites"] = o.apart ? "own" : "shared";
    u["reports_per_s"] = rate;
    u["runs"] = rates;
    out["upserts"].push_back(u);
  }

  auto store = open_store(location, false);
  Grid grid;
  grid.origin = tiles[0].origin();
  grid.columns = std::max(1, static_cast<int>(std::ceil(std::sqrt(o.sites))));
  const double load_s = bulk_load(*store, grid, o.sites);
  std::printf("  bulk load:              %8d sites in %.2f s (%.0f sites/s, one transaction)\n", o.sites, load_s,
              o.sites / load_s);
  std::fflush(stdout);
  out["bulk_load"] = {{"sites", o.sites}, {"seconds", load_s}};

  std::vector<double> p50, p99, mean;
  for (int r = 0; r < o.repeats; ++r) {
    const QueryFigures q = measure_queries(*store, grid, o.queries, o.box_m, 17u + r);
    p50.push_back(q.p50_ms);
    p99.push_back(q.p99_ms);
    mean.push_back(q.mean_sites);
  }
  std::printf(
      "  bbox query (%.0f m box): p50 %.3f ms, p99 %.3f ms  (%d queries per run, %.0f sites per box,"
      " %d sites stored in the tile)\n",
      o.box_m, median(p50), median(p99), o.queries, median(mean), o.sites);
  std::fflush(stdout);
  out["bbox_query"] = {{"box_m", o.box_m},      {"sites_stored", o.sites}, {"queries", o.queries},
                       {"p50_ms", median(p50)}, {"p99_ms", median(p99)},   {"sites_per_box", median(mean)},
                       {"p99_runs_ms", p99}};

  std::vector<double> read, build, ser, total;
  FeedFigures last;
  for (int r = 0; r < o.repeats; ++r) {
    last = measure_feed(*store, grid, std::min(o.feed_sites, o.sites));
    read.push_back(last.read_ms);
    build.push_back(last.build_ms);
    ser.push_back(last.serialize_ms);
    total.push_back(last.total_ms);
  }
  std::printf("  WZDx feed, %zu sites:   %.0f ms (read %.0f ms, build %.0f ms, serialize %.0f ms; %.1f MB)\n",
              last.sites, median(total), median(read), median(build), median(ser), last.bytes / 1e6);
  std::fflush(stdout);
  out["wzdx_feed"] = {{"sites", last.sites},       {"total_ms", median(total)},   {"read_ms", median(read)},
                      {"build_ms", median(build)}, {"serialize_ms", median(ser)}, {"bytes", last.bytes}};
  return out;
}

bool parse_count(const std::string& flag, const std::string& text, int min, int* out) {
  long long v = 0;
  if (!parse_integer(text, &v) || v < min || v > 100'000'000) {
    std::fprintf(stderr, "roadwork map bench: %s expects a whole number >= %d, got '%s'\n", flag.c_str(), min,
                 text.c_str());
    return false;
  }
  *out = static_cast<int>(v);
  return true;
}

}  // namespace

int cmd_bench(const Args& args) {
  if (wants_help(args)) {
    usage(stdout);
    return 0;
  }
  Options o;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    std::string v;
    if (a == "--map") {
      if (!take_value(args, &i, &v)) return 2;
      o.stores.push_back(v);
    } else if (a == "--writers") {
      if (!take_value(args, &i, &v)) return 2;
      o.writers.clear();
      std::stringstream list(v);
      std::string item;
      while (std::getline(list, item, ',')) {
        int n = 0;
        if (!parse_count("--writers", item, 1, &n) || n > 64) return 2;
        o.writers.push_back(n);
      }
      if (o.writers.empty()) {
        std::fprintf(stderr, "roadwork map bench: --writers expects counts like 1,4\n");
        return 2;
      }
    } else if (a == "--reports" || a == "--sites" || a == "--queries" || a == "--feed-sites" || a == "--repeats") {
      if (!take_value(args, &i, &v)) return 2;
      int* target = a == "--reports"      ? &o.reports
                    : a == "--sites"      ? &o.sites
                    : a == "--queries"    ? &o.queries
                    : a == "--feed-sites" ? &o.feed_sites
                                          : &o.repeats;
      if (!parse_count(a, v, 1, target)) return 2;
    } else if (a == "--box") {
      if (!take_value(args, &i, &v)) return 2;
      if (!parse_number(v, &o.box_m) || o.box_m <= 0 || o.box_m > 50'000) {
        std::fprintf(stderr, "roadwork map bench: --box expects metres in (0, 50000], got '%s'\n", v.c_str());
        return 2;
      }
    } else if (a == "--apart") {
      o.apart = true;
    } else if (a == "--json") {
      if (!take_value(args, &i, &o.json_path)) return 2;
    } else {
      std::fprintf(stderr, "roadwork map bench: unknown argument '%s'\n\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  // The bulk-loaded grid (50 m apart) and an upsert area (100 m apart) must fit their tile.
  if (std::ceil(std::sqrt(o.sites)) * 50.0 > 50'000.0) {
    std::fprintf(stderr, "roadwork map bench: --sites %d does not fit one tile (at most 1000000)\n", o.sites);
    return 2;
  }
  for (int w : o.writers)
    if (std::ceil(std::sqrt(static_cast<double>(o.reports) * w / 4)) * 100.0 + (o.apart ? 5000.0 * w : 0.0) >
        50'000.0) {
      std::fprintf(stderr, "roadwork map bench: --reports %d with %d writers does not fit one tile\n", o.reports, w);
      return 2;
    }

  std::string temp_dir;
  if (o.stores.empty()) {
    temp_dir = (std::filesystem::temp_directory_path() / "roadwork_bench_XXXXXX").string();
    if (!::mkdtemp(temp_dir.data())) {
      std::fprintf(stderr, "roadwork map bench: cannot make a temporary folder\n");
      return 1;
    }
    o.stores.push_back(temp_dir + "/bench.gpkg");
  }

  Json all;
  all["options"] = {{"writers", o.writers},       {"reports_per_writer", o.reports},
                    {"apart", o.apart},           {"sites", o.sites},
                    {"queries", o.queries},       {"box_m", o.box_m},
                    {"feed_sites", o.feed_sites}, {"repeats", o.repeats}};
  int code = 0;
  for (const auto& location : o.stores) {
    try {
      Json figures = bench_store(location, o);
      if (figures.contains("failed")) code = 1;
      all["stores"].push_back(std::move(figures));
    } catch (const MapError& e) {
      std::fprintf(stderr, "roadwork map bench: %s\n", e.what());
      all["stores"].push_back({{"store", location}, {"error", e.what()}});
      code = 1;
    }
  }
  if (!temp_dir.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(temp_dir, ec);
  }
  if (!o.json_path.empty()) {
    const Status st = write_file_atomically(o.json_path, all.dump(2) + "\n");
    if (!st.is_ok()) {
      std::fprintf(stderr, "roadwork map bench: %s\n", st.message().c_str());
      return 1;
    }
  }
  return code;
}

}  // namespace roadwork::map::cli
