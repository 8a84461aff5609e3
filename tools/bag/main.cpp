// roadwork bag info BAG: the storage, size, duration, time range, message count and every topic
// with its type, serialization and count, for a rosbag2 bag (sqlite3 or MCAP) or a single
// .db3 / .mcap file. Exit 0, or 2 with the reason for a bag it cannot read.
#include <cstdio>
#include <ctime>
#include <string>

#include "bag.h"

namespace {

int usage(FILE* f, int code) {
  std::fprintf(f,
               "usage: roadwork bag info BAG\n"
               "\n"
               "BAG is a rosbag2 folder (metadata.yaml and a .db3 or .mcap file) or one such file.\n"
               "Prints what `ros2 bag info` prints: files, size, storage, duration, start and end,\n"
               "messages, and per topic its type, count and serialization format.\n");
  return code;
}

std::string stamp(std::int64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1000000000);
  char buf[64];
  std::tm tm{};
  gmtime_r(&s, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  char out[96];
  std::snprintf(out, sizeof out, "%s.%09lld UTC (%lld.%09lld)", buf, static_cast<long long>(ns % 1000000000),
                static_cast<long long>(ns / 1000000000), static_cast<long long>(ns % 1000000000));
  return out;
}

std::string size_text(std::uint64_t b) {
  char buf[32];
  if (b >= (1ull << 30)) std::snprintf(buf, sizeof buf, "%.1f GiB", b / double(1ull << 30));
  else if (b >= (1ull << 20)) std::snprintf(buf, sizeof buf, "%.1f MiB", b / double(1ull << 20));
  else if (b >= 1024) std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024.0);
  else std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(b));
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help")) return usage(stdout, 0);
  if (argc != 3 || std::string(argv[1]) != "info") return usage(stderr, 2);
  roadwork::bag::BagSummary s;
  std::string error;
  if (!roadwork::bag::summarize(argv[2], &s, &error)) {
    std::fprintf(stderr, "roadwork bag: %s\n", error.c_str());
    return 2;
  }
  const double duration = s.message_count ? (s.end_ns - s.start_ns) * 1e-9 : 0.0;
  std::printf("Files:             %s\n", s.path.c_str());
  std::printf("Bag size:          %s\n", size_text(s.bytes).c_str());
  std::printf("Storage id:        %s%s\n", roadwork::bag::storage_name(s.storage),
              s.compression.empty() ? "" : (" (chunks: " + s.compression + ")").c_str());
  std::printf("Duration:          %.9fs\n", duration);
  std::printf("Start:             %s\n", stamp(s.start_ns).c_str());
  std::printf("End:               %s\n", stamp(s.end_ns).c_str());
  std::printf("Messages:          %llu\n", static_cast<unsigned long long>(s.message_count));
  std::printf("Topic information:");
  if (s.topics.empty()) std::printf("\n");
  for (size_t i = 0; i < s.topics.size(); ++i) {
    const auto& t = s.topics[i];
    std::printf("%sTopic: %s | Type: %s | Count: %llu | Serialization Format: %s\n", i == 0 ? " " : "                   ",
                t.name.c_str(), t.type.c_str(), static_cast<unsigned long long>(t.message_count),
                t.serialization_format.c_str());
  }
  return 0;
}
