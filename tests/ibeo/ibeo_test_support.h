// Fixtures of the Ibeo node, TCP, CLI and graph tests: a temporary folder, IDC messages built from
// known values, and a LUX scan payload written field by field from FORMAT.md's table (the library
// has no scan encoder: a scan built here checks the decoder and the mount independently).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ibeo_convert.h"
#include "ibeo_protocol.h"

namespace ibeotest {

namespace fs = std::filesystem;
namespace ibeo = roadwork::ibeo;
using Bytes = std::vector<std::uint8_t>;

// 2024-01-01 00:00:00.25 UTC: a quarter second, so that a lost fraction shows.
constexpr std::int64_t kStartNs = 1704067200250000000LL;
constexpr std::int64_t kCycleNs = 80000000;  // 12.5 Hz

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    static int counter = 0;
    path = fs::temp_directory_path() /
           ("roadwork_ibeo_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

inline void append(Bytes& to, const Bytes& from) { to.insert(to.end(), from.begin(), from.end()); }

inline void write_file(const std::string& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// One object list message: `count` objects with ids first_id.., each a short contour ahead of the
// car at x = 10 + object index, y = `y` (m).
inline ibeo::ObjectList object_list(std::uint32_t first_id, int count, double y = 1.5) {
  ibeo::ObjectList list;
  for (int i = 0; i < count; ++i) {
    ibeo::Object o;
    o.id = first_id + std::uint32_t(i);
    o.age = 3;
    o.classification = 2;
    o.box_center = {10.25 + i, y};
    o.reference = o.box_center;
    o.box_size = {0.5, 0.25};
    o.yaw = 0.125;
    o.velocity = {0.0, 0.5};
    o.contour = {{10.0 + i, y - 0.125}, {10.5 + i, y + 0.125}};
    list.objects.push_back(o);
  }
  return list;
}

inline Bytes objects_message(const ibeo::ObjectList& list, std::int64_t unix_ns, std::uint8_t device = 1) {
  ibeo::ObjectList l = list;
  l.scan_start = ibeo::ntp_of_unix_ns(unix_ns);
  return ibeo::frame_message(device, std::uint16_t(ibeo::DataType::kObjectsEcuEt), l.scan_start, 0,
                             ibeo::encode_objects_ecu_et(l));
}

// A recording of `n` ECU cycles at 12.5 Hz from kStartNs: message i holds one object, id 100 + i.
inline Bytes ecu_recording(int n, std::uint8_t device = 1) {
  Bytes out;
  for (int i = 0; i < n; ++i) append(out, objects_message(object_list(100 + std::uint32_t(i), 1), kStartNs + i * kCycleNs, device));
  return out;
}

// ---- 0x2202, little-endian, by FORMAT.md's offsets

inline void put_le(Bytes& b, std::size_t at, std::uint64_t v, std::size_t width) {
  for (std::size_t i = 0; i < width; ++i) b[at + i] = std::uint8_t(v >> (8 * i));
}
inline void put_i16(Bytes& b, std::size_t at, int v) { put_le(b, at, std::uint16_t(std::int16_t(v)), 2); }

struct LuxPoint {
  int layer;
  int flags;
  int angle_ticks;  // 32 per degree
  int distance_cm;
  int echo_width_cm;
};

struct LuxMountTicks {
  int yaw = 0, pitch = 0, roll = 0;  // angle ticks (32 per degree)
  int x_cm = 0, y_cm = 0, z_cm = 0;
};

inline Bytes scan_payload(const std::vector<LuxPoint>& points, std::int64_t start_ns, std::int64_t end_ns,
                          int start_ticks, int end_ticks, const LuxMountTicks& mount = {}) {
  Bytes b(44 + 10 * points.size(), 0);
  put_le(b, 0, 4711, 2);  // scan number
  put_le(b, 6, ibeo::ntp_of_unix_ns(start_ns).raw, 8);
  put_le(b, 14, ibeo::ntp_of_unix_ns(end_ns).raw, 8);
  put_le(b, 22, 11520, 2);
  put_i16(b, 24, start_ticks);
  put_i16(b, 26, end_ticks);
  put_le(b, 28, points.size(), 2);
  put_i16(b, 30, mount.yaw);
  put_i16(b, 32, mount.pitch);
  put_i16(b, 34, mount.roll);
  put_i16(b, 36, mount.x_cm);
  put_i16(b, 38, mount.y_cm);
  put_i16(b, 40, mount.z_cm);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t at = 44 + 10 * i;
    b[at] = std::uint8_t(points[i].layer);
    b[at + 1] = std::uint8_t(points[i].flags);
    put_i16(b, at + 2, points[i].angle_ticks);
    put_le(b, at + 4, std::uint16_t(points[i].distance_cm), 2);
    put_le(b, at + 6, std::uint16_t(points[i].echo_width_cm), 2);
  }
  return b;
}

inline Bytes framed(std::uint16_t type, const Bytes& payload, std::int64_t unix_ns, std::uint8_t device = 1) {
  return ibeo::frame_message(device, type, ibeo::ntp_of_unix_ns(unix_ns), 0, payload);
}

}  // namespace ibeotest
