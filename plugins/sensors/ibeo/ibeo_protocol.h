// Ibeo LUX / ECU binary protocol: the 24-byte data header, decoders for the scan and object data
// types the LUX and the ECU send, an encoder for ECU object data (0x2280), and a resynchronizing
// reader for byte streams. Framework-free: standard library only. Field tables: FORMAT.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace roadwork::ibeo {

constexpr std::uint32_t kMagic = 0xAFFEC0C2u;
constexpr std::size_t kHeaderSize = 24;
constexpr std::uint32_t kMaxPayload = 16u << 20;  // anything larger is treated as corrupt

enum class DataType : std::uint16_t {
  kScanLux = 0x2202,
  kObjectsLux = 0x2221,
  kObjectsEcu = 0x2225,
  kObjectsEcuEt = 0x2280,
};
const char* data_type_name(std::uint16_t type);  // "ScanLux", ..., or "unknown"
bool is_known_data_type(std::uint16_t type);

// NTP time stamp: 32.32 fixed point, seconds since 1900-01-01 00:00 UTC and a binary fraction.
struct NtpTime {
  std::uint64_t raw = 0;
  double seconds_since_1900() const;
  double unix_seconds() const;
  static NtpTime from_unix(double s);  // clamps to the representable range [1900, 2036)
};
constexpr std::uint64_t kNtpUnixEpochOffset = 2208988800u;  // seconds from 1900 to 1970

struct Header {
  std::uint32_t previous_size = 0;  // payload size of the previous message in a file, 0 if none
  std::uint32_t payload_size = 0;   // header excluded
  std::uint8_t device_id = 0;
  std::uint16_t data_type = 0;
  NtpTime time;
};

// A parse failure: what was wrong and where (byte offset into the message payload, or into the
// stream / file).
struct Error {
  std::string what;
  std::size_t offset = 0;
};

template <class T>
struct Result {  // value or error; keep it tiny
  std::optional<T> value;
  Error error;
  bool ok() const { return value.has_value(); }
};

template <class T>
Result<T> success(T value) {
  Result<T> r;
  r.value.emplace(std::move(value));
  return r;
}
template <class T>
Result<T> failure(Error error) {
  Result<T> r;
  r.error = std::move(error);
  return r;
}

Result<Header> parse_header(const std::uint8_t* data, std::size_t size);  // checks magic, size <= kMaxPayload
void encode_header(const Header& h, std::uint8_t out[kHeaderSize]);

// Bounds-checked reader over one buffer, used by every decoder. The first failure sticks: later
// reads return 0 and leave the error unchanged, so a decoder may read a fixed block and check
// ok() once, but must check it before using a value as a count or an index.
enum class ByteOrder { kBig, kLittle };
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size, ByteOrder order);

  std::uint8_t u8(const char* field);
  std::uint16_t u16(const char* field);
  std::int16_t i16(const char* field);
  std::uint32_t u32(const char* field);
  std::uint64_t u64(const char* field);
  double f32(const char* field);  // IEEE single; NaN or infinity is an error
  void skip(std::size_t n, const char* field);

  // Names the item being read (e.g. "object", 2) so that errors say which one was broken.
  void set_item(const char* kind, std::size_t index);
  void clear_item();
  // Records a semantic error (a count that cannot fit, a value out of range) at `offset`.
  void fail(const std::string& what, std::size_t offset);

  bool ok() const { return !failed_; }
  const Error& error() const { return error_; }
  std::size_t offset() const { return pos_; }
  std::size_t size() const { return size_; }
  std::size_t remaining() const { return size_ - pos_; }

 private:
  const std::uint8_t* take(std::size_t n, const char* field);
  std::uint64_t read_unsigned(std::size_t n, const char* field);
  std::string prefix() const;

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  ByteOrder order_;
  const char* item_kind_ = nullptr;
  std::size_t item_index_ = 0;
  bool failed_ = false;
  Error error_;
};

struct Point2 {
  double x = 0, y = 0;  // metres
};

struct Object {
  std::uint32_t id = 0;              // 16-bit on the wire for most types; widened here
  std::uint32_t age = 0;             // scans (or cycles) since first seen
  std::uint16_t classification = 0;  // 0 unclassified, 1 unknown small, 2 unknown big, 3 pedestrian,
                                     // 4 bike, 5 car, 6 truck (per type: FORMAT.md)
  std::uint16_t flags = 0;
  Point2 reference;                  // reference point (m)
  Point2 box_center;                 // object box centre (m)
  Point2 box_size;                   // length (along the box heading), width (m)
  double yaw = 0;                    // object box orientation (rad)
  Point2 velocity;                   // absolute velocity (m/s)
  std::vector<Point2> contour;       // ordered contour points (m)
};

struct ObjectList {
  std::uint16_t data_type = 0;  // which wire type it came from
  NtpTime scan_start;           // from the list header where the type has one, else the data header time
  std::vector<Object> objects;
};

struct ScanPoint {
  std::uint8_t layer = 0, echo = 0, flags = 0;
  double x = 0, y = 0, z = 0;   // sensor frame (m): x forward, y left, z up
  double distance = 0;          // radial distance (m)
  double horizontal_angle = 0;  // rad, counter-clockwise from x
  double echo_width = 0;        // echo pulse width (m)
};

struct Scan {
  std::uint16_t scan_number = 0;
  NtpTime start, end;
  std::vector<ScanPoint> points;
  // Scan header fields, converted to SI units.
  std::uint16_t scanner_status = 0;
  std::uint16_t flags = 0;  // bit 10: rear mirror side
  std::uint16_t angle_ticks_per_rotation = 0;
  double start_angle = 0, end_angle = 0;                 // rad
  double mounting_yaw = 0, mounting_pitch = 0, mounting_roll = 0;  // rad
  double mounting_x = 0, mounting_y = 0, mounting_z = 0;           // m
};

// LUX layer elevation (rad): four layers 0.8 deg apart, symmetric about the horizontal plane.
double lux_layer_elevation(std::uint8_t layer);

// Decoders take the payload (after the 24-byte header). Every read is bounds checked against
// `size`; every allocation is bounded by what `size` can hold (a count field larger than the
// payload can carry is an error, reported before anything is allocated). Non-finite floats in
// the fields an Object carries are an error. Bytes after the last item are an error too.
Result<ObjectList> decode_objects_ecu_et(const std::uint8_t* payload, std::size_t size);  // 0x2280
Result<ObjectList> decode_objects_ecu(const std::uint8_t* payload, std::size_t size);     // 0x2225
Result<ObjectList> decode_objects_lux(const std::uint8_t* payload, std::size_t size);     // 0x2221
Result<ObjectList> decode_objects(std::uint16_t data_type, const std::uint8_t* payload,
                                  std::size_t size);  // dispatch; error for non-object types
Result<Scan> decode_scan_lux(const std::uint8_t* payload, std::size_t size);  // 0x2202

// 0x2280 payload for the list; fields the Object does not carry are written as zero / "unknown".
// The wire is narrower than Object: ids keep their low 16 bits, classification values above 255
// become 0, at most 65535 objects and 255 contour points per object are written, doubles become
// floats.
std::vector<std::uint8_t> encode_objects_ecu_et(const ObjectList& list);
// Header + payload, ready to write to a file or socket.
std::vector<std::uint8_t> frame_message(std::uint8_t device_id, std::uint16_t data_type, NtpTime time,
                                        std::uint32_t previous_size,
                                        const std::vector<std::uint8_t>& payload);

// Finds messages in a byte stream that may start mid-message, contain garbage, or arrive in
// pieces (TCP). feed() appends bytes; next() returns the next complete message or nothing yet.
// After garbage or a corrupt header it scans forward for the next magic word and counts skipped
// bytes. Garbage is dropped as soon as it is recognised, so what stays buffered is at most one
// incomplete message plus whatever was fed since the last next() that returned nothing: drain
// next() after every feed() and the buffer stays below kHeaderSize + kMaxPayload + one feed.
struct Message {
  Header header;
  std::vector<std::uint8_t> payload;
};
class StreamReader {
 public:
  void feed(const std::uint8_t* data, std::size_t size);
  std::optional<Message> next();
  std::uint64_t skipped_bytes() const;  // bytes discarded while resyncing
  std::uint64_t resyncs() const;        // times it lost and found the magic word
  std::size_t buffered() const;

 private:
  void discard(std::size_t n);  // drops n bytes from the front as garbage
  void drop_garbage_before_magic();
  void compact();

  std::vector<std::uint8_t> buffer_;
  std::size_t head_ = 0;  // first unread byte in buffer_
  std::uint64_t skipped_ = 0;
  std::uint64_t resyncs_ = 0;
  bool lost_ = false;  // bytes were discarded since the last good header
};

// Per-type counts for `info`-style summaries.
struct Counts {
  std::map<std::uint16_t, std::uint64_t> messages_per_type;
  std::uint64_t skipped_unknown = 0, decode_errors = 0;
};
// Counts one message: per type, and for the known types whether it decodes.
void tally(Counts& counts, const Message& message);

}  // namespace roadwork::ibeo
