// rosbag2 bags, both storage formats ROS 2 writes: sqlite3 (BAG/BAG_0.db3) and MCAP
// (BAG/BAG_0.mcap), each with BAG/metadata.yaml. Messages are opaque serialized bytes (CDR for
// ROS 2) with a topic and a receive time: this library knows the containers and nothing of the
// message types or of nodes, so tools, fuzz targets and benchmarks link it alone.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace roadwork::bag {

struct TopicInfo {
  std::string name;                       // "/odom"
  std::string type;                       // ROS 2 name: "nav_msgs/msg/Odometry"
  std::string serialization_format = "cdr";
  std::string offered_qos_profiles;       // rosbag2's YAML text, may be empty
  std::string schema_encoding;            // MCAP: "ros2idl", "ros2msg", ... (empty: none)
  std::string schema;                     // MCAP: the type's definition text
  std::uint64_t message_count = 0;        // filled by readers and the writer
};

struct Message {
  int topic = -1;            // index into the bag's topics()
  std::int64_t time_ns = 0;  // receive time, nanoseconds since the epoch
  std::vector<std::uint8_t> data;
};

enum class Storage { kSqlite3, kMcap };
enum class Compression { kNone, kZstd, kLz4 };  // MCAP chunks; sqlite3 stores messages as they are

bool parse_storage(const std::string& s, Storage* out);        // "sqlite3", "mcap"
bool parse_compression(const std::string& s, Compression* out);  // "", "none", "zstd", "lz4"
const char* storage_name(Storage s);

struct BagSummary {
  std::string path;
  Storage storage = Storage::kSqlite3;
  std::string compression;  // as the file says ("" none)
  std::vector<TopicInfo> topics;
  std::uint64_t message_count = 0;
  std::int64_t start_ns = 0, end_ns = 0;  // first and last message times (0, 0 when empty)
  std::uint64_t bytes = 0;                // size of the storage file(s)

  // One more message on topic index `topic` at `time_ns`: counts and time range.
  void count(int topic, std::int64_t time_ns) {
    start_ns = message_count == 0 ? time_ns : std::min(start_ns, time_ns);
    end_ns = message_count == 0 ? time_ns : std::max(end_ns, time_ns);
    ++message_count;
    ++topics[static_cast<size_t>(topic)].message_count;
  }
};

// Sequential reading in the storage's order (sqlite3: by time; MCAP: file order, which the
// writer keeps in time order). Errors name the file and, where it applies, the record or row.
class Reader {
 public:
  virtual ~Reader() = default;
  // Opens a bag folder (or a single .db3 / .mcap file). Null and `error` set when it cannot.
  static std::unique_ptr<Reader> open(const std::string& path, std::string* error);
  virtual const std::vector<TopicInfo>& topics() const = 0;
  // False at the end or on an error (then error() is non-empty).
  virtual bool next(Message* m) = 0;
  // Only these topics (by index) from next() on; the others are passed over without reading their
  // data. Empty: every topic.
  virtual void only_topics(const std::vector<int>& topics) = 0;
  virtual const std::string& error() const = 0;
  virtual const BagSummary& summary() const = 0;
};

class Writer {
 public:
  virtual ~Writer() = default;
  // Creates the bag folder `path` (which must not exist or be empty) with PATH/<name>_0.<ext>.
  static std::unique_ptr<Writer> create(const std::string& path, Storage storage, Compression compression,
                                        std::string* error);
  // Index of the topic for write().
  virtual int add_topic(const TopicInfo& topic) = 0;
  virtual bool write(int topic, std::int64_t time_ns, const std::uint8_t* data, size_t size) = 0;
  // Finishes the file and writes metadata.yaml; a bag not closed has no metadata.yaml.
  virtual bool close() = 0;
  virtual const std::string& error() const = 0;
};

// The summary ros2 bag info prints, from metadata.yaml where present, else from the file.
bool summarize(const std::string& path, BagSummary* out, std::string* error);

}  // namespace roadwork::bag
