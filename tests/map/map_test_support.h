// Shared by the map tests: a temporary folder, and sites and reports built in metres.
#pragma once

#include <stdlib.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <roadwork_map/geometry.h>
#include <roadwork_map/model.h>

namespace maptest {

// A folder removed with everything in it when the test ends (kept when ROADWORK_KEEP_TEST_FILES
// is set, to look at what a test wrote).
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "roadwork_map_XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data()) ? tmpl : std::string();
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty() && !std::getenv("ROADWORK_KEEP_TEST_FILES")) std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Near Berlin; every test geometry is given in metres east/north of here.
inline const roadwork::map::LonLat kHere{13.40950, 52.52010};

inline roadwork::map::LonLat at(double east, double north) {
  return roadwork::map::MetricFrame(kHere).to_lonlat(roadwork::Vec2(east, north));
}

// A w x h rectangle with its lower left corner at (east, north), counter-clockwise.
inline roadwork::map::Ring rect(double east, double north, double w, double h) {
  return {at(east, north), at(east + w, north), at(east + w, north + h), at(east, north + h)};
}

// 2026-05-<d> at <hour>:00 UTC.
inline roadwork::map::UtcMicros day(int d, int hour = 8) {
  char text[32];
  std::snprintf(text, sizeof text, "2026-05-%02dT%02d:00:00Z", d, hour);
  roadwork::map::UtcMicros t = 0;
  if (!roadwork::map::parse_utc(text, &t)) std::abort();  // a test's own mistake
  return t;
}

// A report of a site spanning [east, east + length] along a street running east, 2 m deep.
inline roadwork::map::Report report(const std::string& vehicle, const std::string& drive, std::int64_t id,
                                    double east, double length, roadwork::map::UtcMicros when) {
  roadwork::map::Report r;
  r.vehicle = vehicle;
  r.drive = drive;
  r.roadwork_id = id;
  r.first_seen = when;
  r.last_seen = when + 5 * roadwork::map::kMicrosPerSecond;
  r.outline = rect(east, -4.0, length, 2.0);
  r.start = at(east, -2.0);
  r.end = at(east + length, -2.0);
  r.far_corner = at(east + length, -4.0);
  r.length_m = length;
  r.depth_m = 2.0;
  r.objects = {{0, 0, static_cast<int>(length / 10) + 1, 0}};
  r.source = vehicle + "/" + drive + "#" + std::to_string(id);
  return r;
}

// A straight track along the street from east0 to east1 (north 0), one point every 5 m.
inline roadwork::map::Track track(const std::string& vehicle, const std::string& drive, double east0, double east1,
                                  roadwork::map::UtcMicros start) {
  roadwork::map::Track t;
  t.vehicle = vehicle;
  t.drive = drive;
  for (double e = east0; e <= east1 + 1e-9; e += 5.0) {
    t.points.push_back(at(e, 0.0));
    t.times.push_back(start + static_cast<roadwork::map::UtcMicros>((e - east0) / 14.0 * 1e6));
  }
  return t;
}

}  // namespace maptest
