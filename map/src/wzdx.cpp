// The WZDx 4.2 Work Zone Feed of the map's current sites (see wzdx.h).
#include "roadwork_map/wzdx.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "lonlat_json.h"
#include "roadwork_map/geometry.h"

namespace roadwork::map {
namespace {

using Json = nlohmann::ordered_json;

constexpr const char* kWzdxVersion = "4.2";
constexpr const char* kLicense = "https://creativecommons.org/publicdomain/zero/1.0/";
// Start and end closer than this are one point: the LineString needs two distinct positions.
constexpr double kSamePointM = 0.05;

// ---- RFC 4122 version 5 ids (SHA-1 of a namespace and a name) -----------------------------------

std::uint32_t rotl(std::uint32_t x, int n) { return (x << n) | (x >> (32 - n)); }

std::array<std::uint8_t, 20> sha1(const std::string& message) {
  std::uint32_t h[5] = {0x67452301u, 0xEFCDAB89u, 0x98BADCFEu, 0x10325476u, 0xC3D2E1F0u};
  std::string m = message;
  const std::uint64_t bit_length = static_cast<std::uint64_t>(message.size()) * 8;
  m += static_cast<char>(0x80);
  while (m.size() % 64 != 56) m += static_cast<char>(0);
  for (int i = 7; i >= 0; --i) m += static_cast<char>((bit_length >> (i * 8)) & 0xFF);
  for (size_t block = 0; block < m.size(); block += 64) {
    std::uint32_t w[80];
    for (int i = 0; i < 16; ++i) {
      const auto* b = reinterpret_cast<const unsigned char*>(m.data() + block + 4 * i);
      w[i] = (std::uint32_t{b[0]} << 24) | (std::uint32_t{b[1]} << 16) | (std::uint32_t{b[2]} << 8) | b[3];
    }
    for (int i = 16; i < 80; ++i) w[i] = rotl(w[i - 3] ^ w[i - 8] ^ w[i - 14] ^ w[i - 16], 1);
    std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4];
    for (int i = 0; i < 80; ++i) {
      std::uint32_t f, k;
      if (i < 20) {
        f = (b & c) | (~b & d);
        k = 0x5A827999u;
      } else if (i < 40) {
        f = b ^ c ^ d;
        k = 0x6ED9EBA1u;
      } else if (i < 60) {
        f = (b & c) | (b & d) | (c & d);
        k = 0x8F1BBCDCu;
      } else {
        f = b ^ c ^ d;
        k = 0xCA62C1D6u;
      }
      const std::uint32_t t = rotl(a, 5) + f + e + k + w[i];
      e = d;
      d = c;
      c = rotl(b, 30);
      b = a;
      a = t;
    }
    h[0] += a;
    h[1] += b;
    h[2] += c;
    h[3] += d;
    h[4] += e;
  }
  std::array<std::uint8_t, 20> out{};
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j) out[static_cast<size_t>(4 * i + j)] = static_cast<std::uint8_t>(h[i] >> (24 - 8 * j));
  return out;
}

// RFC 4122's namespace for URLs (and URIs generally): the names here are URNs.
constexpr std::array<std::uint8_t, 16> kUrlNamespace = {0x6b, 0xa7, 0xb8, 0x11, 0x9d, 0xad, 0x11, 0xd1,
                                                        0x80, 0xb4, 0x00, 0xc0, 0x4f, 0xd4, 0x30, 0xc8};

std::string uuid_v5(const std::string& name) {
  std::string input(reinterpret_cast<const char*>(kUrlNamespace.data()), kUrlNamespace.size());
  input += name;
  auto hash = sha1(input);
  hash[6] = static_cast<std::uint8_t>((hash[6] & 0x0F) | 0x50);  // version 5
  hash[8] = static_cast<std::uint8_t>((hash[8] & 0x3F) | 0x80);  // RFC 4122 variant
  std::string out;
  char hex[3];
  for (size_t i = 0; i < 16; ++i) {
    if (i == 4 || i == 6 || i == 8 || i == 10) out += '-';
    std::snprintf(hex, sizeof hex, "%02x", hash[i]);
    out += hex;
  }
  return out;
}

// ---- geometry --------------------------------------------------------------------------------

// The road event's path: start to end reference point, as WZDx wants a line along the road.
// A site whose start and end coincide (a single object, a very short outline) falls back to its
// outline's two vertices farthest apart; a site that is one point is a MultiPoint of that point.
// Everything is measured in one tangent plane at the site's start: a site spans metres, not
// kilometres, so one frame per site is as exact as one per pair and costs one projection setup.
std::vector<LonLat> event_path(const Site& s) {
  const MetricFrame frame(s.start);
  if (frame.to_metres(s.end).norm() >= kSamePointM) return {s.start, s.end};
  std::vector<Vec2> outline;
  outline.reserve(s.outline.size());
  for (const auto& p : s.outline) outline.push_back(frame.to_metres(p));
  double best = 0.0;
  size_t from = 0, to = 0;
  // Outlines have a handful of vertices (a hull of the devices seen), so all pairs is cheap.
  for (size_t i = 0; i < outline.size(); ++i)
    for (size_t j = i + 1; j < outline.size(); ++j) {
      const double d = (outline[i] - outline[j]).norm();
      if (d > best) {
        best = d;
        from = i;
        to = j;
      }
    }
  if (best < kSamePointM) return {s.start};
  return {s.outline[from], s.outline[to]};
}

// ---- text ------------------------------------------------------------------------------------

std::string counted(int n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string format_metres(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, m < 10.0 ? "%.1f m" : "%.0f m", m);
  return buf;
}

std::string describe_site(const Site& s) {
  static const char* const kOne[kNumClasses] = {"barrier", "traffic cone", "pass-left panel", "pass-right panel"};
  static const char* const kMany[kNumClasses] = {"barriers", "traffic cones", "pass-left panels",
                                                 "pass-right panels"};
  std::string objects;
  for (int c = 0; c < kNumClasses; ++c) {
    const int n = s.objects[static_cast<size_t>(c)];
    if (n <= 0) continue;
    if (!objects.empty()) objects += ", ";
    objects += counted(n, kOne[c], kMany[c]);
  }
  std::string text = "Roadwork detected by fleet vehicles";
  text += objects.empty() ? "" : ": " + objects;
  text += "; " + format_metres(s.length_m) + " long, " + format_metres(s.depth_m) + " deep. ";
  text += "Seen on " + counted(s.drive_count, "drive", "drives") + " (" +
          counted(s.observation_count, "observation", "observations") + "), state " + state_name(s.state) +
          "; last seen " + format_utc(s.last_seen);
  if (!s.last_vehicle.empty()) text += " by " + s.last_vehicle;
  text += ".";
  return text;
}

struct Box {
  double min_lon = 1e9, min_lat = 1e9, max_lon = -1e9, max_lat = -1e9;
  bool empty() const { return min_lon > max_lon; }
  void add(const LonLat& p) {
    min_lon = std::min(min_lon, p.lon);
    max_lon = std::max(max_lon, p.lon);
    min_lat = std::min(min_lat, p.lat);
    max_lat = std::max(max_lat, p.lat);
  }
  Json json() const {
    return Json::array({round_degrees(min_lon), round_degrees(min_lat), round_degrees(max_lon), round_degrees(max_lat)});
  }
};

// end_date = last sighting + the horizon the publisher trusts a sighting for.
UtcMicros horizon_micros(const WzdxOptions& o) {
  return static_cast<UtcMicros>(std::llround(o.end_date_horizon_days * 86400.0)) * kMicrosPerSecond;
}

// A site is in the feed while it is a current work zone: not found gone, and seen within the
// horizon, so that its end date is not yet past (unless the publisher asked for stale ones too).
bool in_feed(const Site& s, const WzdxOptions& o, UtcMicros now) {
  if (s.state == SiteState::kGone) return false;
  return o.include_stale || s.last_seen + horizon_micros(o) >= now;
}

// The site's RoadEventFeature; its geometry's points are added to `feed_box`.
Json road_event(const Site& s, const WzdxOptions& o, Box* feed_box) {
  const std::string where = "site " + std::to_string(s.id);
  for (const LonLat* p : {&s.start, &s.end})
    if (!valid_lonlat(*p)) throw MapError("WZDx feed: " + where + ": its start/end point is not a finite lon/lat");
  for (const auto& p : s.outline)
    if (!valid_lonlat(p)) throw MapError("WZDx feed: " + where + ": its outline has a point that is not a finite lon/lat");
  if (s.last_seen < s.first_seen)
    throw MapError("WZDx feed: " + where + ": last seen " + format_utc(s.last_seen) + " before first seen " +
                   format_utc(s.first_seen));

  Json core;
  core["data_source_id"] = o.data_source_id;
  core["event_type"] = "work-zone";
  core["road_names"] = o.road_names.empty() ? Json::array({"unknown"}) : Json(o.road_names);
  core["direction"] = o.direction;
  core["name"] = "roadwork map " + where;
  core["description"] = describe_site(s);
  core["creation_date"] = format_utc(s.first_seen);  // when the map first had it
  core["update_date"] = format_utc(s.last_seen);     // when a vehicle last confirmed it

  Json props;
  props["core_details"] = std::move(core);
  // The start and end points come from the detected devices, measured by the vehicle's own
  // perception; no device at the work zone reported them, so they are not "verified" in WZDx's sense.
  props["is_start_position_verified"] = false;
  props["is_end_position_verified"] = false;
  // The work began at or before the first sighting; nobody confirmed when.
  props["start_date"] = format_utc(s.first_seen);
  // WZDx requires an end date. A vehicle sees that a site is there, never when it will be gone, so
  // the feed promises only the horizon the publisher chose past the last sighting, unverified;
  // every new sighting moves it on. A site found gone leaves the feed, and so does one nobody has
  // seen within the horizon (in_feed); published anyway (include_stale), it keeps this honest end
  // date, in the past, rather than one no sighting supports.
  props["end_date"] = format_utc(s.last_seen + horizon_micros(o));
  props["is_start_date_verified"] = false;
  props["is_end_date_verified"] = false;
  // Seen across drives at the same place: a stationary work zone, not a moving operation.
  props["work_zone_type"] = "static";
  // Start and end are the first and last channelizing devices (cones, barriers, panels) seen.
  props["location_method"] = "channel-device-method";
  // Which lanes are closed needs the lane geometry, which the map does not have.
  props["vehicle_impact"] = "unknown";

  const std::vector<LonLat> path = event_path(s);
  Json coords = Json::array();
  Box box;
  for (const auto& p : path) {
    coords.push_back(position(p));
    box.add(p);
    feed_box->add(p);
  }
  Json geometry{{"type", path.size() >= 2 ? "LineString" : "MultiPoint"}, {"coordinates", std::move(coords)}};

  Json feature;
  feature["id"] = wzdx_event_id(o.data_source_id, s.id);
  feature["type"] = "Feature";
  feature["properties"] = std::move(props);
  feature["geometry"] = std::move(geometry);
  feature["bbox"] = box.json();
  return feature;
}

}  // namespace

const std::vector<std::string>& wzdx_directions() {
  static const std::vector<std::string> kDirections = {"northbound", "eastbound", "southbound", "westbound",
                                                       "undefined",  "unknown",   "inner-loop", "outer-loop"};
  return kDirections;
}

std::string wzdx_event_id(const std::string& data_source_id, std::int64_t site_id) {
  return uuid_v5("urn:roadwork-map:" + data_source_id + ":site:" + std::to_string(site_id));
}

std::string wzdx_options_problem(const WzdxOptions& o) {
  if (o.publisher.empty()) return "the publisher is empty";
  if (o.data_source_id.empty()) return "the data source id is empty";
  const auto& dirs = wzdx_directions();
  if (std::find(dirs.begin(), dirs.end(), o.direction) == dirs.end()) {
    std::string list;
    for (const auto& d : dirs) list += (list.empty() ? "" : ", ") + d;
    return "direction '" + o.direction + "': expected one of " + list;
  }
  for (const auto& name : o.road_names)
    if (name.empty()) return "a road name is empty";
  if (!std::isfinite(o.end_date_horizon_days) || o.end_date_horizon_days < 0.0 || o.end_date_horizon_days > 3660.0)
    return "end date horizon " + std::to_string(o.end_date_horizon_days) + " days: expected 0 to 3660";
  if (o.update_frequency_s < 0) return "update frequency " + std::to_string(o.update_frequency_s) + " s is negative";
  if (!o.contact_email.empty() && o.contact_email.find('@') == std::string::npos)
    return "contact email '" + o.contact_email + "' has no '@'";
  return {};
}

Json wzdx_feed(const std::vector<Site>& sites, const WzdxOptions& o) {
  const std::string problem = wzdx_options_problem(o);
  if (!problem.empty()) throw MapError("WZDx feed: " + problem);
  const UtcMicros now = o.update_date != 0 ? o.update_date : utc_now();
  // Whole seconds: consumers compare update dates, and microseconds only add noise there.
  const std::string update_date = format_utc(now / kMicrosPerSecond * kMicrosPerSecond);

  Json source;
  source["data_source_id"] = o.data_source_id;
  source["organization_name"] = o.organization_name.empty() ? o.publisher : o.organization_name;
  if (!o.contact_name.empty()) source["contact_name"] = o.contact_name;
  if (!o.contact_email.empty()) source["contact_email"] = o.contact_email;
  if (o.update_frequency_s > 0) source["update_frequency"] = o.update_frequency_s;
  std::vector<const Site*> current;
  UtcMicros latest = 0;
  for (const auto& s : sites) {
    if (!in_feed(s, o, now)) continue;
    current.push_back(&s);
    latest = std::max(latest, s.last_seen);
  }
  if (!current.empty()) source["update_date"] = format_utc(latest);  // the newest sighting in the feed

  Json info;
  info["publisher"] = o.publisher;
  if (!o.contact_name.empty()) info["contact_name"] = o.contact_name;
  if (!o.contact_email.empty()) info["contact_email"] = o.contact_email;
  if (o.update_frequency_s > 0) info["update_frequency"] = o.update_frequency_s;
  info["update_date"] = update_date;
  info["version"] = kWzdxVersion;
  if (o.cc0_license) info["license"] = kLicense;
  info["data_sources"] = Json::array({std::move(source)});

  Json features = Json::array();
  Box box;
  for (const Site* s : current) features.push_back(road_event(*s, o, &box));

  Json feed;
  feed["feed_info"] = std::move(info);
  feed["type"] = "FeatureCollection";
  feed["features"] = std::move(features);
  if (!box.empty()) feed["bbox"] = box.json();
  return feed;
}

}  // namespace roadwork::map
