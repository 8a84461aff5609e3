// NTP <-> nanoseconds, object lists <-> LIDAR_OBJECTS, LUX scans -> POINT_CLOUD.
#include "ibeo_convert.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roadwork::ibeo {

namespace {

constexpr std::int64_t kNanos = 1000000000;
constexpr std::uint64_t kTwo32 = std::uint64_t{1} << 32;
constexpr double kFloatMax = std::numeric_limits<float>::max();

bool finite(double v) { return std::isfinite(v); }

std::string object_name(std::size_t i, std::uint32_t id) {
  return "object " + std::to_string(i) + " (id " + std::to_string(id) + ")";
}

// A value the 0x2280 wire carries as a float: finite, and finite once narrowed.
bool wire_float(double v, const std::string& what, std::string* why) {
  if (!finite(v)) {
    *why = what + " is not finite (" + std::to_string(v) + ")";
    return false;
  }
  if (std::fabs(v) > kFloatMax) {
    *why = what + " " + std::to_string(v) + " is beyond the float range of the wire";
    return false;
  }
  return true;
}

}  // namespace

std::int64_t unix_ns_of(NtpTime t) {
  const std::int64_t seconds = std::int64_t(t.raw >> 32) - std::int64_t(kNtpUnixEpochOffset);
  const std::uint64_t fraction = t.raw & (kTwo32 - 1);
  // fraction * 1e9 < 2^62: no overflow; adding half a step rounds to nearest (1e9 carries into
  // the seconds by plain addition).
  const std::uint64_t nanos = (fraction * std::uint64_t(kNanos) + kTwo32 / 2) >> 32;
  return seconds * kNanos + std::int64_t(nanos);
}

NtpTime ntp_of_unix_ns(std::int64_t unix_ns) {
  // Floor division, so that times before 1970 keep a fraction in [0, 1 s).
  std::int64_t seconds = unix_ns / kNanos;
  std::int64_t rest = unix_ns % kNanos;
  if (rest < 0) {
    rest += kNanos;
    seconds -= 1;
  }
  std::uint64_t fraction = (std::uint64_t(rest) * kTwo32 + std::uint64_t(kNanos) / 2) / std::uint64_t(kNanos);
  if (fraction == kTwo32) {  // rounded up into the next second
    fraction = 0;
    seconds += 1;
  }
  const std::int64_t ntp_seconds = seconds + std::int64_t(kNtpUnixEpochOffset);
  NtpTime t;
  if (ntp_seconds < 0) return t;  // before 1900
  if (ntp_seconds >= std::int64_t(kTwo32)) {
    t.raw = std::numeric_limits<std::uint64_t>::max();  // 2036 and later
    return t;
  }
  t.raw = (std::uint64_t(ntp_seconds) << 32) | fraction;
  return t;
}

bool to_lidar_objects(const ObjectList& list, LidarObjects* out, std::string* why) {
  LidarObjects result;
  result.objects.reserve(list.objects.size());
  for (std::size_t i = 0; i < list.objects.size(); ++i) {
    const Object& o = list.objects[i];
    const double values[] = {o.box_center.x, o.box_center.y, o.box_size.x, o.box_size.y,
                             o.yaw,          o.velocity.x,   o.velocity.y};
    const char* names[] = {"box centre x", "box centre y", "box length", "box width",
                           "box yaw",      "velocity x",   "velocity y"};
    for (std::size_t k = 0; k < std::size(values); ++k) {
      if (!finite(values[k])) {
        *why = object_name(i, o.id) + ": " + names[k] + " is not finite";
        return false;
      }
    }
    LidarObject& to = result.objects.emplace_back();
    to.id = o.id;
    to.age = o.age;
    to.classification = o.classification;
    to.flags = o.flags;
    to.reference = Vec2(o.box_center.x, o.box_center.y);
    to.size = Vec2(o.box_size.x, o.box_size.y);
    to.yaw = o.yaw;
    to.velocity = Vec2(o.velocity.x, o.velocity.y);
    to.contour.reserve(o.contour.size());
    for (std::size_t p = 0; p < o.contour.size(); ++p) {
      const Point2& c = o.contour[p];
      if (!finite(c.x) || !finite(c.y)) {
        *why = object_name(i, o.id) + ": contour point " + std::to_string(p) + " is not finite";
        return false;
      }
      to.contour.emplace_back(c.x, c.y);
    }
  }
  *out = std::move(result);
  return true;
}

bool to_object_list(const LidarObjects& in, NtpTime scan_start, ObjectList* out, std::string* why, WireLoss* loss) {
  ObjectList list;
  list.data_type = std::uint16_t(DataType::kObjectsEcuEt);
  list.scan_start = scan_start;
  list.objects.reserve(in.objects.size());
  WireLoss lost;
  for (std::size_t i = 0; i < in.objects.size(); ++i) {
    const LidarObject& o = in.objects[i];
    const std::string name = object_name(i, o.id) + ": ";
    if (!wire_float(o.reference.x(), name + "reference x", why) || !wire_float(o.reference.y(), name + "reference y", why) ||
        !wire_float(o.size.x(), name + "box length", why) || !wire_float(o.size.y(), name + "box width", why) ||
        !wire_float(o.yaw, name + "box yaw", why) || !wire_float(o.velocity.x(), name + "velocity x", why) ||
        !wire_float(o.velocity.y(), name + "velocity y", why))
      return false;
    Object& to = list.objects.emplace_back();
    to.id = o.id;
    to.age = o.age;
    to.classification = o.classification;
    to.flags = o.flags;
    to.box_center = {o.reference.x(), o.reference.y()};
    to.reference = to.box_center;  // the encoder then names the reference point "box centre"
    to.box_size = {o.size.x(), o.size.y()};
    to.yaw = o.yaw;
    to.velocity = {o.velocity.x(), o.velocity.y()};
    to.contour.reserve(o.contour.size());
    for (std::size_t p = 0; p < o.contour.size(); ++p) {
      const std::string point = name + "contour point " + std::to_string(p);
      if (!wire_float(o.contour[p].x(), point + " x", why) || !wire_float(o.contour[p].y(), point + " y", why))
        return false;
      to.contour.push_back({o.contour[p].x(), o.contour[p].y()});
    }
    if (o.id > 0xFFFFu) ++lost.wide_ids;
    if (o.contour.size() > 0xFF) ++lost.cut_contours;
    if (o.classification > 0xFF) ++lost.wide_classes;
  }
  *out = std::move(list);
  if (loss) {
    loss->wide_ids += lost.wide_ids;
    loss->cut_contours += lost.cut_contours;
    loss->wide_classes += lost.wide_classes;
  }
  return true;
}

Mount mount_of(const Scan& scan) {
  Mount m;
  m.x = scan.mounting_x;
  m.y = scan.mounting_y;
  m.z = scan.mounting_z;
  m.yaw = scan.mounting_yaw;
  m.pitch = scan.mounting_pitch;
  m.roll = scan.mounting_roll;
  return m;
}

bool to_point_cloud(const Scan& scan, const CloudOptions& options, PointCloud* out, std::string* why) {
  const Mount& m = options.mount;
  for (double v : {m.x, m.y, m.z, m.yaw, m.pitch, m.roll}) {
    if (!finite(v)) {
      *why = "the mount (position and angles) must be finite";
      return false;
    }
  }
  // R = Rz(yaw) Ry(pitch) Rx(roll), written out once per scan.
  const double cy = std::cos(m.yaw), sy = std::sin(m.yaw);
  const double cp = std::cos(m.pitch), sp = std::sin(m.pitch);
  const double cr = std::cos(m.roll), sr = std::sin(m.roll);
  const double r00 = cy * cp, r01 = cy * sp * sr - sy * cr, r02 = cy * sp * cr + sy * sr;
  const double r10 = sy * cp, r11 = sy * sp * sr + cy * cr, r12 = sy * sp * cr - cy * sr;
  const double r20 = -sp, r21 = cp * sr, r22 = cp * cr;

  const double duration_s = double(unix_ns_of(scan.end) - unix_ns_of(scan.start)) * 1e-9;
  const double sweep = scan.end_angle - scan.start_angle;

  PointCloud cloud;
  cloud.scan_number = scan.scan_number;
  cloud.rings = 4;
  cloud.points.reserve(scan.points.size());
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const ScanPoint& p = scan.points[i];
    if ((p.flags & options.drop_flags) != 0) continue;
    if (!finite(p.x) || !finite(p.y) || !finite(p.z) || !finite(p.echo_width) || !finite(p.horizontal_angle)) {
      *why = "point " + std::to_string(i) + " is not finite";
      return false;
    }
    CloudPoint& c = cloud.points.emplace_back();
    c.x = float(m.x + r00 * p.x + r01 * p.y + r02 * p.z);
    c.y = float(m.y + r10 * p.x + r11 * p.y + r12 * p.z);
    c.z = float(m.z + r20 * p.x + r21 * p.y + r22 * p.z);
    c.intensity = float(std::clamp(p.echo_width / kFullEchoWidth, 0.0, 1.0));
    c.ring = p.layer;
    const double along = sweep != 0 ? std::clamp((p.horizontal_angle - scan.start_angle) / sweep, 0.0, 1.0) : 0.0;
    c.time = float(along * duration_s);
  }
  *out = std::move(cloud);
  return true;
}

}  // namespace roadwork::ibeo
