// One ROS 2 message per SDK port type that crosses a process boundary: the port, the ROS 2 type
// (its fastddsgen type and the name bags give it), the default topic, and the conversions. The
// DDS nodes and the rosbag2 player and recorder are written once over these traits.
#pragma once

#include <string>

#include <roadwork/contract.h>
#include <roadwork/options.h>

#include "geometry_msgs/msg/PolygonStampedPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "roadwork_msgs/msg/DetectionsPubSubTypes.h"
#include "roadwork_msgs/msg/GeoOriginPubSubTypes.h"
#include "roadwork_msgs/msg/LidarObjectsPubSubTypes.h"
#include "roadwork_msgs/msg/RoadworksPubSubTypes.h"
#include "roadwork_msgs/msg/TrackedObjectsPubSubTypes.h"
#include "roadwork_msgs/msg/TruthBoxesPubSubTypes.h"
#include "image_direct.h"
#include "point_cloud_convert.h"
#include "ros2_convert.h"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/CompressedImagePubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "sensor_msgs/msg/NavSatFixPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

namespace roadwork::dds::wire {

using roadwork::Contract;
using roadwork::Timestamp;

// One ROS 2 message per SDK port type. `Config` holds what a node needs beyond the message
// (frame ids to send, a camera mount the message lacks); `in_options` / `out_options` declare it.
struct NoConfig {
  static void in_options(Contract&) {}
  static void out_options(Contract&) {}
  void load(const roadwork::Options&) {}
};

struct FrameConfig {
  std::string frame_id, child_frame_id;
  static void in_options(Contract&) {}
  static void out_options(Contract& c) {
    c.option_string("frame_id", "").describe("header.frame_id sent; \"\" = the message type's usual frame");
    c.option_string("child_frame_id", "base_link").describe("child_frame_id sent (odometry)");
  }
  void load(const roadwork::Options& o) {
    frame_id = o.get_string("frame_id");
    child_frame_id = o.get_string("child_frame_id");
  }
  const std::string& frame(const std::string& usual) const { return frame_id.empty() ? usual : frame_id; }
};

struct OdometryWire {
  static constexpr const char* kRosType = "nav_msgs/msg/Odometry";
  using Sdk = roadwork::Odometry;
  using Ros = nav_msgs::msg::dds_::Odometry_;
  using PubSub = nav_msgs::msg::dds_::Odometry_PubSubType;
  using Config = FrameConfig;
  static constexpr const char* kPort = "ODOM";
  static constexpr const char* kTopic = "/odom";
  static constexpr bool kLatched = false;
  static bool from(const Ros& m, Sdk* v, Timestamp* t, std::string* why, const Config&) {
    return roadwork::dds::from_ros(m, v, t, why);
  }
  static Ros to(const Sdk& v, Timestamp t, const Config& c) {
    return roadwork::dds::to_ros(v, t, c.frame("odom"), c.child_frame_id);
  }
};

struct GnssWire {
  static constexpr const char* kRosType = "sensor_msgs/msg/NavSatFix";
  using Sdk = roadwork::GnssFix;
  using Ros = sensor_msgs::msg::dds_::NavSatFix_;
  using PubSub = sensor_msgs::msg::dds_::NavSatFix_PubSubType;
  using Config = FrameConfig;
  static constexpr const char* kPort = "FIX";
  static constexpr const char* kTopic = "/fix";
  static constexpr bool kLatched = false;
  static bool from(const Ros& m, Sdk* v, Timestamp* t, std::string* why, const Config&) {
    return roadwork::dds::from_ros(m, v, t, why);
  }
  static Ros to(const Sdk& v, Timestamp t, const Config& c) { return roadwork::dds::to_ros(v, t, c.frame("gnss")); }
};

// Point clouds in the SDK's layout out, any x/y/z float layout in (point_cloud_convert.h).
struct PointCloudWire {
  static constexpr const char* kRosType = "sensor_msgs/msg/PointCloud2";
  using Sdk = roadwork::PointCloud;
  using Ros = sensor_msgs::msg::dds_::PointCloud2_;
  using PubSub = sensor_msgs::msg::dds_::PointCloud2_PubSubType;
  using Config = FrameConfig;
  static constexpr const char* kPort = "CLOUD";
  static constexpr const char* kTopic = "/points";
  static constexpr bool kLatched = false;
  static bool from(const Ros& m, Sdk* v, Timestamp* t, std::string* why, const Config&) {
    return roadwork::dds::from_ros(m, v, t, why);
  }
  static Ros to(const Sdk& v, Timestamp t, const Config& c) { return roadwork::dds::to_ros(v, t, c.frame("base_link")); }
};

struct ImageWire {
  static constexpr const char* kRosType = "sensor_msgs/msg/Image";
  using Sdk = roadwork::Image;
  using Ros = sensor_msgs::msg::dds_::Image_;
  using PubSub = roadwork::dds::ImageDirectPubSubType;  // writes straight from the SDK image
  using Config = NoConfig;
  static constexpr const char* kPort = "IMAGE";
  static constexpr const char* kTopic = "/camera/image_raw";
  static constexpr bool kLatched = false;
  // Takes the message's pixels rather than copying them: the message is not used again.
  static bool from(Ros& m, Sdk* v, Timestamp* t, std::string* why, const Config&) {
    return roadwork::dds::from_ros_taking(m, v, t, why);
  }
  static roadwork::dds::DirectImage to(const Sdk& v, Timestamp t, const Config&) { return {&v, t}; }
};

struct CompressedImageWire {
  static constexpr const char* kRosType = "sensor_msgs/msg/CompressedImage";
  using Sdk = roadwork::Image;
  using Ros = sensor_msgs::msg::dds_::CompressedImage_;
  using PubSub = sensor_msgs::msg::dds_::CompressedImage_PubSubType;
  using Config = NoConfig;
  static constexpr const char* kPort = "IMAGE";
  static constexpr const char* kTopic = "/camera/image_raw/compressed";
  static constexpr bool kLatched = false;
  static bool from(const Ros& m, Sdk* v, Timestamp* t, std::string* why, const Config&) {
    return roadwork::dds::from_ros(m, v, t, why);
  }
};

// The mount of the camera in the vehicle frame, which CameraInfo does not carry.
struct MountConfig : FrameConfig {
  roadwork::CameraInfo mount;
  static void in_options(Contract& c) {
    c.option_doubles("mount_position", {0.0, 0.0, 1.5}).describe("camera position in the vehicle frame: x, y, z (m)");
    c.option_doubles("mount_angles_deg", {0.0, 0.0, 0.0}).describe(
        "camera yaw (left +), pitch (down +), roll (clockwise +) against vehicle forward (degrees)");
  }
  void load(const roadwork::Options& o) {
    if (o.has("frame_id")) FrameConfig::load(o);
    if (!o.has("mount_position")) return;
    const auto p = o.get_doubles("mount_position"), a = o.get_doubles("mount_angles_deg");
    constexpr double kDeg = 3.14159265358979323846 / 180.0;
    if (p.size() == 3) mount.position = roadwork::Vec3(p[0], p[1], p[2]);
    if (a.size() == 3) mount.yaw = a[0] * kDeg, mount.pitch = a[1] * kDeg, mount.roll = a[2] * kDeg;
  }
};

struct CameraInfoWire {
  static constexpr const char* kRosType = "sensor_msgs/msg/CameraInfo";
  using Sdk = roadwork::CameraInfo;
  using Ros = sensor_msgs::msg::dds_::CameraInfo_;
  using PubSub = sensor_msgs::msg::dds_::CameraInfo_PubSubType;
  using Config = MountConfig;
  static constexpr const char* kPort = "INFO";
  static constexpr const char* kTopic = "/camera/camera_info";
  static constexpr bool kLatched = false;
  static bool from(const Ros& m, Sdk* v, Timestamp* t, std::string* why, const Config& c) {
    return roadwork::dds::from_ros(m, c.mount, v, t, why);
  }
  static Ros to(const Sdk& v, Timestamp t, const Config& c) { return roadwork::dds::to_ros(v, t, c.frame("camera")); }
};

template <class S, class R, class P, const char* Port, const char* Topic, bool Latched, const char* RosType>
struct ProjectWire {
  static constexpr const char* kRosType = RosType;
  using Sdk = S;
  using Ros = R;
  using PubSub = P;
  using Config = NoConfig;
  static constexpr const char* kPort = Port;
  static constexpr const char* kTopic = Topic;
  static constexpr bool kLatched = Latched;
  static bool from(const Ros& m, Sdk* v, Timestamp* t, std::string* why, const Config&) {
    return roadwork::dds::from_ros(m, v, t, why);
  }
  static Ros to(const Sdk& v, Timestamp t, const Config&) { return roadwork::dds::to_ros(v, t); }
};

constexpr char kOriginPort[] = "ORIGIN", kOriginTopic[] = "/roadwork/geo_origin",
               kOriginType[] = "roadwork_msgs/msg/GeoOrigin";
constexpr char kObjectsPort[] = "OBJECTS", kObjectsTopic[] = "/lux/objects",
               kObjectsType[] = "roadwork_msgs/msg/LidarObjects";
constexpr char kDetectionsPort[] = "DETECTIONS", kDetectionsTopic[] = "/roadwork/detections",
               kDetectionsType[] = "roadwork_msgs/msg/Detections";
constexpr char kRoadworksPort[] = "ROADWORKS", kActiveTopic[] = "/roadwork/active",
               kFinishedTopic[] = "/roadwork/finished", kRoadworksType[] = "roadwork_msgs/msg/Roadworks";
constexpr char kTrackedPort[] = "TRACKED", kTrackedTopic[] = "/roadwork/tracked",
               kTrackedType[] = "roadwork_msgs/msg/TrackedObjects";
constexpr char kTruthPort[] = "TRUTH", kTruthTopic[] = "/sim/camera/truth",
               kTruthType[] = "roadwork_msgs/msg/TruthBoxes";
namespace rm = roadwork_msgs::msg::dds_;
// The geo origin and finished roadworks are latched (transient local) by default: a late joiner
// must still learn where the frame is and which sites were reported.
using OriginWire = ProjectWire<roadwork::GeoOrigin, rm::GeoOrigin_, rm::GeoOrigin_PubSubType, kOriginPort,
                               kOriginTopic, true, kOriginType>;
using ObjectsWire = ProjectWire<roadwork::LidarObjects, rm::LidarObjects_, rm::LidarObjects_PubSubType, kObjectsPort,
                                kObjectsTopic, false, kObjectsType>;
using DetectionsWire = ProjectWire<roadwork::Detections, rm::Detections_, rm::Detections_PubSubType, kDetectionsPort,
                                   kDetectionsTopic, false, kDetectionsType>;
using ActiveWire = ProjectWire<roadwork::Roadworks, rm::Roadworks_, rm::Roadworks_PubSubType, kRoadworksPort,
                               kActiveTopic, false, kRoadworksType>;
using FinishedWire = ProjectWire<roadwork::Roadworks, rm::Roadworks_, rm::Roadworks_PubSubType, kRoadworksPort,
                                 kFinishedTopic, true, kRoadworksType>;

using TrackedWire = ProjectWire<roadwork::TrackedObjects, rm::TrackedObjects_, rm::TrackedObjects_PubSubType,
                                kTrackedPort, kTrackedTopic, false, kTrackedType>;
using TruthWire = ProjectWire<roadwork::TruthBoxes, rm::TruthBoxes_, rm::TruthBoxes_PubSubType, kTruthPort,
                              kTruthTopic, false, kTruthType>;

}  // namespace roadwork::dds::wire
