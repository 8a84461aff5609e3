// Fast DDS transport nodes (docs/ros2.md). Each pairs one SDK port type with one ROS 2 message
// (the table at the end): dds.<type>_in subscribes and emits, dds.<type>_out publishes its input.
// Topic names are ROS 2 names ("/odom"), sent as the DDS topic "rt/odom" with the ROS 2 type
// name, so a ROS 2 node on the same domain talks to these without ROS installed here.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <roadwork/plugin.h>

#include "participant.h"
#include "wires.h"

namespace {

using roadwork::Context;
using roadwork::Contract;
using roadwork::OpenContext;
using roadwork::Status;
using roadwork::Timestamp;
namespace fdds = eprosima::fastdds::dds;
using namespace roadwork::dds::wire;

// "/odom" -> "rt/odom"; a name that already carries the prefix is kept.
std::string dds_topic(const std::string& ros_name) {
  if (ros_name.rfind("rt/", 0) == 0) return ros_name;
  return "rt/" + (ros_name.rfind('/', 0) == 0 ? ros_name.substr(1) : ros_name);
}

void common_options(Contract& c, const char* topic, bool latched) {
  c.option_int("domain", 0).range(0, 232).describe("DDS domain id (ROS_DOMAIN_ID)");
  c.option_string("topic", topic).describe("ROS 2 topic name; sent as the DDS topic rt/<name>");
  c.option_string("transport", "default").one_of({"default", "loopback", "shm"}).describe(
      "default: Fast DDS's own (UDP and shared memory, as ROS 2 uses); loopback: 127.0.0.1 only; "
      "shm: shared memory only");
  c.option_bool("reliable", true).describe("reliable delivery; false: best effort (sensor QoS)");
  c.option_int("depth", 10).range(0, 100000).describe("keep-last history depth; 0: keep all (nothing lost)");
  c.option_bool("transient_local", latched).describe("late joiners get the last `depth` samples");
  c.option_string("partition", "").describe(
      "DDS partition: only readers and writers of the same partition meet (\"\" = the default one)");
}

struct Entities {
  std::shared_ptr<roadwork::dds::Participant> participant;
  fdds::Topic* topic = nullptr;
  std::string topic_name;
  roadwork::dds::QosChoice qos;
  std::string partition;
};

template <class Wire>
Status make_entities(OpenContext& ctx, Entities* e) {
  const auto& o = ctx.options();
  roadwork::dds::TransportKind transport;
  if (!roadwork::dds::parse_transport(o.get_string("transport"), &transport))
    return Status::invalid("transport: expected default, loopback or shm");
  std::string error;
  e->participant = roadwork::dds::Participant::shared(static_cast<int>(o.get_int("domain")), transport, &error);
  if (!e->participant) return Status::precondition(error);
  auto* p = e->participant->get();
  fdds::TypeSupport type(new typename Wire::PubSub());
  if (p->find_type(type.get_type_name()).empty() && type.register_type(p) != ReturnCode_t::RETCODE_OK)
    return Status::internal("cannot register the DDS type " + type.get_type_name());
  e->topic_name = dds_topic(o.get_string("topic"));
  // Another node of this process may have made the topic already (the participant is shared).
  if (auto* existing = dynamic_cast<fdds::Topic*>(p->lookup_topicdescription(e->topic_name))) {
    if (existing->get_type_name() != type.get_type_name())
      return Status::invalid("topic " + e->topic_name + " is " + existing->get_type_name() + " in this process, not " +
                             type.get_type_name());
    e->topic = existing;
  } else {
    e->topic = p->create_topic(e->topic_name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  }
  if (!e->topic) return Status::internal("cannot create the DDS topic " + e->topic_name);
  e->qos.reliable = o.get_bool("reliable");
  e->qos.depth = static_cast<int>(o.get_int("depth"));
  e->qos.transient_local = o.get_bool("transient_local");
  e->partition = o.get_string("partition");
  return Status::ok();
}

// Subscriber: a source that emits each message in order of its header stamp. Samples arrive on
// Fast DDS's thread and wait in a queue; a poll emits the next one or, after up to 50 ms without
// one, returns empty-handed (the runtime polls again). It is not a live source, so it also runs in
// deterministic mode, where the scheduler waits for every source's next packet and merges them by
// timestamp: graphs joined by topics then give what one graph gives (docs/graph-files.md).
template <class Wire>
class TopicIn : public roadwork::Node, private fdds::DataReaderListener {
 public:
  static void contract(Contract& c) {
    c.source();
    c.output<typename Wire::Sdk>(Wire::kPort).describe("one packet per message, stamped with its header.stamp");
    common_options(c, Wire::kTopic, Wire::kLatched);
    Wire::Config::in_options(c);
    c.option_bool("end_with_publisher", false).describe(
        "finish once a publisher has come and every publisher has gone (the end of a drive another graph "
        "publishes); false: a publisher that goes may come back, and the gap is counted");
    c.option_double("wait_for_publisher_s", 0.0).at_least(0).describe(
        "fail when no publisher has appeared after this long (s); 0: wait as long as it takes");
    c.option_double("idle_timeout_s", 0.0).at_least(0).describe(
        "finish when no message has arrived for this long (s); 0: run until stopped");
    c.option_int("max_messages", 0).at_least(0).describe("finish after this many messages; 0: no limit");
    c.option_int("queue", 256).range(0, 100000000).describe(
        "messages waiting to be emitted at most, beyond it the oldest is dropped and counted; 0: no limit");
  }

  Status open(OpenContext& ctx) override {
    if (Status s = make_entities<Wire>(ctx, &e_); !s.is_ok()) return s;
    const auto& o = ctx.options();
    end_with_publisher_ = o.get_bool("end_with_publisher");
    wait_for_publisher_ = o.get_double("wait_for_publisher_s");
    idle_timeout_ = o.get_double("idle_timeout_s");
    max_messages_ = o.get_int("max_messages");
    queue_limit_ = static_cast<size_t>(o.get_int("queue"));
    config_.load(o);
    opened_ = last_arrival_ = std::chrono::steady_clock::now();
    fdds::SubscriberQos sq = fdds::SUBSCRIBER_QOS_DEFAULT;
    if (!e_.partition.empty()) sq.partition().push_back(e_.partition.c_str());
    subscriber_ = e_.participant->get()->create_subscriber(sq);
    if (!subscriber_) return Status::internal("cannot create a DDS subscriber");
    reader_ = subscriber_->create_datareader(e_.topic, roadwork::dds::reader_qos(e_.qos), this);
    if (!reader_) return Status::internal("cannot create a DDS reader on " + e_.topic_name);
    return Status::ok();
  }

  Status process(Context& ctx) override {
    typename Wire::Ros msg;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(50), [&] { return !queue_.empty(); });
      if (queue_.empty()) {
        lock.unlock();
        return idle(ctx);
      }
      msg = std::move(queue_.front());
      queue_.pop_front();
    }
    ++received_;
    typename Wire::Sdk value;
    Timestamp t = 0;
    std::string why;
    if (!Wire::from(msg, &value, &t, &why, config_)) {
      if (rejected_++ == 0) first_rejection_ = why;
    } else if (emitted_ > 0 && t <= last_stamp_) {
      ++out_of_order_;  // the port's timestamps must not decrease
    } else {
      ctx.emit(Wire::kPort, t, std::move(value));
      last_stamp_ = t;
      ++emitted_;
    }
    if (max_messages_ > 0 && received_ >= max_messages_) ctx.finish();
    return Status::ok();
  }

  Status close(Context& ctx) override {
    if (reader_) subscriber_->delete_datareader(reader_);
    reader_ = nullptr;
    std::string line = e_.topic_name + ": " + std::to_string(received_) + " received, " + std::to_string(emitted_) +
                       " emitted";
    if (rejected_) line += ", " + std::to_string(rejected_) + " refused (first: " + first_rejection_ + ")";
    if (out_of_order_) line += ", " + std::to_string(out_of_order_) + " out of stamp order";
    if (dropped_) line += ", " + std::to_string(dropped_) + " dropped (queue full)";
    if (gaps_) {
      char buf[96];
      std::snprintf(buf, sizeof buf, ", publisher gone %d time(s), longest %.1f s", gaps_, longest_gap_);
      line += buf;
    }
    ctx.log(rejected_ || out_of_order_ || dropped_ || gaps_ ? roadwork::LogLevel::kWarning : roadwork::LogLevel::kInfo,
            line);
    return Status::ok();
  }

 private:
  Status idle(Context& ctx) {
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    if (end_with_publisher_ && seen_publisher_ && publishers_ == 0) {
      // Samples acknowledged just before the publisher left may still be in the reader.
      take_all();
      if (queue_.empty()) ctx.finish();
      return Status::ok();
    }
    const double idle = std::chrono::duration<double>(now - last_arrival_).count();
    if (idle_timeout_ > 0 && idle > idle_timeout_) ctx.finish();
    const double waited = std::chrono::duration<double>(now - opened_).count();
    if (wait_for_publisher_ > 0 && !seen_publisher_ && waited > wait_for_publisher_)
      return Status::precondition("no publisher on " + e_.topic_name + " after " + std::to_string(waited) + " s",
                                  Wire::kPort);
    return Status::ok();
  }

  // Called with mutex_ held.
  void take_all() {
    typename Wire::Ros msg;
    fdds::SampleInfo info;
    while (reader_ && reader_->take_next_sample(&msg, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (queue_limit_ > 0 && queue_.size() >= queue_limit_) {
        queue_.pop_front();
        ++dropped_;
      }
      queue_.push_back(msg);
      last_arrival_ = std::chrono::steady_clock::now();
    }
  }

  void on_data_available(fdds::DataReader*) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      take_all();
    }
    cv_.notify_one();
  }

  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    if (info.current_count_change > 0) {
      if (seen_publisher_ && publishers_ == 0) {
        ++gaps_;
        longest_gap_ = std::max(longest_gap_, std::chrono::duration<double>(now - gone_since_).count());
      }
      seen_publisher_ = true;
    }
    publishers_ = info.current_count;
    if (publishers_ == 0) gone_since_ = now;
  }

  Entities e_;
  typename Wire::Config config_;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<typename Wire::Ros> queue_;
  std::chrono::steady_clock::time_point opened_, last_arrival_, gone_since_;
  size_t queue_limit_ = 256;
  bool end_with_publisher_ = false, seen_publisher_ = false;
  int publishers_ = 0, gaps_ = 0;
  double wait_for_publisher_ = 0.0, longest_gap_ = 0.0, idle_timeout_ = 0.0;
  std::int64_t max_messages_ = 0, received_ = 0, emitted_ = 0, rejected_ = 0, out_of_order_ = 0, dropped_ = 0;
  Timestamp last_stamp_ = 0;
  std::string first_rejection_;
};

// A publishing node's writer: made at open, waiting for its readers if asked, and at the end
// waiting (up to 2 s) for them to acknowledge what it sent, so that the last messages of a run
// do not go down with it.
void writer_options(Contract& c) {
  c.option_int("wait_for_readers", 0).range(0, 1000).describe(
      "before the first message, wait until this many readers have matched: what is written before a "
      "reader matches is lost to it unless both ends are transient_local");
  c.option_double("wait_for_readers_s", 10.0).at_least(0).describe(
      "... for at most this long (s), then publish anyway with a warning");
}

struct Writer {
  Entities e;
  fdds::Publisher* publisher = nullptr;
  fdds::DataWriter* writer = nullptr;

  Status open(OpenContext& ctx) {
    fdds::PublisherQos pq = fdds::PUBLISHER_QOS_DEFAULT;
    if (!e.partition.empty()) pq.partition().push_back(e.partition.c_str());
    publisher = e.participant->get()->create_publisher(pq);
    if (!publisher) return Status::internal("cannot create a DDS publisher");
    writer = publisher->create_datawriter(e.topic, roadwork::dds::writer_qos(e.qos));
    if (!writer) return Status::internal("cannot create a DDS writer on " + e.topic_name);
    const auto want = ctx.options().get_int("wait_for_readers");
    const double limit = ctx.options().get_double("wait_for_readers_s");
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<std::int64_t>(limit * 1000));
    fdds::PublicationMatchedStatus st;
    while (want > 0 && std::chrono::steady_clock::now() < end) {
      if (writer->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK && st.current_count >= want) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (want > 0 && st.current_count < want)
      ctx.log(roadwork::LogLevel::kWarning, e.topic_name + ": " + std::to_string(st.current_count) + " of " +
                                                std::to_string(want) + " readers matched in time; publishing anyway");
    return Status::ok();
  }

  void close() {
    if (writer && e.qos.reliable) writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    if (writer) publisher->delete_datawriter(writer);
    writer = nullptr;
  }
};

// Publisher: every packet of the input port as one message.
template <class Wire>
class TopicOut : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<typename Wire::Sdk>(Wire::kPort).describe("each packet is published, header.stamp its timestamp");
    common_options(c, Wire::kTopic, Wire::kLatched);
    Wire::Config::out_options(c);
    writer_options(c);
  }

  Status open(OpenContext& ctx) override {
    if (Status s = make_entities<Wire>(ctx, &w_.e); !s.is_ok()) return s;
    config_.load(ctx.options());
    return w_.open(ctx);
  }

  Status process(Context& ctx) override {
    const auto* v = ctx.get<typename Wire::Sdk>(Wire::kPort);
    if (!v) return Status::ok();
    auto msg = Wire::to(*v, ctx.timestamp(), config_);
    if (!w_.writer->write(&msg)) return Status::internal("DDS write failed on " + w_.e.topic_name, Wire::kPort);
    return Status::ok();
  }

  Status close(Context&) override {
    w_.close();
    return Status::ok();
  }

 private:
  Writer w_;
  typename Wire::Config config_;
};

// The hull of every finished site as its own geometry_msgs/PolygonStamped, for RViz and other
// ROS 2 viewers (the full site, with UTM, is dds.finished_roadworks_out's roadwork_msgs/Roadworks).
struct HullWire {
  using PubSub = geometry_msgs::msg::dds_::PolygonStamped_PubSubType;
  static constexpr const char* kTopic = "/roadwork/hulls";
  static constexpr bool kLatched = true;
};

class HullsOut : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<roadwork::Roadworks>("ROADWORKS").describe("sites; each one's hull is published");
    common_options(c, HullWire::kTopic, HullWire::kLatched);
    c.option_string("frame_id", "map").describe("header.frame_id: the local world frame's name");
    writer_options(c);
  }
  Status open(OpenContext& ctx) override {
    if (Status s = make_entities<HullWire>(ctx, &w_.e); !s.is_ok()) return s;
    frame_ = ctx.options().get_string("frame_id");
    return w_.open(ctx);
  }
  Status process(Context& ctx) override {
    const auto* r = ctx.get<roadwork::Roadworks>("ROADWORKS");
    if (!r) return Status::ok();
    for (const roadwork::Roadwork& site : r->sites) {
      auto m = roadwork::dds::hull_polygon(site, ctx.timestamp(), frame_);
      if (!w_.writer->write(&m)) return Status::internal("DDS write failed on " + w_.e.topic_name, "ROADWORKS");
    }
    return Status::ok();
  }
  Status close(Context&) override {
    w_.close();
    return Status::ok();
  }

 private:
  Writer w_;
  std::string frame_;
};

}  // namespace

#define RW_IN(Wire, name, what) roadwork::node_type<TopicIn<Wire>>(name, roadwork::kind::kSensor, what)
#define RW_OUT(Wire, name, what) roadwork::node_type<TopicOut<Wire>>(name, roadwork::kind::kOutput, what)
ROADWORK_PLUGIN("roadwork_transport_dds", "0.2.0",
                RW_IN(OdometryWire, "dds.odometry_in", "nav_msgs/Odometry from a DDS topic"),
                RW_OUT(OdometryWire, "dds.odometry_out", "ODOMETRY to a DDS topic as nav_msgs/Odometry"),
                RW_IN(GnssWire, "dds.gnss_in", "sensor_msgs/NavSatFix from a DDS topic"),
                RW_OUT(GnssWire, "dds.gnss_out", "GNSS_FIX to a DDS topic as sensor_msgs/NavSatFix"),
                RW_IN(ImageWire, "dds.image_in", "sensor_msgs/Image (bgr8, rgb8, mono8) from a DDS topic"),
                RW_OUT(ImageWire, "dds.image_out", "IMAGE to a DDS topic as sensor_msgs/Image"),
                RW_IN(CompressedImageWire, "dds.compressed_image_in",
                      "sensor_msgs/CompressedImage (JPEG, PNG) from a DDS topic, decoded"),
                RW_IN(CameraInfoWire, "dds.camera_info_in", "sensor_msgs/CameraInfo from a DDS topic, with the mount"),
                RW_OUT(CameraInfoWire, "dds.camera_info_out", "CAMERA_INFO to a DDS topic as sensor_msgs/CameraInfo"),
                RW_IN(OriginWire, "dds.geo_origin_in", "roadwork_msgs/GeoOrigin from a DDS topic"),
                RW_OUT(OriginWire, "dds.geo_origin_out", "GEO_ORIGIN to a DDS topic as roadwork_msgs/GeoOrigin"),
                RW_IN(PointCloudWire, "dds.point_cloud_in",
                      "sensor_msgs/PointCloud2 (x, y, z float; intensity, ring, time when present) from a DDS topic"),
                RW_OUT(PointCloudWire, "dds.point_cloud_out", "POINT_CLOUD to a DDS topic as sensor_msgs/PointCloud2"),
                RW_IN(ObjectsWire, "dds.lidar_objects_in", "roadwork_msgs/LidarObjects (ECU object lists)"),
                RW_OUT(ObjectsWire, "dds.lidar_objects_out", "LIDAR_OBJECTS as roadwork_msgs/LidarObjects"),
                RW_IN(DetectionsWire, "dds.detections_in", "roadwork_msgs/Detections from a DDS topic"),
                RW_OUT(DetectionsWire, "dds.detections_out", "DETECTIONS as roadwork_msgs/Detections"),
                RW_IN(TrackedWire, "dds.tracked_objects_in", "roadwork_msgs/TrackedObjects from a DDS topic"),
                RW_OUT(TrackedWire, "dds.tracked_objects_out", "TRACKED_OBJECTS as roadwork_msgs/TrackedObjects"),
                RW_IN(TruthWire, "dds.truth_in", "roadwork_msgs/TruthBoxes (simulator ground truth) from a DDS topic"),
                RW_OUT(TruthWire, "dds.truth_out", "TRUTH_BOXES (simulator ground truth) as roadwork_msgs/TruthBoxes"),
                RW_IN(ActiveWire, "dds.roadworks_in", "roadwork_msgs/Roadworks (open sites) from a DDS topic"),
                RW_OUT(ActiveWire, "dds.roadworks_out", "ROADWORKS (open sites) as roadwork_msgs/Roadworks"),
                RW_IN(FinishedWire, "dds.finished_roadworks_in",
                      "roadwork_msgs/Roadworks (finished sites, latched) from a DDS topic"),
                RW_OUT(FinishedWire, "dds.finished_roadworks_out",
                       "ROADWORKS (finished sites, latched) as roadwork_msgs/Roadworks"),
                roadwork::node_type<HullsOut>("dds.roadwork_hulls_out", roadwork::kind::kOutput,
                                              "each site's hull as geometry_msgs/PolygonStamped (local frame)"))
