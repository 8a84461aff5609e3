// Object list decoders: 0x2280 (ECU, extended tracking), 0x2225 (ECU), 0x2221 (LUX).
// Each object's size depends on its contour count, so each object starts where the previous one
// was parsed to end; layouts are in FORMAT.md.
#include <cmath>
#include <cstdio>

#include "ibeo_protocol.h"

namespace roadwork::ibeo {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCentimetre = 0.01;
constexpr double kCentidegree = kPi / 18000.0;

constexpr std::size_t kEcuEtObjectSize = 168;  // 0x2280 object without contour points
constexpr std::size_t kEcuObjectSize = 132;    // 0x2225
constexpr std::size_t kLuxObjectSize = 58;     // 0x2221
constexpr std::size_t kFloatPointSize = 8;
constexpr std::size_t kCmPointSize = 4;
constexpr std::uint16_t kLuxContourCountMeansOne = 0xFFFF;  // the LUX sends this for a single point

std::string hex16(std::uint16_t v) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%04X", unsigned(v));
  return text;
}

// A count is only trusted once the bytes it promises are known to be there, so that a corrupt
// count cannot make us allocate more than the payload could ever hold.
bool count_fits(ByteReader& r, std::size_t count, std::size_t item_size, std::size_t count_offset,
                const char* count_name, const char* item_name) {
  if (!r.ok()) return false;
  if (count <= r.remaining() / item_size) return true;
  r.fail(std::string(count_name) + " " + std::to_string(count) + " at offset " + std::to_string(count_offset) +
             " needs at least " + std::to_string(count * item_size) + " bytes of " + item_name + ", but only " +
             std::to_string(r.remaining()) + " bytes follow at offset " + std::to_string(r.offset()),
         count_offset);
  return false;
}

bool ends_here(ByteReader& r, std::size_t objects) {
  if (!r.ok()) return false;
  r.clear_item();
  if (r.remaining() == 0) return true;
  r.fail("expected the payload to end at offset " + std::to_string(r.offset()) + " after " +
             std::to_string(objects) + " objects, but it is " + std::to_string(r.size()) + " bytes long",
         r.offset());
  return false;
}

std::size_t read_list_header(ByteReader& r, ObjectList& list, std::size_t min_object_size) {
  list.scan_start.raw = r.u64("list time stamp");
  const std::size_t count_offset = r.offset();
  const std::size_t count = r.u16("number of objects");
  if (!count_fits(r, count, min_object_size, count_offset, "object count", "objects")) return 0;
  list.objects.reserve(count);
  return count;
}

void read_float_contour(ByteReader& r, Object& o, std::size_t count, std::size_t count_offset) {
  if (!count_fits(r, count, kFloatPointSize, count_offset, "contour point count", "contour points")) return;
  o.contour.resize(count);
  for (Point2& p : o.contour) {
    p.x = r.f32("contour point x");
    p.y = r.f32("contour point y");
  }
}

Point2 read_float_point(ByteReader& r, const char* x_name, const char* y_name) {
  Point2 p;
  p.x = r.f32(x_name);
  p.y = r.f32(y_name);
  return p;
}

Point2 read_cm_point(ByteReader& r, const char* x_name, const char* y_name) {
  Point2 p;
  p.x = r.i16(x_name) * kCentimetre;
  p.y = r.i16(y_name) * kCentimetre;
  return p;
}

// The fields 0x2280 and 0x2225 share, from the object id to the reserved block before the
// contour count; the two types differ only in what the 2 bytes after the time stamp hold.
void read_ecu_object_head(ByteReader& r, Object& o, const char* age_field) {
  o.id = r.u16("object id");
  o.flags = r.u16("flags");
  o.age = r.u32("object age");
  r.skip(8, "object time stamp");
  r.skip(2, age_field);
  o.classification = r.u8("classification");
  r.skip(1, "classification certainty");
  r.skip(4, "classification age");
  r.skip(16, "bounding box centre and size");
  o.box_center = read_float_point(r, "object box centre x", "object box centre y");
  r.skip(8, "object box centre sigma");
  o.box_size = read_float_point(r, "object box length", "object box width");
  r.skip(8, "object box size sigma");
  o.yaw = r.f32("object box orientation");
  r.skip(4, "object box orientation sigma");
  r.skip(16, "relative velocity and its sigma");
  o.velocity = read_float_point(r, "absolute velocity x", "absolute velocity y");
  r.skip(8, "absolute velocity sigma");
  r.skip(18, "reserved block");
}

}  // namespace

Result<ObjectList> decode_objects_ecu_et(const std::uint8_t* payload, std::size_t size) {
  ByteReader r(payload, size, ByteOrder::kBig);
  ObjectList list;
  list.data_type = std::uint16_t(DataType::kObjectsEcuEt);
  const std::size_t count = read_list_header(r, list, kEcuEtObjectSize);
  for (std::size_t i = 0; i < count && r.ok(); ++i) {
    r.set_item("object", i);
    Object& o = list.objects.emplace_back();
    read_ecu_object_head(r, o, "prediction age");
    const std::size_t count_offset = r.offset();
    const std::size_t points = r.u8("number of contour points");
    r.skip(1, "index of closest point");
    r.skip(2, "reference point location");
    o.reference = read_float_point(r, "reference point x", "reference point y");
    r.skip(8, "reference point sigma");
    r.skip(4, "reference point correlation coefficient");
    r.skip(8, "reserved");
    r.skip(2, "object priority");
    r.skip(4, "object existence measure");
    read_float_contour(r, o, points, count_offset);
  }
  if (!ends_here(r, count)) return failure<ObjectList>(r.error());
  return success(std::move(list));
}

Result<ObjectList> decode_objects_ecu(const std::uint8_t* payload, std::size_t size) {
  ByteReader r(payload, size, ByteOrder::kBig);
  ObjectList list;
  list.data_type = std::uint16_t(DataType::kObjectsEcu);
  const std::size_t count = read_list_header(r, list, kEcuObjectSize);
  for (std::size_t i = 0; i < count && r.ok(); ++i) {
    r.set_item("object", i);
    Object& o = list.objects.emplace_back();
    read_ecu_object_head(r, o, "hidden status age");
    const std::size_t count_offset = r.offset();
    const std::size_t points = r.u8("number of contour points");
    r.skip(1, "index of closest point");
    o.reference = o.box_center;  // this type has no separate reference point
    read_float_contour(r, o, points, count_offset);
  }
  if (!ends_here(r, count)) return failure<ObjectList>(r.error());
  return success(std::move(list));
}

Result<ObjectList> decode_objects_lux(const std::uint8_t* payload, std::size_t size) {
  ByteReader r(payload, size, ByteOrder::kLittle);
  ObjectList list;
  list.data_type = std::uint16_t(DataType::kObjectsLux);
  const std::size_t count = read_list_header(r, list, kLuxObjectSize);
  for (std::size_t i = 0; i < count && r.ok(); ++i) {
    r.set_item("object", i);
    Object& o = list.objects.emplace_back();
    o.id = r.u16("object id");
    o.age = r.u16("object age");
    r.skip(2, "prediction age");
    r.skip(2, "relative time stamp");
    o.reference = read_cm_point(r, "reference point x", "reference point y");
    r.skip(4, "reference point sigma");
    r.skip(4, "closest point");
    r.skip(4, "bounding box centre");
    r.skip(4, "bounding box width and length");
    o.box_center = read_cm_point(r, "object box centre x", "object box centre y");
    o.box_size.x = r.u16("object box length") * kCentimetre;
    o.box_size.y = r.u16("object box width") * kCentimetre;
    o.yaw = r.i16("object box orientation") * kCentidegree;
    o.velocity = read_cm_point(r, "absolute velocity x", "absolute velocity y");  // cm/s
    r.skip(4, "absolute velocity sigma");
    r.skip(4, "relative velocity");
    o.classification = r.u16("classification");
    r.skip(2, "classification age");
    r.skip(2, "classification certainty");
    const std::size_t count_offset = r.offset();
    std::size_t points = r.u16("number of contour points");
    if (points == kLuxContourCountMeansOne) points = 1;
    if (!count_fits(r, points, kCmPointSize, count_offset, "contour point count", "contour points")) break;
    o.contour.resize(points);
    for (Point2& p : o.contour) p = read_cm_point(r, "contour point x", "contour point y");
  }
  if (!ends_here(r, count)) return failure<ObjectList>(r.error());
  return success(std::move(list));
}

Result<ObjectList> decode_objects(std::uint16_t data_type, const std::uint8_t* payload, std::size_t size) {
  switch (static_cast<DataType>(data_type)) {
    case DataType::kObjectsEcuEt: return decode_objects_ecu_et(payload, size);
    case DataType::kObjectsEcu: return decode_objects_ecu(payload, size);
    case DataType::kObjectsLux: return decode_objects_lux(payload, size);
    case DataType::kScanLux: break;
  }
  return failure<ObjectList>({"decode_objects: expected an object data type (0x2221, 0x2225 or 0x2280), got " +
                                  hex16(data_type) + " (" + data_type_name(data_type) + ")",
                              0});
}

void tally(Counts& counts, const Message& message) {
  const std::uint16_t type = message.header.data_type;
  ++counts.messages_per_type[type];
  if (!is_known_data_type(type)) {
    ++counts.skipped_unknown;
    return;
  }
  const bool ok = type == std::uint16_t(DataType::kScanLux)
                      ? decode_scan_lux(message.payload.data(), message.payload.size()).ok()
                      : decode_objects(type, message.payload.data(), message.payload.size()).ok();
  if (!ok) ++counts.decode_errors;
}

}  // namespace roadwork::ibeo
