// Fuzz target for the Ibeo protocol library: the input goes through the stream resynchronizer
// (in chunks whose size the input picks) and every decoder; a few invariants are checked.
//
// With -DIBEO_FUZZ_STANDALONE_MAIN it builds without libFuzzer:
//   ibeo_fuzz [FILE|DIR]...         runs each file (each file of each DIR) once
//   ibeo_fuzz                       runs the built-in seeds
//   ibeo_fuzz --write-seeds DIR     writes the built-in seeds to DIR (the checked-in corpus)
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ibeo_protocol.h"

namespace {

using roadwork::ibeo::Message;
using roadwork::ibeo::ObjectList;

[[noreturn]] void invariant_broken(const char* what) {
  std::fprintf(stderr, "ibeo_fuzz: invariant broken: %s\n", what);
  __builtin_trap();
}

bool same_objects(const ObjectList& a, const ObjectList& b) {
  if (a.scan_start.raw != b.scan_start.raw || a.objects.size() != b.objects.size()) return false;
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const auto& x = a.objects[i];
    const auto& y = b.objects[i];
    if (x.id != y.id || x.age != y.age || x.classification != y.classification || x.flags != y.flags ||
        x.reference.x != y.reference.x || x.reference.y != y.reference.y || x.box_center.x != y.box_center.x ||
        x.box_center.y != y.box_center.y || x.box_size.x != y.box_size.x || x.box_size.y != y.box_size.y ||
        x.yaw != y.yaw || x.velocity.x != y.velocity.x || x.velocity.y != y.velocity.y ||
        x.contour.size() != y.contour.size()) {
      return false;
    }
    for (std::size_t p = 0; p < x.contour.size(); ++p) {
      if (x.contour[p].x != y.contour[p].x || x.contour[p].y != y.contour[p].y) return false;
    }
  }
  return true;
}

void decode_all(std::uint16_t type, const std::uint8_t* data, std::size_t size) {
  using namespace roadwork::ibeo;
  if (type == std::uint16_t(DataType::kScanLux)) {
    const auto scan = decode_scan_lux(data, size);
    if (scan.ok() && scan.value->points.size() * 10 + 44 != size) invariant_broken("scan size");
    return;
  }
  const auto list = decode_objects(type, data, size);
  if (list.ok() && type == std::uint16_t(DataType::kObjectsEcuEt)) {
    // Whatever decodes must survive the encoder unchanged: every carried field fits the wire.
    const std::vector<std::uint8_t> again = encode_objects_ecu_et(*list.value);
    if (again.size() != size) invariant_broken("0x2280 re-encoded size");
    const auto back = decode_objects_ecu_et(again.data(), again.size());
    if (!back.ok() || !same_objects(*list.value, *back.value)) invariant_broken("0x2280 round trip");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace roadwork::ibeo;

  // The raw input as a header and as the payload of each type.
  (void)parse_header(data, size);
  for (DataType t : {DataType::kScanLux, DataType::kObjectsLux, DataType::kObjectsEcu, DataType::kObjectsEcuEt}) {
    decode_all(std::uint16_t(t), data, size);
  }
  (void)decode_objects(0x1234, data, size);

  // The raw input as a byte stream, fed in pieces; every byte must end up in a message, in the
  // skipped count, or still buffered.
  StreamReader reader;
  const std::size_t chunk = size == 0 ? 1 : std::size_t(data[0] % 64) + 1;
  std::uint64_t consumed = 0;
  Counts counts;
  for (std::size_t at = 0; at < size; at += chunk) {
    const std::size_t n = size - at < chunk ? size - at : chunk;
    reader.feed(data + at, n);
    while (std::optional<Message> m = reader.next()) {
      if (m->payload.size() != m->header.payload_size) invariant_broken("payload size");
      consumed += kHeaderSize + m->payload.size();
      decode_all(m->header.data_type, m->payload.data(), m->payload.size());
      tally(counts, *m);
    }
    if (reader.buffered() > kHeaderSize + kMaxPayload + chunk) invariant_broken("buffer bound");
  }
  if (consumed + reader.skipped_bytes() + reader.buffered() != size) invariant_broken("byte accounting");
  return 0;
}

#ifdef IBEO_FUZZ_STANDALONE_MAIN

#include <dirent.h>
#include <sys/stat.h>

#include <fstream>
#include <iterator>
#include <utility>

namespace {

using Bytes = std::vector<std::uint8_t>;

void put(Bytes& b, std::uint64_t v, std::size_t width, bool little) {
  for (std::size_t i = 0; i < width; ++i) {
    const std::size_t shift = 8 * (little ? i : width - 1 - i);
    b.push_back(std::uint8_t(v >> shift));
  }
}
void put_be_float(Bytes& b, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  put(b, u, 4, false);
}

Bytes framed(std::uint16_t type, const Bytes& payload, std::uint64_t ntp) {
  roadwork::ibeo::NtpTime t;
  t.raw = ntp;
  return roadwork::ibeo::frame_message(1, type, t, 0, payload);
}

Bytes seed_ecu_et_payload() {
  ObjectList list;
  list.scan_start.raw = 0xE3C5A2B100000000ull;
  for (int i = 0; i < 2; ++i) {
    roadwork::ibeo::Object o;
    o.id = std::uint32_t(10 + i);
    o.age = 5;
    o.classification = 5;
    o.box_center = {8.0 + i, -1.5};
    o.reference = o.box_center;
    o.box_size = {4.0, 1.8};
    o.yaw = 0.25;
    o.velocity = {3.0, 0.0};
    for (int p = 0; p <= 2 * i; ++p) o.contour.push_back({7.0 + i + 0.25 * p, -2.0 + 0.5 * p});
    list.objects.push_back(o);
  }
  return roadwork::ibeo::encode_objects_ecu_et(list);
}

Bytes seed_ecu_payload() {  // one 0x2225 object with two contour points, big-endian
  Bytes b;
  put(b, 0xE3C5A2B100000000ull, 8, false);
  put(b, 1, 2, false);
  Bytes o(132, 0);
  o[1] = 7;   // id
  o[18] = 6;  // truck
  b.insert(b.end(), o.begin(), o.end());
  b[10 + 130] = 2;
  put_be_float(b, 12.5f);
  put_be_float(b, 1.0f);
  put_be_float(b, 12.5f);
  put_be_float(b, 3.0f);
  return b;
}

Bytes seed_lux_objects_payload() {  // two 0x2221 objects, little-endian, with 1 and 3 points
  Bytes b;
  put(b, 0xE3C5A2B100000000ull, 8, true);
  put(b, 2, 2, true);
  for (std::uint16_t points : {std::uint16_t(1), std::uint16_t(3)}) {
    Bytes o(58, 0);
    o[0] = std::uint8_t(points);  // id
    o[28] = 0xE8;                 // object box centre x = 1000 cm
    o[29] = 0x03;
    o[56] = std::uint8_t(points);
    b.insert(b.end(), o.begin(), o.end());
    for (std::uint16_t p = 0; p < points; ++p) {
      put(b, 990 + 5 * p, 2, true);
      put(b, std::uint16_t(std::int16_t(-20 + 10 * p)), 2, true);
    }
  }
  return b;
}

Bytes seed_scan_payload() {  // three 0x2202 points, little-endian
  Bytes b;
  put(b, 77, 2, true);  // scan number
  put(b, 0, 2, true);
  put(b, 0, 2, true);
  put(b, 0xE3C5A2B100000000ull, 8, true);
  put(b, 0xE3C5A2B110000000ull, 8, true);
  put(b, 11520, 2, true);
  put(b, 1600, 2, true);
  put(b, std::uint16_t(std::int16_t(-1920)), 2, true);
  put(b, 3, 2, true);
  for (int i = 0; i < 7; ++i) put(b, 0, 2, true);  // mounting position, flags
  for (std::uint8_t layer = 0; layer < 3; ++layer) {
    b.push_back(std::uint8_t((layer & 1) << 4 | layer));
    b.push_back(layer == 2 ? 0x04 : 0x00);
    put(b, std::uint16_t(std::int16_t(-300 + 300 * layer)), 2, true);
    put(b, 1500 + 100 * layer, 2, true);
    put(b, 40, 2, true);
    put(b, 0, 2, true);
  }
  return b;
}

std::vector<std::pair<std::string, Bytes>> seeds() {
  std::vector<std::pair<std::string, Bytes>> out;
  const Bytes et = seed_ecu_et_payload();
  const Bytes ecu = seed_ecu_payload();
  const Bytes lux = seed_lux_objects_payload();
  const Bytes scan = seed_scan_payload();
  out.push_back({"msg_2280_objects_ecu_et", framed(0x2280, et, 0xE3C5A2B100000000ull)});
  out.push_back({"msg_2225_objects_ecu", framed(0x2225, ecu, 0xE3C5A2B100000000ull)});
  out.push_back({"msg_2221_objects_lux", framed(0x2221, lux, 0xE3C5A2B100000000ull)});
  out.push_back({"msg_2202_scan_lux", framed(0x2202, scan, 0xE3C5A2B100000000ull)});
  out.push_back({"payload_2280", et});
  out.push_back({"payload_2221", lux});
  out.push_back({"payload_2202", scan});
  Bytes stream = {0x13, 0x37, 0xAF, 0xFE};  // garbage with a partial magic word
  for (const auto& m : {framed(0x2202, scan, 1), framed(0x2805, Bytes{1, 2, 3}, 2), framed(0x2280, et, 3)}) {
    stream.insert(stream.end(), m.begin(), m.end());
    stream.push_back(0x55);
  }
  out.push_back({"stream_with_garbage", stream});
  return out;
}

bool read_file(const std::string& path, Bytes& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return true;
}

std::vector<std::string> expand(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return {path};
  std::vector<std::string> files;
  if (DIR* dir = ::opendir(path.c_str())) {
    while (const dirent* e = ::readdir(dir)) {
      const std::string name = e->d_name;
      if (name == "." || name == "..") continue;
      const std::string full = path + "/" + name;
      if (::stat(full.c_str(), &st) == 0 && S_ISREG(st.st_mode)) files.push_back(full);
    }
    ::closedir(dir);
  }
  return files;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--write-seeds") {
    for (const auto& [name, bytes] : seeds()) {
      const std::string path = std::string(argv[2]) + "/" + name;
      std::ofstream out(path, std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
      if (!out) {
        std::fprintf(stderr, "ibeo_fuzz: cannot write %s\n", path.c_str());
        return 1;
      }
    }
    return 0;
  }
  std::size_t runs = 0;
  if (argc == 1) {
    for (const auto& seed : seeds()) {
      LLVMFuzzerTestOneInput(seed.second.data(), seed.second.size());
      ++runs;
    }
  }
  for (int i = 1; i < argc; ++i) {
    for (const std::string& path : expand(argv[i])) {
      Bytes bytes;
      if (!read_file(path, bytes)) {
        std::fprintf(stderr, "ibeo_fuzz: cannot read %s\n", path.c_str());
        return 1;
      }
      LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
      ++runs;
    }
  }
  std::printf("ibeo_fuzz: %zu inputs ran without findings\n", runs);
  return runs > 0 ? 0 : 1;
}

#endif  // IBEO_FUZZ_STANDALONE_MAIN
