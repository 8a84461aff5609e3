#include "ros2_convert.h"

#include <cmath>

namespace roadwork::dds {

bool from_ros_time(const builtin_interfaces::msg::dds_::Time_& t, Timestamp* out, std::string* why) {
  if (t.sec() < 0) {
    *why = "header.stamp.sec is negative (" + std::to_string(t.sec()) + ")";
    return false;
  }
  if (t.nanosec() >= 1000000000u) {
    *why = "header.stamp.nanosec is " + std::to_string(t.nanosec()) + ", not below 1e9";
    return false;
  }
  *out = static_cast<Timestamp>(t.sec()) * 1000000000LL + static_cast<Timestamp>(t.nanosec());
  return true;
}

builtin_interfaces::msg::dds_::Time_ to_ros_time(Timestamp t) {
  builtin_interfaces::msg::dds_::Time_ out;
  out.sec(static_cast<std::int32_t>(t / 1000000000LL));
  out.nanosec(static_cast<std::uint32_t>(t % 1000000000LL));
  return out;
}

bool from_ros(const nav_msgs::msg::dds_::Odometry_& m, Odometry* out, Timestamp* stamp, std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  const auto& p = m.pose().pose().position();
  const auto& q = m.pose().pose().orientation();
  const auto& v = m.twist().twist().linear();
  const auto& w = m.twist().twist().angular();
  for (double x : {p.x(), p.y(), q.x(), q.y(), q.z(), q.w(), v.x(), w.z()})
    if (!std::isfinite(x)) {
      *why = "a non-finite number in the pose or twist";
      return false;
    }
  const double n2 = q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w();
  if (n2 < 1e-12) {
    *why = "pose.pose.orientation is the zero quaternion";
    return false;
  }
  out->pose.x = p.x();
  out->pose.y = p.y();
  // Yaw of the quaternion (rotation about z), in a form that needs no normalization.
  out->pose.yaw = std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                             q.w() * q.w() + q.x() * q.x() - q.y() * q.y() - q.z() * q.z());
  out->speed = v.x();
  out->yaw_rate = w.z();
  return true;
}

nav_msgs::msg::dds_::Odometry_ to_ros(const Odometry& o, Timestamp stamp, const std::string& frame_id,
                                      const std::string& child_frame_id) {
  nav_msgs::msg::dds_::Odometry_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id(frame_id);
  m.child_frame_id(child_frame_id);
  m.pose().pose().position().x(o.pose.x);
  m.pose().pose().position().y(o.pose.y);
  m.pose().pose().position().z(0.0);
  m.pose().pose().orientation().x(0.0);
  m.pose().pose().orientation().y(0.0);
  m.pose().pose().orientation().z(std::sin(0.5 * o.pose.yaw));
  m.pose().pose().orientation().w(std::cos(0.5 * o.pose.yaw));
  m.twist().twist().linear().x(o.speed);
  m.twist().twist().angular().z(o.yaw_rate);
  return m;
}

bool from_ros(const sensor_msgs::msg::dds_::NavSatFix_& m, GnssFix* out, Timestamp* stamp, std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  if (m.status().status() < 0) {
    *why = "no fix (status " + std::to_string(static_cast<int>(m.status().status())) + ")";
    return false;
  }
  if (!std::isfinite(m.latitude()) || !std::isfinite(m.longitude()) || std::abs(m.latitude()) > 90.0 ||
      std::abs(m.longitude()) > 180.0) {
    *why = "latitude/longitude out of range";
    return false;
  }
  out->latitude = m.latitude();
  out->longitude = m.longitude();
  out->altitude = std::isfinite(m.altitude()) ? m.altitude() : 0.0;
  const auto& c = m.position_covariance();
  const double var = 0.5 * (c[0] + c[4]);
  out->horizontal_sigma = m.position_covariance_type() >= 1 && std::isfinite(var) && var > 0 ? std::sqrt(var) : 0.0;
  return true;
}

sensor_msgs::msg::dds_::NavSatFix_ to_ros(const GnssFix& g, Timestamp stamp, const std::string& frame_id) {
  sensor_msgs::msg::dds_::NavSatFix_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id(frame_id);
  m.status().status(0);
  m.status().service(1);
  m.latitude(g.latitude);
  m.longitude(g.longitude);
  m.altitude(g.altitude);
  std::array<double, 9> c{};
  c[0] = c[4] = g.horizontal_sigma * g.horizontal_sigma;
  m.position_covariance(c);
  m.position_covariance_type(g.horizontal_sigma > 0 ? 2 : 0);
  return m;
}

}  // namespace roadwork::dds
