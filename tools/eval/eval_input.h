// Reading truth.geojson and roadworks.geojson (docs/formats.md) into UTM geometry.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::eval {

// All coordinates below are UTM (easting, northing) in the file's zone.
struct ReferencePoints {
  Vec2 start{0, 0};
  Vec2 end{0, 0};
  Vec2 far_corner{0, 0};
};

struct TruthSite {
  std::int64_t site_id = 0;
  std::string name;
  std::string site_type;
  Polyline outline;  // ring without the closing point
  ReferencePoints ref;
  double length_m = 0.0;
  double depth_m = 0.0;
};

struct TruthObject {
  std::int64_t object_id = 0;
  std::string class_name;
  std::optional<std::int64_t> site_id;  // none for distractors
  Polyline footprint;
};

struct TruthFile {
  std::string path;
  std::string utm_zone;  // e.g. "33N"
  std::vector<TruthSite> sites;
  std::vector<TruthObject> objects;
  std::vector<Polyline> routes;
};

struct DetectedSite {
  std::int64_t roadwork_id = 0;
  Polyline raw;   // ring without the closing point (may be empty)
  Polyline hull;  // convex, counter-clockwise; the hull of `raw` when the file has none
  ReferencePoints ref;
  double length_m = 0.0;
  double depth_m = 0.0;
  int object_count = 0;
  std::string close_reason;
  bool degenerate = false;
};

struct DetectedFile {
  std::string path;
  std::string utm_zone;
  std::vector<DetectedSite> sites;  // in file order of their first feature
};

// A missing, unreadable or malformed input; what() names the file and, where it can, the
// position (line/column for syntax errors, a JSON pointer for wrong content).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

TruthFile load_truth(const std::string& path);
DetectedFile load_detected(const std::string& path);

}  // namespace roadwork::eval
