// ROS 2 message conversions (plugins/transport/dds/ros2_convert.h), field by field.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgcodecs.hpp>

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

namespace {

TEST(Ros2Convert, AnImageShorterThanStepTimesHeightIsRefused) {
  sensor_msgs::msg::dds_::Image_ m;
  m.header().stamp().sec(1);
  m.width(4);
  m.height(3);
  m.encoding("bgr8");
  m.step(12);
  m.data(std::vector<std::uint8_t>(35, 7));  // one byte short of 12 x 3
  roadwork::Image im;
  roadwork::Timestamp t = 0;
  std::string why;
  EXPECT_FALSE(roadwork::dds::from_ros(m, &im, &t, &why));
  EXPECT_NE(why.find("step x height"), std::string::npos) << why;
  m.data().push_back(7);
  ASSERT_TRUE(roadwork::dds::from_ros(m, &im, &t, &why)) << why;
  EXPECT_EQ(im.data.size(), 36u);
  m.step(11);  // less than width x 3
  EXPECT_FALSE(roadwork::dds::from_ros(m, &im, &t, &why));
  m.step(12);
  m.encoding("yuv422");
  EXPECT_FALSE(roadwork::dds::from_ros(m, &im, &t, &why));
  EXPECT_NE(why.find("yuv422"), std::string::npos);
}

TEST(Ros2Convert, ACompressedImageDecodesToBgr8) {
  cv::Mat img(6, 8, CV_8UC3, cv::Scalar(10, 200, 30));
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(cv::imencode(".png", img, png));
  sensor_msgs::msg::dds_::CompressedImage_ m;
  m.header().stamp().sec(2);
  m.format("bgr8; png compressed bgr8");
  m.data(png);
  roadwork::Image im;
  roadwork::Timestamp t = 0;
  std::string why;
  ASSERT_TRUE(roadwork::dds::from_ros(m, &im, &t, &why)) << why;
  EXPECT_EQ(im.width, 8);
  EXPECT_EQ(im.height, 6);
  EXPECT_EQ(im.encoding, "bgr8");
  EXPECT_EQ(im.data[1], 200);
  m.data(std::vector<std::uint8_t>(png.begin(), png.begin() + 10));  // truncated
  EXPECT_FALSE(roadwork::dds::from_ros(m, &im, &t, &why));
  m.format("theora");
  EXPECT_FALSE(roadwork::dds::from_ros(m, &im, &t, &why));
}

TEST(Ros2Convert, CameraInfoTakesKAndDAndTheMountGiven) {
  roadwork::CameraInfo c;
  c.width = 1820;
  c.height = 940;
  c.fx = 1580, c.fy = 1581, c.cx = 910, c.cy = 470;
  c.distortion = {{-0.1, 0.02, 0.001, 0.002, 0.0}};
  const auto m = roadwork::dds::to_ros(c, 5, "camera");
  EXPECT_EQ(m.distortion_model(), "plumb_bob");
  EXPECT_DOUBLE_EQ(m.k()[4], 1581);
  roadwork::CameraInfo mount, back;
  mount.position = roadwork::Vec3(1.6, 0, 1.4);
  mount.pitch = 0.03;
  roadwork::Timestamp t = 0;
  std::string why;
  ASSERT_TRUE(roadwork::dds::from_ros(m, mount, &back, &t, &why)) << why;
  EXPECT_DOUBLE_EQ(back.fy, 1581);
  EXPECT_DOUBLE_EQ(back.cx, 910);
  EXPECT_DOUBLE_EQ(back.distortion[3], 0.002);
  EXPECT_DOUBLE_EQ(back.position.z(), 1.4);
  EXPECT_DOUBLE_EQ(back.pitch, 0.03);
}

TEST(Ros2Convert, LidarObjectsAndRoadworksGoThereAndBackExactly) {
  roadwork::LidarObjects o;
  o.scan_number = 42;
  roadwork::LidarObject lo;
  lo.id = 7;
  lo.contour = {roadwork::Vec2(10.125, -2.5), roadwork::Vec2(10.5, -2.75)};
  lo.size = roadwork::Vec2(0.4, 0.3);
  lo.classification = 1;
  lo.age = 9;
  o.objects.push_back(lo);
  roadwork::LidarObjects o2;
  roadwork::Timestamp t = 0;
  std::string why;
  ASSERT_TRUE(roadwork::dds::from_ros(roadwork::dds::to_ros(o, 123456789), &o2, &t, &why)) << why;
  EXPECT_EQ(t, 123456789);
  ASSERT_EQ(o2.objects.size(), 1u);
  EXPECT_EQ(o2.objects[0].contour, lo.contour);
  EXPECT_EQ(o2.objects[0].age, 9u);
  EXPECT_EQ(o2.scan_number, 42u);

  roadwork::Roadworks r;
  roadwork::Roadwork w;
  w.id = 3;
  w.hull_world = {roadwork::Vec2(0, 0), roadwork::Vec2(30, 0), roadwork::Vec2(30, -3)};
  w.outline_world = w.hull_world;
  w.class_counts = {{4, 0, 2, 0}};
  w.finished = true;
  w.close_reason = "distance";
  w.has_origin = true;
  w.origin = roadwork::GeoOrigin{52.4772, 13.4351, 40.0};
  r.sites.push_back(w);
  const auto m = roadwork::dds::to_ros(r, 77);
  ASSERT_EQ(m.sites()[0].hull_utm().size(), 3u);
  EXPECT_EQ(m.sites()[0].utm_zone(), 33);
  EXPECT_GT(m.sites()[0].hull_utm()[0].y(), 5.8e6);  // a northing, in double
  roadwork::Roadworks r2;
  ASSERT_TRUE(roadwork::dds::from_ros(m, &r2, &t, &why)) << why;
  ASSERT_EQ(r2.sites.size(), 1u);
  EXPECT_EQ(r2.sites[0].hull_world, w.hull_world);
  EXPECT_EQ(r2.sites[0].class_counts, w.class_counts);
  EXPECT_EQ(r2.sites[0].close_reason, "distance");
  EXPECT_DOUBLE_EQ(r2.sites[0].origin.latitude, 52.4772);
}

}  // namespace

#include "cdr.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

namespace {

// The CDR layout of a ROS 2 message, byte for byte as rmw_fastrtps writes it: a 4-byte
// encapsulation header (CDR little endian), then the fields in order, aligned to their size.
TEST(Ros2Cdr, PointCloud2HasTheRos2LayoutAndComesBack) {
  sensor_msgs::msg::dds_::PointCloud2_ m;
  m.header().stamp().sec(3);
  m.header().stamp().nanosec(4);
  m.header().frame_id("lidar");
  m.height(1);
  m.width(2);
  sensor_msgs::msg::dds_::PointField_ x;
  x.name("x");
  x.offset(0);
  x.datatype(7);
  x.count(1);
  m.fields().push_back(x);
  m.point_step(4);
  m.row_step(8);
  m.data({1, 2, 3, 4, 5, 6, 7, 8});
  m.is_dense(true);
  std::vector<std::uint8_t> b;
  ASSERT_TRUE((roadwork::dds::encode_cdr<sensor_msgs::msg::dds_::PointCloud2_PubSubType>(m, &b)));
  const std::vector<std::uint8_t> head = {0x00, 0x01, 0x00, 0x00,  // CDR_LE encapsulation
                                          3, 0, 0, 0, 4, 0, 0, 0,  // stamp.sec, stamp.nanosec
                                          6, 0, 0, 0, 'l', 'i', 'd', 'a', 'r', 0};  // frame_id with its NUL
  ASSERT_GE(b.size(), head.size());
  EXPECT_EQ(std::vector<std::uint8_t>(b.begin(), b.begin() + static_cast<long>(head.size())), head);
  sensor_msgs::msg::dds_::PointCloud2_ back;
  std::string why;
  ASSERT_TRUE((roadwork::dds::decode_cdr<sensor_msgs::msg::dds_::PointCloud2_PubSubType>(b.data(), b.size(), &back, &why)))
      << why;
  EXPECT_EQ(back.fields()[0].name(), "x");
  EXPECT_EQ(back.data(), m.data());
  EXPECT_TRUE(back.is_dense());
  // Cut short anywhere: refused, never a crash.
  for (size_t n = 0; n < b.size(); ++n)
    EXPECT_FALSE((roadwork::dds::decode_cdr<sensor_msgs::msg::dds_::PointCloud2_PubSubType>(b.data(), n, &back, &why)))
        << n;
}

}  // namespace

#include "image_direct.h"

namespace {

// dds.image_out writes the SDK image straight into the payload: the bytes must be those of the
// generated sensor_msgs Image_ type, which any ROS 2 reader uses.
TEST(Ros2Cdr, AnImageWrittenStraightFromTheSdkHasTheGeneratedTypesBytes) {
  for (const std::string frame : {"camera", "cam", ""}) {
    roadwork::Image im;
    im.width = 5;
    im.height = 3;
    im.encoding = frame.size() % 2 ? "rgb8" : "bgr8";
    im.step = 15;
    im.frame_id = frame;
    im.data.resize(45);
    for (size_t i = 0; i < im.data.size(); ++i) im.data[i] = static_cast<std::uint8_t>(i * 7);
    std::vector<std::uint8_t> direct, generated;
    ASSERT_TRUE((roadwork::dds::encode_cdr<roadwork::dds::ImageDirectPubSubType>(
        roadwork::dds::DirectImage{&im, 1234567890123LL}, &direct)));
    ASSERT_TRUE((roadwork::dds::encode_cdr<sensor_msgs::msg::dds_::Image_PubSubType>(
        roadwork::dds::to_ros(im, 1234567890123LL), &generated)));
    EXPECT_EQ(direct, generated) << "frame_id '" << frame << "'";
  }
}

}  // namespace

namespace {

TEST(Ros2Convert, TrackedObjectsGoThereAndBackAndAHullBecomesAPolygonStamped) {
  roadwork::TrackedObjects t;
  t.threshold = 3;
  t.speed = 13.9;
  t.vehicle_pose = roadwork::Pose2{100.0, -2.0, 0.1};
  roadwork::TrackedObject o;
  o.lidar_id = 12;
  o.class_id = 2;
  o.detections = 4;
  o.confirmed = true;
  o.contour_world = {roadwork::Vec2(101.5, -3.25), roadwork::Vec2(101.75, -3.5)};
  o.first_seen = 1000;
  o.last_seen = 2000;
  t.objects.push_back(o);
  roadwork::TrackedObjects back;
  roadwork::Timestamp stamp = 0;
  std::string why;
  ASSERT_TRUE(roadwork::dds::from_ros(roadwork::dds::to_ros(t, 3000), &back, &stamp, &why)) << why;
  EXPECT_EQ(stamp, 3000);
  EXPECT_EQ(back.threshold, 3);
  ASSERT_EQ(back.objects.size(), 1u);
  EXPECT_EQ(back.objects[0].contour_world, o.contour_world);
  EXPECT_TRUE(back.objects[0].confirmed);
  EXPECT_EQ(back.objects[0].last_seen, 2000);

  roadwork::Roadwork site;
  site.hull_world = {roadwork::Vec2(0, 0), roadwork::Vec2(25.5, 0), roadwork::Vec2(25.5, -3.25)};
  const auto poly = roadwork::dds::hull_polygon(site, 7000000000LL, "map");
  EXPECT_EQ(poly.header().frame_id(), "map");
  EXPECT_EQ(poly.header().stamp().sec(), 7);
  ASSERT_EQ(poly.polygon().points().size(), 3u);
  EXPECT_FLOAT_EQ(poly.polygon().points()[2].y(), -3.25f);
}

}  // namespace

#include <cstring>
#include <limits>

#include "point_cloud_convert.h"

namespace {

// POINT_CLOUD goes out in the SDK's own layout and comes back equal through CDR.
TEST(Ros2PointCloud, TheSdkLayoutGoesThereAndBackThroughCdr) {
  roadwork::PointCloud c;
  for (int i = 0; i < 5; ++i) {
    roadwork::CloudPoint q;
    q.x = 1.5f * i;
    q.y = -0.25f * i;
    q.z = 0.1f + i;
    q.intensity = 0.5f;
    q.ring = static_cast<std::uint16_t>(i * 3);
    q.time = 0.01f * i;
    c.points.push_back(q);
  }
  const auto m = roadwork::dds::to_ros(c, roadwork::from_seconds(12.5), "base_link");
  EXPECT_EQ(m.point_step(), 24u);
  EXPECT_EQ(m.width(), 5u);
  ASSERT_EQ(m.fields().size(), 6u);
  EXPECT_EQ(m.fields()[4].name(), "ring");
  EXPECT_EQ(m.fields()[4].offset(), 16u);
  EXPECT_EQ(m.fields()[4].datatype(), 4);  // UINT16
  std::vector<std::uint8_t> b;
  ASSERT_TRUE((roadwork::dds::encode_cdr<sensor_msgs::msg::dds_::PointCloud2_PubSubType>(m, &b)));
  sensor_msgs::msg::dds_::PointCloud2_ wire;
  std::string why;
  ASSERT_TRUE((roadwork::dds::decode_cdr<sensor_msgs::msg::dds_::PointCloud2_PubSubType>(b.data(), b.size(), &wire, &why)));
  roadwork::PointCloud back;
  roadwork::Timestamp t = 0;
  ASSERT_TRUE(roadwork::dds::from_ros(wire, &back, &t, &why)) << why;
  EXPECT_EQ(t, roadwork::from_seconds(12.5));
  EXPECT_EQ(back.frame_id, "base_link");
  EXPECT_EQ(back.rings, 13);
  ASSERT_EQ(back.points.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_FLOAT_EQ(back.points[i].x, c.points[i].x);
    EXPECT_FLOAT_EQ(back.points[i].z, c.points[i].z);
    EXPECT_EQ(back.points[i].ring, c.points[i].ring);
    EXPECT_FLOAT_EQ(back.points[i].time, c.points[i].time);
  }
}

// A driver's own layout (x, y, z, a gap, intensity, integer nanosecond offsets t, a channel
// number, 32-byte points), with a NaN return, is read by field name; bad layouts are refused.
TEST(Ros2PointCloud, ForeignLayoutsAreReadByNameAndBadOnesRefused) {
  sensor_msgs::msg::dds_::PointCloud2_ m;
  auto f = [](const char* name, std::uint32_t offset, std::uint8_t type) {
    sensor_msgs::msg::dds_::PointField_ x;
    x.name(name);
    x.offset(offset);
    x.datatype(type);
    x.count(1);
    return x;
  };
  m.fields({f("x", 0, 7), f("y", 4, 7), f("z", 8, 7), f("intensity", 16, 7), f("t", 20, 6), f("ring", 24, 2)});
  m.height(1);
  m.width(3);
  m.point_step(32);
  m.row_step(96);
  m.data(std::vector<std::uint8_t>(96, 0));
  auto put = [&](int i, std::uint32_t off, auto v) { std::memcpy(m.data().data() + 32 * i + off, &v, sizeof v); };
  for (int i = 0; i < 3; ++i) {
    put(i, 0, 10.0f + i);
    put(i, 4, -1.0f);
    put(i, 8, i == 1 ? std::numeric_limits<float>::quiet_NaN() : 0.5f);
    put(i, 16, 200.0f);
    put(i, 20, static_cast<std::uint32_t>(5'000'000 * i));  // 5 ms apart
    put(i, 24, static_cast<std::uint8_t>(40 + i));
  }
  roadwork::PointCloud c;
  roadwork::Timestamp t = 0;
  std::string why;
  std::size_t dropped = 0;
  ASSERT_TRUE(roadwork::dds::from_ros(m, &c, &t, &why, &dropped)) << why;
  EXPECT_EQ(dropped, 1u);
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_FLOAT_EQ(c.points[1].x, 12.0f);
  EXPECT_FLOAT_EQ(c.points[1].intensity, 200.0f);
  EXPECT_EQ(c.points[1].ring, 42);
  EXPECT_NEAR(c.points[1].time, 0.010, 1e-6);
  EXPECT_EQ(c.rings, 43);

  auto refused = [&](sensor_msgs::msg::dds_::PointCloud2_ bad, const char* expect) {
    EXPECT_FALSE(roadwork::dds::from_ros(bad, &c, &t, &why));
    EXPECT_NE(why.find(expect), std::string::npos) << why;
  };
  auto short_data = m;
  short_data.data().resize(95);
  refused(short_data, "data holds 95 bytes");
  auto no_z = m;
  no_z.fields().erase(no_z.fields().begin() + 2);
  refused(no_z, "x, y and z");
  auto outside = m;
  outside.fields()[3].offset(30);  // a FLOAT32 at 30 runs past the 32-byte point
  refused(outside, "does not fit");
  auto big = m;
  big.is_bigendian(true);
  refused(big, "big-endian");
  auto rows = m;
  rows.row_step(64);  // three 32-byte points do not fit a 64-byte row
  refused(rows, "cannot hold");
}

}  // namespace
