// `track.geojson`: where the vehicle drove, when (docs/formats.md). The map service needs it
// to tell that a site is gone: a car passed the place and saw nothing there.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <roadwork/geo.h>
#include <roadwork/messages.h>
#include <roadwork/status.h>

#include "drive_clock.h"

namespace roadwork::outputs {

struct TrackOptions {
  double min_spacing_m = 2.0;    // a point is kept once the vehicle moved this far
  // Sensor seconds between durable rewrites while driving (at least 1 s per 1000 points).
  double rewrite_every_s = 5.0;
};

class TrackFile {
 public:
  TrackFile(std::string path, TrackOptions options, DriveClock clock);

  Status open();  // an empty track, so the file exists from the start
  // One odometry pose (local frame) at sensor time t; the origin places the local frame.
  Status add(Timestamp t, const Vec2& position, const GeoOrigin& origin);
  Status close();  // the last pose, and a final rewrite

  std::string text() const;
  size_t point_count() const { return lonlat_.size(); }

 private:
  Status write();

  std::string path_;
  TrackOptions options_;
  DriveClock clock_;
  std::optional<GeoOrigin> origin_;
  std::optional<geo::LocalFrame> frame_;  // of origin_, built once
  std::vector<Vec2> local_;
  std::vector<std::pair<double, double>> lonlat_;
  std::vector<double> times_s_;
  double length_m_ = 0.0;
  Timestamp last_write_ = 0;
  bool have_pending_ = false;  // the latest pose, kept until the spacing is reached
  Timestamp pending_t_ = 0;
  Vec2 pending_{0, 0};
};

}  // namespace roadwork::outputs
