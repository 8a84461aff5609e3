// rosbag2 player and recorder (docs/bags.md).
//   bag.player    a bag's topics onto ports: IMAGE, INFO, OBJECTS, ODOM, FIX, ORIGIN, DETECTIONS
//   bag.recorder  those ports, the tracked objects and the roadworks (ACTIVE, FINISHED) into a
//                 bag, CDR as ROS 2 does
// Each port has a `<port>_topic` option (the ROS 2 topic; "" leaves the port out). Messages are
// converted with the DDS transport's traits (plugins/transport/dds/wires.h), so a bag carries
// exactly what the DDS topics carry.
#include <algorithm>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <roadwork/plugin.h>

#include "bag.h"
#include "cdr.h"
#include "idl_schema.h"
#include "wires.h"

namespace {

using roadwork::Context;
using roadwork::Contract;
using roadwork::OpenContext;
using roadwork::Packet;
using roadwork::Status;
using roadwork::Timestamp;
using namespace roadwork::dds::wire;

// One port's codec, whatever its type.
class Codec {
 public:
  virtual ~Codec() = default;
  virtual const char* ros_type() const = 0;
  // Bytes -> packet stamped with the message's header stamp.
  virtual bool decode(const std::vector<std::uint8_t>& data, Packet* out, Timestamp* stamp, std::string* why) = 0;
  // Packet -> bytes.
  virtual bool encode(const Packet& p, std::vector<std::uint8_t>* out) = 0;
};

template <class Wire>
class WireCodec : public Codec {
 public:
  explicit WireCodec(typename Wire::Config config = {}) : config_(std::move(config)) {}
  const char* ros_type() const override { return Wire::kRosType; }
  bool decode(const std::vector<std::uint8_t>& data, Packet* out, Timestamp* stamp, std::string* why) override {
    typename Wire::Ros msg;
    if (!roadwork::dds::decode_cdr<typename Wire::PubSub>(data.data(), data.size(), &msg, why)) return false;
    typename Wire::Sdk v;
    if (!Wire::from(msg, &v, stamp, why, config_)) return false;
    *out = Packet::make<typename Wire::Sdk>(*stamp, std::move(v));
    return true;
  }
  bool encode(const Packet& p, std::vector<std::uint8_t>* out) override {
    if constexpr (std::is_same_v<Wire, CompressedImageWire>) {
      return false;  // never recorded: images are recorded raw
    } else {
      const auto* v = p.get<typename Wire::Sdk>();
      if (!v) return false;
      return roadwork::dds::encode_cdr<typename Wire::PubSub>(Wire::to(*v, p.timestamp(), config_), out);
    }
  }

 private:
  typename Wire::Config config_;
};

struct PortDef {
  const char* port;
  const char* type_doc;
  const char* topic;
};

// The ports both nodes know, with their default topics.
const PortDef kPlayed[] = {
    {"IMAGE", "IMAGE", ImageWire::kTopic},        {"INFO", "CAMERA_INFO", CameraInfoWire::kTopic},
    {"OBJECTS", "LIDAR_OBJECTS", ObjectsWire::kTopic}, {"ODOM", "ODOMETRY", OdometryWire::kTopic},
    {"FIX", "GNSS_FIX", GnssWire::kTopic},        {"ORIGIN", "GEO_ORIGIN", OriginWire::kTopic},
    {"DETECTIONS", "DETECTIONS", DetectionsWire::kTopic}, {"CLOUD", "POINT_CLOUD", PointCloudWire::kTopic},
};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

template <class T>
void declare_output(Contract& c, const char* port, const char* doc) {
  c.output<T>(port).describe(doc);
}

// ------------------------------------------------------------------------------------ player

class Player : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.source();
    c.output<roadwork::Image>("IMAGE").describe("sensor_msgs/Image or CompressedImage (decoded)");
    c.output<roadwork::CameraInfo>("INFO").describe("sensor_msgs/CameraInfo, with the mount of the options");
    c.output<roadwork::LidarObjects>("OBJECTS").describe("roadwork_msgs/LidarObjects");
    c.output<roadwork::Odometry>("ODOM").describe("nav_msgs/Odometry");
    c.output<roadwork::GnssFix>("FIX").describe("sensor_msgs/NavSatFix");
    c.output<roadwork::GeoOrigin>("ORIGIN").describe("roadwork_msgs/GeoOrigin");
    c.output<roadwork::Detections>("DETECTIONS").describe("roadwork_msgs/Detections");
    c.output<roadwork::PointCloud>("CLOUD").describe("sensor_msgs/PointCloud2");
    c.option_path("bag").mandatory().existing().describe("bag folder (metadata.yaml and a .db3 or .mcap), or the file");
    for (const PortDef& p : kPlayed)
      c.option_string(lower(p.port) + "_topic", p.topic)
          .describe(std::string("topic played on ") + p.port + " (when connected; \"\" = none)");
    c.option_string("time", "header").one_of({"header", "receive"}).describe(
        "packet timestamps: the messages' header.stamp, or the time the bag received them");
    c.option_double("start_s", 0.0).at_least(0).describe("skip the bag's first seconds");
    c.option_double("end_s", 0.0).at_least(0).describe("stop this many seconds after the bag's start; 0: its end");
    c.option_int("loops", 1).range(1, 1000000).describe("play the bag this many times, each pass later by its length");
    c.option_string("on_bad_message", "fail").one_of({"fail", "skip"}).describe(
        "a message that does not decode: stop with an error naming it, or skip it and count");
    MountConfig::in_options(c);
  }

  Status open(OpenContext& ctx) override {
    const auto& o = ctx.options();
    path_ = o.get_path("bag");
    std::string error;
    reader_ = roadwork::bag::Reader::open(path_, &error);
    if (!reader_) return Status::not_found(error);
    receive_time_ = o.get_string("time") == "receive";
    skip_bad_ = o.get_string("on_bad_message") == "skip";
    loops_ = o.get_int("loops");
    MountConfig mount;
    mount.load(o);
    const auto& topics = reader_->topics();
    codecs_.clear();
    codecs_.resize(topics.size());
    for (const PortDef& p : kPlayed) {
      const std::string topic = o.get_string(lower(p.port) + "_topic");
      if (topic.empty() || !ctx.connected(p.port)) continue;
      int found = -1;
      for (size_t i = 0; i < topics.size(); ++i)
        if (topics[i].name == topic) found = static_cast<int>(i);
      if (found < 0) {
        std::string have;
        for (const auto& t : topics) have += (have.empty() ? "" : ", ") + t.name;
        return Status::not_found(path_ + ": no topic " + topic + " for " + p.port + " (the bag has: " + have + ")",
                                 p.port);
      }
      auto codec = make_codec(p.port, topics[found].type, mount);
      if (!codec)
        return Status::invalid(path_ + ": topic " + topic + " is " + topics[found].type + ", which " + p.port +
                                   " cannot take",
                               p.port);
      codecs_[found] = {p.port, std::move(codec)};
    }
    wanted_.clear();
    for (size_t i = 0; i < codecs_.size(); ++i)
      if (codecs_[i].codec) wanted_.push_back(static_cast<int>(i));
    reader_->only_topics(wanted_.empty() ? std::vector<int>{-1} : wanted_);
    const auto& s = reader_->summary();
    const double start = o.get_double("start_s"), end = o.get_double("end_s");
    from_ns_ = s.start_ns + static_cast<std::int64_t>(start * 1e9);
    to_ns_ = end > 0 ? s.start_ns + static_cast<std::int64_t>(end * 1e9) : s.end_ns;
    span_ = (s.end_ns - s.start_ns) + 1000000;  // a pass later by the bag's length and 1 ms
    return Status::ok();
  }

  Status process(Context& ctx) override {
    // Messages wait in a window of reorder_ns of bag time, so that packets go out in timestamp
    // order even where header stamps and receive times disagree slightly.
    while (!eof_ && (pending_.empty() || last_read_ns_ - pending_.front().read_ns < kReorderNs)) {
      if (Status s = read_one(); !s.is_ok()) return s;
    }
    if (pending_.empty()) {
      if (++pass_ < loops_) {
        std::string error;
        reader_ = roadwork::bag::Reader::open(path_, &error);
        if (!reader_) return Status::not_found(error);
        reader_->only_topics(wanted_.empty() ? std::vector<int>{-1} : wanted_);
        eof_ = false;
        offset_ += span_;
        return Status::ok();
      }
      if (skipped_ || out_of_order_)
        ctx.log(roadwork::LogLevel::kWarning, path_ + ": " + std::to_string(skipped_) + " messages skipped (bad), " +
                                                  std::to_string(out_of_order_) + " out of stamp order");
      ctx.finish();
      return Status::ok();
    }
    auto it = std::min_element(pending_.begin(), pending_.end(),
                               [](const Pending& a, const Pending& b) { return a.packet.timestamp() < b.packet.timestamp(); });
    Pending p = std::move(*it);
    pending_.erase(it);
    Timestamp& last = last_stamp_[p.port];
    if (p.packet.timestamp() <= last && last != 0) {
      ++out_of_order_;
      return Status::ok();
    }
    last = p.packet.timestamp();
    ctx.emit(p.port, std::move(p.packet));
    return Status::ok();
  }

 private:
  static constexpr std::int64_t kReorderNs = 500000000;
  struct Slot {
    std::string port;
    std::unique_ptr<Codec> codec;
  };
  struct Pending {
    std::string port;
    Packet packet;
    std::int64_t read_ns;
  };

  static std::unique_ptr<Codec> make_codec(const std::string& port, const std::string& type, const MountConfig& mount) {
    if (port == "IMAGE" && type == ImageWire::kRosType) return std::make_unique<WireCodec<ImageWire>>();
    if (port == "IMAGE" && type == CompressedImageWire::kRosType) return std::make_unique<WireCodec<CompressedImageWire>>();
    if (port == "INFO" && type == CameraInfoWire::kRosType) return std::make_unique<WireCodec<CameraInfoWire>>(mount);
    if (port == "OBJECTS" && type == ObjectsWire::kRosType) return std::make_unique<WireCodec<ObjectsWire>>();
    if (port == "ODOM" && type == OdometryWire::kRosType) return std::make_unique<WireCodec<OdometryWire>>();
    if (port == "FIX" && type == GnssWire::kRosType) return std::make_unique<WireCodec<GnssWire>>();
    if (port == "ORIGIN" && type == OriginWire::kRosType) return std::make_unique<WireCodec<OriginWire>>();
    if (port == "DETECTIONS" && type == DetectionsWire::kRosType) return std::make_unique<WireCodec<DetectionsWire>>();
    if (port == "CLOUD" && type == PointCloudWire::kRosType) return std::make_unique<WireCodec<PointCloudWire>>();
    return nullptr;
  }

  Status read_one() {
    roadwork::bag::Message m;
    if (!reader_->next(&m)) {
      if (!reader_->error().empty()) return Status::invalid(reader_->error());
      eof_ = true;
      return Status::ok();
    }
    ++index_;
    last_read_ns_ = m.time_ns;
    Slot& slot = codecs_[static_cast<size_t>(m.topic)];
    if (!slot.codec || m.time_ns < from_ns_ || m.time_ns > to_ns_) return Status::ok();
    Packet packet;
    Timestamp stamp = 0;
    std::string why;
    if (!slot.codec->decode(m.data, &packet, &stamp, &why)) {
      const std::string where = path_ + ": message " + std::to_string(index_) + " on " +
                                reader_->topics()[m.topic].name + " (" + slot.codec->ros_type() + "): " + why;
      if (!skip_bad_) return Status::invalid(where + " (on_bad_message: skip to go on)", slot.port);
      ++skipped_;
      return Status::ok();
    }
    const Timestamp t = (receive_time_ ? m.time_ns : stamp) + offset_;
    if (t != packet.timestamp()) packet = packet.at(t);
    pending_.push_back(Pending{slot.port, std::move(packet), m.time_ns});
    return Status::ok();
  }

  std::string path_;
  std::unique_ptr<roadwork::bag::Reader> reader_;
  std::vector<Slot> codecs_;  // per bag topic
  std::vector<int> wanted_;   // the topics played
  std::deque<Pending> pending_;
  std::map<std::string, Timestamp> last_stamp_;
  bool receive_time_ = false, skip_bad_ = false, eof_ = false;
  std::int64_t loops_ = 1, pass_ = 0, offset_ = 0, span_ = 0, from_ns_ = 0, to_ns_ = 0, last_read_ns_ = 0;
  std::uint64_t index_ = 0, skipped_ = 0, out_of_order_ = 0;
};

// ------------------------------------------------------------------------------------ recorder

struct RecordedPort {
  const char* port;
  const char* topic;
};
const RecordedPort kRecorded[] = {
    {"IMAGE", ImageWire::kTopic},     {"INFO", CameraInfoWire::kTopic}, {"OBJECTS", ObjectsWire::kTopic},
    {"ODOM", OdometryWire::kTopic},   {"FIX", GnssWire::kTopic},        {"ORIGIN", OriginWire::kTopic},
    {"DETECTIONS", DetectionsWire::kTopic}, {"TRACKED", TrackedWire::kTopic}, {"ACTIVE", ActiveWire::kTopic},
    {"FINISHED", FinishedWire::kTopic}, {"CLOUD", PointCloudWire::kTopic},
};

class Recorder : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<roadwork::Image>("IMAGE").trigger().optional_port().describe("as sensor_msgs/Image");
    c.input<roadwork::CameraInfo>("INFO").trigger().optional_port().describe("as sensor_msgs/CameraInfo");
    c.input<roadwork::LidarObjects>("OBJECTS").trigger().optional_port().describe("as roadwork_msgs/LidarObjects");
    c.input<roadwork::Odometry>("ODOM").trigger().optional_port().describe("as nav_msgs/Odometry");
    c.input<roadwork::GnssFix>("FIX").trigger().optional_port().describe("as sensor_msgs/NavSatFix");
    c.input<roadwork::GeoOrigin>("ORIGIN").trigger().optional_port().describe("as roadwork_msgs/GeoOrigin");
    c.input<roadwork::Detections>("DETECTIONS").trigger().optional_port().describe("as roadwork_msgs/Detections");
    c.input<roadwork::TrackedObjects>("TRACKED").trigger().optional_port().describe("as roadwork_msgs/TrackedObjects");
    c.input<roadwork::Roadworks>("ACTIVE").trigger().optional_port().describe("open sites, roadwork_msgs/Roadworks");
    c.input<roadwork::Roadworks>("FINISHED").trigger().optional_port().describe("finished sites, roadwork_msgs/Roadworks");
    c.input<roadwork::PointCloud>("CLOUD").trigger().optional_port().describe("as sensor_msgs/PointCloud2");
    c.option_string("bag", "bag").describe("bag folder, in the output folder; must not exist yet");
    c.option_string("storage", "mcap").one_of({"mcap", "sqlite3"}).describe("storage format");
    c.option_string("compression", "none").one_of({"none", "zstd", "lz4"}).describe("MCAP chunk compression");
    for (const RecordedPort& p : kRecorded)
      c.option_string(lower(p.port) + "_topic", p.topic).describe(std::string("topic recorded from ") + p.port);
    c.option_string("frame_id", "").describe("header.frame_id of odometry, fixes and camera info; \"\": usual");
    c.option_string("child_frame_id", "base_link").describe("child_frame_id of odometry");
  }

  Status open(OpenContext& ctx) override {
    const auto& o = ctx.options();
    roadwork::bag::Storage storage;
    roadwork::bag::Compression compression;
    roadwork::bag::parse_storage(o.get_string("storage"), &storage);
    roadwork::bag::parse_compression(o.get_string("compression"), &compression);
    std::string error;
    writer_ = roadwork::bag::Writer::create(ctx.output_path(o.get_string("bag")), storage, compression, &error);
    if (!writer_) return Status::precondition(error);
    FrameConfig frames;
    frames.load(o);
    for (const RecordedPort& p : kRecorded) {
      if (!ctx.connected(p.port)) continue;
      std::unique_ptr<Codec> codec = make_codec(p.port, frames);
      roadwork::bag::TopicInfo t;
      t.name = o.get_string(lower(p.port) + "_topic");
      t.type = codec->ros_type();
      t.schema_encoding = "ros2idl";
      t.schema = roadwork::dds::idl_schema(t.type);
      const bool latched = std::string(p.port) == "ORIGIN" || std::string(p.port) == "FINISHED";
      t.offered_qos_profiles = qos_yaml(latched);
      const int id = writer_->add_topic(t);
      if (id < 0) return Status::internal(writer_->error());
      ports_[p.port] = {id, std::move(codec)};
    }
    return Status::ok();
  }

  Status process(Context& ctx) override {
    for (auto& [port, slot] : ports_) {
      if (!ctx.fired(port)) continue;
      const Packet* p = ctx.input(port);
      if (!p) continue;
      buf_.clear();
      if (!slot.codec->encode(*p, &buf_)) return Status::internal("cannot serialize the packet", port);
      if (!writer_->write(slot.topic, p->timestamp(), buf_.data(), buf_.size())) return Status::internal(writer_->error(), port);
    }
    return Status::ok();
  }

  Status close(Context&) override {
    if (writer_ && !writer_->close()) return Status::internal(writer_->error());
    return Status::ok();
  }

 private:
  struct Slot {
    int topic = -1;
    std::unique_ptr<Codec> codec;
  };
  static std::unique_ptr<Codec> make_codec(const std::string& port, const FrameConfig& f) {
    MountConfig m;
    static_cast<FrameConfig&>(m) = f;
    if (port == "IMAGE") return std::make_unique<WireCodec<ImageWire>>();
    if (port == "INFO") return std::make_unique<WireCodec<CameraInfoWire>>(m);
    if (port == "OBJECTS") return std::make_unique<WireCodec<ObjectsWire>>();
    if (port == "ODOM") return std::make_unique<WireCodec<OdometryWire>>(f);
    if (port == "FIX") return std::make_unique<WireCodec<GnssWire>>(f);
    if (port == "ORIGIN") return std::make_unique<WireCodec<OriginWire>>();
    if (port == "DETECTIONS") return std::make_unique<WireCodec<DetectionsWire>>();
    if (port == "TRACKED") return std::make_unique<WireCodec<TrackedWire>>();
    if (port == "CLOUD") return std::make_unique<WireCodec<PointCloudWire>>(f);
    return std::make_unique<WireCodec<ActiveWire>>();  // ACTIVE, FINISHED
  }
  // rosbag2's offered_qos_profiles: reliable, keep last 10, volatile (latched: transient local).
  static std::string qos_yaml(bool latched) {
    return std::string("- history: 3\n  depth: 0\n  reliability: 1\n  durability: ") + (latched ? "1" : "2") +
           "\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n  lifespan:\n    sec: 2147483647\n"
           "    nsec: 4294967295\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 2147483647\n"
           "    nsec: 4294967295\n  avoid_ros_namespace_conventions: false";
  }

  std::unique_ptr<roadwork::bag::Writer> writer_;
  std::map<std::string, Slot> ports_;
  std::vector<std::uint8_t> buf_;
};

}  // namespace

ROADWORK_PLUGIN("roadwork_rosbag2", "0.1.0",
                roadwork::node_type<Player>("bag.player", roadwork::kind::kSensor,
                                            "Plays a rosbag2 bag (sqlite3 or MCAP) onto the graph's ports"),
                roadwork::node_type<Recorder>("bag.recorder", roadwork::kind::kOutput,
                                              "Records ports into a rosbag2 bag (MCAP or sqlite3), CDR as ROS 2"))
