#include "object_tracker.h"

#include <algorithm>
#include <cmath>

namespace roadwork::tracking {

int detection_threshold(double speed_mps, const ThresholdParams& p) {
  const double v = std::abs(speed_mps);
  if (!(v >= p.min_speed) || !std::isfinite(v)) return p.max_threshold;  // NaN lands here too
  const double frames = p.range_m / v * p.fps;
  const double t = std::round(p.a * std::log(frames / p.b));
  if (!std::isfinite(t)) return p.max_threshold;
  if (t < p.min_threshold) return p.min_threshold;
  if (t > p.max_threshold) return p.max_threshold;
  return static_cast<int>(t);
}

TrackedObjects ObjectTracker::update(Timestamp t, const Matches& matches, const ContourBoxes& contours,
                                     double speed) {
  TrackedObjects out;
  out.threshold = detection_threshold(speed, params_.threshold);
  out.speed = speed;
  out.vehicle_pose = contours.vehicle_pose;

  // CNN confirmations of this frame, counted once per LiDAR object.
  for (const Match& m : matches.items) {
    if (m.box_index < 0 || m.box_index >= static_cast<int>(contours.boxes.size())) continue;
    const ContourBox& box = contours.boxes[m.box_index];
    if (box.lidar_id != m.lidar_id || box.distance > params_.max_distance) continue;
    auto [it, inserted] = entries_.try_emplace(m.lidar_id);
    Entry& e = it->second;
    if (inserted) e.first_seen = t;
    if (m.class_id >= 0 && m.class_id < kNumClasses) {
      ++e.votes[m.class_id];
      // Majority vote; ties go to the class seen most recently.
      if (e.class_id < 0 || e.votes[m.class_id] >= e.votes[e.class_id]) e.class_id = m.class_id;
    }
    if (e.last_detected != t) {
      ++e.detections;
      e.last_detected = t;
    }
  }

  out.objects.reserve(std::min(entries_.size(), contours.boxes.size()));
  for (const ContourBox& box : contours.boxes) {
    auto it = entries_.find(box.lidar_id);
    if (it == entries_.end()) continue;
    Entry& e = it->second;
    if (e.last_reported == t) continue;  // an id listed twice in one scan
    e.last_reported = t;
    e.last_seen = t;
    const bool now = e.last_detected == t;
    if (now || (box.in_image && box.distance <= params_.max_distance)) e.recent = (e.recent << 1) | (now ? 1u : 0u);
    if (e.detections >= out.threshold) {
      if (params_.min_hit_ratio <= 0) {
        e.confirmed = true;
      } else {
        const int window = std::min(64, static_cast<int>(std::ceil(out.threshold / params_.min_hit_ratio - 1e-9)));
        const std::uint64_t mask = window >= 64 ? ~0ull : ((1ull << window) - 1);
        if (static_cast<int>(std::bitset<64>(e.recent & mask).count()) >= out.threshold) e.confirmed = true;
      }
    }
    TrackedObject o;
    o.lidar_id = box.lidar_id;
    o.class_id = e.class_id;
    o.detections = e.detections;
    o.detected_now = e.last_detected == t;
    o.confirmed = e.confirmed;
    o.contour_world = box.contour_world;
    o.distance = box.distance;
    o.first_seen = e.first_seen;
    o.last_seen = t;
    out.objects.push_back(std::move(o));
  }

  const Timestamp forget_before = t - from_seconds(params_.forget_after_s);
  for (auto it = entries_.begin(); it != entries_.end();) {
    const Timestamp seen = std::max(it->second.last_seen, it->second.last_detected);
    if (seen < forget_before) it = entries_.erase(it);
    else ++it;
  }
  return out;
}

}  // namespace roadwork::tracking
