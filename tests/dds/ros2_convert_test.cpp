// ROS 2 message conversions (plugins/transport/dds/ros2_convert.h), field by field.
#include <gtest/gtest.h>

#include <cmath>

#include "ros2_convert.h"

namespace {

using roadwork::dds::from_ros;
using roadwork::dds::to_ros;

nav_msgs::msg::dds_::Odometry_ odometry(double yaw, std::int32_t sec, std::uint32_t nsec) {
  nav_msgs::msg::dds_::Odometry_ m;
  m.header().stamp().sec(sec);
  m.header().stamp().nanosec(nsec);
  m.header().frame_id("odom");
  m.child_frame_id("base_link");
  m.pose().pose().position().x(12.5);
  m.pose().pose().position().y(-3.25);
  m.pose().pose().orientation().z(std::sin(0.5 * yaw));
  m.pose().pose().orientation().w(std::cos(0.5 * yaw));
  m.twist().twist().linear().x(13.9);
  m.twist().twist().angular().z(0.05);
  return m;
}

TEST(Ros2Convert, OdometryGivesPoseYawSpeedAndYawRate) {
  roadwork::Odometry o;
  roadwork::Timestamp t = 0;
  std::string why;
  ASSERT_TRUE(from_ros(odometry(2.5, 7, 250000000), &o, &t, &why)) << why;
  EXPECT_EQ(t, 7250000000LL);
  EXPECT_DOUBLE_EQ(o.pose.x, 12.5);
  EXPECT_DOUBLE_EQ(o.pose.y, -3.25);
  EXPECT_NEAR(o.pose.yaw, 2.5, 1e-12);
  EXPECT_DOUBLE_EQ(o.speed, 13.9);
  EXPECT_DOUBLE_EQ(o.yaw_rate, 0.05);
  // A quaternion that is not of unit length gives the same yaw.
  auto m = odometry(-1.0, 0, 0);
  m.pose().pose().orientation().z(3.0 * m.pose().pose().orientation().z());
  m.pose().pose().orientation().w(3.0 * m.pose().pose().orientation().w());
  ASSERT_TRUE(from_ros(m, &o, &t, &why));
  EXPECT_NEAR(o.pose.yaw, -1.0, 1e-12);
  // And back: the same message fields.
  const auto back = to_ros(o, t, "odom", "base_link");
  EXPECT_NEAR(back.pose().pose().orientation().z(), std::sin(-0.5), 1e-12);
  EXPECT_EQ(back.header().frame_id(), "odom");
}

TEST(Ros2Convert, BadOdometryIsRefusedWithTheReason) {
  roadwork::Odometry o;
  roadwork::Timestamp t = 0;
  std::string why;
  EXPECT_FALSE(from_ros(odometry(0.0, -1, 0), &o, &t, &why));
  EXPECT_NE(why.find("negative"), std::string::npos) << why;
  EXPECT_FALSE(from_ros(odometry(0.0, 1, 1000000000u), &o, &t, &why));
  EXPECT_NE(why.find("nanosec"), std::string::npos) << why;
  auto zero = odometry(0.0, 1, 0);
  zero.pose().pose().orientation().w(0.0);
  EXPECT_FALSE(from_ros(zero, &o, &t, &why));
  EXPECT_NE(why.find("zero quaternion"), std::string::npos) << why;
  auto nan = odometry(0.0, 1, 0);
  nan.twist().twist().linear().x(std::nan(""));
  EXPECT_FALSE(from_ros(nan, &o, &t, &why));
}

TEST(Ros2Convert, NavSatFixNeedsAFixAndGivesTheHorizontalSigma) {
  sensor_msgs::msg::dds_::NavSatFix_ m;
  m.header().stamp().sec(3);
  m.status().status(0);
  m.latitude(52.4772);
  m.longitude(13.4351);
  m.altitude(40.0);
  std::array<double, 9> c{};
  c[0] = 4.0;  // east variance (m²)
  c[4] = 4.0;  // north
  c[8] = 9.0;
  m.position_covariance(c);
  m.position_covariance_type(2);
  roadwork::GnssFix g;
  roadwork::Timestamp t = 0;
  std::string why;
  ASSERT_TRUE(from_ros(m, &g, &t, &why)) << why;
  EXPECT_EQ(t, 3000000000LL);
  EXPECT_DOUBLE_EQ(g.latitude, 52.4772);
  EXPECT_DOUBLE_EQ(g.horizontal_sigma, 2.0);
  m.position_covariance_type(0);  // unknown: no sigma
  ASSERT_TRUE(from_ros(m, &g, &t, &why));
  EXPECT_DOUBLE_EQ(g.horizontal_sigma, 0.0);
  m.status().status(-1);  // STATUS_NO_FIX
  EXPECT_FALSE(from_ros(m, &g, &t, &why));
  EXPECT_NE(why.find("no fix"), std::string::npos);
  m.status().status(0);
  m.latitude(123.0);
  EXPECT_FALSE(from_ros(m, &g, &t, &why));
}

}  // namespace
