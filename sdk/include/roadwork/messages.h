// The message types that flow between the pipeline's nodes. Each has a kType string used as its
// port type. Frames (see docs/architecture.md):
//   vehicle  x forward, y left, z up; origin on the ground under the rear axle
//   camera   OpenCV convention: x right, y down, z along the optical axis
//   local    the drive's local world frame: east-north-up axes, origin at the vehicle's position at
//            the start of the drive (GEO_ORIGIN gives its latitude/longitude)
//   UTM      only for output, from the local frame through roadwork/geo.h
// Changing the layout of any struct here is an ABI change (version.h).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "roadwork/packet.h"

namespace roadwork {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Polyline = std::vector<Vec2>;

// ---------------------------------------------------------------------------------------------
// Object classes of the detector (the paper's four). Index = YOLO class id.
enum ObjectClass : int {
  kBarrier = 0,
  kTrafficCone = 1,
  kPanelPassLeft = 2,
  kPanelPassRight = 3,
};
constexpr int kNumClasses = 4;

inline const char* class_name(int c) {
  switch (c) {
    case kBarrier: return "barrier";
    case kTrafficCone: return "traffic_cone";
    case kPanelPassLeft: return "panel_pass_left";
    case kPanelPassRight: return "panel_pass_right";
    default: return "unknown";
  }
}
inline int class_from_name(std::string_view n) {
  for (int c = 0; c < kNumClasses; ++c)
    if (n == class_name(c)) return c;
  return -1;
}
inline bool is_panel(int c) { return c == kPanelPassLeft || c == kPanelPassRight; }

// ---------------------------------------------------------------------------------------------
// 2-D pose in the local world frame.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;  // rad, counter-clockwise from the local x axis (east)

  Vec2 position() const { return Vec2(x, y); }
  Vec2 heading() const { return Vec2(std::cos(yaw), std::sin(yaw)); }
  // vehicle frame -> local world frame
  Vec2 to_world(const Vec2& p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return Vec2(x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y());
  }
  // local world frame -> vehicle frame
  Vec2 to_vehicle(const Vec2& p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    const double dx = p.x() - x, dy = p.y() - y;
    return Vec2(c * dx + s * dy, -s * dx + c * dy);
  }
};

// Axis-aligned box in image pixels; x1 > x0, y1 > y0 for a valid box.
struct Box {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  double area() const { return width() > 0 && height() > 0 ? width() * height() : 0.0; }
  bool valid() const { return x1 > x0 && y1 > y0; }
  Vec2 center() const { return Vec2(0.5 * (x0 + x1), 0.5 * (y0 + y1)); }
};

// ---------------------------------------------------------------------------------------------
struct Image {
  static constexpr const char* kType = "IMAGE";
  int width = 0;
  int height = 0;
  std::string encoding = "bgr8";  // ROS names: bgr8, rgb8, mono8
  int step = 0;                   // bytes per row
  std::vector<std::uint8_t> data;
  std::string frame_id = "camera";
  std::uint64_t sequence = 0;

  int channels() const { return encoding == "mono8" ? 1 : 3; }
};

// Pinhole intrinsics, Brown-Conrady distortion and the camera's mount in the vehicle frame.
struct CameraInfo {
  static constexpr const char* kType = "CAMERA_INFO";
  int width = 0;
  int height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  std::array<double, 5> distortion{{0, 0, 0, 0, 0}};  // k1, k2, p1, p2, k3 (OpenCV order)
  // Mount: camera position in the vehicle frame (m) and rotation of the optical axis relative to
  // vehicle forward: yaw left-positive, pitch down-positive, roll clockwise-positive (rad).
  Vec3 position{0, 0, 0};
  double yaw = 0.0, pitch = 0.0, roll = 0.0;
};

struct Detection {
  int class_id = -1;
  std::string label;
  float score = 0.0f;
  Box box;  // pixels of the source image (not the network input)
};

struct Detections {
  static constexpr const char* kType = "DETECTIONS";
  Timestamp image_stamp = 0;  // capture time of the image the boxes were found in
  int image_width = 0;
  int image_height = 0;
  std::vector<Detection> items;
};

// ---------------------------------------------------------------------------------------------
// LiDAR objects as an Ibeo LUX ECU delivers them: fused over all scanners, tracked, with ordered
// contour points in the vehicle frame.
struct LidarObject {
  std::uint32_t id = 0;   // stable while the ECU tracks the object; a lost object comes back new
  Polyline contour;       // ordered contour points, vehicle frame (m)
  Vec2 reference{0, 0};   // object reference point (box centre), vehicle frame
  Vec2 velocity{0, 0};    // absolute velocity, vehicle frame (m/s)
  Vec2 size{0, 0};        // object box length, width (m)
  double yaw = 0.0;       // object box orientation, vehicle frame (rad)
  std::uint16_t classification = 0;  // ECU class: 0 unclassified, 1 unknown small, 2 unknown big,
                                     // 3 pedestrian, 4 bike, 5 car, 6 truck
  std::uint16_t flags = 0;
  std::uint32_t age = 0;  // scans since first seen
  double height = 0.0;    // top above the ground (m); 0: not measured (an ECU's object lists)
};

// The ECU class an object's box size suggests, for sources that classify by size alone (the
// simulated ECU, point clouds): 1 unknown small under 0.6 m long, 5 car at car size, else 2.
inline std::uint16_t ecu_class_by_size(const Vec2& size) {
  if (size.x() < 0.6) return 1;
  if (size.x() >= 3.0 && size.x() <= 6.0 && size.y() >= 1.4 && size.y() <= 2.3) return 5;
  return 2;
}

struct LidarObjects {
  static constexpr const char* kType = "LIDAR_OBJECTS";
  std::string frame_id = "vehicle";
  std::uint32_t scan_number = 0;
  std::vector<LidarObject> objects;
};

// ---------------------------------------------------------------------------------------------
// One return of a spinning (or any point-cloud) LiDAR. The layout is the one most ROS 2 LiDAR
// drivers publish as sensor_msgs/PointCloud2 fields, so a cloud crosses DDS and bags as one copy:
//   x @0, y @4, z @8, intensity @12 (FLOAT32), ring @16 (UINT16), time @20 (FLOAT32); point_step 24.
struct CloudPoint {
  float x = 0, y = 0, z = 0;  // vehicle frame (m): z above the ground under the car
  float intensity = 0;        // 0..1 reflectivity, sensor-specific scale
  std::uint16_t ring = 0;     // beam index, 0 = lowest
  std::uint16_t reserved = 0; // keeps `time` 4-byte aligned; always 0
  float time = 0;             // s after the scan's start (the packet's timestamp)
};
static_assert(sizeof(CloudPoint) == 24, "CloudPoint must keep its PointCloud2 layout");

// One full revolution (or frame) of a point-cloud LiDAR, stamped with the scan's start.
struct PointCloud {
  static constexpr const char* kType = "POINT_CLOUD";
  std::string frame_id = "vehicle";
  std::uint32_t scan_number = 0;
  std::uint16_t rings = 0;  // beams of the sensor (0: unknown)
  std::vector<CloudPoint> points;
};

// ---------------------------------------------------------------------------------------------
struct Odometry {
  static constexpr const char* kType = "ODOMETRY";
  Pose2 pose;             // vehicle pose in the local world frame
  double speed = 0.0;     // m/s, longitudinal
  double yaw_rate = 0.0;  // rad/s
};

// Latitude/longitude of the local world frame's origin (WGS84).
struct GeoOrigin {
  static constexpr const char* kType = "GEO_ORIGIN";
  double latitude = 0.0;
  double longitude = 0.0;
  double altitude = 0.0;
};

struct GnssFix {
  static constexpr const char* kType = "GNSS_FIX";
  double latitude = 0.0;
  double longitude = 0.0;
  double altitude = 0.0;
  double horizontal_sigma = 0.0;  // m
};

// ---------------------------------------------------------------------------------------------
// A LiDAR object projected into the camera: bottom contour line and the assumed top line form
// the contour box the matcher compares with CNN boxes.
struct ContourBox {
  std::uint32_t lidar_id = 0;
  Polyline contour_vehicle;   // vehicle frame at the LiDAR time
  Polyline contour_world;     // local world frame
  double distance = 0.0;      // closest contour point to the vehicle origin (m)
  bool in_image = false;      // some part projects inside the image
  bool clipped = false;       // a point was interpolated at the image boundary or near plane
  Box box;                    // pixels (valid when in_image)
  Polyline bottom_px;         // projected ground contour, pixels
  Polyline top_px;            // projected upper contour at the assumed height, pixels
  double bottom_y = 0.0;      // mean y of the bottom line (pixels): the matcher's tie-break
  double height = 0.0;        // the LiDAR object's measured height (m); 0: not measured
};

struct ContourBoxes {
  static constexpr const char* kType = "CONTOUR_BOXES";
  Timestamp camera_stamp = 0;  // the image the boxes were projected for
  Pose2 vehicle_pose;          // at the LiDAR time, local world frame
  int image_width = 0;
  int image_height = 0;
  std::vector<ContourBox> boxes;  // every LiDAR object of the scan, in or out of view
};

struct Match {
  std::uint32_t lidar_id = 0;
  int class_id = -1;
  std::string label;
  float score = 0.0f;
  int detection_index = -1;  // into the DETECTIONS packet of this firing
  int box_index = -1;        // into the CONTOUR_BOXES packet of this firing
  double iou = 0.0;
};

// The matches of one firing, with the two packets they index into, so that a consumer needs
// MATCHES alone: `contour_of(m)` and `detection_of(m)` join them (shared, never copied).
struct Matches {
  static constexpr const char* kType = "MATCHES";
  std::vector<Match> items;
  int unmatched_detections = 0;
  std::shared_ptr<const Detections> detections;  // the DETECTIONS packet matched (may be null)
  std::shared_ptr<const ContourBoxes> contours;  // the CONTOUR_BOXES packet matched (may be null)

  // nullptr when the packet is not attached or the index is out of its range.
  const ContourBox* contour_of(const Match& m) const {
    if (!contours || m.box_index < 0 || m.box_index >= static_cast<int>(contours->boxes.size())) return nullptr;
    return &contours->boxes[static_cast<std::size_t>(m.box_index)];
  }
  const Detection* detection_of(const Match& m) const {
    if (!detections || m.detection_index < 0 || m.detection_index >= static_cast<int>(detections->items.size()))
      return nullptr;
    return &detections->items[static_cast<std::size_t>(m.detection_index)];
  }
};

// Objects the tracker holds: detection counts per LiDAR id against the speed-adaptive threshold.
struct TrackedObject {
  std::uint32_t lidar_id = 0;
  int class_id = -1;
  int detections = 0;          // times the CNN confirmed this LiDAR object
  bool detected_now = false;   // matched in this frame (false: LiDAR-only, kept after confirmation)
  bool confirmed = false;      // detections >= threshold at some point
  Polyline contour_world;
  double distance = 0.0;
  Timestamp first_seen = 0;
  Timestamp last_seen = 0;
};

struct TrackedObjects {
  static constexpr const char* kType = "TRACKED_OBJECTS";
  int threshold = 0;        // T(v) used this frame
  double speed = 0.0;       // m/s used for T(v)
  Pose2 vehicle_pose;
  std::vector<TrackedObject> objects;  // all objects in the dictionary seen this frame
};

// ---------------------------------------------------------------------------------------------
struct RoadworkObject {
  std::uint32_t lidar_id = 0;
  int class_id = -1;
  Polyline points_world;   // full contour for the site's first object, its last point otherwise
  bool ghost = false;      // visual continuation only, never a measurement
  Timestamp last_seen = 0;
};

struct Roadwork {
  std::uint64_t id = 0;
  std::vector<RoadworkObject> objects;  // in site order along the driving direction
  Polyline outline_world;  // raw polygon as recorded (no ghosts), local frame
  Polyline hull_world;     // convex hull of the outline, local frame
  double length_m = 0.0;   // max distance from the first point to all others
  double depth_m = 0.0;    // max orthogonal distance from that axis
  Vec2 start_world{0, 0};  // reference points (see geometry.h reference_points)
  Vec2 end_world{0, 0};
  Vec2 far_corner_world{0, 0};
  Timestamp first_seen = 0;
  Timestamp last_seen = 0;
  std::array<int, kNumClasses> class_counts{{0, 0, 0, 0}};
  bool finished = false;
  std::string close_reason;  // "distance" (50 m without objects) or "end_of_drive"
  bool has_origin = false;   // whether `origin` is known (needed for UTM / lon-lat)
  GeoOrigin origin;
};

struct Roadworks {
  static constexpr const char* kType = "ROADWORKS";
  Pose2 vehicle_pose;
  std::vector<Roadwork> sites;
};

// ---------------------------------------------------------------------------------------------
// Simulator ground truth per camera frame: every object in view with its true box.
struct TruthBox {
  std::uint32_t object_id = 0;  // simulator object id (not an ECU id)
  int class_id = -1;            // ObjectClass, or -1 for a distractor
  std::string kind;             // "barrier", "wall", "parked_car", ...
  Box box;                      // pixels, clipped to the image
  double distance = 0.0;        // m from the camera to the object's closest point
  double visible_fraction = 0.0;  // unoccluded share of the object's projected area
};

struct TruthBoxes {
  static constexpr const char* kType = "TRUTH_BOXES";
  int image_width = 0;
  int image_height = 0;
  std::vector<TruthBox> items;
};

}  // namespace roadwork
