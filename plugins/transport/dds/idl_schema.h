// The IDL of a ROS 2 type with everything it includes, in the "ros2idl" schema encoding MCAP
// bags use: the type's own IDL first, then each included file once, each after a line of 80 '='
// and "IDL: pkg/msg/Type". Empty for a type without IDL here.
#pragma once

#include <string>

namespace roadwork::dds {

std::string idl_schema(const std::string& ros_type);  // "nav_msgs/msg/Odometry"

}  // namespace roadwork::dds
