// ibeo.idc_reader and ibeo.idc_writer as the runtime loads them (from the plugin folder): seek,
// loop and both time bases to the nanosecond, the device filter, LUX scans on CLOUD in the vehicle
// frame, every kind of bad file refused naming the file and where (or skipped with on_error: skip),
// and the writer's file read back; `roadwork ibeo info` and `dump --json` on a written file.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include <roadwork/messages.h>
#include <roadwork/testing.h>

#include "ibeo_test_support.h"
#include "idc_file.h"
#include "run_command.h"

namespace {

using namespace ibeotest;
using roadwork::LidarObjects;
using roadwork::PointCloud;
using roadwork::testing::NodeRunner;

constexpr double kPi = 3.14159265358979323846;
const std::string kRoadwork = std::string(ROADWORK_BINARY_DIR) + "/bin/roadwork";

NodeRunner reader(const std::string& file, roadwork::testing::OptionStrings options = {}) {
  options["file"] = file;
  return NodeRunner::from_type("ibeo.idc_reader", options);
}

std::vector<roadwork::Timestamp> stamps(const NodeRunner& r, const std::string& port) {
  std::vector<roadwork::Timestamp> out;
  for (const auto& p : r.outputs(port)) out.push_back(p.timestamp());
  return out;
}

std::vector<std::uint32_t> first_ids(const NodeRunner& r) {
  std::vector<std::uint32_t> out;
  for (const auto& o : r.outputs_as<LidarObjects>("OBJECTS")) out.push_back(o->objects.empty() ? 0 : o->objects[0].id);
  return out;
}

// ------------------------------------------------------------------ reader: time, seek, loop

TEST(IdcReader, RelativeTimeStartsAtZeroAndKeepsEveryNanosecond) {
  TempDir d("relative");
  write_file(d.file("drive.idc"), ecu_recording(25));
  auto r = reader(d.file("drive.idc"));
  ASSERT_TRUE(r.run().is_ok());
  const auto t = stamps(r, "OBJECTS");
  ASSERT_EQ(t.size(), 25u);
  for (size_t i = 0; i < t.size(); ++i) EXPECT_EQ(t[i], std::int64_t(i) * kCycleNs) << i;
  const auto objects = r.outputs_as<LidarObjects>("OBJECTS");
  EXPECT_EQ(objects[3]->objects[0].id, 103u);
  EXPECT_EQ(objects[3]->scan_number, 3u);
  EXPECT_NEAR(objects[3]->objects[0].contour[1].x(), 10.5, 1e-6);
  EXPECT_NEAR(objects[3]->objects[0].contour[1].y(), 1.625, 1e-6);
  EXPECT_TRUE(r.outputs("CLOUD").empty());
}

TEST(IdcReader, AbsoluteTimeIsTheHeaderTimeInUnixNanoseconds) {
  TempDir d("absolute");
  write_file(d.file("drive.idc"), ecu_recording(5));
  auto r = reader(d.file("drive.idc"), {{"time", "absolute"}});
  ASSERT_TRUE(r.run().is_ok());
  const auto t = stamps(r, "OBJECTS");
  ASSERT_EQ(t.size(), 5u);
  for (size_t i = 0; i < t.size(); ++i) EXPECT_EQ(t[i], kStartNs + std::int64_t(i) * kCycleNs) << i;
}

TEST(IdcReader, StartSecondsSkipsToTheFirstMessageAtOrAfterIt) {
  TempDir d("seek");
  write_file(d.file("drive.idc"), ecu_recording(25));
  // 1.0 s lies between cycles 12 (0.96 s) and 13 (1.04 s); 1.04 s is a cycle exactly.
  for (const auto& [start, first] : {std::pair<std::string, int>{"1.0", 13}, {"1.04", 13}, {"1.0400001", 14}}) {
    SCOPED_TRACE(start);
    auto r = reader(d.file("drive.idc"), {{"start_s", start}});
    ASSERT_TRUE(r.run().is_ok());
    const auto t = stamps(r, "OBJECTS");
    ASSERT_EQ(t.size(), size_t(25 - first));
    EXPECT_EQ(t.front(), first * kCycleNs);  // still measured from the file's first message
    EXPECT_EQ(first_ids(r).front(), 100u + std::uint32_t(first));
  }
  auto past = reader(d.file("drive.idc"), {{"start_s", "5"}});
  const roadwork::Status st = past.run();
  EXPECT_FALSE(st.is_ok());
  EXPECT_NE(st.message().find("drive.idc: start_s 5 s is past the last message, 1.92 s after the first"),
            std::string::npos)
      << st.message();
}

TEST(IdcReader, LoopReplaysWithTimestampsContinuing) {
  TempDir d("loop");
  write_file(d.file("drive.idc"), ecu_recording(25));
  auto r = reader(d.file("drive.idc"), {{"loop", "3"}});
  ASSERT_TRUE(r.run().is_ok());
  const auto t = stamps(r, "OBJECTS");
  ASSERT_EQ(t.size(), 75u);
  // Each pass is later by the span (1.92 s) and one cycle: 12.5 Hz across the seams.
  for (size_t i = 0; i < t.size(); ++i) EXPECT_EQ(t[i], std::int64_t(i) * kCycleNs) << i;
  const auto ids = first_ids(r);
  EXPECT_EQ(ids[24], 124u);
  EXPECT_EQ(ids[25], 100u);
  // A seek and a loop together replay the section from start_s.
  auto part = reader(d.file("drive.idc"), {{"loop", "2"}, {"start_s", "1.6"}, {"time", "absolute"}});
  ASSERT_TRUE(part.run().is_ok());
  const auto u = stamps(part, "OBJECTS");
  ASSERT_EQ(u.size(), 10u);
  EXPECT_EQ(u[0], kStartNs + 20 * kCycleNs);
  EXPECT_EQ(u[5], kStartNs + 25 * kCycleNs);  // span 0.32 s + one cycle
  EXPECT_EQ(first_ids(part)[5], 120u);
}

TEST(IdcReader, TheDeviceFilterKeepsOneDevicesMessages) {
  TempDir d("devices");
  Bytes file;
  for (int i = 0; i < 6; ++i)
    append(file, objects_message(object_list(std::uint32_t(10 * (i % 2 + 1) + i), 1), kStartNs + i * kCycleNs,
                                 std::uint8_t(i % 2 + 1)));
  write_file(d.file("two.idc"), file);
  auto r = reader(d.file("two.idc"), {{"devices", "[2]"}});
  ASSERT_TRUE(r.run().is_ok());
  EXPECT_EQ(first_ids(r), (std::vector<std::uint32_t>{21, 23, 25}));
  EXPECT_EQ(stamps(r, "OBJECTS").front(), kCycleNs);  // relative to the file's first message, device 1's
  auto bad = reader(d.file("two.idc"), {{"devices", "[2.5]"}});
  EXPECT_FALSE(bad.run().is_ok());
}

TEST(IdcReader, RecordedTimingHoldsMessagesToTheirHeaderTimes) {
  TempDir d("timing");
  write_file(d.file("drive.idc"), ecu_recording(6));  // 0.40 s from the first to the last
  const auto t0 = std::chrono::steady_clock::now();
  auto r = reader(d.file("drive.idc"), {{"timing", "recorded"}});
  ASSERT_TRUE(r.run().is_ok());
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.39);
  EXPECT_EQ(stamps(r, "OBJECTS").size(), 6u);
}

// ------------------------------------------------------------------ reader: LUX scans

TEST(IdcReader, LuxScansComeOutOnCloudInTheVehicleFrame) {
  TempDir d("cloud");
  // A scan starting 10 ms after the first message, then its object list, then an unknown type.
  const std::vector<LuxPoint> points = {{1, 0, 0, 1000, 100}, {2, 0x04, 90 * 32, 500, 100}, {0, 0, -45 * 32, 2000, 100}};
  Bytes file = objects_message(object_list(1, 2), kStartNs);
  append(file, framed(0x2202, scan_payload(points, kStartNs + 10000000, kStartNs + 50000000, 90 * 32, -90 * 32),
                      kStartNs + 60000000, 3));
  append(file, framed(0x2805, Bytes{1, 2, 3}, kStartNs + 70000000));
  append(file, objects_message(object_list(3, 1), kStartNs + kCycleNs));
  write_file(d.file("scans.idc"), file);

  auto r = reader(d.file("scans.idc"), {{"mount_position", "[3.5, -0.5, 0.4]"}, {"mount_angles_deg", "[90, 0, 0]"}});
  ASSERT_TRUE(r.run().is_ok());
  ASSERT_EQ(r.outputs("CLOUD").size(), 1u);
  EXPECT_EQ(r.outputs("CLOUD")[0].timestamp(), 10000000);  // the scan's start, relative
  EXPECT_EQ(stamps(r, "OBJECTS"), (std::vector<roadwork::Timestamp>{0, kCycleNs}));
  const PointCloud& cloud = *r.outputs_as<PointCloud>("CLOUD")[0];
  ASSERT_EQ(cloud.points.size(), 3u);
  // Rotated 90 deg left, then moved: the sensor's ahead is the car's left.
  const double e[] = {-1.2 * kPi / 180, -0.4 * kPi / 180, 0.4 * kPi / 180};
  EXPECT_NEAR(cloud.points[0].x, 3.5, 1e-5);
  EXPECT_NEAR(cloud.points[0].y, -0.5 + 10 * std::cos(e[1]), 1e-5);
  EXPECT_NEAR(cloud.points[0].z, 0.4 + 10 * std::sin(e[1]), 1e-5);
  EXPECT_NEAR(cloud.points[1].x, 3.5 - 5 * std::cos(e[2]), 1e-5);
  EXPECT_NEAR(cloud.points[1].y, -0.5, 1e-5);
  const double h = -45 * kPi / 180, g = 20 * std::cos(e[0]);
  EXPECT_NEAR(cloud.points[2].x, 3.5 - g * std::sin(h), 1e-5);
  EXPECT_NEAR(cloud.points[2].y, -0.5 + g * std::cos(h), 1e-5);
  EXPECT_NEAR(cloud.points[2].z, 0.4 + 20 * std::sin(e[0]), 1e-5);
  EXPECT_NEAR(cloud.points[2].time, 0.75 * 0.040, 1e-6);

  // Another device filter leaves the scan out; the ground flag drops a point.
  auto ecu_only = reader(d.file("scans.idc"), {{"devices", "[1]"}});
  ASSERT_TRUE(ecu_only.run().is_ok());
  EXPECT_TRUE(ecu_only.outputs("CLOUD").empty());
  auto no_ground = reader(d.file("scans.idc"), {{"cloud_drop_flags", "4"}});
  ASSERT_TRUE(no_ground.run().is_ok());
  EXPECT_EQ(no_ground.outputs_as<PointCloud>("CLOUD")[0]->points.size(), 2u);
}

TEST(IdcReader, TheMountCanComeFromTheScanHeader) {
  TempDir d("scanmount");
  LuxMountTicks m;
  m.x_cm = 370;
  m.y_cm = -80;
  m.z_cm = 45;
  m.yaw = -30 * 32;
  write_file(d.file("scan.idc"),
             framed(0x2202, scan_payload({{1, 0, 0, 1000, 100}}, kStartNs, kStartNs + 40000000, 0, 0, m), kStartNs, 3));
  auto r = reader(d.file("scan.idc"), {{"mount_from_scan", "true"}, {"mount_position", "[9, 9, 9]"}});
  ASSERT_TRUE(r.run().is_ok());
  ASSERT_EQ(r.outputs("CLOUD").size(), 1u);
  const auto& p = r.outputs_as<PointCloud>("CLOUD")[0]->points[0];
  const double g = 10 * std::cos(-0.4 * kPi / 180), yaw = -30 * kPi / 180;
  EXPECT_NEAR(p.x, 3.7 + g * std::cos(yaw), 1e-5);
  EXPECT_NEAR(p.y, -0.8 + g * std::sin(yaw), 1e-5);
  EXPECT_NEAR(p.z, 0.45 + 10 * std::sin(-0.4 * kPi / 180), 1e-5);
}

// ------------------------------------------------------------------ reader: bad files

std::string run_error(NodeRunner r) {
  const roadwork::Status st = r.run();
  EXPECT_FALSE(st.is_ok());
  return st.to_string();
}

TEST(IdcReader, EmptyAndNonIdcFilesAreRefusedNamingThem) {
  TempDir d("bad");
  write_file(d.file("empty.idc"), {});
  write_file(d.file("magic.idc"), {0xAF, 0xFE, 0xC0, 0xC3, 0x12, 0x34});  // one bit off the magic word
  write_file(d.file("text.idc"), Bytes(100, 'x'));
  for (const char* name : {"empty.idc", "magic.idc", "text.idc"}) {
    const std::string e = run_error(reader(d.file(name)));
    EXPECT_NE(e.find(d.file(name) + ": no Ibeo message found"), std::string::npos) << e;
  }
  // A file that is not there is an option error, before anything opens.
  const std::string e = run_error(reader(d.file("missing.idc")));
  EXPECT_NE(e.find("missing.idc"), std::string::npos) << e;
}

TEST(IdcReader, AFileCutOffMidMessageStopsAtTheCutOrPlaysWhatIsComplete) {
  TempDir d("truncated");
  Bytes file = ecu_recording(4);
  const std::size_t one = file.size() / 4;
  file.resize(3 * one + one / 2);
  write_file(d.file("cut.idc"), file);
  auto stop = reader(d.file("cut.idc"));
  const roadwork::Status st = stop.run();
  ASSERT_FALSE(st.is_ok());
  EXPECT_NE(st.message().find(d.file("cut.idc") + ": the file (" + std::to_string(file.size()) +
                              " bytes) ends inside a message after offset " + std::to_string(3 * one)),
            std::string::npos)
      << st.message();
  EXPECT_EQ(stop.outputs("OBJECTS").size(), 3u);  // everything complete went out first
  auto skip = reader(d.file("cut.idc"), {{"on_error", "skip"}});
  ASSERT_TRUE(skip.run().is_ok());
  EXPECT_EQ(first_ids(skip), (std::vector<std::uint32_t>{100, 101, 102}));
}

TEST(IdcReader, AContourCountBeyondThePayloadNamesMessageOffsetAndReasonOrIsSkipped) {
  TempDir d("contour");
  Bytes second = objects_message(object_list(200, 1), kStartNs + kCycleNs);
  second[24 + 10 + 130] = 200;  // the one object's contour count: 200 points, 2 follow
  Bytes file = objects_message(object_list(100, 1), kStartNs);
  const std::size_t at = file.size();
  append(file, second);
  append(file, objects_message(object_list(300, 1), kStartNs + 2 * kCycleNs));
  write_file(d.file("count.idc"), file);
  const std::string e = run_error(reader(d.file("count.idc")));
  EXPECT_NE(e.find("port 'OBJECTS'"), std::string::npos) << e;
  EXPECT_NE(e.find(d.file("count.idc") + ": message 1 at offset " + std::to_string(at) +
                   " (0x2280 ObjectsEcuEt, device 1): object 0: contour point count 200 at offset 140"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("(file offset " + std::to_string(at + 24 + 140) + ")"), std::string::npos) << e;
  EXPECT_NE(e.find("on_error: skip"), std::string::npos) << e;
  auto skip = reader(d.file("count.idc"), {{"on_error", "skip"}});
  ASSERT_TRUE(skip.run().is_ok());
  EXPECT_EQ(first_ids(skip), (std::vector<std::uint32_t>{100, 300}));
  EXPECT_EQ(stamps(skip, "OBJECTS"), (std::vector<roadwork::Timestamp>{0, 2 * kCycleNs}));
}

TEST(IdcReader, GarbageBetweenMessagesIsSkipped) {
  TempDir d("garbage");
  Bytes file = {0x13, 0x37, 0xAF, 0xFE};
  append(file, objects_message(object_list(1, 1), kStartNs));
  append(file, Bytes(77, 0x55));
  append(file, objects_message(object_list(2, 1), kStartNs + kCycleNs));
  write_file(d.file("g.idc"), file);
  auto r = reader(d.file("g.idc"));
  ASSERT_TRUE(r.run().is_ok());
  EXPECT_EQ(first_ids(r), (std::vector<std::uint32_t>{1, 2}));
}

// ------------------------------------------------------------------ writer

TEST(IdcWriter, EachPacketBecomesOne2280MessageAtStartPlusItsTimestamp) {
  TempDir d("writer");
  auto w = NodeRunner::from_type("ibeo.idc_writer", {{"device_id", "7"}, {"start_unix_s", "1704067200.25"}});
  w.out_dir(d.path.string());
  for (int i = 0; i < 3; ++i) {
    LidarObjects objects;
    for (int k = 0; k < i; ++k) {
      roadwork::LidarObject o;
      o.id = std::uint32_t(50 + k);
      o.reference = roadwork::Vec2(20.0 + k, -2.0);
      o.size = roadwork::Vec2(0.4, 0.4);
      o.contour = {roadwork::Vec2(19.8 + k, -2.2), roadwork::Vec2(20.2 + k, -1.8)};
      objects.objects.push_back(o);
    }
    w.push("OBJECTS", i * kCycleNs + 7, objects);  // 7 ns: nanoseconds must survive
  }
  ASSERT_TRUE(w.run().is_ok());
  EXPECT_FALSE(fs::exists(d.file("objects.idc.part")));
  auto file = ibeo::IdcFile::open(d.file("objects.idc"));
  ASSERT_TRUE(file.ok()) << file.error.what;
  ASSERT_EQ(file.value->index().size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const ibeo::Header& h = file.value->index()[i].header;
    EXPECT_EQ(h.device_id, 7);
    EXPECT_EQ(h.data_type, 0x2280);
    EXPECT_EQ(ibeo::unix_ns_of(h.time), kStartNs + std::int64_t(i) * kCycleNs + 7);
    auto m = file.value->read(i);
    ASSERT_TRUE(m.ok());
    auto list = ibeo::decode_objects_ecu_et(m.value->payload.data(), m.value->payload.size());
    ASSERT_TRUE(list.ok()) << list.error.what;
    ASSERT_EQ(list.value->objects.size(), i);
    if (i == 2) {
      EXPECT_EQ(list.value->objects[1].id, 51u);
      EXPECT_NEAR(list.value->objects[1].contour[1].x, 21.2, 1e-5);
      EXPECT_NEAR(list.value->objects[1].box_center.y, -2.0, 1e-6);
    }
  }
}

TEST(IdcWriter, RefusesToOverwriteAndNamesANonFiniteValue) {
  TempDir d("writer_bad");
  write_file(d.file("objects.idc"), Bytes{1});
  auto w = NodeRunner::from_type("ibeo.idc_writer");
  w.out_dir(d.path.string());
  w.push("OBJECTS", 0, LidarObjects{});
  const std::string e = run_error(std::move(w));
  EXPECT_NE(e.find(d.file("objects.idc") + ": refusing to overwrite an existing file"), std::string::npos) << e;

  auto nan = NodeRunner::from_type("ibeo.idc_writer", {{"file", "nan.idc"}});
  nan.out_dir(d.path.string());
  LidarObjects objects;
  objects.objects.resize(2);
  objects.objects[1].id = 12;
  objects.objects[1].contour = {roadwork::Vec2(1, 1), roadwork::Vec2(std::nan(""), 1)};
  nan.push("OBJECTS", 80, objects);
  const std::string f = run_error(std::move(nan));
  EXPECT_NE(f.find("port 'OBJECTS': packet at 80 ns: object 1 (id 12): contour point 1 x is not finite"),
            std::string::npos)
      << f;
}

// ------------------------------------------------------------------ roadwork ibeo info / dump

struct CliFile {
  TempDir dir{"cli"};
  std::string path = dir.file("drive.idc");
  CliFile() {
    Bytes file = objects_message(object_list(40, 3, -2.5), kStartNs);
    append(file, Bytes{0x00, 0xAF, 0xFE, 0x01, 0x02});  // 5 bytes of garbage
    append(file, framed(0x2202, scan_payload({{0, 0, 0, 900, 10}, {1, 0, 32, 910, 10}, {2, 0, 64, 920, 10}, {3, 0, 96, 930, 10}},
                                             kStartNs + 5000000, kStartNs + 45000000, 0, 96),
                        kStartNs + 50000000, 3));
    append(file, framed(0x2805, Bytes(10, 0), kStartNs + 60000000));
    append(file, objects_message(object_list(60, 1), kStartNs + kCycleNs));
    write_file(path, file);
  }
};

TEST(IbeoCli, InfoCountsTypesDevicesGarbageAndTheSpan) {
  CliFile f;
  const auto r = rwtest::run_command(kRoadwork + " ibeo info " + f.path, f.dir.file("info.log"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("Messages:        4"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Start:           2024-01-01 00:00:00.250000000 UTC"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Duration:        0.080 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Devices:         1 (3), 3 (1)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0x2202 ScanLux              1 messages  4 points"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0x2280 ObjectsEcuEt         2 messages  4 objects"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0x2805 unknown              1 messages  skipped (unknown type)"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("Garbage:         5 bytes between messages"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Truncated tail:  no"), std::string::npos) << r.output;
}

TEST(IbeoCli, DumpJsonHasEveryMessageWithObjectsInMetres) {
  CliFile f;
  const auto r = rwtest::run_command(kRoadwork + " ibeo dump " + f.path + " --json 2>/dev/null", f.dir.file("dump.log"));
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("skipped_messages"), 1);
  EXPECT_EQ(j.at("garbage_bytes"), 5);
  const auto& m = j.at("messages");
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0].at("data_type"), "0x2280");
  EXPECT_EQ(m[0].at("time_ns"), kStartNs);
  const auto& o = m[0].at("objects").at(2);
  EXPECT_EQ(o.at("id"), 42);
  EXPECT_EQ(o.at("class_name"), "unknown_big");
  EXPECT_NEAR(o.at("box").at("center").at(0).get<double>(), 12.25, 1e-6);
  EXPECT_NEAR(o.at("box").at("center").at(1).get<double>(), -2.5, 1e-6);
  EXPECT_NEAR(o.at("contour").at(1).at(0).get<double>(), 12.5, 1e-6);
  EXPECT_NEAR(o.at("contour").at(1).at(1).get<double>(), -2.375, 1e-6);
  EXPECT_EQ(m[1].at("type_name"), "ScanLux");
  EXPECT_EQ(m[1].at("device"), 3);
  EXPECT_EQ(m[1].at("points"), 4);
  EXPECT_EQ(m[1].at("scan_start_ns"), kStartNs + 5000000);
  EXPECT_EQ(m[2].at("skipped"), true);
  EXPECT_EQ(m[3].at("objects").size(), 1u);
}

TEST(IbeoCli, BadFilesExitNonZeroWithTheReason) {
  TempDir d("cli_bad");
  auto missing = rwtest::run_command(kRoadwork + " ibeo info " + d.file("none.idc"), d.file("a.log"));
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.output.find(d.file("none.idc") + ": cannot open: No such file or directory"), std::string::npos)
      << missing.output;
  write_file(d.file("junk.idc"), Bytes(64, 0x20));
  auto junk = rwtest::run_command(kRoadwork + " ibeo dump " + d.file("junk.idc") + " --json", d.file("b.log"));
  EXPECT_EQ(junk.code, 2);
  EXPECT_NE(junk.output.find("no Ibeo message found"), std::string::npos) << junk.output;
  Bytes bad = objects_message(object_list(1, 1), kStartNs);
  bad[24 + 10 + 130] = 9;  // contour count beyond the payload
  write_file(d.file("bad.idc"), bad);
  auto info = rwtest::run_command(kRoadwork + " ibeo info " + d.file("bad.idc"), d.file("c.log"));
  EXPECT_EQ(info.code, 1);
  EXPECT_NE(info.output.find("Decode errors:   1 (first: message 0 at offset 0: object 0: contour point count 9"),
            std::string::npos)
      << info.output;
  auto usage = rwtest::run_command(kRoadwork + " ibeo frobnicate x", d.file("d.log"));
  EXPECT_EQ(usage.code, 2);
  EXPECT_NE(usage.output.find("usage: roadwork ibeo info FILE"), std::string::npos) << usage.output;
  auto help = rwtest::run_command(kRoadwork + " ibeo --help", d.file("e.log"));
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.output.find("roadwork ibeo dump FILE [--json]"), std::string::npos) << help.output;
}

}  // namespace
