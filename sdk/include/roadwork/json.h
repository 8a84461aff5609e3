// The SDK's messages as JSON, through nlohmann::json (Debian's nlohmann-json3-dev), for recorders
// and other output nodes: `nlohmann::json j = odometry;` and `j.dump()`.
//
// Component `json` of the SDK package: find_package(RoadworkSDK COMPONENTS json) and link
// RoadworkSDK::json. Points are [x, y] in metres (or pixels for boxes), times nanoseconds.
// Only writing is offered: the field names are the messages' own.
#pragma once

#include <nlohmann/json.hpp>

#include "roadwork/messages.h"

namespace nlohmann {
template <>
struct adl_serializer<roadwork::Vec2> {
  static void to_json(json& j, const roadwork::Vec2& v) { j = json::array({v.x(), v.y()}); }
};
}  // namespace nlohmann

namespace roadwork {

inline void to_json(nlohmann::json& j, const Pose2& p) { j = {{"x", p.x}, {"y", p.y}, {"yaw", p.yaw}}; }

inline void to_json(nlohmann::json& j, const Box& b) { j = nlohmann::json::array({b.x0, b.y0, b.x1, b.y1}); }

inline void to_json(nlohmann::json& j, const Detection& d) {
  j = {{"class", class_name(d.class_id)}, {"label", d.label}, {"score", d.score}, {"box", d.box}};
}

inline void to_json(nlohmann::json& j, const Detections& d) {
  j = {{"image_stamp", d.image_stamp}, {"image_width", d.image_width}, {"image_height", d.image_height},
       {"items", d.items}};
}

inline void to_json(nlohmann::json& j, const LidarObject& o) {
  j = {{"id", o.id},       {"contour", o.contour},           {"reference", o.reference}, {"velocity", o.velocity},
       {"size", o.size},   {"yaw", o.yaw},                   {"classification", o.classification},
       {"flags", o.flags}, {"age", o.age},                {"height", o.height}};
}

inline void to_json(nlohmann::json& j, const ContourBox& c) {
  j = {{"lidar_id", c.lidar_id}, {"contour_vehicle", c.contour_vehicle}, {"contour_world", c.contour_world},
       {"distance", c.distance}, {"in_image", c.in_image},              {"box", c.box},
       {"height", c.height}};
}

inline void to_json(nlohmann::json& j, const Match& m) {
  j = {{"lidar_id", m.lidar_id}, {"class", class_name(m.class_id)}, {"score", m.score}, {"iou", m.iou}};
}

// Each match with its contour and detection joined in, when the packets are attached.
inline void to_json(nlohmann::json& j, const Matches& ms) {
  j = nlohmann::json::array();
  for (const Match& m : ms.items) {
    nlohmann::json e = m;
    if (const ContourBox* c = ms.contour_of(m)) {
      e["contour_vehicle"] = c->contour_vehicle;
      e["contour_world"] = c->contour_world;
      e["distance"] = c->distance;
    }
    if (const Detection* d = ms.detection_of(m)) e["box"] = d->box;
    j.push_back(std::move(e));
  }
}

inline void to_json(nlohmann::json& j, const Odometry& o) {
  j = {{"pose", o.pose}, {"speed", o.speed}, {"yaw_rate", o.yaw_rate}};
}

inline void to_json(nlohmann::json& j, const TrackedObject& o) {
  j = {{"lidar_id", o.lidar_id},   {"class", class_name(o.class_id)},     {"detections", o.detections},
       {"confirmed", o.confirmed}, {"detected_now", o.detected_now},       {"contour_world", o.contour_world},
       {"distance", o.distance},   {"first_seen", o.first_seen},         {"last_seen", o.last_seen}};
}

inline void to_json(nlohmann::json& j, const Roadwork& r) {
  j = {{"id", r.id},           {"outline_world", r.outline_world}, {"hull_world", r.hull_world},
       {"length_m", r.length_m}, {"depth_m", r.depth_m},           {"start_world", r.start_world},
       {"end_world", r.end_world}, {"far_corner_world", r.far_corner_world},
       {"first_seen", r.first_seen}, {"last_seen", r.last_seen},   {"objects", r.objects.size()},
       {"finished", r.finished}};
}

}  // namespace roadwork
