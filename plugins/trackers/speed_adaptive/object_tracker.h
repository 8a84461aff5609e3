// The paper's object tracker (DESIGN §4.1, §4.5): a dictionary of roadwork objects keyed by ECU
// id with class votes, detection count and contour. An object is confirmed once the CNN has
// confirmed it in T(v) frames, T from the current speed; confirmed objects keep being reported
// while the LiDAR tracks them, even in frames where the CNN misses them (occlusion).
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::tracking {

struct ThresholdParams {
  double a = 5.0;
  double b = 12.5;
  double range_m = 50.0;   // d: the distance objects are tracked over
  double fps = 10.0;       // expected processing rate
  int min_threshold = 2;
  int max_threshold = 5;
  double min_speed = 0.5;  // m/s; below this (standstill) the strictest threshold applies
};

// T(v) = round(a ln((d / v * fps) / b)) clamped to [min, max]; |v| < min_speed -> max.
// Never returns a value outside the clamp range, whatever v is (NaN and inf included).
int detection_threshold(double speed_mps, const ThresholdParams& p);

struct TrackerParams {
  ThresholdParams threshold;
  double max_distance = 50.0;   // m; matches of farther objects are not counted
  double forget_after_s = 1.0;  // an id not in the scans for this long is dropped
  // Confirmation needs the T(v) detections within the last ceil(T(v) / min_hit_ratio) frames in
  // which the object was in view and in range (at most 64). A real object is detected in most
  // frames once visible; a distractor the CNN mistakes now and then would otherwise collect T(v)
  // detections over a long approach. 0 gives the paper's plain count.
  double min_hit_ratio = 0.2;
};

class ObjectTracker {
 public:
  explicit ObjectTracker(const TrackerParams& p = TrackerParams()) : params_(p) {}

  // One LiDAR frame: matches and the contour boxes they index, at time t, at `speed` (m/s).
  // Returns every dictionary object present in this frame's contours.
  TrackedObjects update(Timestamp t, const Matches& matches, const ContourBoxes& contours, double speed);

  size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    std::array<int, kNumClasses> votes{{0, 0, 0, 0}};
    int class_id = -1;
    int detections = 0;
    std::uint64_t recent = 0;  // one bit per frame in view and in range, newest lowest: detected
    bool confirmed = false;
    Timestamp first_seen = 0;
    Timestamp last_seen = 0;
    Timestamp last_detected = -1;
    Timestamp last_reported = -1;
  };

  TrackerParams params_;
  std::unordered_map<std::uint32_t, Entry> entries_;
  std::vector<std::uint32_t> scratch_;
};

}  // namespace roadwork::tracking
