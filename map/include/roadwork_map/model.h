// The roadwork map's data: what vehicles report, what the map keeps per site.
//
// Geometry is WGS84 lon/lat (EPSG:4326), the stores' and the feed's CRS; metric work (overlap,
// distances) projects into a local tangent plane first (geometry.h). Times are absolute UTC:
// a feed needs dates, not seconds since the start of some run.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <roadwork/geo.h>
#include <roadwork/messages.h>

namespace roadwork::map {

using LonLat = geo::LonLat;
// A polygon ring, counter-clockwise, without the closing point.
using Ring = std::vector<LonLat>;

// Microseconds since 1970-01-01T00:00:00Z.
using UtcMicros = std::int64_t;
constexpr UtcMicros kMicrosPerSecond = 1'000'000;

// "2026-12-22T14:06:24Z", with ".123456" when the time has a fraction of a second.
std::string format_utc(UtcMicros t);
// RFC 3339 / ISO 8601 with a Z or +hh:mm offset ("2026-12-22T14:06:24.5Z", "...+01:00"), or a
// bare date ("2026-12-22", midnight UTC). False for anything else.
bool parse_utc(const std::string& text, UtcMicros* out);
UtcMicros utc_now();

// A bad input or a store failure. what() names the file, layer, feature or connection.
class MapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using ObjectCounts = std::array<int, kNumClasses>;  // by roadwork::ObjectClass

// One finished roadwork as one vehicle saw it on one drive.
struct Report {
  std::string vehicle;
  std::string drive;            // unique per drive of a vehicle (the drive's start time by default)
  std::int64_t roadwork_id = 0;  // the id within that drive's output
  UtcMicros first_seen = 0;
  UtcMicros last_seen = 0;
  Ring outline;                 // the roadwork's hull
  LonLat start, end, far_corner;  // the paper's reference points
  double length_m = 0.0;
  double depth_m = 0.0;
  ObjectCounts objects{{0, 0, 0, 0}};
  std::string source;  // where it came from: "FILE#roadwork-3", "node fleet/ingest"
};

// Where a vehicle drove, for "gone" (it passed a site and saw nothing) and for the web map.
struct Track {
  std::string vehicle;
  std::string drive;
  std::vector<LonLat> points;
  std::vector<UtcMicros> times;  // one per point
};

// Everything one drive of one vehicle contributes. Ingested in one transaction.
struct DriveReport {
  std::string vehicle;
  std::string drive;
  std::vector<Report> reports;
  std::optional<Track> track;  // without it, no site can be declared gone by this drive
};

// new: seen on one drive; confirmed: seen again on another drive (any vehicle) with the same
// outline; changed: the latest drive saw a different outline (grown, shrunk, moved);
// gone: a later drive passed it within sensor range and saw nothing there.
enum class SiteState { kNew, kConfirmed, kChanged, kGone };
const char* state_name(SiteState s);
bool parse_state(const std::string& s, SiteState* out);

struct Site {
  std::int64_t id = 0;  // assigned by the store
  SiteState state = SiteState::kNew;
  Ring outline;  // current: the latest observation's
  LonLat start, end, far_corner;
  double length_m = 0.0;
  double depth_m = 0.0;
  ObjectCounts objects{{0, 0, 0, 0}};
  UtcMicros first_seen = 0;
  UtcMicros last_seen = 0;
  std::optional<UtcMicros> gone_since;  // the pass that found it gone
  int observation_count = 0;
  int drive_count = 0;  // distinct (vehicle, drive) pairs among the observations
  std::string last_vehicle;
};

struct Observation {
  std::int64_t id = 0;
  std::int64_t site_id = 0;
  Report report;
};

// A drive that passed a site within sensor range without reporting it.
struct Pass {
  std::int64_t site_id = 0;
  std::string vehicle;
  std::string drive;
  UtcMicros time = 0;  // closest approach
};

struct BBox {
  double min_lon = 0, min_lat = 0, max_lon = 0, max_lat = 0;
  bool contains(const LonLat& p) const {
    return p.lon >= min_lon && p.lon <= max_lon && p.lat >= min_lat && p.lat <= max_lat;
  }
  bool intersects(const BBox& o) const {
    return o.min_lon <= max_lon && o.max_lon >= min_lon && o.min_lat <= max_lat && o.max_lat >= min_lat;
  }
};
BBox bbox_of(const std::vector<LonLat>& pts);
// `b` grown by `metres` on every side (at its latitude).
BBox expand(const BBox& b, double metres);

}  // namespace roadwork::map
