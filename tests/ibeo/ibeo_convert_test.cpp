// ibeo_convert: NTP <-> nanoseconds exactly, object lists <-> LIDAR_OBJECTS field by field, what the
// 0x2280 wire narrows, non-finite values refused with the field named, and LUX scans moved into the
// vehicle frame by a mount whose rotation is checked against hand-computed points.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "ibeo_convert.h"
#include "ibeo_test_support.h"

namespace {

namespace ibeo = roadwork::ibeo;
using roadwork::LidarObject;
using roadwork::LidarObjects;
using roadwork::Vec2;

constexpr double kPi = 3.14159265358979323846;

TEST(IbeoTime, NanosecondsSurviveNtpExactlyAcrossItsRange) {
  std::mt19937_64 rng(5);
  // 1900 to 2036, as unix ns, plus the edges of seconds where rounding could carry.
  std::uniform_int_distribution<std::int64_t> any(-2208988800LL * 1000000000LL, 2085978495LL * 1000000000LL);
  std::vector<std::int64_t> cases = {0, 1, 999999999, 1000000000, -1, -999999999, ibeotest::kStartNs,
                                     ibeotest::kStartNs + 999999999, 1704067199999999999LL};
  for (int i = 0; i < 200000; ++i) cases.push_back(any(rng));
  for (std::int64_t ns : cases) ASSERT_EQ(ibeo::unix_ns_of(ibeo::ntp_of_unix_ns(ns)), ns) << ns;
}

TEST(IbeoTime, KnownDatesAndRoundingToTheNearestNanosecond) {
  ibeo::NtpTime t;
  t.raw = (std::uint64_t(ibeo::kNtpUnixEpochOffset + 1704067200u) << 32) | 0x40000000u;  // + 0.25 s
  EXPECT_EQ(ibeo::unix_ns_of(t), ibeotest::kStartNs);
  EXPECT_EQ(ibeo::ntp_of_unix_ns(ibeotest::kStartNs).raw, t.raw);
  // One NTP step is 0.2328 ns: 2 steps = 0.466 ns round to 0, 3 steps = 0.698 ns to 1 ns.
  t.raw = (std::uint64_t(ibeo::kNtpUnixEpochOffset) << 32) | 2u;
  EXPECT_EQ(ibeo::unix_ns_of(t), 0);
  t.raw = (std::uint64_t(ibeo::kNtpUnixEpochOffset) << 32) | 3u;
  EXPECT_EQ(ibeo::unix_ns_of(t), 1);
  // The last fraction of a second rounds up into the next one.
  t.raw = (std::uint64_t(ibeo::kNtpUnixEpochOffset) << 32) | 0xFFFFFFFFu;
  EXPECT_EQ(ibeo::unix_ns_of(t), 1000000000);
  // Outside NTP's era the value clamps instead of wrapping.
  EXPECT_EQ(ibeo::ntp_of_unix_ns(-2208988801LL * 1000000000LL).raw, 0u);
  EXPECT_EQ(ibeo::ntp_of_unix_ns(std::numeric_limits<std::int64_t>::max()).raw, ~std::uint64_t{0});
}

LidarObjects three_objects() {
  LidarObjects in;
  for (int i = 0; i < 3; ++i) {
    LidarObject o;
    o.id = 7 + std::uint32_t(i);
    o.age = 40 + std::uint32_t(i);
    o.classification = std::uint16_t(i + 1);
    o.flags = 0x40;
    o.reference = Vec2(12.5 + i, -3.25);
    o.size = Vec2(1.5, 0.75);
    o.yaw = 0.5 - i;
    o.velocity = Vec2(-1.25, 0.25 * i);
    for (int p = 0; p <= i; ++p) o.contour.push_back(Vec2(12.0 + i + 0.5 * p, -3.5 + 0.25 * p));
    in.objects.push_back(o);
  }
  return in;
}

TEST(IbeoObjectsConvert, LidarObjectsSurviveThe2280WireWithinFloatPrecision) {
  const LidarObjects in = three_objects();
  ibeo::ObjectList list;
  std::string why;
  ASSERT_TRUE(ibeo::to_object_list(in, ibeo::ntp_of_unix_ns(ibeotest::kStartNs), &list, &why)) << why;
  const auto payload = ibeo::encode_objects_ecu_et(list);
  auto back = ibeo::decode_objects_ecu_et(payload.data(), payload.size());
  ASSERT_TRUE(back.ok()) << back.error.what;
  EXPECT_EQ(ibeo::unix_ns_of(back.value->scan_start), ibeotest::kStartNs);
  LidarObjects out;
  ASSERT_TRUE(ibeo::to_lidar_objects(*back.value, &out, &why)) << why;
  ASSERT_EQ(out.objects.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const LidarObject &a = in.objects[i], &b = out.objects[i];
    EXPECT_EQ(b.id, a.id);
    EXPECT_EQ(b.age, a.age);
    EXPECT_EQ(b.classification, a.classification);
    EXPECT_EQ(b.flags, a.flags);
    EXPECT_NEAR((b.reference - a.reference).norm(), 0, 1e-6);
    EXPECT_NEAR((b.size - a.size).norm(), 0, 1e-6);
    EXPECT_NEAR(b.yaw, a.yaw, 1e-6);
    EXPECT_NEAR((b.velocity - a.velocity).norm(), 0, 1e-6);
    ASSERT_EQ(b.contour.size(), a.contour.size());
    for (size_t p = 0; p < a.contour.size(); ++p) EXPECT_NEAR((b.contour[p] - a.contour[p]).norm(), 0, 1e-6);
  }
}

TEST(IbeoObjectsConvert, TheBoxCentreIsTheSdkReferencePoint) {
  ibeo::ObjectList list = ibeotest::object_list(5, 1);
  list.objects[0].reference = {99.0, 99.0};  // a corner, say: the SDK has no place for it
  LidarObjects out;
  std::string why;
  ASSERT_TRUE(ibeo::to_lidar_objects(list, &out, &why)) << why;
  EXPECT_DOUBLE_EQ(out.objects[0].reference.x(), 10.25);
  EXPECT_DOUBLE_EQ(out.objects[0].reference.y(), 1.5);
}

TEST(IbeoObjectsConvert, WhatTheWireCannotHoldIsCounted) {
  LidarObjects in = three_objects();
  in.objects[0].id = 70000;
  in.objects[1].classification = 300;
  in.objects[2].contour.assign(300, Vec2(5, 5));
  ibeo::ObjectList list;
  ibeo::WireLoss loss;
  std::string why;
  ASSERT_TRUE(ibeo::to_object_list(in, {}, &list, &why, &loss)) << why;
  EXPECT_EQ(loss.wide_ids, 1u);
  EXPECT_EQ(loss.wide_classes, 1u);
  EXPECT_EQ(loss.cut_contours, 1u);
  const auto payload = ibeo::encode_objects_ecu_et(list);
  auto back = ibeo::decode_objects_ecu_et(payload.data(), payload.size());
  ASSERT_TRUE(back.ok()) << back.error.what;
  EXPECT_EQ(back.value->objects[0].id, 70000u & 0xFFFFu);
  EXPECT_EQ(back.value->objects[2].contour.size(), 255u);
}

TEST(IbeoObjectsConvert, NonFiniteValuesAreRefusedNamingObjectAndField) {
  const double bad[] = {std::nan(""), std::numeric_limits<double>::infinity(), 1e300};
  for (double v : bad) {
    LidarObjects in = three_objects();
    in.objects[2].contour[1] = Vec2(1.0, v);
    ibeo::ObjectList list;
    std::string why;
    EXPECT_FALSE(ibeo::to_object_list(in, {}, &list, &why));
    EXPECT_NE(why.find("object 2 (id 9): contour point 1 y"), std::string::npos) << why;
    in = three_objects();
    in.objects[1].velocity = Vec2(v, 0);
    EXPECT_FALSE(ibeo::to_object_list(in, {}, &list, &why));
    EXPECT_NE(why.find("object 1 (id 8): velocity x"), std::string::npos) << why;
  }
  ibeo::ObjectList list = ibeotest::object_list(1, 2);
  list.objects[1].yaw = std::nan("");
  LidarObjects out;
  std::string why;
  EXPECT_FALSE(ibeo::to_lidar_objects(list, &out, &why));
  EXPECT_NE(why.find("object 1 (id 2): box yaw is not finite"), std::string::npos) << why;
  list = ibeotest::object_list(1, 2);
  list.objects[0].contour[1].x = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(ibeo::to_lidar_objects(list, &out, &why));
  EXPECT_NE(why.find("object 0 (id 1): contour point 1 is not finite"), std::string::npos) << why;
}

// One point straight ahead on layer 1 (elevation -0.4 deg) at 10 m, one 90 deg to the left on
// layer 2 (+0.4 deg) at 5 m.
ibeo::Scan two_point_scan() {
  using ibeotest::LuxPoint;
  const auto payload = ibeotest::scan_payload({LuxPoint{1, 0, 0, 1000, 100}, LuxPoint{2, 0x04, 90 * 32, 500, 300}},
                                              ibeotest::kStartNs, ibeotest::kStartNs + 40000000, 90 * 32, -90 * 32);
  auto scan = ibeo::decode_scan_lux(payload.data(), payload.size());
  EXPECT_TRUE(scan.ok()) << scan.error.what;
  return scan.ok() ? *scan.value : ibeo::Scan{};
}

TEST(IbeoScanConvert, TheMountMovesPointsIntoTheVehicleFrame) {
  const ibeo::Scan scan = two_point_scan();
  ASSERT_EQ(scan.points.size(), 2u);
  const double e1 = -0.4 * kPi / 180, e2 = 0.4 * kPi / 180;
  struct Case {
    ibeo::Mount mount;
    double ahead[3], left[3];  // where the two points must land
  };
  const double c10 = std::cos(10 * kPi / 180), s10 = std::sin(10 * kPi / 180);
  const Case cases[] = {
      // No rotation: the position is added.
      {{3.5, -0.5, 0.4, 0, 0, 0},
       {3.5 + 10 * std::cos(e1), -0.5, 0.4 + 10 * std::sin(e1)},
       {3.5, -0.5 + 5 * std::cos(e2), 0.4 + 5 * std::sin(e2)}},
      // Yaw 90 deg left: ahead of the sensor is left of the car, the sensor's left is behind.
      {{0, 0, 0, kPi / 2, 0, 0}, {0, 10 * std::cos(e1), 10 * std::sin(e1)}, {-5 * std::cos(e2), 0, 5 * std::sin(e2)}},
      // Pitch 10 deg down: the ahead point drops; the left one lies near the pitch axis and only
      // its small height (the layer's elevation) swings forward.
      {{0, 0, 0, 0, 10 * kPi / 180, 0},
       {10 * std::cos(e1) * c10 + 10 * std::sin(e1) * s10, 0, -10 * std::cos(e1) * s10 + 10 * std::sin(e1) * c10},
       {5 * std::sin(e2) * s10, 5 * std::cos(e2), 5 * std::sin(e2) * c10}},
      // Roll 10 deg, right side down: the left point rises; the ahead one lies near the roll axis
      // and only its small height swings sideways.
      {{0, 0, 0, 0, 0, 10 * kPi / 180},
       {10 * std::cos(e1), -10 * std::sin(e1) * s10, 10 * std::sin(e1) * c10},
       {0, 5 * std::cos(e2) * c10 - 5 * std::sin(e2) * s10, 5 * std::cos(e2) * s10 + 5 * std::sin(e2) * c10}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.mount.yaw + 10 * c.mount.pitch + 100 * c.mount.roll);
    ibeo::CloudOptions options;
    options.mount = c.mount;
    roadwork::PointCloud cloud;
    std::string why;
    ASSERT_TRUE(ibeo::to_point_cloud(scan, options, &cloud, &why)) << why;
    ASSERT_EQ(cloud.points.size(), 2u);
    const auto& a = cloud.points[0];
    const auto& b = cloud.points[1];
    EXPECT_NEAR(a.x, c.ahead[0], 1e-5);
    EXPECT_NEAR(a.y, c.ahead[1], 1e-5);
    EXPECT_NEAR(a.z, c.ahead[2], 1e-5);
    EXPECT_NEAR(b.x, c.left[0], 1e-5);
    EXPECT_NEAR(b.y, c.left[1], 1e-5);
    EXPECT_NEAR(b.z, c.left[2], 1e-5);
  }
}

TEST(IbeoScanConvert, RingIntensityTimeAndDroppedFlags) {
  const ibeo::Scan scan = two_point_scan();
  roadwork::PointCloud cloud;
  std::string why;
  ASSERT_TRUE(ibeo::to_point_cloud(scan, {}, &cloud, &why)) << why;
  EXPECT_EQ(cloud.rings, 4);
  EXPECT_EQ(cloud.scan_number, 4711u);
  ASSERT_EQ(cloud.points.size(), 2u);
  EXPECT_EQ(cloud.points[0].ring, 1);
  EXPECT_EQ(cloud.points[1].ring, 2);
  EXPECT_NEAR(cloud.points[0].intensity, 1.0 / ibeo::kFullEchoWidth, 1e-6);
  EXPECT_NEAR(cloud.points[1].intensity, 1.0, 1e-6);  // 3 m: clamped
  // The sweep runs from +90 to -90 deg in 40 ms: 0 deg is half way, +90 deg its start.
  EXPECT_NEAR(cloud.points[0].time, 0.020, 1e-6);
  EXPECT_NEAR(cloud.points[1].time, 0.0, 1e-6);
  ibeo::CloudOptions ground_out;
  ground_out.drop_flags = 0x04;
  ASSERT_TRUE(ibeo::to_point_cloud(scan, ground_out, &cloud, &why)) << why;
  ASSERT_EQ(cloud.points.size(), 1u);
  EXPECT_EQ(cloud.points[0].ring, 1);
}

TEST(IbeoScanConvert, TheScanHeadersMountAndANonFiniteMount) {
  using ibeotest::LuxPoint;
  ibeotest::LuxMountTicks m;
  m.yaw = 90 * 32;
  m.x_cm = 150;
  m.z_cm = 40;
  const auto payload = ibeotest::scan_payload({LuxPoint{1, 0, 0, 1000, 100}}, ibeotest::kStartNs,
                                              ibeotest::kStartNs + 40000000, 0, 0, m);
  auto scan = ibeo::decode_scan_lux(payload.data(), payload.size());
  ASSERT_TRUE(scan.ok()) << scan.error.what;
  ibeo::CloudOptions options;
  options.mount = ibeo::mount_of(*scan.value);
  EXPECT_NEAR(options.mount.yaw, kPi / 2, 1e-12);
  roadwork::PointCloud cloud;
  std::string why;
  ASSERT_TRUE(ibeo::to_point_cloud(*scan.value, options, &cloud, &why)) << why;
  const double e1 = -0.4 * kPi / 180;
  EXPECT_NEAR(cloud.points[0].x, 1.5, 1e-5);
  EXPECT_NEAR(cloud.points[0].y, 10 * std::cos(e1), 1e-5);
  EXPECT_NEAR(cloud.points[0].z, 0.4 + 10 * std::sin(e1), 1e-5);
  EXPECT_NEAR(cloud.points[0].time, 0.0, 1e-9);  // start and end angle equal: no sweep
  options.mount.roll = std::nan("");
  EXPECT_FALSE(ibeo::to_point_cloud(*scan.value, options, &cloud, &why));
  EXPECT_NE(why.find("mount"), std::string::npos) << why;
}

}  // namespace
