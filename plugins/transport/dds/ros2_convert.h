// ROS 2 messages (the fastddsgen types of idl/) <-> the SDK's messages. Pure functions: no DDS
// entities, so tests and fuzz targets call them directly. A message that cannot be converted
// (non-finite numbers, a zero quaternion, no fix) gives false and the reason.
#pragma once

#include <string>

#include <roadwork/messages.h>
#include <roadwork/packet.h>

#include "builtin_interfaces/msg/Time.h"
#include "nav_msgs/msg/Odometry.h"
#include "roadwork_msgs/msg/Detections.h"
#include "roadwork_msgs/msg/GeoOrigin.h"
#include "roadwork_msgs/msg/LidarObjects.h"
#include "roadwork_msgs/msg/Roadworks.h"
#include "roadwork_msgs/msg/TrackedObjects.h"
#include "roadwork_msgs/msg/TruthBoxes.h"
#include "geometry_msgs/msg/PolygonStamped.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/CompressedImage.h"
#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/NavSatFix.h"

namespace roadwork::dds {


// builtin_interfaces/Time <-> nanoseconds. A negative time is refused (the SDK's clock starts at 0).
bool from_ros_time(const builtin_interfaces::msg::dds_::Time_& t, Timestamp* out, std::string* why);
builtin_interfaces::msg::dds_::Time_ to_ros_time(Timestamp t);

// nav_msgs/Odometry: pose.pose (x, y, yaw from the quaternion) in the local world frame,
// twist.twist.linear.x the longitudinal speed and angular.z the yaw rate (REP 103: the twist is
// in the child frame, the vehicle's).
bool from_ros(const nav_msgs::msg::dds_::Odometry_& m, Odometry* out, Timestamp* stamp, std::string* why);
nav_msgs::msg::dds_::Odometry_ to_ros(const Odometry& o, Timestamp stamp, const std::string& frame_id,
                                      const std::string& child_frame_id);

// sensor_msgs/NavSatFix: a fix (status >= STATUS_FIX) with its horizontal sigma from the
// covariance's east and north variances when the covariance is known or approximated (else 0).
bool from_ros(const sensor_msgs::msg::dds_::NavSatFix_& m, GnssFix* out, Timestamp* stamp, std::string* why);
sensor_msgs::msg::dds_::NavSatFix_ to_ros(const GnssFix& g, Timestamp stamp, const std::string& frame_id);

// sensor_msgs/Image: bgr8, rgb8 and mono8 (8 bits, so is_bigendian does not matter), the data at
// least step x height bytes with step at least width x channels.
bool from_ros(const sensor_msgs::msg::dds_::Image_& m, Image* out, Timestamp* stamp, std::string* why);
// The same, taking the message's pixel buffer instead of copying it (a frame is megabytes).
bool from_ros_taking(sensor_msgs::msg::dds_::Image_& m, Image* out, Timestamp* stamp, std::string* why);
sensor_msgs::msg::dds_::Image_ to_ros(const Image& im, Timestamp stamp);

// sensor_msgs/CompressedImage: JPEG or PNG, decoded to bgr8 (mono8 for a grey PNG or JPEG).
bool from_ros(const sensor_msgs::msg::dds_::CompressedImage_& m, Image* out, Timestamp* stamp, std::string* why);

// sensor_msgs/CameraInfo: K and the plumb_bob distortion (k1 k2 p1 p2 k3). The camera's mount in
// the vehicle frame is not in the message (ROS keeps it in TF): it is taken from `mount`.
bool from_ros(const sensor_msgs::msg::dds_::CameraInfo_& m, const CameraInfo& mount, CameraInfo* out,
              Timestamp* stamp, std::string* why);
sensor_msgs::msg::dds_::CameraInfo_ to_ros(const CameraInfo& c, Timestamp stamp, const std::string& frame_id);

// The project's own messages (roadwork_msgs), field for field.
bool from_ros(const roadwork_msgs::msg::dds_::GeoOrigin_& m, GeoOrigin* out, Timestamp* stamp, std::string* why);
roadwork_msgs::msg::dds_::GeoOrigin_ to_ros(const GeoOrigin& g, Timestamp stamp);
bool from_ros(const roadwork_msgs::msg::dds_::LidarObjects_& m, LidarObjects* out, Timestamp* stamp,
              std::string* why);
roadwork_msgs::msg::dds_::LidarObjects_ to_ros(const LidarObjects& o, Timestamp stamp);
bool from_ros(const roadwork_msgs::msg::dds_::Detections_& m, Detections* out, Timestamp* stamp, std::string* why);
roadwork_msgs::msg::dds_::Detections_ to_ros(const Detections& d, Timestamp stamp);
bool from_ros(const roadwork_msgs::msg::dds_::Roadworks_& m, Roadworks* out, Timestamp* stamp, std::string* why);
bool from_ros(const roadwork_msgs::msg::dds_::TruthBoxes_& m, TruthBoxes* out, Timestamp* stamp, std::string* why);
roadwork_msgs::msg::dds_::TruthBoxes_ to_ros(const TruthBoxes& t, Timestamp stamp);
bool from_ros(const roadwork_msgs::msg::dds_::TrackedObjects_& m, TrackedObjects* out, Timestamp* stamp,
              std::string* why);
roadwork_msgs::msg::dds_::TrackedObjects_ to_ros(const TrackedObjects& t, Timestamp stamp);
// A site's hull as geometry_msgs/PolygonStamped in the local world frame (float32 is enough for
// local metres; UTM needs double and is in roadwork_msgs/Roadwork), for RViz and the like.
geometry_msgs::msg::dds_::PolygonStamped_ hull_polygon(const Roadwork& site, Timestamp stamp, const std::string& frame_id);
// With a site's origin known, its hull also in UTM (zone of the origin).
roadwork_msgs::msg::dds_::Roadworks_ to_ros(const Roadworks& r, Timestamp stamp);

}  // namespace roadwork::dds
