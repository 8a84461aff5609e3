// ROS 2 messages (the fastddsgen types of idl/) <-> the SDK's messages. Pure functions: no DDS
// entities, so tests and fuzz targets call them directly. A message that cannot be converted
// (non-finite numbers, a zero quaternion, no fix) gives false and the reason.
#pragma once

#include <string>

#include <roadwork/messages.h>
#include <roadwork/packet.h>

#include "builtin_interfaces/msg/Time.h"
#include "nav_msgs/msg/Odometry.h"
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

}  // namespace roadwork::dds
