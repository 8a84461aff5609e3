// Local world frame <-> WGS84 <-> UTM, on GeographicLib. Link RoadworkSDK::geo to use it.
//
// The local frame is the east-north-up tangent plane at the GEO_ORIGIN (GeographicLib's
// LocalCartesian). UTM uses the zone of the origin for every point of a drive, so a site that
// straddles a zone border stays in one coordinate system.
#pragma once

#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include "roadwork/messages.h"

namespace roadwork::geo {

struct LonLat {
  double lon = 0.0;
  double lat = 0.0;
};

struct Utm {
  double easting = 0.0;
  double northing = 0.0;
};

class LocalFrame {
 public:
  explicit LocalFrame(const GeoOrigin& origin)
      : origin_(origin), proj_(origin.latitude, origin.longitude, origin.altitude) {
    zone_ = GeographicLib::UTMUPS::StandardZone(origin.latitude, origin.longitude);
    north_ = origin.latitude >= 0;
  }

  const GeoOrigin& origin() const { return origin_; }
  int utm_zone() const { return zone_; }
  bool utm_north() const { return north_; }
  // e.g. "33N"
  std::string utm_zone_name() const { return std::to_string(zone_) + (north_ ? "N" : "S"); }
  // EPSG code of the zone (WGS84 / UTM), e.g. 32633.
  int utm_epsg() const { return (north_ ? 32600 : 32700) + zone_; }

  LonLat to_lonlat(const Vec2& local) const {
    double lat, lon, h;
    proj_.Reverse(local.x(), local.y(), 0.0, lat, lon, h);
    return LonLat{lon, lat};
  }

  Vec2 from_lonlat(const LonLat& ll) const {
    double x, y, z;
    proj_.Forward(ll.lat, ll.lon, origin_.altitude, x, y, z);
    return Vec2(x, y);
  }

  Utm to_utm(const Vec2& local) const {
    const LonLat ll = to_lonlat(local);
    int zone;
    bool north;
    double e, n;
    GeographicLib::UTMUPS::Forward(ll.lat, ll.lon, zone, north, e, n, zone_);
    if (north != north_) n += north_ ? -10'000'000.0 : 10'000'000.0;  // keep one hemisphere's false northing
    return Utm{e, n};
  }

  Vec2 from_utm(const Utm& u) const {
    double lat, lon;
    GeographicLib::UTMUPS::Reverse(zone_, north_, u.easting, u.northing, lat, lon);
    return from_lonlat(LonLat{lon, lat});
  }

 private:
  GeoOrigin origin_;
  GeographicLib::LocalCartesian proj_;
  int zone_ = 0;
  bool north_ = true;
};

}  // namespace roadwork::geo
