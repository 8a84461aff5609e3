// Ibeo protocol: test vectors are built by hand from the field tables (FORMAT.md), writing each
// field at its documented offset into a block pre-filled with a filler byte, so that a decoder
// reading a wrong offset sees the filler instead of the value. The project's encoder is only used
// for its own round trip.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "ibeo_protocol.h"
#include "idc_file.h"

namespace roadwork::ibeo {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

constexpr std::uint8_t kFiller = 0x41;  // as a BE float 12.08, as an LE int16 167.05 m
constexpr double kPi = 3.14159265358979323846;

// ---- hand byte builder ----

void set_be(Bytes& b, std::size_t at, std::uint64_t v, std::size_t width) {
  ASSERT_LE(at + width, b.size());
  for (std::size_t i = 0; i < width; ++i) b[at + i] = std::uint8_t(v >> (8 * (width - 1 - i)));
}
void set_le(Bytes& b, std::size_t at, std::uint64_t v, std::size_t width) {
  ASSERT_LE(at + width, b.size());
  for (std::size_t i = 0; i < width; ++i) b[at + i] = std::uint8_t(v >> (8 * i));
}
std::uint32_t float_bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}
void set_be_float(Bytes& b, std::size_t at, float f) { set_be(b, at, float_bits(f), 4); }
void set_le_i16(Bytes& b, std::size_t at, int v) { set_le(b, at, std::uint16_t(std::int16_t(v)), 2); }
void append(Bytes& to, const Bytes& from) { to.insert(to.end(), from.begin(), from.end()); }

Bytes hand_header(std::uint32_t previous, std::uint32_t payload_size, std::uint8_t device, std::uint16_t type,
                  std::uint64_t ntp) {
  Bytes h(24, 0);
  set_be(h, 0, 0xAFFEC0C2u, 4);
  set_be(h, 4, previous, 4);
  set_be(h, 8, payload_size, 4);
  h[12] = 0;
  h[13] = device;
  set_be(h, 14, type, 2);
  set_be(h, 16, ntp, 8);
  return h;
}

Bytes hand_message(std::uint16_t type, const Bytes& payload, std::uint64_t ntp = 0, std::uint32_t previous = 0) {
  Bytes m = hand_header(previous, std::uint32_t(payload.size()), 1, type, ntp);
  append(m, payload);
  return m;
}

// ---- 0x2280 / 0x2225 (big-endian, floats in metres) ----

struct FloatObject {
  std::uint16_t id;
  std::uint16_t flags;
  std::uint32_t age;
  std::uint8_t cls;
  float ref_x, ref_y;
  float cx, cy, length, width, yaw;
  float vx, vy;
  std::vector<std::pair<float, float>> contour;
};

const std::vector<FloatObject>& three_float_objects() {
  static const std::vector<FloatObject> objects = {
      {0x0102, 0x0140, 70000, 5, 11.5f, -2.25f, 12.0f, -2.0f, 4.5f, 1.75f, 0.125f, 13.5f, 0.5f, {{10.0f, -1.0f}}},
      {0x0203, 0x0080, 3, 3, -4.0f, 6.5f, -4.25f, 6.75f, 0.5f, 0.5f, -1.5f, 0.0f, 1.25f,
       {{-4.5f, 6.5f}, {-4.0f, 6.5f}, {-4.0f, 7.0f}, {-4.5f, 7.0f}, {-4.75f, 6.75f}}},
      {0x7FFE, 0x0100, 1, 6, 30.0f, 8.0f, 31.0f, 8.5f, 12.0f, 2.5f, 3.0f, -8.0f, -0.25f, {{25.0f, 7.5f}, {25.0f, 9.5f}}},
  };
  return objects;
}

Bytes hand_ecu_et_object(const FloatObject& o) {
  Bytes b(168 + 8 * o.contour.size(), kFiller);
  set_be(b, 0, o.id, 2);
  set_be(b, 2, o.flags, 2);
  set_be(b, 4, o.age, 4);
  b[18] = o.cls;
  set_be_float(b, 40, o.cx);
  set_be_float(b, 44, o.cy);
  set_be_float(b, 56, o.length);
  set_be_float(b, 60, o.width);
  set_be_float(b, 72, o.yaw);
  set_be_float(b, 96, o.vx);
  set_be_float(b, 100, o.vy);
  b[130] = std::uint8_t(o.contour.size());
  set_be_float(b, 134, o.ref_x);
  set_be_float(b, 138, o.ref_y);
  for (std::size_t i = 0; i < o.contour.size(); ++i) {
    set_be_float(b, 168 + 8 * i, o.contour[i].first);
    set_be_float(b, 172 + 8 * i, o.contour[i].second);
  }
  return b;
}

Bytes hand_ecu_object(const FloatObject& o) {
  Bytes b(132 + 8 * o.contour.size(), kFiller);
  set_be(b, 0, o.id, 2);
  set_be(b, 2, o.flags, 2);
  set_be(b, 4, o.age, 4);
  b[18] = o.cls;
  set_be_float(b, 40, o.cx);
  set_be_float(b, 44, o.cy);
  set_be_float(b, 56, o.length);
  set_be_float(b, 60, o.width);
  set_be_float(b, 72, o.yaw);
  set_be_float(b, 96, o.vx);
  set_be_float(b, 100, o.vy);
  b[130] = std::uint8_t(o.contour.size());
  b[131] = 0;
  for (std::size_t i = 0; i < o.contour.size(); ++i) {
    set_be_float(b, 132 + 8 * i, o.contour[i].first);
    set_be_float(b, 136 + 8 * i, o.contour[i].second);
  }
  return b;
}

constexpr std::uint64_t kListTime = 0xBC17C20080000000ull;  // 2000-01-01 00:00:00.5 UTC

Bytes hand_float_list(bool extended, const std::vector<FloatObject>& objects) {
  Bytes b(10, 0);
  set_be(b, 0, kListTime, 8);
  set_be(b, 8, objects.size(), 2);
  for (const FloatObject& o : objects) append(b, extended ? hand_ecu_et_object(o) : hand_ecu_object(o));
  return b;
}

void expect_float_objects(const ObjectList& list, bool has_reference) {
  const auto& want = three_float_objects();
  ASSERT_EQ(list.objects.size(), want.size());
  EXPECT_EQ(list.scan_start.raw, kListTime);
  for (std::size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE("object " + std::to_string(i));
    const Object& o = list.objects[i];
    const FloatObject& w = want[i];
    EXPECT_EQ(o.id, w.id);
    EXPECT_EQ(o.flags, w.flags);
    EXPECT_EQ(o.age, w.age);
    EXPECT_EQ(o.classification, w.cls);
    EXPECT_DOUBLE_EQ(o.box_center.x, w.cx);
    EXPECT_DOUBLE_EQ(o.box_center.y, w.cy);
    EXPECT_DOUBLE_EQ(o.box_size.x, w.length);
    EXPECT_DOUBLE_EQ(o.box_size.y, w.width);
    EXPECT_DOUBLE_EQ(o.yaw, w.yaw);
    EXPECT_DOUBLE_EQ(o.velocity.x, w.vx);
    EXPECT_DOUBLE_EQ(o.velocity.y, w.vy);
    EXPECT_DOUBLE_EQ(o.reference.x, has_reference ? w.ref_x : w.cx);
    EXPECT_DOUBLE_EQ(o.reference.y, has_reference ? w.ref_y : w.cy);
    ASSERT_EQ(o.contour.size(), w.contour.size());
    for (std::size_t p = 0; p < w.contour.size(); ++p) {
      EXPECT_DOUBLE_EQ(o.contour[p].x, w.contour[p].first) << "point " << p;
      EXPECT_DOUBLE_EQ(o.contour[p].y, w.contour[p].second) << "point " << p;
    }
  }
}

// ---- 0x2221 (little-endian, int16 centimetres) ----

struct LuxObject {
  std::uint16_t id, age, cls;
  int ref_x, ref_y, cx, cy;
  unsigned length, width;
  int yaw_centideg, vx, vy;
  std::vector<std::pair<int, int>> contour;
};

const std::vector<LuxObject>& three_lux_objects() {
  static const std::vector<LuxObject> objects = {
      {0x0102, 12, 5, 1150, -225, 1200, -200, 450, 175, 9000, 1350, 50, {{1000, -100}}},
      {7, 300, 3, -400, 650, -425, 675, 50, 50, -4500, 0, 125,
       {{-450, 650}, {-400, 650}, {-400, 700}, {-450, 700}, {-475, 675}}},
      {32000, 1, 6, 3000, 800, 3100, 850, 1200, 250, 18000, -800, -25, {{2500, 750}, {2500, 950}}},
  };
  return objects;
}

Bytes hand_lux_object(const LuxObject& o) {
  Bytes b(58 + 4 * o.contour.size(), kFiller);
  set_le(b, 0, o.id, 2);
  set_le(b, 2, o.age, 2);
  set_le_i16(b, 8, o.ref_x);
  set_le_i16(b, 10, o.ref_y);
  set_le_i16(b, 28, o.cx);
  set_le_i16(b, 30, o.cy);
  set_le(b, 32, o.length, 2);
  set_le(b, 34, o.width, 2);
  set_le_i16(b, 36, o.yaw_centideg);
  set_le_i16(b, 38, o.vx);
  set_le_i16(b, 40, o.vy);
  set_le(b, 50, o.cls, 2);
  set_le(b, 56, o.contour.size(), 2);
  for (std::size_t i = 0; i < o.contour.size(); ++i) {
    set_le_i16(b, 58 + 4 * i, o.contour[i].first);
    set_le_i16(b, 60 + 4 * i, o.contour[i].second);
  }
  return b;
}

Bytes hand_lux_list(const std::vector<LuxObject>& objects) {
  Bytes b(10, 0);
  set_le(b, 0, kListTime, 8);
  set_le(b, 8, objects.size(), 2);
  for (const LuxObject& o : objects) append(b, hand_lux_object(o));
  return b;
}

// ---- 0x2202 (little-endian scan) ----

struct LuxPoint {
  std::uint8_t layer, echo, flags;
  int angle_ticks;
  unsigned distance_cm, echo_width_cm;
};

constexpr std::uint64_t kScanStart = 0xBC17C20000000000ull;
constexpr std::uint64_t kScanEnd = 0xBC17C20019999999ull;  // +0.1 s

Bytes hand_scan(const std::vector<LuxPoint>& points, unsigned ticks_per_rotation = 11520) {
  Bytes b(44 + 10 * points.size(), kFiller);
  set_le(b, 0, 4321, 2);   // scan number
  set_le(b, 2, 0x0007, 2); // scanner status
  set_le(b, 4, 0, 2);      // sync phase offset
  set_le(b, 6, kScanStart, 8);
  set_le(b, 14, kScanEnd, 8);
  set_le(b, 22, ticks_per_rotation, 2);
  set_le_i16(b, 24, 1600);   // start angle 50 deg
  set_le_i16(b, 26, -1920);  // end angle -60 deg
  set_le(b, 28, points.size(), 2);
  set_le_i16(b, 30, 32);     // mounting yaw 1 deg
  set_le_i16(b, 32, -16);    // pitch -0.5 deg
  set_le_i16(b, 34, 0);      // roll
  set_le_i16(b, 36, 150);    // x 1.5 m
  set_le_i16(b, 38, -20);    // y -0.2 m
  set_le_i16(b, 40, 45);     // z 0.45 m
  set_le(b, 42, 0x0400, 2);  // flags: rear mirror side
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t at = 44 + 10 * i;
    b[at] = std::uint8_t((points[i].echo << 4) | points[i].layer);
    b[at + 1] = points[i].flags;
    set_le_i16(b, at + 2, points[i].angle_ticks);
    set_le(b, at + 4, points[i].distance_cm, 2);
    set_le(b, at + 6, points[i].echo_width_cm, 2);
  }
  return b;
}

const std::vector<LuxPoint>& four_points() {
  static const std::vector<LuxPoint> points = {
      {0, 1, 0x04, 0, 1000, 250},      // layer 0, second echo, ground, straight ahead, 10 m
      {3, 0, 0x00, 2880, 2000, 100},   // layer 3, 90 deg left, 20 m
      {1, 2, 0x08, -1440, 500, 30},    // layer 1, third echo, dirt, 45 deg right, 5 m
      {2, 0, 0x01, 5760, 1234, 0},     // layer 2, transparent, straight behind
  };
  return points;
}

// ---- helpers ----

// A copy of the first n bytes on the heap, so that ASan sees any read past n.
Bytes prefix(const Bytes& b, std::size_t n) { return Bytes(b.begin(), b.begin() + std::ptrdiff_t(n)); }

fs::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path dir = fs::temp_directory_path() /
                 ("ibeo_test_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_file(const fs::path& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

std::vector<Message> drain(StreamReader& reader) {
  std::vector<Message> out;
  while (auto m = reader.next()) out.push_back(std::move(*m));
  return out;
}

// ============================== header / NTP ==============================

TEST(IbeoHeader, ParsesTheBigEndianFieldsAtTheirOffsets) {
  const Bytes h = hand_header(0x01020304, 0x00000100, 7, 0x2280, 0xBC17C20080000000ull);
  const Result<Header> r = parse_header(h.data(), h.size());
  ASSERT_TRUE(r.ok()) << r.error.what;
  EXPECT_EQ(r.value->previous_size, 0x01020304u);
  EXPECT_EQ(r.value->payload_size, 256u);
  EXPECT_EQ(r.value->device_id, 7);
  EXPECT_EQ(r.value->data_type, 0x2280);
  EXPECT_EQ(r.value->time.raw, 0xBC17C20080000000ull);
}

TEST(IbeoHeader, EncodeWritesTheSameBytesAsTheFieldTable) {
  Header h;
  h.previous_size = 0x01020304;
  h.payload_size = 256;
  h.device_id = 7;
  h.data_type = 0x2280;
  h.time.raw = 0xBC17C20080000000ull;
  std::uint8_t out[kHeaderSize];
  encode_header(h, out);
  EXPECT_EQ(Bytes(out, out + kHeaderSize), hand_header(0x01020304, 256, 7, 0x2280, 0xBC17C20080000000ull));
}

TEST(IbeoHeader, RejectsAWrongMagicWordAtOffsetZero) {
  Bytes h = hand_header(0, 16, 1, 0x2280, 0);
  h[3] = 0xC3;
  const Result<Header> r = parse_header(h.data(), h.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.offset, 0u);
  EXPECT_NE(r.error.what.find("0xAFFEC0C2"), std::string::npos) << r.error.what;
  EXPECT_NE(r.error.what.find("0xAFFEC0C3"), std::string::npos) << r.error.what;
}

TEST(IbeoHeader, RejectsAPayloadSizeAboveTheLimitAtOffsetEight) {
  const Bytes h = hand_header(0, kMaxPayload + 1, 1, 0x2280, 0);
  const Result<Header> r = parse_header(h.data(), h.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.offset, 8u);
  EXPECT_TRUE(parse_header(hand_header(0, kMaxPayload, 1, 0x2280, 0).data(), 24).ok());
}

TEST(IbeoHeader, RejectsShortInputAtEveryLength) {
  const Bytes h = hand_header(0, 16, 1, 0x2280, 0);
  for (std::size_t n = 0; n < kHeaderSize; ++n) {
    const Bytes p = prefix(h, n);
    EXPECT_FALSE(parse_header(p.data(), p.size()).ok()) << n;
  }
}

TEST(IbeoHeader, NtpTimeOfAKnownDateConvertsToUnixSeconds) {
  NtpTime t;
  t.raw = 0xBC17C20080000000ull;  // 3155673600 s since 1900 + 0.5 = 2000-01-01 00:00:00.5 UTC
  EXPECT_DOUBLE_EQ(t.seconds_since_1900(), 3155673600.5);
  EXPECT_DOUBLE_EQ(t.unix_seconds(), 946684800.5);
  EXPECT_EQ(NtpTime::from_unix(946684800.5).raw, 0xBC17C20080000000ull);
  EXPECT_EQ(NtpTime::from_unix(0.0).raw, std::uint64_t{2208988800u} << 32);
}

TEST(IbeoHeader, NtpFromUnixRoundTripsWithinOneFractionStepAndClamps) {
  for (double s : {1.0, 1234567890.123456, 1700000000.999999999}) {
    EXPECT_NEAR(NtpTime::from_unix(s).unix_seconds(), s, 1e-6) << s;
  }
  EXPECT_EQ(NtpTime::from_unix(-3e9).raw, 0u);
  EXPECT_EQ(NtpTime::from_unix(std::nan("")).raw, 0u);
  EXPECT_EQ(NtpTime::from_unix(1e12).raw, std::numeric_limits<std::uint64_t>::max());
}

TEST(IbeoHeader, NamesTheKnownDataTypes) {
  EXPECT_STREQ(data_type_name(0x2202), "ScanLux");
  EXPECT_STREQ(data_type_name(0x2221), "ObjectsLux");
  EXPECT_STREQ(data_type_name(0x2225), "ObjectsEcu");
  EXPECT_STREQ(data_type_name(0x2280), "ObjectsEcuEt");
  EXPECT_STREQ(data_type_name(0x2805), "unknown");
}

TEST(IbeoHeader, FrameMessagePrependsTheHeader) {
  const Bytes payload = {1, 2, 3, 4, 5};
  NtpTime t;
  t.raw = 42;
  EXPECT_EQ(frame_message(3, 0x2221, t, 99, payload), [&] {
    Bytes m = hand_header(99, 5, 3, 0x2221, 42);
    append(m, payload);
    return m;
  }());
}

// ============================== objects ==============================

TEST(IbeoObjects, ThreeEcuEtObjectsWithDifferentContourCountsKeepTheirOwnPoints) {
  const Bytes payload = hand_float_list(true, three_float_objects());
  const Result<ObjectList> r = decode_objects_ecu_et(payload.data(), payload.size());
  ASSERT_TRUE(r.ok()) << r.error.what << " at " << r.error.offset;
  EXPECT_EQ(r.value->data_type, 0x2280);
  expect_float_objects(*r.value, true);
}

TEST(IbeoObjects, ThreeEcuObjectsWithDifferentContourCountsKeepTheirOwnPoints) {
  const Bytes payload = hand_float_list(false, three_float_objects());
  const Result<ObjectList> r = decode_objects_ecu(payload.data(), payload.size());
  ASSERT_TRUE(r.ok()) << r.error.what << " at " << r.error.offset;
  EXPECT_EQ(r.value->data_type, 0x2225);
  expect_float_objects(*r.value, false);
}

TEST(IbeoObjects, ThreeLuxObjectsConvertCentimetresToMetresAndKeepTheirOwnPoints) {
  const Bytes payload = hand_lux_list(three_lux_objects());
  const Result<ObjectList> r = decode_objects_lux(payload.data(), payload.size());
  ASSERT_TRUE(r.ok()) << r.error.what << " at " << r.error.offset;
  EXPECT_EQ(r.value->data_type, 0x2221);
  EXPECT_EQ(r.value->scan_start.raw, kListTime);
  const auto& want = three_lux_objects();
  ASSERT_EQ(r.value->objects.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE("object " + std::to_string(i));
    const Object& o = r.value->objects[i];
    const LuxObject& w = want[i];
    EXPECT_EQ(o.id, w.id);
    EXPECT_EQ(o.age, w.age);
    EXPECT_EQ(o.classification, w.cls);
    EXPECT_EQ(o.flags, 0);
    EXPECT_DOUBLE_EQ(o.reference.x, w.ref_x / 100.0);
    EXPECT_DOUBLE_EQ(o.reference.y, w.ref_y / 100.0);
    EXPECT_DOUBLE_EQ(o.box_center.x, w.cx / 100.0);
    EXPECT_DOUBLE_EQ(o.box_center.y, w.cy / 100.0);
    EXPECT_DOUBLE_EQ(o.box_size.x, w.length / 100.0);
    EXPECT_DOUBLE_EQ(o.box_size.y, w.width / 100.0);
    EXPECT_NEAR(o.yaw, w.yaw_centideg / 100.0 * kPi / 180.0, 1e-12);
    EXPECT_DOUBLE_EQ(o.velocity.x, w.vx / 100.0);
    EXPECT_DOUBLE_EQ(o.velocity.y, w.vy / 100.0);
    ASSERT_EQ(o.contour.size(), w.contour.size());
    for (std::size_t p = 0; p < w.contour.size(); ++p) {
      EXPECT_DOUBLE_EQ(o.contour[p].x, w.contour[p].first / 100.0) << "point " << p;
      EXPECT_DOUBLE_EQ(o.contour[p].y, w.contour[p].second / 100.0) << "point " << p;
    }
  }
}

TEST(IbeoObjects, SixteenBitIdsReadInTheWireByteOrder) {
  // 0x0102 must read 258, not 513, in both the big-endian and the little-endian types.
  Bytes ecu = hand_float_list(true, {three_float_objects()[0]});
  ASSERT_EQ(ecu[10], 0x01);
  ASSERT_EQ(ecu[11], 0x02);
  EXPECT_EQ(decode_objects_ecu_et(ecu.data(), ecu.size()).value->objects[0].id, 258u);

  Bytes lux = hand_lux_list({three_lux_objects()[0]});
  ASSERT_EQ(lux[10], 0x02);
  ASSERT_EQ(lux[11], 0x01);
  EXPECT_EQ(decode_objects_lux(lux.data(), lux.size()).value->objects[0].id, 258u);
}

TEST(IbeoObjects, LuxListTimeIsLittleEndian) {
  Bytes lux = hand_lux_list({});
  ASSERT_EQ(lux[7], 0xBC);  // most significant byte last
  const auto r = decode_objects_lux(lux.data(), lux.size());
  ASSERT_TRUE(r.ok()) << r.error.what;
  EXPECT_DOUBLE_EQ(r.value->scan_start.unix_seconds(), 946684800.5);
  EXPECT_TRUE(r.value->objects.empty());
}

TEST(IbeoObjects, LuxContourCountAllOnesMeansOnePoint) {
  LuxObject o = three_lux_objects()[0];
  Bytes payload = hand_lux_list({o});
  set_le(payload, 10 + 56, 0xFFFF, 2);
  const auto r = decode_objects_lux(payload.data(), payload.size());
  ASSERT_TRUE(r.ok()) << r.error.what;
  ASSERT_EQ(r.value->objects[0].contour.size(), 1u);
  EXPECT_DOUBLE_EQ(r.value->objects[0].contour[0].x, 10.0);
}

TEST(IbeoObjects, DecodeObjectsDispatchesOnTheDataType) {
  const Bytes et = hand_float_list(true, three_float_objects());
  const Bytes ecu = hand_float_list(false, three_float_objects());
  const Bytes lux = hand_lux_list(three_lux_objects());
  EXPECT_EQ(decode_objects(0x2280, et.data(), et.size()).value->objects.size(), 3u);
  EXPECT_EQ(decode_objects(0x2225, ecu.data(), ecu.size()).value->objects.size(), 3u);
  EXPECT_EQ(decode_objects(0x2221, lux.data(), lux.size()).value->objects.size(), 3u);
}

TEST(IbeoObjects, DecodeObjectsRejectsNonObjectTypes) {
  const Bytes payload = hand_float_list(true, three_float_objects());
  for (std::uint16_t type : {std::uint16_t(0x2202), std::uint16_t(0x1234), std::uint16_t(0)}) {
    const auto r = decode_objects(type, payload.data(), payload.size());
    ASSERT_FALSE(r.ok()) << type;
    EXPECT_NE(r.error.what.find("expected an object data type"), std::string::npos) << r.error.what;
  }
}

TEST(IbeoObjects, TruncatedPayloadFailsAtEveryLength) {
  const Bytes et = hand_float_list(true, three_float_objects());
  const Bytes ecu = hand_float_list(false, three_float_objects());
  const Bytes lux = hand_lux_list(three_lux_objects());
  for (std::size_t n = 0; n < et.size(); ++n) {
    const Bytes p = prefix(et, n);
    const auto r = decode_objects_ecu_et(p.data(), p.size());
    ASSERT_FALSE(r.ok()) << n;
    EXPECT_LE(r.error.offset, n) << r.error.what;
  }
  for (std::size_t n = 0; n < ecu.size(); ++n) {
    const Bytes p = prefix(ecu, n);
    ASSERT_FALSE(decode_objects_ecu(p.data(), p.size()).ok()) << n;
  }
  for (std::size_t n = 0; n < lux.size(); ++n) {
    const Bytes p = prefix(lux, n);
    ASSERT_FALSE(decode_objects_lux(p.data(), p.size()).ok()) << n;
  }
}

TEST(IbeoObjects, TruncationErrorSaysWhatWasExpectedAndWhere) {
  const Bytes et = hand_float_list(true, three_float_objects());
  const std::size_t third = 10 + (168 + 8) + (168 + 5 * 8);  // start of object 2
  const Bytes p = prefix(et, third + 136);                    // cuts its reference point x in half
  const auto r = decode_objects_ecu_et(p.data(), p.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.offset, third + 134);
  EXPECT_NE(r.error.what.find("object 2"), std::string::npos) << r.error.what;
  EXPECT_NE(r.error.what.find("reference point x"), std::string::npos) << r.error.what;
  EXPECT_NE(r.error.what.find("expected 4 bytes"), std::string::npos) << r.error.what;

  // A cut inside the contour points is caught by the contour count check, at the count field.
  const Bytes c = prefix(et, et.size() - 2);
  const auto rc = decode_objects_ecu_et(c.data(), c.size());
  ASSERT_FALSE(rc.ok());
  EXPECT_EQ(rc.error.offset, third + 130);
  EXPECT_NE(rc.error.what.find("object 2: contour point count 2"), std::string::npos) << rc.error.what;

  // Short of even the fixed part of the objects, the count check speaks first.
  const Bytes q = prefix(et, 200);
  const auto s = decode_objects_ecu_et(q.data(), q.size());
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error.offset, 8u);
  EXPECT_NE(s.error.what.find("object count 3"), std::string::npos) << s.error.what;
}

TEST(IbeoObjects, ContourCountBeyondThePayloadIsAnErrorAtTheCountField) {
  Bytes et = hand_float_list(true, three_float_objects());
  const std::size_t second = 10 + 168 + 8;
  et[second + 130] = 255;
  auto r = decode_objects_ecu_et(et.data(), et.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.offset, second + 130);
  EXPECT_NE(r.error.what.find("contour point count 255"), std::string::npos) << r.error.what;

  Bytes lux = hand_lux_list(three_lux_objects());
  set_le(lux, 10 + 56, 0xFFFE, 2);
  r = decode_objects_lux(lux.data(), lux.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.offset, 10u + 56u);
}

TEST(IbeoObjects, ObjectCountBeyondThePayloadIsAnErrorBeforeAllocating) {
  Bytes et = hand_float_list(true, three_float_objects());
  set_be(et, 8, 60000, 2);
  auto r = decode_objects_ecu_et(et.data(), et.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.offset, 8u);
  EXPECT_NE(r.error.what.find("object count 60000"), std::string::npos) << r.error.what;

  Bytes lux = hand_lux_list(three_lux_objects());
  set_le(lux, 8, 4, 2);  // one more than there is
  r = decode_objects_lux(lux.data(), lux.size());
  ASSERT_FALSE(r.ok());
}

TEST(IbeoObjects, BytesAfterTheLastObjectAreAnError) {
  Bytes et = hand_float_list(true, three_float_objects());
  const std::size_t end = et.size();
  et.push_back(0);
  const auto r = decode_objects_ecu_et(et.data(), et.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.offset, end);
}

TEST(IbeoObjects, NonFiniteFloatsInEcuEtObjectsAreAnError) {
  const std::size_t second = 10 + 168 + 8;
  struct Case {
    std::size_t at;
    float value;
    const char* field;
  };
  const Case cases[] = {
      {second + 40, std::numeric_limits<float>::quiet_NaN(), "object box centre x"},
      {second + 72, std::numeric_limits<float>::infinity(), "object box orientation"},
      {second + 100, -std::numeric_limits<float>::infinity(), "absolute velocity y"},
      {second + 134, std::numeric_limits<float>::quiet_NaN(), "reference point x"},
      {second + 168 + 8 * 4 + 4, std::numeric_limits<float>::quiet_NaN(), "contour point y"},
  };
  for (const Case& c : cases) {
    Bytes et = hand_float_list(true, three_float_objects());
    set_be_float(et, c.at, c.value);
    const auto r = decode_objects_ecu_et(et.data(), et.size());
    ASSERT_FALSE(r.ok()) << c.field;
    EXPECT_EQ(r.error.offset, c.at) << r.error.what;
    EXPECT_NE(r.error.what.find(c.field), std::string::npos) << r.error.what;
    EXPECT_NE(r.error.what.find("finite"), std::string::npos) << r.error.what;
  }
}

TEST(IbeoObjects, EncoderRoundTripsEveryCarriedField) {
  ObjectList list;
  list.data_type = 0x2280;
  list.scan_start.raw = kListTime;
  for (const FloatObject& f : three_float_objects()) {
    Object o;
    o.id = f.id;
    o.flags = f.flags;
    o.age = f.age;
    o.classification = f.cls;
    o.reference = {f.ref_x, f.ref_y};
    o.box_center = {f.cx, f.cy};
    o.box_size = {f.length, f.width};
    o.yaw = f.yaw;
    o.velocity = {f.vx, f.vy};
    for (const auto& p : f.contour) o.contour.push_back({p.first, p.second});
    list.objects.push_back(o);
  }
  const Bytes payload = encode_objects_ecu_et(list);
  EXPECT_EQ(payload.size(), 10u + 3u * 168u + 8u * (1 + 5 + 2));
  // A spot check against the field table: object 1's box centre x is a big-endian float at 40.
  const std::size_t second = 10 + 168 + 8;
  EXPECT_EQ((std::uint32_t(payload[second + 40]) << 24) | (std::uint32_t(payload[second + 41]) << 16) |
                (std::uint32_t(payload[second + 42]) << 8) | payload[second + 43],
            float_bits(-4.25f));
  const auto r = decode_objects_ecu_et(payload.data(), payload.size());
  ASSERT_TRUE(r.ok()) << r.error.what;
  expect_float_objects(*r.value, true);
}

TEST(IbeoObjects, EncoderClampsWhatTheWireCannotHold) {
  ObjectList list;
  Object o;
  o.id = 0x12345;
  o.classification = 300;
  o.contour.resize(300);
  list.objects.push_back(o);
  const Bytes payload = encode_objects_ecu_et(list);
  const auto r = decode_objects_ecu_et(payload.data(), payload.size());
  ASSERT_TRUE(r.ok()) << r.error.what;
  EXPECT_EQ(r.value->objects[0].id, 0x2345u);
  EXPECT_EQ(r.value->objects[0].classification, 0);
  EXPECT_EQ(r.value->objects[0].contour.size(), 255u);
}

TEST(IbeoObjects, TallyCountsTypesUnknownsAndDecodeErrors) {
  Counts counts;
  Message good;
  good.header.data_type = 0x2280;
  good.payload = hand_float_list(true, three_float_objects());
  Message bad = good;
  bad.payload.pop_back();
  Message unknown;
  unknown.header.data_type = 0x2805;
  unknown.payload = {1, 2, 3};
  for (const Message* m : {&good, &bad, &unknown, &unknown}) tally(counts, *m);
  EXPECT_EQ(counts.messages_per_type[0x2280], 2u);
  EXPECT_EQ(counts.messages_per_type[0x2805], 2u);
  EXPECT_EQ(counts.skipped_unknown, 2u);
  EXPECT_EQ(counts.decode_errors, 1u);
}

// ============================== scan ==============================

TEST(IbeoScan, UnpacksLayerEchoAndFlagsAndPlacesPointsByLayerElevation) {
  const Bytes payload = hand_scan(four_points());
  const Result<Scan> r = decode_scan_lux(payload.data(), payload.size());
  ASSERT_TRUE(r.ok()) << r.error.what << " at " << r.error.offset;
  const Scan& s = *r.value;
  EXPECT_EQ(s.scan_number, 4321);
  EXPECT_EQ(s.scanner_status, 7);
  EXPECT_EQ(s.start.raw, kScanStart);
  EXPECT_EQ(s.end.raw, kScanEnd);
  EXPECT_NEAR(s.end.unix_seconds() - s.start.unix_seconds(), 0.1, 1e-6);
  EXPECT_EQ(s.angle_ticks_per_rotation, 11520);
  EXPECT_NEAR(s.start_angle, 50.0 * kPi / 180, 1e-12);
  EXPECT_NEAR(s.end_angle, -60.0 * kPi / 180, 1e-12);
  EXPECT_NEAR(s.mounting_yaw, 1.0 * kPi / 180, 1e-12);
  EXPECT_NEAR(s.mounting_pitch, -0.5 * kPi / 180, 1e-12);
  EXPECT_DOUBLE_EQ(s.mounting_x, 1.5);
  EXPECT_DOUBLE_EQ(s.mounting_y, -0.2);
  EXPECT_DOUBLE_EQ(s.mounting_z, 0.45);
  EXPECT_EQ(s.flags, 0x0400);

  const double elevation_deg[4] = {-1.2, -0.4, 0.4, 1.2};  // LUX layers, bottom to top
  const auto& want = four_points();
  ASSERT_EQ(s.points.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE("point " + std::to_string(i));
    const ScanPoint& p = s.points[i];
    EXPECT_EQ(p.layer, want[i].layer);
    EXPECT_EQ(p.echo, want[i].echo);
    EXPECT_EQ(p.flags, want[i].flags);
    const double d = want[i].distance_cm / 100.0;
    const double h = want[i].angle_ticks / 32.0 * kPi / 180;
    const double v = elevation_deg[want[i].layer] * kPi / 180;
    EXPECT_DOUBLE_EQ(p.distance, d);
    EXPECT_NEAR(p.horizontal_angle, h, 1e-12);
    EXPECT_DOUBLE_EQ(p.echo_width, want[i].echo_width_cm / 100.0);
    EXPECT_NEAR(p.x, d * std::cos(v) * std::cos(h), 1e-9);
    EXPECT_NEAR(p.y, d * std::cos(v) * std::sin(h), 1e-9);
    EXPECT_NEAR(p.z, d * std::sin(v), 1e-9);
  }
  // Concrete geometry: the 10 m point straight ahead on the lowest layer is 21 cm below the sensor.
  EXPECT_NEAR(s.points[0].x, 9.9978, 1e-4);
  EXPECT_NEAR(s.points[0].y, 0.0, 1e-12);
  EXPECT_NEAR(s.points[0].z, -0.2094, 1e-4);
  // The 20 m point 90 deg left on the top layer is to the left and above.
  EXPECT_NEAR(s.points[1].x, 0.0, 1e-9);
  EXPECT_NEAR(s.points[1].y, 19.9956, 1e-4);
  EXPECT_NEAR(s.points[1].z, 0.4188, 1e-4);
}

TEST(IbeoScan, TruncatedPayloadFailsAtEveryLength) {
  const Bytes payload = hand_scan(four_points());
  for (std::size_t n = 0; n < payload.size(); ++n) {
    const Bytes p = prefix(payload, n);
    ASSERT_FALSE(decode_scan_lux(p.data(), p.size()).ok()) << n;
  }
}

TEST(IbeoScan, PointCountBeyondThePayloadIsAnErrorAtTheCountField) {
  Bytes payload = hand_scan(four_points());
  set_le(payload, 28, 5, 2);
  const auto r = decode_scan_lux(payload.data(), payload.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.offset, 28u);
  EXPECT_NE(r.error.what.find("point count 5"), std::string::npos) << r.error.what;
}

TEST(IbeoScan, LayerOutsideTheFourLuxLayersIsAnError) {
  Bytes payload = hand_scan(four_points());
  payload[44 + 10 * 2] = 0x24;  // echo 2, layer 4
  const auto r = decode_scan_lux(payload.data(), payload.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.offset, 64u);
  EXPECT_NE(r.error.what.find("point 2"), std::string::npos) << r.error.what;
}

TEST(IbeoScan, ZeroAngleTicksPerRotationIsAnError) {
  const Bytes payload = hand_scan(four_points(), 0);
  const auto r = decode_scan_lux(payload.data(), payload.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.offset, 22u);
}

TEST(IbeoScan, EndBeforeStartIsAnError) {
  Bytes payload = hand_scan(four_points());
  set_le(payload, 14, kScanStart - 1, 8);
  const auto r = decode_scan_lux(payload.data(), payload.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.offset, 14u);
}

// ============================== stream ==============================

Bytes three_message_stream(std::vector<Bytes>* payloads = nullptr) {
  const Bytes p0 = hand_float_list(true, three_float_objects());
  const Bytes p1 = hand_scan(four_points());
  const Bytes p2 = hand_lux_list(three_lux_objects());
  Bytes s = hand_message(0x2280, p0, 1);
  append(s, hand_message(0x2202, p1, 2));
  append(s, hand_message(0x2221, p2, 3));
  if (payloads) *payloads = {p0, p1, p2};
  return s;
}

void expect_three_messages(const std::vector<Message>& got, const std::vector<Bytes>& payloads) {
  ASSERT_EQ(got.size(), 3u);
  const std::uint16_t types[3] = {0x2280, 0x2202, 0x2221};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(got[i].header.data_type, types[i]);
    EXPECT_EQ(got[i].header.time.raw, i + 1);
    EXPECT_EQ(got[i].payload, payloads[i]);
  }
}

TEST(IbeoStream, MessagesSplitAtEveryByteBoundaryComeOutWhole) {
  std::vector<Bytes> payloads;
  const Bytes stream = three_message_stream(&payloads);
  for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
    StreamReader reader;
    reader.feed(stream.data(), cut);
    std::vector<Message> got = drain(reader);
    reader.feed(stream.data() + cut, stream.size() - cut);
    for (Message& m : drain(reader)) got.push_back(std::move(m));
    ASSERT_NO_FATAL_FAILURE(expect_three_messages(got, payloads)) << "cut at " << cut;
    ASSERT_EQ(reader.skipped_bytes(), 0u);
    ASSERT_EQ(reader.resyncs(), 0u);
    ASSERT_EQ(reader.buffered(), 0u);
  }
}

TEST(IbeoStream, MessagesFedOneByteAtATimeComeOutWhole) {
  std::vector<Bytes> payloads;
  const Bytes stream = three_message_stream(&payloads);
  StreamReader reader;
  std::vector<Message> got;
  for (std::uint8_t byte : stream) {
    reader.feed(&byte, 1);
    for (Message& m : drain(reader)) got.push_back(std::move(m));
    ASSERT_LE(reader.buffered(), kHeaderSize + 10 + 3 * 168 + 64);
  }
  expect_three_messages(got, payloads);
  EXPECT_EQ(reader.skipped_bytes(), 0u);
}

TEST(IbeoStream, GarbageBeforeBetweenAndACorruptHeaderAreSkippedAndCounted) {
  const Bytes p0 = hand_float_list(true, three_float_objects());
  const Bytes p1 = hand_scan(four_points());
  const Bytes p2 = hand_lux_list(three_lux_objects());
  Bytes stream = {0x00, 0xAF, 0xFE, 0x13, 0x37, 0xC0, 0xC2};  // 7 bytes, with a partial magic word
  append(stream, hand_message(0x2280, p0, 1));
  const Bytes between(13, 0x55);
  append(stream, between);
  append(stream, hand_message(0x2202, p1, 2));
  Bytes corrupt = hand_message(0x2221, {9, 9, 9, 9}, 7);
  corrupt[3] = 0xC3;  // wrong magic: the whole message is garbage
  append(stream, corrupt);
  append(stream, hand_message(0x2221, p2, 3));

  for (std::size_t chunk : {std::size_t(1), std::size_t(5), std::size_t(64), stream.size()}) {
    StreamReader reader;
    std::vector<Message> got;
    for (std::size_t at = 0; at < stream.size(); at += chunk) {
      reader.feed(stream.data() + at, std::min(chunk, stream.size() - at));
      for (Message& m : drain(reader)) got.push_back(std::move(m));
    }
    SCOPED_TRACE("chunk " + std::to_string(chunk));
    expect_three_messages(got, {p0, p1, p2});
    EXPECT_EQ(reader.skipped_bytes(), 7u + 13u + corrupt.size());
    EXPECT_EQ(reader.resyncs(), 3u);
    EXPECT_EQ(reader.buffered(), 0u);
  }
}

TEST(IbeoStream, AnAbsurdPayloadSizeIsSkippedInsteadOfWaitedFor) {
  const Bytes p0 = hand_float_list(true, three_float_objects());
  Bytes stream = hand_header(0, 0xFFFFFFF0u, 1, 0x2280, 0);
  append(stream, hand_message(0x2280, p0, 1));
  StreamReader reader;
  reader.feed(stream.data(), stream.size());
  const auto got = drain(reader);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].payload, p0);
  EXPECT_EQ(reader.skipped_bytes(), kHeaderSize);
  EXPECT_EQ(reader.resyncs(), 1u);
}

TEST(IbeoStream, EndlessGarbageKeepsTheBufferSmall) {
  StreamReader reader;
  Bytes garbage(1 << 20);
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = std::uint8_t(i * 7 + 1);
  garbage.back() = 0xAF;  // a possible start of a magic word is kept
  for (int round = 0; round < 4; ++round) {
    reader.feed(garbage.data(), garbage.size());
    EXPECT_FALSE(reader.next().has_value());
    EXPECT_LE(reader.buffered(), 3u);
  }
  EXPECT_GE(reader.skipped_bytes(), 4u * garbage.size() - 3);
}

TEST(IbeoStream, AnIncompleteMessageWaitsForTheRest) {
  const Bytes m = hand_message(0x2280, hand_float_list(true, three_float_objects()), 1);
  StreamReader reader;
  reader.feed(m.data(), m.size() - 1);
  EXPECT_FALSE(reader.next().has_value());
  EXPECT_EQ(reader.buffered(), m.size() - 1);
  reader.feed(&m.back(), 1);
  EXPECT_TRUE(reader.next().has_value());
  EXPECT_EQ(reader.skipped_bytes(), 0u);
}

// ============================== IDC files ==============================

TEST(IdcFile, WrittenMessagesAreIndexedSeekableAndReadable) {
  const fs::path dir = temp_dir();
  const std::string path = (dir / "drive.idc").string();
  const double t0 = 1700000000.0;
  std::vector<Bytes> payloads = {hand_float_list(true, three_float_objects()), hand_scan(four_points()),
                                 Bytes{1, 2, 3}};
  const std::uint16_t types[3] = {0x2280, 0x2202, 0x2805};
  {
    auto w = IdcWriter::create(path);
    ASSERT_TRUE(w.ok()) << w.error.what;
    for (int i = 0; i < 3; ++i) {
      const auto e = w.value->write(std::uint8_t(i), types[i], NtpTime::from_unix(t0 + i), payloads[std::size_t(i)]);
      ASSERT_FALSE(e.has_value()) << e->what;
    }
    ASSERT_FALSE(fs::exists(path));
    const auto e = w.value->close();
    ASSERT_FALSE(e.has_value()) << e->what;
  }
  EXPECT_FALSE(fs::exists(path + ".part"));

  auto f = IdcFile::open(path);
  ASSERT_TRUE(f.ok()) << f.error.what;
  const auto& index = f.value->index();
  ASSERT_EQ(index.size(), 3u);
  EXPECT_EQ(index[0].offset, 0u);
  EXPECT_EQ(index[1].offset, kHeaderSize + payloads[0].size());
  EXPECT_EQ(index[2].offset, 2 * kHeaderSize + payloads[0].size() + payloads[1].size());
  EXPECT_EQ(index[0].header.previous_size, 0u);
  EXPECT_EQ(index[1].header.previous_size, payloads[0].size());
  EXPECT_EQ(index[2].header.previous_size, payloads[1].size());
  EXPECT_EQ(index[2].header.device_id, 2);
  EXPECT_EQ(f.value->skipped_bytes(), 0u);
  EXPECT_FALSE(f.value->truncated_tail());

  EXPECT_EQ(f.value->seek(t0 - 100), 0u);
  EXPECT_EQ(f.value->seek(t0), 0u);
  EXPECT_EQ(f.value->seek(t0 + 0.5), 1u);
  EXPECT_EQ(f.value->seek(t0 + 2), 2u);
  EXPECT_EQ(f.value->seek(t0 + 2.5), 3u);

  for (std::size_t i : {std::size_t(2), std::size_t(0), std::size_t(1)}) {
    const auto m = f.value->read(i);
    ASSERT_TRUE(m.ok()) << m.error.what;
    EXPECT_EQ(m.value->header.data_type, types[i]);
    EXPECT_EQ(m.value->payload, payloads[i]);
  }
  const auto out_of_range = f.value->read(3);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_NE(out_of_range.error.what.find(path), std::string::npos);

  Counts counts;
  for (std::size_t i = 0; i < index.size(); ++i) tally(counts, *f.value->read(i).value);
  EXPECT_EQ(counts.skipped_unknown, 1u);
  EXPECT_EQ(counts.decode_errors, 0u);
  EXPECT_EQ(counts.messages_per_type.size(), 3u);
  fs::remove_all(dir);
}

TEST(IdcFile, GarbageBetweenMessagesIsSkippedAndCounted) {
  const fs::path dir = temp_dir();
  const Bytes p0 = hand_lux_list(three_lux_objects());
  Bytes file = hand_message(0x2221, p0, 1);
  append(file, Bytes(37, 0x13));
  append(file, Bytes{0xAF, 0xFE, 0xC0});  // a partial magic word is garbage too
  append(file, hand_message(0x2221, p0, 2));
  Bytes oversized = hand_header(0, kMaxPayload + 1, 1, 0x2280, 0);  // corrupt size
  append(file, oversized);
  append(file, hand_message(0x2221, p0, 3));
  write_file(dir / "g.idc", file);

  const auto f = IdcFile::open((dir / "g.idc").string());
  ASSERT_TRUE(f.ok()) << f.error.what;
  ASSERT_EQ(f.value->index().size(), 3u);
  EXPECT_EQ(f.value->skipped_bytes(), 37u + 3u + kHeaderSize);
  EXPECT_FALSE(f.value->truncated_tail());
  EXPECT_EQ(f.value->index()[2].header.time.raw, 3u);
  EXPECT_EQ(f.value->read(2).value->payload, p0);
  fs::remove_all(dir);
}

TEST(IdcFile, LongGarbageIsScannedAcrossReadChunks) {
  // The scan for the next magic word reads 64 KiB at a time; a magic word may straddle two reads.
  const fs::path dir = temp_dir();
  const Bytes p0 = hand_lux_list(three_lux_objects());
  for (std::size_t garbage : {std::size_t(65533), std::size_t(65534), std::size_t(65535), std::size_t(65536),
                              std::size_t(65537), std::size_t(200000)}) {
    Bytes file = hand_message(0x2221, p0, 1);
    append(file, Bytes(garbage, 0x5A));
    append(file, hand_message(0x2221, p0, 2));
    write_file(dir / "long.idc", file);
    const auto f = IdcFile::open((dir / "long.idc").string());
    ASSERT_TRUE(f.ok()) << f.error.what;
    ASSERT_EQ(f.value->index().size(), 2u) << garbage;
    EXPECT_EQ(f.value->skipped_bytes(), garbage);
    EXPECT_EQ(f.value->index()[1].offset, kHeaderSize + p0.size() + garbage);
  }
  fs::remove_all(dir);
}

TEST(IdcFile, TruncatedTailIsReportedAndIgnored) {
  const fs::path dir = temp_dir();
  const Bytes p0 = hand_float_list(true, three_float_objects());
  const Bytes whole = hand_message(0x2280, p0, 1);
  Bytes cut_payload = whole;
  append(cut_payload, prefix(hand_message(0x2280, p0, 2), kHeaderSize + 100));
  Bytes cut_header = whole;
  append(cut_header, prefix(hand_message(0x2280, p0, 2), 10));
  Bytes garbage_tail = whole;
  append(garbage_tail, Bytes(10, 0x77));
  write_file(dir / "a.idc", cut_payload);
  write_file(dir / "b.idc", cut_header);
  write_file(dir / "c.idc", garbage_tail);

  for (const char* name : {"a.idc", "b.idc"}) {
    const auto f = IdcFile::open((dir / name).string());
    ASSERT_TRUE(f.ok()) << f.error.what;
    EXPECT_EQ(f.value->index().size(), 1u) << name;
    EXPECT_TRUE(f.value->truncated_tail()) << name;
    EXPECT_EQ(f.value->skipped_bytes(), 0u) << name;
  }
  const auto c = IdcFile::open((dir / "c.idc").string());
  ASSERT_TRUE(c.ok());
  EXPECT_FALSE(c.value->truncated_tail());
  EXPECT_EQ(c.value->skipped_bytes(), 10u);
  fs::remove_all(dir);
}

TEST(IdcFile, AFileWithoutMessagesOrMissingIsAnErrorNamingIt) {
  const fs::path dir = temp_dir();
  write_file(dir / "empty.idc", {});
  write_file(dir / "junk.idc", Bytes(1000, 0x01));
  for (const char* name : {"empty.idc", "junk.idc", "missing.idc"}) {
    const std::string path = (dir / name).string();
    const auto f = IdcFile::open(path);
    ASSERT_FALSE(f.ok()) << name;
    EXPECT_NE(f.error.what.find(path), std::string::npos) << f.error.what;
  }
  fs::remove_all(dir);
}

TEST(IdcFile, WriterRefusesToOverwriteAnExistingFile) {
  const fs::path dir = temp_dir();
  write_file(dir / "keep.idc", {1, 2, 3});
  const auto w = IdcWriter::create((dir / "keep.idc").string());
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error.what.find("overwrite"), std::string::npos) << w.error.what;
  EXPECT_EQ(fs::file_size(dir / "keep.idc"), 3u);
  fs::remove_all(dir);
}

TEST(IdcFile, WithoutCloseTheFinalNameDoesNotExistAndThePartFileKeepsTheData) {
  const fs::path dir = temp_dir();
  const std::string path = (dir / "crash.idc").string();
  const Bytes p0 = hand_lux_list(three_lux_objects());
  {
    auto w = IdcWriter::create(path);
    ASSERT_TRUE(w.ok()) << w.error.what;
    ASSERT_FALSE(w.value->write(1, 0x2221, NtpTime::from_unix(1.0), p0).has_value());
    ASSERT_FALSE(w.value->write(1, 0x2221, NtpTime::from_unix(2.0), p0).has_value());
  }  // destroyed without close()
  EXPECT_FALSE(fs::exists(path));
  ASSERT_TRUE(fs::exists(path + ".part"));
  const auto f = IdcFile::open(path + ".part");
  ASSERT_TRUE(f.ok()) << f.error.what;
  EXPECT_EQ(f.value->index().size(), 2u);

  // The leftover .part may be the only copy of that data: a new writer must not clobber it.
  const auto again = IdcWriter::create(path);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error.what.find(".part"), std::string::npos) << again.error.what;
  fs::remove_all(dir);
}

TEST(IdcFile, WriterRejectsWritesAfterCloseAndOversizedPayloads) {
  const fs::path dir = temp_dir();
  auto w = IdcWriter::create((dir / "x.idc").string());
  ASSERT_TRUE(w.ok());
  EXPECT_TRUE(w.value->write(1, 0x2221, NtpTime{}, Bytes(kMaxPayload + 1)).has_value());
  ASSERT_FALSE(w.value->write(1, 0x2221, NtpTime{}, Bytes{1}).has_value());
  ASSERT_FALSE(w.value->close().has_value());
  EXPECT_TRUE(w.value->write(1, 0x2221, NtpTime{}, Bytes{1}).has_value());
  EXPECT_TRUE(w.value->close().has_value());
  EXPECT_EQ(fs::file_size(dir / "x.idc"), kHeaderSize + 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roadwork::ibeo
