// Encoder for ECU object data (0x2280) and message framing (data header + payload).
#include <algorithm>
#include <cstring>

#include "ibeo_protocol.h"

namespace roadwork::ibeo {

namespace {

constexpr std::size_t kMaxObjects = 0xFFFF;   // the count is 16 bits
constexpr std::size_t kMaxContourPoints = 0xFF;  // the per-object count is 8 bits
constexpr std::uint16_t kRefPointObjectCenter = 9;
constexpr std::uint16_t kRefPointUnknown = 0xFF;

class BigEndianWriter {
 public:
  explicit BigEndianWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void f32(double v) {
    const float f = float(v);
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    u32(bits);
  }
  void point(const Point2& p) {
    f32(p.x);
    f32(p.y);
  }
  void zeros(std::size_t n) { out_.insert(out_.end(), n, 0); }

 private:
  void put(std::uint64_t v, std::size_t bytes) {
    for (std::size_t i = bytes; i > 0; --i) out_.push_back(std::uint8_t(v >> (8 * (i - 1))));
  }
  std::vector<std::uint8_t>& out_;
};

}  // namespace

std::vector<std::uint8_t> encode_objects_ecu_et(const ObjectList& list) {
  const std::size_t count = std::min(list.objects.size(), kMaxObjects);
  std::size_t bytes = 10;
  for (std::size_t i = 0; i < count; ++i) {
    bytes += 168 + 8 * std::min(list.objects[i].contour.size(), kMaxContourPoints);
  }
  std::vector<std::uint8_t> out;
  out.reserve(bytes);
  BigEndianWriter w(out);
  w.u64(list.scan_start.raw);
  w.u16(std::uint16_t(count));
  for (std::size_t i = 0; i < count; ++i) {
    const Object& o = list.objects[i];
    const std::size_t points = std::min(o.contour.size(), kMaxContourPoints);
    w.u16(std::uint16_t(o.id & 0xFFFFu));
    w.u16(o.flags);
    w.u32(o.age);
    w.u64(0);   // object time stamp
    w.u16(0);   // prediction age
    w.u8(o.classification <= 0xFF ? std::uint8_t(o.classification) : 0);
    w.u8(0);    // classification certainty
    w.u32(0);   // classification age
    w.zeros(16);  // bounding box centre and size
    w.point(o.box_center);
    w.zeros(8);   // object box centre sigma
    w.point(o.box_size);
    w.zeros(8);   // object box size sigma
    w.f32(o.yaw);
    w.zeros(4);   // orientation sigma
    w.zeros(16);  // relative velocity and its sigma
    w.point(o.velocity);
    w.zeros(8);   // absolute velocity sigma
    w.zeros(18);  // reserved block
    w.u8(std::uint8_t(points));
    w.u8(0);      // index of closest point
    const bool at_center = o.reference.x == o.box_center.x && o.reference.y == o.box_center.y;
    w.u16(at_center ? kRefPointObjectCenter : kRefPointUnknown);
    w.point(o.reference);
    w.zeros(8);   // reference point sigma
    w.zeros(4);   // correlation coefficient
    w.zeros(8);   // reserved
    w.u16(0);     // object priority
    w.zeros(4);   // existence measure
    for (std::size_t p = 0; p < points; ++p) w.point(o.contour[p]);
  }
  return out;
}

std::vector<std::uint8_t> frame_message(std::uint8_t device_id, std::uint16_t data_type, NtpTime time,
                                        std::uint32_t previous_size, const std::vector<std::uint8_t>& payload) {
  Header h;
  h.previous_size = previous_size;
  h.payload_size = std::uint32_t(payload.size());
  h.device_id = device_id;
  h.data_type = data_type;
  h.time = time;
  std::vector<std::uint8_t> out(kHeaderSize + payload.size());
  encode_header(h, out.data());
  std::copy(payload.begin(), payload.end(), out.begin() + std::ptrdiff_t(kHeaderSize));
  return out;
}

}  // namespace roadwork::ibeo
