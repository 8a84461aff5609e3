#include "point_cloud_convert.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "ros2_convert.h"

namespace roadwork::dds {

namespace {

using Field = sensor_msgs::msg::dds_::PointField_;
enum Datatype : std::uint8_t { kInt8 = 1, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::size_t datatype_size(std::uint8_t t) {
  switch (t) {
    case kInt8: case kUint8: return 1;
    case kInt16: case kUint16: return 2;
    case kInt32: case kUint32: case kFloat32: return 4;
    case kFloat64: return 8;
    default: return 0;
  }
}

// One numeric field read from a little-endian point record.
double read_field(const std::uint8_t* p, std::uint8_t t) {
  switch (t) {
    case kInt8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case kUint8: return *p;
    case kInt16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case kUint16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case kInt32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case kUint32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case kFloat32: { float v; std::memcpy(&v, p, 4); return v; }
    case kFloat64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return 0;
  }
}

Field field(const char* name, std::uint32_t offset, std::uint8_t type) {
  Field f;
  f.name(name);
  f.offset(offset);
  f.datatype(type);
  f.count(1);
  return f;
}

}  // namespace

bool from_ros(const sensor_msgs::msg::dds_::PointCloud2_& m, PointCloud* out, Timestamp* stamp, std::string* why,
              std::size_t* dropped_nonfinite) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  if (m.is_bigendian()) {
    *why = "big-endian point data is not supported";
    return false;
  }
  const std::uint64_t points = static_cast<std::uint64_t>(m.width()) * m.height();
  const std::uint64_t step = m.point_step();
  if (points > 0 && (step == 0 || static_cast<std::uint64_t>(m.row_step()) < step * m.width())) {
    *why = "point_step " + std::to_string(step) + " / row_step " + std::to_string(m.row_step()) +
           " cannot hold " + std::to_string(m.width()) + " points a row";
    return false;
  }
  if (static_cast<std::uint64_t>(m.row_step()) * m.height() > m.data().size()) {
    *why = "data holds " + std::to_string(m.data().size()) + " bytes, row_step x height needs " +
           std::to_string(static_cast<std::uint64_t>(m.row_step()) * m.height());
    return false;
  }
  const Field *fx = nullptr, *fy = nullptr, *fz = nullptr, *fi = nullptr, *fr = nullptr, *ft = nullptr;
  for (const Field& f : m.fields()) {
    const std::size_t size = datatype_size(f.datatype());
    if (size == 0 || f.offset() + size > step) {
      *why = "field '" + f.name() + "' (datatype " + std::to_string(static_cast<int>(f.datatype())) + " at offset " +
             std::to_string(f.offset()) + ") does not fit a " + std::to_string(step) + "-byte point";
      return false;
    }
    const std::string& n = f.name();
    if (n == "x") fx = &f;
    else if (n == "y") fy = &f;
    else if (n == "z") fz = &f;
    else if (n == "intensity" || n == "reflectivity") { if (!fi || n == "intensity") fi = &f; }
    else if (n == "ring" || n == "channel") fr = &f;
    else if (n == "time" || n == "t" || n == "time_offset") ft = &f;  // offsets; "timestamp" is absolute
  }
  const char* names[] = {"x", "y", "z"};
  const Field* xyz[] = {fx, fy, fz};
  for (int k = 0; k < 3; ++k)
    if (!xyz[k] || (xyz[k]->datatype() != kFloat32 && xyz[k]->datatype() != kFloat64)) {
      *why = std::string("field ") + names[k] +
             (xyz[k] ? " has datatype " + std::to_string(static_cast<int>(xyz[k]->datatype())) : std::string(" is missing")) +
             ": fields x, y and z must be FLOAT32 (7) or FLOAT64 (8)";
      return false;
    }
  out->frame_id = m.header().frame_id().empty() ? "vehicle" : m.header().frame_id();
  out->rings = 0;
  out->points.clear();
  out->points.reserve(static_cast<std::size_t>(points));
  std::size_t dropped = 0;
  std::uint16_t max_ring = 0;
  for (std::uint32_t row = 0; row < m.height(); ++row) {
    const std::uint8_t* base = m.data().data() + static_cast<std::size_t>(row) * m.row_step();
    for (std::uint32_t col = 0; col < m.width(); ++col) {
      const std::uint8_t* p = base + static_cast<std::size_t>(col) * step;
      CloudPoint q;
      q.x = static_cast<float>(read_field(p + fx->offset(), fx->datatype()));
      q.y = static_cast<float>(read_field(p + fy->offset(), fy->datatype()));
      q.z = static_cast<float>(read_field(p + fz->offset(), fz->datatype()));
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) { ++dropped; continue; }
      if (fi) q.intensity = static_cast<float>(read_field(p + fi->offset(), fi->datatype()));
      if (fr) {
        const double r = read_field(p + fr->offset(), fr->datatype());
        q.ring = r >= 0 && r <= 65535 ? static_cast<std::uint16_t>(r) : 0;
        max_ring = std::max(max_ring, q.ring);
      }
      if (ft) {
        double t = read_field(p + ft->offset(), ft->datatype());
        // Integer offsets are nanoseconds (Ouster's t), floats seconds.
        if (ft->datatype() != kFloat32 && ft->datatype() != kFloat64) t *= 1e-9;
        q.time = std::isfinite(t) ? static_cast<float>(t) : 0.0f;
      }
      out->points.push_back(q);
    }
  }
  if (fr && !out->points.empty()) out->rings = static_cast<std::uint16_t>(max_ring + 1);
  if (dropped_nonfinite) *dropped_nonfinite = dropped;
  return true;
}

sensor_msgs::msg::dds_::PointCloud2_ to_ros(const PointCloud& c, Timestamp stamp, const std::string& frame_id) {
  sensor_msgs::msg::dds_::PointCloud2_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id(frame_id);
  m.height(1);
  m.width(static_cast<std::uint32_t>(c.points.size()));
  m.fields({field("x", 0, kFloat32), field("y", 4, kFloat32), field("z", 8, kFloat32),
            field("intensity", 12, kFloat32), field("ring", 16, kUint16), field("time", 20, kFloat32)});
  m.is_bigendian(false);
  m.point_step(sizeof(CloudPoint));
  m.row_step(static_cast<std::uint32_t>(sizeof(CloudPoint) * c.points.size()));
  m.data().resize(sizeof(CloudPoint) * c.points.size());
  if (!c.points.empty()) std::memcpy(m.data().data(), c.points.data(), m.data().size());
  m.is_dense(true);
  return m;
}

}  // namespace roadwork::dds
