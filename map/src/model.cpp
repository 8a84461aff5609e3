#include "roadwork_map/model.h"

#include <algorithm>
#include <cmath>

#include <roadwork/utc.h>

namespace roadwork::map {

std::string format_utc(UtcMicros t) { return utc::format(t); }
bool parse_utc(const std::string& text, UtcMicros* out) { return utc::parse(text, out); }
UtcMicros utc_now() { return utc::now(); }

const char* state_name(SiteState s) {
  switch (s) {
    case SiteState::kNew: return "new";
    case SiteState::kConfirmed: return "confirmed";
    case SiteState::kChanged: return "changed";
    case SiteState::kGone: return "gone";
  }
  return "new";
}

bool parse_state(const std::string& s, SiteState* out) {
  for (SiteState v : {SiteState::kNew, SiteState::kConfirmed, SiteState::kChanged, SiteState::kGone})
    if (s == state_name(v)) {
      *out = v;
      return true;
    }
  return false;
}

BBox bbox_of(const std::vector<LonLat>& pts) {
  BBox b;
  if (pts.empty()) return b;
  b.min_lon = b.max_lon = pts.front().lon;
  b.min_lat = b.max_lat = pts.front().lat;
  for (const auto& p : pts) {
    b.min_lon = std::min(b.min_lon, p.lon);
    b.max_lon = std::max(b.max_lon, p.lon);
    b.min_lat = std::min(b.min_lat, p.lat);
    b.max_lat = std::max(b.max_lat, p.lat);
  }
  return b;
}

BBox expand(const BBox& b, double metres) {
  // Metres per degree on the WGS84 ellipsoid, to well under 1 % for a margin.
  constexpr double kMetresPerDegreeLat = 111'132.0;
  const double lat = std::max(std::abs(b.min_lat), std::abs(b.max_lat));
  const double m_per_deg_lon = std::max(1.0, kMetresPerDegreeLat * std::cos(lat * M_PI / 180.0));
  BBox o = b;
  o.min_lat -= metres / kMetresPerDegreeLat;
  o.max_lat += metres / kMetresPerDegreeLat;
  o.min_lon -= metres / m_per_deg_lon;
  o.max_lon += metres / m_per_deg_lon;
  return o;
}

}  // namespace roadwork::map
