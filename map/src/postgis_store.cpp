// The PostGIS map store: PostgreSQL tables with PostGIS geometry, for a fleet whose vehicles
// write at the same time.
//
// Tables, in the connection's current schema (the first of its search_path):
//   roadwork_sites         the map's sites, outline geometry(Polygon,4326)
//   roadwork_observations  every report, outline geometry(Polygon,4326), UNIQUE (vehicle, drive, roadwork_id)
//   roadwork_passes        drives that passed a site and saw nothing
//   roadwork_tracks        one per (vehicle, drive), geometry(LineString,4326)
//   roadwork_map_meta      format_version
// with GiST indexes on the geometries. Every value reads back exactly as written: coordinates
// travel as WKB (the doubles' bits), times go in as RFC 3339 text with all their microseconds and
// come out as integer microseconds since the epoch.
//
// A writer's transaction (READ COMMITTED, whatever the database's default) first takes
// transaction-scoped advisory locks on the 0.01° grid cells its area touches, in ascending
// order: writers on overlapping areas queue behind each other, writers elsewhere run in
// parallel, and no two writers both find nothing somewhere and both add a site there. A site
// found by overlap may reach into cells that another writer holds, though, and two writers
// that read it at once would each write back their own counts. So the transaction then locks
// the rows of every site whose box meets its area (SELECT ... FOR UPDATE, in id order, in one
// statement), and sites_in within a write locks what it returns: a second writer of a site
// waits for the first to commit and then reads the committed row. Each statement under READ
// COMMITTED takes a fresh snapshot, so the site's observations and passes, read after its row
// lock, include everything the previous holder wrote. Since every writer takes cells before
// rows and both in ascending order, writers cannot deadlock on what begin_write locks.
//
// Waits are bounded: a lock wait ends after lock_timeout (120 s unless the session has its own,
// like the GeoPackage store's wait for its lock file), a statement after statement_timeout
// (10 min unless set), a connection attempt after connect_timeout (10 s unless the conninfo or
// PGCONNECT_TIMEOUT says otherwise); each becomes a MapError saying what it waited for.
//
// Opening with create adds only what is missing (the extension, a table, an index): a role with
// only SELECT, INSERT, UPDATE and DELETE on an existing map can write to it, since PostgreSQL
// may check the CREATE privilege or ownership before it skips a CREATE ... IF NOT EXISTS.
// Every value is passed as a query parameter; SQL text is built only from the constants below.
#include <libpq-fe.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "roadwork_map/store.h"

namespace roadwork::map {
namespace {

constexpr int kFormatVersion = 1;

// Advisory lock keys: the high half spells "RMAP" so that the map's keys stay clear of other
// applications' in the same database; the low half is a grid cell, or one of two special keys.
constexpr std::int64_t kLockSpace = static_cast<std::int64_t>(0x524D4150) << 32;
constexpr std::int64_t kSchemaLock = kLockSpace | 0xFFFFFFFELL;  // creating the tables
// Every writer holds this shared; a writer whose area covers too many cells to lock one by one
// takes it exclusively instead, which excludes everyone else.
constexpr std::int64_t kWholeMapLock = kLockSpace | 0xFFFFFFFFLL;
constexpr double kLockCellDeg = 0.01;
constexpr double kMaxCellLocks = 4096;

// Session defaults where the server, the role or the conninfo set none.
constexpr const char* kLockTimeout = "120s";
constexpr const char* kStatementTimeout = "10min";
constexpr const char* kConnectTimeoutS = "10";

// ---------------------------------------------------------------------------------------------
// Columns, described once: CREATE TABLE, INSERT, UPDATE and SELECT are all generated from them,
// so a table's writer and reader cannot disagree about the order of its fields.

struct Column {
  std::string name;
  std::string type;   // in CREATE TABLE
  std::string write;  // the value from a parameter; '?' stands for the parameter ($n)
  std::string read;   // the text selected; '#' stands for the column
};

Column number(const std::string& n) { return {n, "double precision NOT NULL", "?::float8", "#"}; }
Column integer(const std::string& n) { return {n, "integer NOT NULL", "?::int4", "#"}; }
Column bigint(const std::string& n) { return {n, "bigint NOT NULL", "?::int8", "#"}; }
Column text(const std::string& n) { return {n, "text NOT NULL", "?::text", "#"}; }
Column site_ref(const std::string& n) {
  return {n, "bigint NOT NULL REFERENCES roadwork_sites(id) ON DELETE CASCADE", "?::int8", "#"};
}
Column timestamp(const std::string& n, bool nullable = false) {
  return {n, nullable ? "timestamptz" : "timestamptz NOT NULL", "?::timestamptz",
          "(extract(epoch from #) * 1000000)::int8"};
}
Column polygon(const std::string& n) {
  return {n, "geometry(Polygon,4326) NOT NULL", "ST_GeomFromWKB(?::bytea, 4326)",
          "encode(ST_AsBinary(#, 'NDR'), 'hex')"};
}

std::string replace_all(std::string s, char what, const std::string& with) {
  std::string out;
  for (char c : s) {
    if (c == what)
      out += with;
    else
      out += c;
  }
  return out;
}

struct Table {
  std::string name;
  std::vector<Column> columns;  // besides `id bigserial PRIMARY KEY`, which comes first
  std::string constraints;      // appended to the column list

  std::string create_sql() const {
    std::string s = "CREATE TABLE IF NOT EXISTS " + name + " (id bigserial PRIMARY KEY";
    for (const auto& c : columns) s += ", " + c.name + " " + c.type;
    if (!constraints.empty()) s += ", " + constraints;
    return s + ")";
  }
  // Parameters $1.. are the columns in order.
  std::string insert_sql(const std::string& tail = " RETURNING id") const {
    std::string names, values;
    for (size_t i = 0; i < columns.size(); ++i) {
      names += (i ? ", " : "") + columns[i].name;
      values += (i ? ", " : "") + replace_all(columns[i].write, '?', "$" + std::to_string(i + 1));
    }
    return "INSERT INTO " + name + " (" + names + ") VALUES (" + values + ")" + tail;
  }
  // $1 is the id, $2.. the columns.
  std::string update_sql() const {
    std::string s = "UPDATE " + name + " SET ";
    for (size_t i = 0; i < columns.size(); ++i)
      s += (i ? ", " : "") + columns[i].name + " = " + replace_all(columns[i].write, '?', "$" + std::to_string(i + 2));
    return s + " WHERE id = $1::int8";
  }
  // id first, then the columns; `where` may refer to parameters.
  std::string select_sql(const std::string& where) const {
    std::string s = "SELECT id";
    for (const auto& c : columns) s += ", " + replace_all(c.read, '#', c.name);
    return s + " FROM " + name + " " + where;
  }
};

// What a site and an observation both have: the outline and the paper's measures of it.
std::vector<Column> outline_columns() {
  std::vector<Column> c = {polygon("geom"),          number("start_lon"), number("start_lat"),
                           number("end_lon"),        number("end_lat"),   number("far_corner_lon"),
                           number("far_corner_lat"), number("length_m"),  number("depth_m")};
  for (int k = 0; k < kNumClasses; ++k) c.push_back(integer(std::string(class_name(k)) + "_count"));
  c.push_back(timestamp("first_seen"));
  c.push_back(timestamp("last_seen"));
  return c;
}

std::vector<Column> join(std::vector<Column> a, const std::vector<Column>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

const Table& sites_table() {
  static const Table t{
      "roadwork_sites",
      join(join({text("state")}, outline_columns()),
           {timestamp("gone_since", true), integer("observation_count"), integer("drive_count"), text("last_vehicle")}),
      ""};
  return t;
}

const Table& observations_table() {
  static const Table t{
      "roadwork_observations",
      join(join({site_ref("site_id"), text("vehicle"), text("drive"), bigint("roadwork_id")}, outline_columns()),
           {text("source")}),
      "UNIQUE (vehicle, drive, roadwork_id)"};
  return t;
}

const Table& passes_table() {
  static const Table t{"roadwork_passes", {site_ref("site_id"), text("vehicle"), text("drive"), timestamp("time")}, ""};
  return t;
}

// A LineString needs two points; a track of one point is stored with that point twice and its
// true number of points beside it, a track of none without geometry.
const Table& tracks_table() {
  static const Table t{
      "roadwork_tracks",
      {text("vehicle"),
       text("drive"),
       integer("point_count"),
       {"geom", "geometry(LineString,4326)", "ST_GeomFromWKB(?::bytea, 4326)", "encode(ST_AsBinary(#, 'NDR'), 'hex')"},
       {"times", "timestamptz[] NOT NULL", "?::timestamptz[]",
        "ARRAY(SELECT (extract(epoch from u.t) * 1000000)::int8 FROM unnest(#) WITH ORDINALITY "
        "AS u(t, n) ORDER BY u.n)"}},
      "UNIQUE (vehicle, drive)"};
  return t;
}

const char* const kTableNames[] = {"roadwork_sites", "roadwork_observations", "roadwork_passes", "roadwork_tracks",
                                   "roadwork_map_meta"};
constexpr const char* kMetaTable = "roadwork_map_meta";

// A table or index of the map: its name in the schema and the statement that makes it. In
// dependency order (a table before its indexes, sites before what refers to them).
struct SchemaObject {
  std::string name;
  std::string create_sql;
};

const std::vector<SchemaObject>& schema_objects() {
  static const std::vector<SchemaObject> objects = {
      {"roadwork_sites", sites_table().create_sql()},
      {"roadwork_sites_geom_idx",
       "CREATE INDEX IF NOT EXISTS roadwork_sites_geom_idx ON roadwork_sites USING gist (geom)"},
      {"roadwork_observations", observations_table().create_sql()},
      {"roadwork_observations_geom_idx",
       "CREATE INDEX IF NOT EXISTS roadwork_observations_geom_idx ON roadwork_observations USING gist (geom)"},
      {"roadwork_observations_site_idx",
       "CREATE INDEX IF NOT EXISTS roadwork_observations_site_idx ON roadwork_observations (site_id)"},
      {"roadwork_passes", passes_table().create_sql()},
      {"roadwork_passes_site_idx",
       "CREATE INDEX IF NOT EXISTS roadwork_passes_site_idx ON roadwork_passes (site_id)"},
      {"roadwork_tracks", tracks_table().create_sql()},
      {"roadwork_tracks_geom_idx",
       "CREATE INDEX IF NOT EXISTS roadwork_tracks_geom_idx ON roadwork_tracks USING gist (geom)"},
      {kMetaTable, "CREATE TABLE IF NOT EXISTS roadwork_map_meta (format_version integer NOT NULL)"},
  };
  return objects;
}

// ---------------------------------------------------------------------------------------------
// Values in and out.

// Query parameters: text, except geometry, which goes as binary WKB.
class Params {
 public:
  Params& text(const std::string& v) { return add(v, 0); }
  Params& null() {
    values_.emplace_back(std::nullopt);
    formats_.push_back(0);
    return *this;
  }
  Params& integer(std::int64_t v) { return add(std::to_string(v), 0); }
  Params& number(double v) {
    if (std::isnan(v)) return add("NaN", 0);
    if (std::isinf(v)) return add(v > 0 ? "Infinity" : "-Infinity", 0);
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);  // 17 significant digits: the same double back
    return add(buf, 0);
  }
  Params& time(UtcMicros t) { return add(format_utc(t), 0); }
  Params& optional_time(const std::optional<UtcMicros>& t) { return t ? time(*t) : null(); }
  Params& binary(std::string bytes) { return add(std::move(bytes), 1); }

  int size() const { return static_cast<int>(values_.size()); }
  // Pointers into this object, valid while it lives unchanged.
  std::vector<const char*> pointers() const {
    std::vector<const char*> p;
    for (const auto& v : values_) p.push_back(v ? v->data() : nullptr);
    return p;
  }
  std::vector<int> lengths() const {
    std::vector<int> l;
    for (const auto& v : values_) l.push_back(v ? static_cast<int>(v->size()) : 0);
    return l;
  }
  const std::vector<int>& formats() const { return formats_; }

 private:
  Params& add(std::string v, int format) {
    values_.emplace_back(std::move(v));
    formats_.push_back(format);
    return *this;
  }
  std::vector<std::optional<std::string>> values_;
  std::vector<int> formats_;
};

void put_u32(std::string* b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

void put_f64(std::string* b, double d) {
  std::uint64_t v;
  std::memcpy(&v, &d, sizeof v);
  for (int i = 0; i < 8; ++i) b->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

// Little-endian WKB. The polygon's ring is closed here: the model keeps rings open.
std::string polygon_wkb(const Ring& ring) {
  std::string b(1, '\x01');
  put_u32(&b, 3);
  put_u32(&b, 1);
  put_u32(&b, static_cast<std::uint32_t>(ring.size() + 1));
  for (const auto& p : ring) {
    put_f64(&b, p.lon);
    put_f64(&b, p.lat);
  }
  put_f64(&b, ring.front().lon);
  put_f64(&b, ring.front().lat);
  return b;
}

std::string linestring_wkb(const std::vector<LonLat>& pts) {
  std::string b(1, '\x01');
  put_u32(&b, 2);
  put_u32(&b, static_cast<std::uint32_t>(pts.size()));
  for (const auto& p : pts) {
    put_f64(&b, p.lon);
    put_f64(&b, p.lat);
  }
  return b;
}

// Reads the WKB that ST_AsBinary(geom, 'NDR') wrote, as hex.
class WkbReader {
 public:
  explicit WkbReader(const char* hex) {
    const size_t n = std::strlen(hex) / 2;
    bytes_.resize(n);
    for (size_t i = 0; i < n; ++i)
      bytes_[i] = static_cast<unsigned char>(nibble(hex[2 * i]) << 4 | nibble(hex[2 * i + 1]));
    if (u8() != 1) ok_ = false;  // we asked for little-endian
  }
  bool ok() const { return ok_; }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(u8()) << (8 * i);
    return v;
  }
  double f64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(u8()) << (8 * i);
    double d;
    std::memcpy(&d, &v, sizeof d);
    return d;
  }
  std::vector<LonLat> points(std::uint32_t n) {
    std::vector<LonLat> out;
    if (static_cast<std::uint64_t>(n) * 16 > bytes_.size() - std::min(pos_, bytes_.size())) {
      ok_ = false;
      return out;
    }
    out.reserve(n);
    for (std::uint32_t i = 0; i < n; ++i) {
      const double lon = f64();
      out.push_back({lon, f64()});
    }
    return out;
  }

 private:
  static int nibble(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return 0;
  }
  unsigned char u8() {
    if (pos_ >= bytes_.size()) {
      ok_ = false;
      return 0;
    }
    return bytes_[pos_++];
  }
  std::vector<unsigned char> bytes_;
  size_t pos_ = 0;
  bool ok_ = true;
};

// The conninfo as it may be shown: without a password, whether given as password=... or in a
// URI's user:password@ or ?password=.
std::string without_password(const std::string& conninfo) {
  const bool uri = conninfo.rfind("postgresql://", 0) == 0 || conninfo.rfind("postgres://", 0) == 0;
  if (uri) {
    std::string s = conninfo;
    const size_t authority = s.find("://") + 3;
    const size_t authority_end = std::min(s.find('/', authority), s.find('?', authority));
    const size_t at = s.rfind('@', authority_end == std::string::npos ? s.size() : authority_end);
    if (at != std::string::npos && at >= authority) {
      const size_t colon = s.find(':', authority);
      if (colon != std::string::npos && colon < at) s.erase(colon, at - colon);
    }
    const size_t q = s.find('?');
    if (q == std::string::npos) return s;
    std::string query = s.substr(q + 1), kept;
    size_t start = 0;
    while (start <= query.size()) {
      size_t amp = query.find('&', start);
      if (amp == std::string::npos) amp = query.size();
      const std::string item = query.substr(start, amp - start);
      if (!item.empty() && item.rfind("password=", 0) != 0) kept += (kept.empty() ? "" : "&") + item;
      start = amp + 1;
    }
    return s.substr(0, q) + (kept.empty() ? "" : "?" + kept);
  }
  // KEY = VALUE pairs, a value bare or in single quotes with backslash escapes.
  std::string out;
  size_t i = 0;
  const size_t n = conninfo.size();
  while (i < n) {
    while (i < n && std::isspace(static_cast<unsigned char>(conninfo[i]))) ++i;
    if (i >= n) break;
    const size_t pair_start = i;
    while (i < n && conninfo[i] != '=' && !std::isspace(static_cast<unsigned char>(conninfo[i]))) ++i;
    const std::string key = conninfo.substr(pair_start, i - pair_start);
    while (i < n && std::isspace(static_cast<unsigned char>(conninfo[i]))) ++i;
    if (i >= n || conninfo[i] != '=') {
      out += (out.empty() ? "" : " ") + conninfo.substr(pair_start);  // malformed: libpq will say so
      break;
    }
    ++i;
    while (i < n && std::isspace(static_cast<unsigned char>(conninfo[i]))) ++i;
    if (i < n && conninfo[i] == '\'') {
      for (++i; i < n && conninfo[i] != '\''; ++i)
        if (conninfo[i] == '\\') ++i;
      ++i;
    } else {
      for (; i < n && !std::isspace(static_cast<unsigned char>(conninfo[i])); ++i)
        if (conninfo[i] == '\\') ++i;
    }
    i = std::min(i, n);
    if (key == "password") continue;
    out += (out.empty() ? "" : " ") + conninfo.substr(pair_start, i - pair_start);
  }
  return out;
}

// libpq's message on one line: its line breaks, tabs and runs of blanks become one space.
std::string trimmed(const char* msg) {
  std::string s;
  for (const char* c = msg ? msg : ""; *c; ++c) {
    const bool blank = *c == '\n' || *c == '\t' || *c == ' ';
    if (!blank)
      s += *c;
    else if (!s.empty() && s.back() != ' ')
      s += ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s.empty() ? "unknown error" : s;
}

// The SQLSTATE of a failed statement, "" when there is none (the connection broke).
std::string sqlstate(const PGresult* r) {
  const char* code = r ? PQresultErrorField(r, PG_DIAG_SQLSTATE) : nullptr;
  return code ? code : "";
}

struct ResultFree {
  void operator()(PGresult* r) const { PQclear(r); }
};
using Result = std::unique_ptr<PGresult, ResultFree>;

struct ConnFinish {
  void operator()(PGconn* c) const { PQfinish(c); }
};

// Reads one row's columns in order.
class RowReader {
 public:
  RowReader(const PGresult* r, int row, const std::string& where) : r_(r), row_(row), where_(where) {}
  bool is_null() const { return PQgetisnull(r_, row_, col_) != 0; }
  const char* raw() { return PQgetvalue(r_, row_, col_++); }
  std::string text() { return raw(); }
  std::int64_t int64() { return std::strtoll(raw(), nullptr, 10); }
  int int32() { return static_cast<int>(int64()); }
  double number() { return std::strtod(raw(), nullptr); }
  LonLat point() {
    const double lon = number();
    return {lon, number()};
  }
  std::optional<UtcMicros> optional_time() {
    if (is_null()) {
      ++col_;
      return std::nullopt;
    }
    return int64();
  }
  Ring ring() {
    WkbReader w(raw());
    const std::uint32_t type = w.u32();
    const std::uint32_t rings = w.u32();
    Ring out;
    if (w.ok() && type == 3 && rings >= 1) out = w.points(w.u32());
    if (!w.ok() || type != 3 || out.empty()) throw MapError(where_ + ": an outline is not a polygon");
    out.pop_back();  // the closing point, which the model leaves out
    return out;
  }
  std::vector<LonLat> line() {
    if (is_null()) {
      ++col_;
      return {};
    }
    WkbReader w(raw());
    const std::uint32_t type = w.u32();
    std::vector<LonLat> out;
    if (w.ok() && type == 2) out = w.points(w.u32());
    if (!w.ok() || type != 2) throw MapError(where_ + ": a track is not a LineString");
    return out;
  }
  std::vector<std::int64_t> int64_array() {
    std::vector<std::int64_t> out;
    const char* s = raw();
    if (*s == '{') ++s;
    while (*s && *s != '}') {
      char* end = nullptr;
      out.push_back(std::strtoll(s, &end, 10));
      if (end == s) throw MapError(where_ + ": unreadable time array");
      s = end;
      if (*s == ',') ++s;
    }
    return out;
  }

 private:
  const PGresult* r_;
  int row_;
  int col_ = 0;
  const std::string& where_;
};

void add_outline(Params* p, const Ring& outline, const LonLat& start, const LonLat& end, const LonLat& far,
                 double length, double depth, const ObjectCounts& objects, UtcMicros first, UtcMicros last) {
  p->binary(polygon_wkb(outline));
  for (const LonLat* q : {&start, &end, &far}) p->number(q->lon).number(q->lat);
  p->number(length).number(depth);
  for (int k = 0; k < kNumClasses; ++k) p->integer(objects[k]);
  p->time(first).time(last);
}

void read_outline(RowReader* r, Ring* outline, LonLat* start, LonLat* end, LonLat* far, double* length, double* depth,
                  ObjectCounts* objects, UtcMicros* first, UtcMicros* last) {
  *outline = r->ring();
  *start = r->point();
  *end = r->point();
  *far = r->point();
  *length = r->number();
  *depth = r->number();
  for (int k = 0; k < kNumClasses; ++k) (*objects)[k] = r->int32();
  *first = r->int64();
  *last = r->int64();
}

// ---------------------------------------------------------------------------------------------

class PostgisStore : public Store {
 public:
  PostgisStore(const std::string& conninfo, bool create)
      : conninfo_(conninfo), describe_("PostGIS " + without_password(conninfo)) {
    // The conninfo is expanded in dbname's place, so the keywords before it are defaults that
    // it overrides. A server that never answers would otherwise keep libpq waiting for good.
    std::vector<const char*> keys, values;
    const char* env_timeout = std::getenv("PGCONNECT_TIMEOUT");
    if (!env_timeout || !*env_timeout) {
      keys.push_back("connect_timeout");
      values.push_back(kConnectTimeoutS);
    }
    keys.push_back("fallback_application_name");
    values.push_back("roadwork-map");
    keys.push_back("dbname");
    values.push_back(conninfo_.c_str());
    keys.push_back(nullptr);
    values.push_back(nullptr);
    conn_.reset(PQconnectdbParams(keys.data(), values.data(), 1));
    if (!conn_) throw MapError(describe_ + ": cannot connect: out of memory");
    if (PQstatus(conn_.get()) != CONNECTION_OK) throw MapError(describe_ + ": cannot connect: " + connect_failure());
    configure_session();
    if (create) create_missing();
    check_tables();
  }

  ~PostgisStore() override {
    // Ending the session ends its transaction too; the explicit rollback only says so sooner.
    if (in_write_ && conn_ && PQstatus(conn_.get()) == CONNECTION_OK) PQclear(PQexec(conn_.get(), "ROLLBACK"));
  }

  std::string describe() const override { return describe_; }

  void begin_write(const BBox& area) override {
    if (in_write_) throw MapError(describe_ + ": a write transaction is already open");
    const BBox a = expand(area, 0.0);
    if (!std::isfinite(a.min_lon) || !std::isfinite(a.min_lat) || !std::isfinite(a.max_lon) ||
        !std::isfinite(a.max_lat))
      throw MapError(describe_ + ": begin_write: the area's bounds are not finite");
    reconnect_if_lost();
    // The row locks below rely on READ COMMITTED's re-reading a row once its lock is granted;
    // under REPEATABLE READ a second writer of a site would fail instead.
    command("BEGIN ISOLATION LEVEL READ COMMITTED", "cannot start a transaction");
    in_write_ = true;
    try {
      if (lock_area(a)) lock_sites(a);
    } catch (...) {
      rollback_quietly();
      throw;
    }
  }

  void commit() override {
    if (!in_write_) throw MapError(describe_ + ": commit without a write transaction");
    if (PQtransactionStatus(conn_.get()) == PQTRANS_INERROR) {
      rollback_quietly();
      throw MapError(describe_ + ": commit: a statement of this transaction failed, so all of it was rolled back");
    }
    in_write_ = false;
    Result r(PQexec(conn_.get(), "COMMIT"));
    if (!r || PQresultStatus(r.get()) != PGRES_COMMAND_OK)
      throw MapError(describe_ + ": commit failed, nothing of the transaction was written: " +
                     trimmed(PQerrorMessage(conn_.get())));
    if (std::strcmp(PQcmdStatus(r.get()), "COMMIT") != 0)
      throw MapError(describe_ + ": commit: the server rolled the transaction back");
  }

  void rollback() override {
    if (!in_write_) return;
    in_write_ = false;
    if (PQstatus(conn_.get()) != CONNECTION_OK) return;  // the server dropped the transaction with the session
    Result r(PQexec(conn_.get(), "ROLLBACK"));
    if (!r || PQresultStatus(r.get()) != PGRES_COMMAND_OK)
      throw MapError(describe_ + ": rollback failed: " + trimmed(PQerrorMessage(conn_.get())));
  }

  std::vector<Site> sites_in(const BBox& area) override {
    static const std::string sql = sites_table().select_sql(
        "WHERE geom && ST_MakeEnvelope($1::float8, $2::float8, $3::float8, $4::float8, 4326) ORDER BY id");
    // Within a write, what the writer reads it will write back: nobody else may change it
    // meanwhile. Mostly begin_write holds these rows already; this covers a site that came
    // into the area since, or an area beyond the write's.
    static const std::string locking_sql = sql + " FOR UPDATE";
    Params p;
    p.number(area.min_lon).number(area.min_lat).number(area.max_lon).number(area.max_lat);
    std::vector<Site> out = read_sites(query(in_write_ ? locking_sql : sql, p, "sites query"));
    // The index compares single-precision boxes, rounded outwards: keep exactly those whose
    // bounding box intersects.
    out.erase(
        std::remove_if(out.begin(), out.end(), [&](const Site& s) { return !bbox_of(s.outline).intersects(area); }),
        out.end());
    return out;
  }

  std::vector<Site> all_sites() override {
    static const std::string sql = sites_table().select_sql("ORDER BY id");
    return read_sites(query(sql, Params(), "sites query"));
  }

  std::size_t site_count() override { return count("roadwork_sites"); }

  std::int64_t insert_site(const Site& s) override {
    require_write("insert_site");
    static const std::string sql = sites_table().insert_sql();
    Params p;
    add_site(&p, s);
    Result r = query(sql, p, "cannot add a site");
    return std::strtoll(PQgetvalue(r.get(), 0, 0), nullptr, 10);
  }

  void update_site(const Site& s) override {
    require_write("update_site");
    static const std::string sql = sites_table().update_sql();
    Params p;
    p.integer(s.id);
    add_site(&p, s);
    Result r = query(sql, p, "cannot update site " + std::to_string(s.id));
    if (std::strcmp(PQcmdTuples(r.get()), "1") != 0) throw MapError(describe_ + ": no site " + std::to_string(s.id));
  }

  bool has_observation(const std::string& vehicle, const std::string& drive, std::int64_t roadwork_id) override {
    static const std::string sql =
        "SELECT 1 FROM roadwork_observations WHERE vehicle = $1::text AND drive = $2::text AND roadwork_id = $3::int8";
    Params p;
    p.text(vehicle).text(drive).integer(roadwork_id);
    return PQntuples(query(sql, p, "observations query").get()) > 0;
  }

  std::int64_t insert_observation(std::int64_t site_id, const Report& r) override {
    require_write("insert_observation");
    static const std::string sql = observations_table().insert_sql();
    Params p;
    p.integer(site_id).text(r.vehicle).text(r.drive).integer(r.roadwork_id);
    check_ring(r.outline, "observation " + r.source);
    add_outline(&p, r.outline, r.start, r.end, r.far_corner, r.length_m, r.depth_m, r.objects, r.first_seen,
                r.last_seen);
    p.text(r.source);
    Result res = query(sql, p, "cannot add an observation (" + r.source + ")");
    return std::strtoll(PQgetvalue(res.get(), 0, 0), nullptr, 10);
  }

  // Within a write, read after the site's row lock (sites_in): READ COMMITTED gives this
  // statement a fresh snapshot, which holds every observation and pass that the site's previous
  // writer committed. The store adds a site's observations and passes only in transactions that
  // hold the site's row (the merge finds it through sites_in first) or made it.
  std::vector<Observation> observations(std::int64_t site_id) override {
    static const std::string sql = observations_table().select_sql("WHERE site_id = $1::int8 ORDER BY first_seen, id");
    Params p;
    p.integer(site_id);
    Result r = query(sql, p, "observations query");
    std::vector<Observation> out;
    for (int i = 0; i < PQntuples(r.get()); ++i) {
      RowReader row(r.get(), i, describe_);
      Observation o;
      o.id = row.int64();
      o.site_id = row.int64();
      Report& rep = o.report;
      rep.vehicle = row.text();
      rep.drive = row.text();
      rep.roadwork_id = row.int64();
      read_outline(&row, &rep.outline, &rep.start, &rep.end, &rep.far_corner, &rep.length_m, &rep.depth_m, &rep.objects,
                   &rep.first_seen, &rep.last_seen);
      rep.source = row.text();
      out.push_back(std::move(o));
    }
    return out;
  }

  std::size_t observation_count() override { return count("roadwork_observations"); }

  void insert_pass(const Pass& ps) override {
    require_write("insert_pass");
    static const std::string sql = passes_table().insert_sql("");
    Params p;
    p.integer(ps.site_id).text(ps.vehicle).text(ps.drive).time(ps.time);
    query(sql, p, "cannot add a pass of site " + std::to_string(ps.site_id));
  }

  std::vector<Pass> passes(std::int64_t site_id) override {
    static const std::string sql = passes_table().select_sql("WHERE site_id = $1::int8 ORDER BY time, id");
    Params p;
    p.integer(site_id);
    Result r = query(sql, p, "passes query");
    std::vector<Pass> out;
    for (int i = 0; i < PQntuples(r.get()); ++i) {
      RowReader row(r.get(), i, describe_);
      row.int64();  // the row's own id
      Pass ps;
      ps.site_id = row.int64();
      ps.vehicle = row.text();
      ps.drive = row.text();
      ps.time = row.int64();
      out.push_back(std::move(ps));
    }
    return out;
  }

  void put_track(const Track& t) override {
    require_write("put_track");
    if (t.points.size() != t.times.size())
      throw MapError(describe_ + ": track of " + t.vehicle + " " + t.drive + " has " + std::to_string(t.points.size()) +
                     " points but " + std::to_string(t.times.size()) + " times");
    static const std::string sql = tracks_table().insert_sql(
        " ON CONFLICT (vehicle, drive) DO UPDATE SET point_count = EXCLUDED.point_count, geom = EXCLUDED.geom, "
        "times = EXCLUDED.times");
    Params p;
    p.text(t.vehicle).text(t.drive).integer(static_cast<std::int64_t>(t.points.size()));
    if (t.points.empty()) {
      p.null();
    } else if (t.points.size() == 1) {
      p.binary(linestring_wkb({t.points[0], t.points[0]}));
    } else {
      p.binary(linestring_wkb(t.points));
    }
    // An array literal of quoted RFC 3339 times.
    std::string times = "{";
    for (size_t i = 0; i < t.times.size(); ++i) times += (i ? ",\"" : "\"") + format_utc(t.times[i]) + "\"";
    p.text(times + "}");
    query(sql, p, "cannot store the track of " + t.vehicle + " " + t.drive);
  }

  std::vector<Track> tracks() override {
    static const std::string sql = tracks_table().select_sql("ORDER BY id");
    Result r = query(sql, Params(), "tracks query");
    std::vector<Track> out;
    for (int i = 0; i < PQntuples(r.get()); ++i) {
      RowReader row(r.get(), i, describe_);
      row.int64();
      Track t;
      t.vehicle = row.text();
      t.drive = row.text();
      const int n = row.int32();
      t.points = row.line();
      t.points.resize(std::min(t.points.size(), static_cast<size_t>(std::max(n, 0))));
      t.times = row.int64_array();
      out.push_back(std::move(t));
    }
    return out;
  }

 private:
  void configure_session() {
    // CREATE ... IF NOT EXISTS and friends send notices; libpq would print them on stderr.
    PQsetNoticeProcessor(conn_.get(), [](void*, const char*) {}, nullptr);
    // Floats as the shortest text that reads back as the same double (PostgreSQL 12+, any value > 0).
    command("SET extra_float_digits = 3", "cannot configure the session");
    command("SET client_min_messages = warning", "cannot configure the session");
    // Bounded waits, unless the server, the database, the role or the conninfo's options chose
    // a limit already (0 is PostgreSQL's "none").
    const std::string sql = std::string("SELECT set_config('lock_timeout', CASE current_setting('lock_timeout') ") +
                            "WHEN '0' THEN '" + kLockTimeout + "' ELSE current_setting('lock_timeout') END, false), " +
                            "set_config('statement_timeout', CASE current_setting('statement_timeout') WHEN '0' " +
                            "THEN '" + kStatementTimeout + "' ELSE current_setting('statement_timeout') END, false)";
    Result r(PQexec(conn_.get(), sql.c_str()));
    if (!r || PQresultStatus(r.get()) != PGRES_TUPLES_OK || PQntuples(r.get()) != 1)
      throw MapError(failure("cannot configure the session's timeouts", r.get()));
    lock_timeout_ = PQgetvalue(r.get(), 0, 0);
    statement_timeout_ = PQgetvalue(r.get(), 0, 1);
  }

  // Why the connection failed; a timeout says how long it waited.
  std::string connect_failure() const {
    const std::string reason = trimmed(PQerrorMessage(conn_.get()));
    if (reason.find("timeout expired") == std::string::npos) return reason;
    std::string timeout = "?";
    PQconninfoOption* options = PQconninfo(conn_.get());
    for (PQconninfoOption* o = options; o && o->keyword; ++o)
      if (std::strcmp(o->keyword, "connect_timeout") == 0 && o->val) timeout = o->val;
    PQconninfoFree(options);
    return "the server did not answer within connect_timeout (" + timeout + " s): " + reason;
  }

  bool has_postgis() {
    return PQntuples(query("SELECT 1 FROM pg_extension WHERE extname = 'postgis'", Params(),
                           "cannot look up the PostGIS extension")
                         .get()) > 0;
  }

  // The map's tables and indexes that the current schema lacks.
  std::vector<const SchemaObject*> missing_objects() {
    std::string list = "{";
    for (const auto& o : schema_objects()) list += std::string(list.size() > 1 ? "," : "") + o.name;
    Params names;
    names.text(list + "}");
    Result r = query(
        "SELECT relname FROM pg_class WHERE relnamespace = (SELECT oid FROM pg_namespace WHERE nspname = "
        "current_schema()) AND relname = ANY($1::text[])",
        names, "cannot look up the map's tables");
    std::vector<std::string> present;
    for (int i = 0; i < PQntuples(r.get()); ++i) present.emplace_back(PQgetvalue(r.get(), i, 0));
    std::vector<const SchemaObject*> missing;
    for (const auto& o : schema_objects())
      if (std::find(present.begin(), present.end(), o.name) == present.end()) missing.push_back(&o);
    return missing;
  }

  // Adds the extension, tables and indexes that are missing, and touches nothing that is
  // there: a writer without the CREATE privilege opens an existing map with create too.
  void create_missing() {
    if (missing_objects().empty() && has_postgis()) return;
    command("BEGIN", "cannot start creating the map");
    try {
      // Writers that open a new map at the same time would race on the catalogue otherwise.
      Params lock;
      lock.integer(kSchemaLock);
      query("SELECT pg_advisory_xact_lock($1::int8)", lock, "cannot lock the schema");
      // Looked at again under the lock: another writer may have made them meanwhile.
      if (!has_postgis()) {
        Result ext(PQexec(conn_.get(), "CREATE EXTENSION IF NOT EXISTS postgis"));
        if (!ext || PQresultStatus(ext.get()) != PGRES_COMMAND_OK)
          throw MapError(describe_ + ": the database lacks PostGIS and it cannot be added: " +
                         trimmed(PQerrorMessage(conn_.get())));
      }
      for (const SchemaObject* o : missing_objects()) {
        command(o->create_sql, "cannot create the map's " + o->name);
        if (o->name == kMetaTable)
          command("INSERT INTO roadwork_map_meta (format_version) VALUES (" + std::to_string(kFormatVersion) + ")",
                  "cannot create the map's " + o->name);
      }
      command("COMMIT", "cannot create the map's tables");
    } catch (...) {
      PQclear(PQexec(conn_.get(), "ROLLBACK"));
      throw;
    }
  }

  void check_tables() {
    Params names;
    std::string list = "{";
    for (const char* t : kTableNames) list += std::string(list.size() > 1 ? "," : "") + t;
    names.text(list + "}");
    Result r = query(
        "SELECT current_schema(), array_to_string(ARRAY(SELECT t FROM unnest($1::text[]) AS t WHERE NOT EXISTS "
        "(SELECT 1 FROM pg_tables WHERE schemaname = current_schema() AND tablename = t)), ', ')",
        names, "cannot look up the map's tables");
    if (PQgetisnull(r.get(), 0, 0))
      throw MapError(describe_ + ": no schema of the search_path exists, so there is no map here");
    const std::string schema = PQgetvalue(r.get(), 0, 0);
    const std::string missing = PQgetvalue(r.get(), 0, 1);
    if (!missing.empty())
      throw MapError(describe_ + ": not a roadwork map: schema " + schema + " has no table " + missing +
                     " (create the map first, e.g. with `roadwork map ingest`)");
    Result v = query("SELECT format_version FROM roadwork_map_meta", Params(), "cannot read roadwork_map_meta");
    const std::string version = PQntuples(v.get()) > 0 ? PQgetvalue(v.get(), 0, 0) : "missing";
    if (version != std::to_string(kFormatVersion))
      throw MapError(describe_ + ": map format version " + version + ", this build reads " +
                     std::to_string(kFormatVersion));
  }

  // Takes the area's cell locks. Returns false when it took the whole map instead, which
  // excludes every other writer, so that no row needs locking.
  bool lock_area(const BBox& a) {
    auto cell = [](double deg) { return static_cast<std::int64_t>(std::floor(deg / kLockCellDeg)); };
    const double lon0 = std::clamp(std::min(a.min_lon, a.max_lon), -180.0, 180.0);
    const double lon1 = std::clamp(std::max(a.min_lon, a.max_lon), -180.0, 180.0);
    const double lat0 = std::clamp(std::min(a.min_lat, a.max_lat), -90.0, 90.0);
    const double lat1 = std::clamp(std::max(a.min_lat, a.max_lat), -90.0, 90.0);
    const std::int64_t x0 = cell(lon0), x1 = cell(lon1), y0 = cell(lat0), y1 = cell(lat1);
    const double cells = static_cast<double>(x1 - x0 + 1) * static_cast<double>(y1 - y0 + 1);
    Params whole;
    whole.integer(kWholeMapLock);
    if (cells > kMaxCellLocks) {
      query("SELECT pg_advisory_xact_lock($1::int8)", whole, "cannot lock the map");
      return false;
    }
    query("SELECT pg_advisory_xact_lock_shared($1::int8)", whole, "cannot lock the map");
    // Cell (x, y) -> low 32 bits; x + 18000 and y + 9000 are never negative and fit 16 bits.
    std::vector<std::int64_t> keys;
    for (std::int64_t x = x0; x <= x1; ++x)
      for (std::int64_t y = y0; y <= y1; ++y) keys.push_back(kLockSpace | ((x + 18000) << 16) | (y + 9000));
    std::sort(keys.begin(), keys.end());
    std::string array = "{";
    for (size_t i = 0; i < keys.size(); ++i) array += (i ? "," : "") + std::to_string(keys[i]);
    Params p;
    p.text(array + "}");
    // unnest keeps the array's (ascending) order.
    query("SELECT pg_advisory_xact_lock(k) FROM unnest($1::int8[]) AS k", p, "cannot lock the area");
    return true;
  }

  // Locks the rows of the sites whose box meets the area, all in one statement and in id order
  // (the rows are locked after the sort): a writer never holds a site and then waits for one
  // with a lower id, so two writers that share sites but no cell do not deadlock.
  void lock_sites(const BBox& a) {
    static const std::string sql =
        "SELECT id FROM roadwork_sites WHERE geom && ST_MakeEnvelope($1::float8, $2::float8, $3::float8, $4::float8, "
        "4326) ORDER BY id FOR UPDATE";
    Params p;
    p.number(a.min_lon).number(a.min_lat).number(a.max_lon).number(a.max_lat);
    query(sql, p, "cannot lock the sites of the area");
  }

  void add_site(Params* p, const Site& s) {
    check_ring(s.outline, "site " + std::to_string(s.id));
    p->text(state_name(s.state));
    add_outline(p, s.outline, s.start, s.end, s.far_corner, s.length_m, s.depth_m, s.objects, s.first_seen,
                s.last_seen);
    p->optional_time(s.gone_since).integer(s.observation_count).integer(s.drive_count).text(s.last_vehicle);
  }

  std::vector<Site> read_sites(const Result& r) {
    std::vector<Site> out;
    out.reserve(PQntuples(r.get()));
    for (int i = 0; i < PQntuples(r.get()); ++i) {
      RowReader row(r.get(), i, describe_);
      Site s;
      s.id = row.int64();
      const std::string state = row.text();
      if (!parse_state(state, &s.state))
        throw MapError(describe_ + ": site " + std::to_string(s.id) + " has an unknown state '" + state + "'");
      read_outline(&row, &s.outline, &s.start, &s.end, &s.far_corner, &s.length_m, &s.depth_m, &s.objects,
                   &s.first_seen, &s.last_seen);
      s.gone_since = row.optional_time();
      s.observation_count = row.int32();
      s.drive_count = row.int32();
      s.last_vehicle = row.text();
      out.push_back(std::move(s));
    }
    return out;
  }

  std::size_t count(const char* table) {
    Result r = query(std::string("SELECT count(*) FROM ") + table, Params(), std::string("cannot count ") + table);
    return static_cast<std::size_t>(std::strtoull(PQgetvalue(r.get(), 0, 0), nullptr, 10));
  }

  void check_ring(const Ring& r, const std::string& what) const {
    if (r.size() < 3)
      throw MapError(describe_ + ": " + what + " has an outline of " + std::to_string(r.size()) +
                     " points; a polygon needs 3");
  }

  void require_write(const char* what) const {
    if (!in_write_) throw MapError(describe_ + ": " + what + " outside a write transaction");
  }

  // A connection that broke between writes (a restarted server) is opened again; within a
  // write the transaction is lost anyway and the error goes to the writer.
  void reconnect_if_lost() {
    if (PQstatus(conn_.get()) == CONNECTION_OK) return;
    PQreset(conn_.get());
    prepared_.clear();
    if (PQstatus(conn_.get()) != CONNECTION_OK)
      throw MapError(describe_ + ": connection lost and cannot be restored: " + trimmed(PQerrorMessage(conn_.get())));
    configure_session();
  }

  // A failed statement's message. A lock wait or statement cut short by its timeout, and a
  // deadlock, say what happened: the reason alone ("canceling statement due to lock timeout")
  // does not say that another writer was in the way.
  std::string failure(const std::string& what, const PGresult* r) const {
    // A statement on a broken connection may come back without a message of its own.
    const char* own = r ? PQresultErrorMessage(r) : "";
    const std::string reason = trimmed(own && *own ? own : PQerrorMessage(conn_.get()));
    const std::string code = sqlstate(r);
    std::string why;
    if (code == "55P03")
      why = "waited lock_timeout (" + lock_timeout_ + ") for a lock that another writer of the map holds, and gave up";
    else if (code == "57014")
      why = "the statement was cancelled (statement_timeout is " + statement_timeout_ + ")";
    else if (code == "40P01")
      why = "deadlock with another writer of the map; this transaction was rolled back";
    return describe_ + ": " + what + ": " + (why.empty() ? "" : why + ": ") + reason;
  }

  // A statement without parameters and without rows (BEGIN, DDL).
  void command(const std::string& sql, const std::string& what) {
    Result r(PQexec(conn_.get(), sql.c_str()));
    if (!r || PQresultStatus(r.get()) != PGRES_COMMAND_OK) throw MapError(failure(what, r.get()));
  }

  // Runs `sql` as a prepared statement (prepared on first use) with `p`; rows come back as text.
  Result query(const std::string& sql, const Params& p, const std::string& what) {
    if (!in_write_) reconnect_if_lost();
    auto it = prepared_.find(sql);
    if (it == prepared_.end()) {
      const std::string name = "roadwork_" + std::to_string(prepared_.size());
      Result prep(PQprepare(conn_.get(), name.c_str(), sql.c_str(), p.size(), nullptr));
      if (!prep || PQresultStatus(prep.get()) != PGRES_COMMAND_OK) throw MapError(failure(what, prep.get()));
      it = prepared_.emplace(sql, name).first;
    }
    const auto values = p.pointers();
    const auto lengths = p.lengths();
    Result r(PQexecPrepared(conn_.get(), it->second.c_str(), p.size(), values.data(), lengths.data(),
                            p.formats().data(), 0));
    const ExecStatusType st = r ? PQresultStatus(r.get()) : PGRES_FATAL_ERROR;
    if (st != PGRES_TUPLES_OK && st != PGRES_COMMAND_OK) throw MapError(failure(what, r.get()));
    return r;
  }

  void rollback_quietly() {
    try {
      rollback();
    } catch (const MapError&) {
      // The first error is the one to report; the server drops the transaction regardless.
    }
  }

  std::string conninfo_;
  std::string describe_;
  std::unique_ptr<PGconn, ConnFinish> conn_;
  bool in_write_ = false;
  std::string lock_timeout_ = "?", statement_timeout_ = "?";  // as the session has them, for messages
  std::unordered_map<std::string, std::string> prepared_;  // SQL -> statement name
};

}  // namespace

std::unique_ptr<Store> open_postgis(const std::string& conninfo, bool create) {
  return std::make_unique<PostgisStore>(conninfo, create);
}

}  // namespace roadwork::map
