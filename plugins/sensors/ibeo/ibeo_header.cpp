// The data header, NTP time, the bounds-checked byte reader, and the stream resynchronizer.
#include "ibeo_protocol.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace roadwork::ibeo {

namespace {

constexpr std::uint8_t kMagicBytes[4] = {0xAF, 0xFE, 0xC0, 0xC2};
constexpr double kTwoTo32 = 4294967296.0;

std::uint32_t read_be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

void write_be(std::uint8_t* out, std::uint64_t value, std::size_t bytes) {
  for (std::size_t i = 0; i < bytes; ++i) out[i] = std::uint8_t(value >> (8 * (bytes - 1 - i)));
}

// Offset of the first magic word at or after `from` in [data, data + size), or size if none.
std::size_t find_magic(const std::uint8_t* data, std::size_t size, std::size_t from) {
  while (from + 4 <= size) {
    const void* hit = std::memchr(data + from, kMagicBytes[0], size - from - 3);
    if (!hit) return size;
    const std::size_t at = std::size_t(static_cast<const std::uint8_t*>(hit) - data);
    if (std::memcmp(data + at, kMagicBytes, 4) == 0) return at;
    from = at + 1;
  }
  return size;
}

// Length of the longest suffix of [data, data + size) that is a proper prefix of the magic word:
// those bytes may be the start of a magic word whose rest has not arrived yet.
std::size_t magic_prefix_suffix(const std::uint8_t* data, std::size_t size) {
  for (std::size_t n = std::min<std::size_t>(3, size); n > 0; --n) {
    if (std::memcmp(data + size - n, kMagicBytes, n) == 0) return n;
  }
  return 0;
}

}  // namespace

const char* data_type_name(std::uint16_t type) {
  switch (static_cast<DataType>(type)) {
    case DataType::kScanLux: return "ScanLux";
    case DataType::kObjectsLux: return "ObjectsLux";
    case DataType::kObjectsEcu: return "ObjectsEcu";
    case DataType::kObjectsEcuEt: return "ObjectsEcuEt";
  }
  return "unknown";
}

bool is_known_data_type(std::uint16_t type) {
  switch (static_cast<DataType>(type)) {
    case DataType::kScanLux:
    case DataType::kObjectsLux:
    case DataType::kObjectsEcu:
    case DataType::kObjectsEcuEt: return true;
  }
  return false;
}

// ---- NTP time ----

double NtpTime::seconds_since_1900() const {
  return double(raw >> 32) + double(raw & 0xFFFFFFFFu) / kTwoTo32;
}

double NtpTime::unix_seconds() const { return seconds_since_1900() - double(kNtpUnixEpochOffset); }

NtpTime NtpTime::from_unix(double s) {
  NtpTime t;
  const double since_1900 = s + double(kNtpUnixEpochOffset);
  if (!(since_1900 > 0)) return t;  // also NaN
  if (since_1900 >= kTwoTo32) {
    t.raw = std::numeric_limits<std::uint64_t>::max();
    return t;
  }
  double whole = std::floor(since_1900);
  double fraction = std::round((since_1900 - whole) * kTwoTo32);
  if (fraction >= kTwoTo32) {  // rounding carried into the seconds
    fraction = 0;
    whole += 1;
    if (whole >= kTwoTo32) {
      t.raw = std::numeric_limits<std::uint64_t>::max();
      return t;
    }
  }
  t.raw = (std::uint64_t(whole) << 32) | std::uint64_t(fraction);
  return t;
}

// ---- data header ----

Result<Header> parse_header(const std::uint8_t* data, std::size_t size) {
  if (size < kHeaderSize) {
    return failure<Header>({"data header: expected " + std::to_string(kHeaderSize) + " bytes, got " +
                                std::to_string(size),
                            size});
  }
  const std::uint32_t magic = read_be32(data);
  if (magic != kMagic) {
    char text[96];
    std::snprintf(text, sizeof text, "data header: expected magic word 0xAFFEC0C2 at offset 0, got 0x%08X",
                  unsigned(magic));
    return failure<Header>({text, 0});
  }
  Header h;
  h.previous_size = read_be32(data + 4);
  h.payload_size = read_be32(data + 8);
  // data[12] is reserved
  h.device_id = data[13];
  h.data_type = std::uint16_t((data[14] << 8) | data[15]);
  h.time.raw = (std::uint64_t(read_be32(data + 16)) << 32) | read_be32(data + 20);
  if (h.payload_size > kMaxPayload) {
    return failure<Header>({"data header: expected a payload size of at most " + std::to_string(kMaxPayload) +
                                " bytes at offset 8, got " + std::to_string(h.payload_size),
                            8});
  }
  return success(h);
}

void encode_header(const Header& h, std::uint8_t out[kHeaderSize]) {
  write_be(out + 0, kMagic, 4);
  write_be(out + 4, h.previous_size, 4);
  write_be(out + 8, h.payload_size, 4);
  out[12] = 0;
  out[13] = h.device_id;
  write_be(out + 14, h.data_type, 2);
  write_be(out + 16, h.time.raw, 8);
}

// ---- ByteReader ----

ByteReader::ByteReader(const std::uint8_t* data, std::size_t size, ByteOrder order)
    : data_(data), size_(data ? size : 0), order_(order) {}

void ByteReader::set_item(const char* kind, std::size_t index) {
  item_kind_ = kind;
  item_index_ = index;
}

void ByteReader::clear_item() { item_kind_ = nullptr; }

std::string ByteReader::prefix() const {
  if (!item_kind_) return {};
  return std::string(item_kind_) + " " + std::to_string(item_index_) + ": ";
}

void ByteReader::fail(const std::string& what, std::size_t offset) {
  if (failed_) return;
  failed_ = true;
  error_.what = prefix() + what;
  error_.offset = offset;
}

const std::uint8_t* ByteReader::take(std::size_t n, const char* field) {
  if (failed_) return nullptr;
  if (n > size_ - pos_) {
    fail("expected " + std::to_string(n) + " bytes for " + field + " at offset " + std::to_string(pos_) +
             ", but the payload ends at " + std::to_string(size_),
         pos_);
    return nullptr;
  }
  const std::uint8_t* p = data_ + pos_;
  pos_ += n;
  return p;
}

std::uint64_t ByteReader::read_unsigned(std::size_t n, const char* field) {
  const std::uint8_t* p = take(n, field);
  if (!p) return 0;
  std::uint64_t v = 0;
  if (order_ == ByteOrder::kBig) {
    for (std::size_t i = 0; i < n; ++i) v = (v << 8) | p[i];
  } else {
    for (std::size_t i = n; i > 0; --i) v = (v << 8) | p[i - 1];
  }
  return v;
}

std::uint8_t ByteReader::u8(const char* field) { return std::uint8_t(read_unsigned(1, field)); }
std::uint16_t ByteReader::u16(const char* field) { return std::uint16_t(read_unsigned(2, field)); }
std::int16_t ByteReader::i16(const char* field) {
  const std::uint16_t u = u16(field);
  std::int16_t s;
  std::memcpy(&s, &u, sizeof s);  // two's complement reinterpretation without UB
  return s;
}
std::uint32_t ByteReader::u32(const char* field) { return std::uint32_t(read_unsigned(4, field)); }
std::uint64_t ByteReader::u64(const char* field) { return read_unsigned(8, field); }

double ByteReader::f32(const char* field) {
  const std::size_t at = pos_;
  const std::uint32_t bits = u32(field);
  if (failed_) return 0;
  float f;
  std::memcpy(&f, &bits, sizeof f);
  if (!std::isfinite(f)) {
    fail(std::string("expected a finite float for ") + field + " at offset " + std::to_string(at) + ", got " +
             (std::isnan(f) ? "NaN" : "infinity"),
         at);
    return 0;
  }
  return double(f);
}

void ByteReader::skip(std::size_t n, const char* field) { take(n, field); }

// ---- StreamReader ----

void StreamReader::feed(const std::uint8_t* data, std::size_t size) {
  if (!data || size == 0) return;
  compact();
  buffer_.insert(buffer_.end(), data, data + size);
  drop_garbage_before_magic();
}

void StreamReader::discard(std::size_t n) {
  head_ += n;
  skipped_ += n;
  if (n > 0) lost_ = true;
}

void StreamReader::drop_garbage_before_magic() {
  const std::size_t end = buffer_.size();
  const std::size_t at = find_magic(buffer_.data(), end, head_);
  if (at < end) {
    discard(at - head_);
    return;
  }
  // No magic word: keep only a tail that could be the start of one.
  const std::size_t keep = magic_prefix_suffix(buffer_.data() + head_, end - head_);
  discard(end - head_ - keep);
}

void StreamReader::compact() {
  if (head_ == 0) return;
  if (head_ == buffer_.size()) {
    buffer_.clear();
    head_ = 0;
    return;
  }
  // Moving the unread bytes costs as much as the bytes already consumed, so the total stays linear.
  if (head_ >= buffer_.size() - head_ || head_ >= (1u << 20)) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + std::ptrdiff_t(head_));
    head_ = 0;
  }
}

std::optional<Message> StreamReader::next() {
  for (;;) {
    drop_garbage_before_magic();
    if (buffered() < kHeaderSize) return std::nullopt;
    const std::uint8_t* start = buffer_.data() + head_;
    const Result<Header> header = parse_header(start, kHeaderSize);
    if (!header.ok()) {
      discard(1);  // a magic word with an absurd size: not a real header, look further
      continue;
    }
    const std::size_t total = kHeaderSize + header.value->payload_size;
    if (buffered() < total) return std::nullopt;
    Message m;
    m.header = *header.value;
    m.payload.assign(start + kHeaderSize, start + total);
    head_ += total;
    if (lost_) {
      ++resyncs_;
      lost_ = false;
    }
    compact();
    return m;
  }
}

std::uint64_t StreamReader::skipped_bytes() const { return skipped_; }
std::uint64_t StreamReader::resyncs() const { return resyncs_; }
std::size_t StreamReader::buffered() const { return buffer_.size() - head_; }

}  // namespace roadwork::ibeo
