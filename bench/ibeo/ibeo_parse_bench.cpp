// Ibeo IDC parsing throughput against reading the file alone. The setup writes a synthetic ECU
// recording like a busy urban drive: 3 minutes at 12.5 Hz (2250 0x2280 messages), 100 objects per
// message with 4 to 32 contour points each (~70 MB). Then, per iteration over the whole file:
//   IoFloor/read               read() it into memory in 1 MiB blocks and touch every byte
//   IoFloor/mmap               mmap it and touch every byte
//   Parse/IdcFile              IdcFile::open (the index pass) + read + decode every message:
//                              what ibeo.idc_reader does before converting
//   Parse/IdcFileToSdk         ... + to_lidar_objects, all ibeo.idc_reader does but emit
//   Parse/Stream64k            the file's bytes (in memory) through StreamReader in 64 KiB pieces +
//                              decode: what ibeo.tcp_client does with what arrives
//   Parse/DecodeOnly           decode_objects_ecu_et on payloads already in memory
// MB_per_s is 1e6 bytes of the file per second.
//   build/bin/bench_ibeo_parse --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// The file was just written, so the page cache is warm: the floor is the memory's, not the disk's.
#include <benchmark/benchmark.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "ibeo_convert.h"
#include "ibeo_protocol.h"
#include "idc_file.h"

namespace {

namespace fs = std::filesystem;
namespace ibeo = roadwork::ibeo;

constexpr int kMessages = 2250;  // 3 min at 12.5 Hz
constexpr int kObjectsPerMessage = 100;
constexpr std::int64_t kStartNs = 1704067200000000000LL;
constexpr std::int64_t kCycleNs = 80000000;

std::string g_path;
std::uint64_t g_size = 0;

// Objects scattered over the 80 m ahead and 15 m either side, each an ordered contour of 4 to 32
// points along a short bent line, as the ECU reports barriers, cones, cars and walls.
ibeo::ObjectList synthetic_list(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> ahead(1.0, 80.0), side(-15.0, 15.0), heading(-3.14, 3.14), step(0.05, 0.6);
  std::uniform_int_distribution<int> points(4, 32), klass(0, 6);
  ibeo::ObjectList list;
  for (int i = 0; i < kObjectsPerMessage; ++i) {
    ibeo::Object o;
    o.id = std::uint32_t((n * 7 + i) % 65536);
    o.age = std::uint32_t(n % 1000);
    o.classification = std::uint16_t(klass(rng));
    o.box_center = {ahead(rng), side(rng)};
    o.reference = o.box_center;
    o.box_size = {step(rng) * 8, step(rng) * 2};
    o.yaw = heading(rng);
    o.velocity = {step(rng), -step(rng)};
    double x = o.box_center.x, y = o.box_center.y, a = o.yaw;
    for (int p = points(rng); p > 0; --p) {
      o.contour.push_back({x, y});
      a += 0.2 * (step(rng) - 0.3);
      x += step(rng) * std::cos(a);
      y += step(rng) * std::sin(a);
    }
    list.objects.push_back(std::move(o));
  }
  return list;
}

bool write_recording(const std::string& path) {
  auto writer = ibeo::IdcWriter::create(path);
  if (!writer.ok()) {
    std::fprintf(stderr, "bench_ibeo_parse: %s\n", writer.error.what.c_str());
    return false;
  }
  std::mt19937 rng(42);
  for (int n = 0; n < kMessages; ++n) {
    ibeo::ObjectList list = synthetic_list(rng, n);
    list.scan_start = ibeo::ntp_of_unix_ns(kStartNs + n * kCycleNs);
    if (auto e = writer.value->write(1, std::uint16_t(ibeo::DataType::kObjectsEcuEt), list.scan_start,
                                     ibeo::encode_objects_ecu_et(list))) {
      std::fprintf(stderr, "bench_ibeo_parse: %s\n", e->what.c_str());
      return false;
    }
  }
  if (auto e = writer.value->close()) {
    std::fprintf(stderr, "bench_ibeo_parse: %s\n", e->what.c_str());
    return false;
  }
  return true;
}

void count_bytes(benchmark::State& state) {
  state.SetBytesProcessed(std::int64_t(state.iterations() * g_size));
  state.counters["MB_per_s"] = benchmark::Counter(double(g_size) / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}

// Sums the bytes eight at a time: every byte is read, and the sum keeps the loop from vanishing.
std::uint64_t touch(const std::uint8_t* data, std::size_t n) {
  std::uint64_t sum = 0, word = 0;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::memcpy(&word, data + i, 8);
    sum += word;
  }
  for (; i < n; ++i) sum += data[i];
  return sum;
}

void IoFloorRead(benchmark::State& state) {
  std::vector<std::uint8_t> buffer(g_size);
  for (auto _ : state) {
    const int fd = ::open(g_path.c_str(), O_RDONLY | O_CLOEXEC);
    std::size_t at = 0;
    while (at < buffer.size()) {
      const ssize_t got = ::read(fd, buffer.data() + at, std::min<std::size_t>(1 << 20, buffer.size() - at));
      if (got <= 0) break;
      at += std::size_t(got);
    }
    ::close(fd);
    benchmark::DoNotOptimize(touch(buffer.data(), at));
  }
  count_bytes(state);
}

void IoFloorMmap(benchmark::State& state) {
  for (auto _ : state) {
    const int fd = ::open(g_path.c_str(), O_RDONLY | O_CLOEXEC);
    void* map = ::mmap(nullptr, g_size, PROT_READ, MAP_PRIVATE, fd, 0);
    ::close(fd);
    if (map == MAP_FAILED) {
      state.SkipWithError("mmap failed");
      return;
    }
    benchmark::DoNotOptimize(touch(static_cast<const std::uint8_t*>(map), g_size));
    ::munmap(map, g_size);
  }
  count_bytes(state);
}

void ParseIdcFile(benchmark::State& state, bool to_sdk) {
  std::size_t objects = 0;
  for (auto _ : state) {
    auto file = ibeo::IdcFile::open(g_path);
    if (!file.ok()) {
      state.SkipWithError(file.error.what.c_str());
      return;
    }
    for (std::size_t i = 0; i < file.value->index().size(); ++i) {
      auto m = file.value->read(i);
      auto list = ibeo::decode_objects(m.value->header.data_type, m.value->payload.data(), m.value->payload.size());
      if (!list.ok()) {
        state.SkipWithError(list.error.what.c_str());
        return;
      }
      objects += list.value->objects.size();
      if (to_sdk) {
        roadwork::LidarObjects out;
        std::string why;
        ibeo::to_lidar_objects(*list.value, &out, &why);
        benchmark::DoNotOptimize(out.objects.data());
      }
    }
  }
  benchmark::DoNotOptimize(objects);
  count_bytes(state);
}

std::vector<std::uint8_t> whole_file() {
  std::vector<std::uint8_t> bytes(g_size);
  std::FILE* f = std::fopen(g_path.c_str(), "rb");
  const std::size_t got = f ? std::fread(bytes.data(), 1, bytes.size(), f) : 0;
  if (f) std::fclose(f);
  bytes.resize(got);
  return bytes;
}

void ParseStream(benchmark::State& state) {
  const std::vector<std::uint8_t> bytes = whole_file();
  constexpr std::size_t kPiece = 64 * 1024;
  for (auto _ : state) {
    ibeo::StreamReader reader;
    std::size_t messages = 0;
    for (std::size_t at = 0; at < bytes.size(); at += kPiece) {
      reader.feed(bytes.data() + at, std::min(kPiece, bytes.size() - at));
      while (auto m = reader.next()) {
        auto list = ibeo::decode_objects(m->header.data_type, m->payload.data(), m->payload.size());
        messages += list.ok();
      }
    }
    if (messages != std::size_t(kMessages)) {
      state.SkipWithError("the stream did not give every message back");
      return;
    }
  }
  count_bytes(state);
}

void ParseDecodeOnly(benchmark::State& state) {
  const std::vector<std::uint8_t> bytes = whole_file();
  std::vector<std::pair<const std::uint8_t*, std::size_t>> payloads;
  for (std::size_t at = 0; at + ibeo::kHeaderSize <= bytes.size();) {
    auto h = ibeo::parse_header(bytes.data() + at, ibeo::kHeaderSize);
    if (!h.ok()) break;
    payloads.emplace_back(bytes.data() + at + ibeo::kHeaderSize, h.value->payload_size);
    at += ibeo::kHeaderSize + h.value->payload_size;
  }
  for (auto _ : state) {
    std::size_t objects = 0;
    for (const auto& [data, size] : payloads) {
      auto list = ibeo::decode_objects_ecu_et(data, size);
      objects += list.ok() ? list.value->objects.size() : 0;
    }
    benchmark::DoNotOptimize(objects);
  }
  count_bytes(state);
}

}  // namespace

BENCHMARK(IoFloorRead)->Name("IoFloor/read")->Unit(benchmark::kMillisecond);
BENCHMARK(IoFloorMmap)->Name("IoFloor/mmap")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(ParseIdcFile, idc_file, false)->Name("Parse/IdcFile")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(ParseIdcFile, to_sdk, true)->Name("Parse/IdcFileToSdk")->Unit(benchmark::kMillisecond);
BENCHMARK(ParseStream)->Name("Parse/Stream64k")->Unit(benchmark::kMillisecond);
BENCHMARK(ParseDecodeOnly)->Name("Parse/DecodeOnly")->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const fs::path dir = fs::temp_directory_path() / ("roadwork_ibeo_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  g_path = (dir / "synthetic.idc").string();
  const bool written = write_recording(g_path);
  std::error_code ec;
  g_size = written ? fs::file_size(g_path, ec) : 0;
  if (written) {
    std::fprintf(stderr, "bench_ibeo_parse: %s: %d messages, %.1f MB\n", g_path.c_str(), kMessages, g_size / 1e6);
    benchmark::RunSpecifiedBenchmarks();
  }
  benchmark::Shutdown();
  fs::remove_all(dir, ec);
  return written ? 0 : 1;
}
