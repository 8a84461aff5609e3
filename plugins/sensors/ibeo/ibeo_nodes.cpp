// Ibeo LUX / ECU nodes (docs/lidar.md; the wire format is FORMAT.md):
//   ibeo.idc_reader  an IDC recording onto OBJECTS (ECU and LUX object lists) and CLOUD (LUX scans)
//   ibeo.tcp_client  the same ports from a live ECU (or LUX) over TCP
//   ibeo.idc_writer  OBJECTS into an IDC file, one 0x2280 message per packet (how the simulator
//                    writes its ECU output as a recording)
// The protocol library (ibeo_protocol.h, idc_file.h, ibeo_tcp.h) owns the bounds checks and the
// connection, ibeo_convert.h the conversions to the SDK's messages; these nodes own options, ports,
// time stamps and counting.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <roadwork/plugin.h>

#include "ibeo_convert.h"
#include "ibeo_protocol.h"
#include "ibeo_tcp.h"
#include "idc_file.h"

namespace {

using roadwork::Context;
using roadwork::Contract;
using roadwork::LidarObjects;
using roadwork::OpenContext;
using roadwork::PointCloud;
using roadwork::Status;
using roadwork::StatusCode;
using roadwork::Timestamp;
namespace ibeo = roadwork::ibeo;
using Clock = std::chrono::steady_clock;

constexpr double kDegree = 3.14159265358979323846 / 180.0;
constexpr std::int64_t kEcuCycleNs = 80000000;  // 12.5 Hz: the loop seam of a one-message file

std::string hex16(std::uint16_t v) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%04X", unsigned(v));
  return text;
}

std::string type_text(std::uint16_t type) { return hex16(type) + " " + ibeo::data_type_name(type); }

std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g s", s);
  return text;
}

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// ------------------------------------------------------------------ shared by the two sources

void source_outputs(Contract& c) {
  c.output<LidarObjects>("OBJECTS").describe(
      "one packet per object list (0x2280 ECU with extended tracking, 0x2225 ECU, 0x2221 LUX), vehicle frame, "
      "stamped with the message's header time");
  c.output<PointCloud>("CLOUD").describe(
      "one packet per LUX scan (0x2202), moved into the vehicle frame by the mount, stamped with the scan's start");
}

void source_options(Contract& c) {
  c.option_string("time", "relative").one_of({"relative", "absolute"}).describe(
      "packet timestamps: header time minus the first message's (a drive starts at 0, as the simulator's), "
      "or unix time in ns");
  c.option_doubles("devices", {}).range(0, 255).describe("only messages from these device ids; [] = every device");
  c.option_doubles("mount_position", {0.0, 0.0, 0.0}).describe("CLOUD: the LUX's position in the vehicle frame: x, y, z (m)");
  c.option_doubles("mount_angles_deg", {0.0, 0.0, 0.0}).range(-180, 180).describe(
      "CLOUD: the LUX's yaw (left +), pitch (down +), roll (right side down +) against vehicle forward (degrees)");
  c.option_bool("mount_from_scan", false).describe(
      "CLOUD: use the mount each scan header reports (a LUX configured with its position) instead of the options");
  c.option_int("cloud_drop_flags", 0).range(0, 255).describe(
      "CLOUD: leave out points with any of these flags: 1 transparent, 2 clutter (rain), 4 ground, 8 dirt");
}

struct SourceConfig {
  bool absolute = false;
  std::array<bool, 256> device{};  // wanted device ids
  ibeo::CloudOptions cloud;
  bool mount_from_scan = false;
  bool objects = false, clouds = false;  // connected ports
};

Status load_source_config(OpenContext& ctx, SourceConfig* cfg) {
  const auto& o = ctx.options();
  cfg->absolute = o.get_string("time") == "absolute";
  const std::vector<double> devices = o.get_doubles("devices");
  cfg->device.fill(devices.empty());
  for (double d : devices) {
    if (d != std::floor(d)) return Status::invalid("devices: expected whole device ids from 0 to 255, got " + std::to_string(d));
    cfg->device[std::size_t(d)] = true;
  }
  const std::vector<double> p = o.get_doubles("mount_position"), a = o.get_doubles("mount_angles_deg");
  if (p.size() != 3) return Status::invalid("mount_position: expected [x, y, z], got " + std::to_string(p.size()) + " values");
  if (a.size() != 3)
    return Status::invalid("mount_angles_deg: expected [yaw, pitch, roll], got " + std::to_string(a.size()) + " values");
  cfg->cloud.mount = {p[0], p[1], p[2], a[0] * kDegree, a[1] * kDegree, a[2] * kDegree};
  cfg->cloud.drop_flags = std::uint8_t(o.get_int("cloud_drop_flags"));
  cfg->mount_from_scan = o.get_bool("mount_from_scan");
  cfg->objects = ctx.connected("OBJECTS");
  cfg->clouds = ctx.connected("CLOUD");
  if (!cfg->objects && !cfg->clouds) return Status::invalid("neither OBJECTS nor CLOUD is connected: nothing to read for");
  return Status::ok();
}

bool is_object_type(std::uint16_t type) {
  return type == std::uint16_t(ibeo::DataType::kObjectsEcuEt) || type == std::uint16_t(ibeo::DataType::kObjectsEcu) ||
         type == std::uint16_t(ibeo::DataType::kObjectsLux);
}

// One message decoded for a port, with its time as unix ns (before the node's time base).
struct Decoded {
  const char* port = nullptr;
  std::int64_t unix_ns = 0;
  LidarObjects objects;
  PointCloud cloud;
};

// What a source saw; close() logs it.
struct Tally {
  std::map<std::uint16_t, std::uint64_t> per_type;  // messages of the wanted devices, by data type
  std::uint64_t other_device = 0, unknown = 0, unrouted = 0, errors = 0, out_of_order = 0;
  std::uint64_t objects = 0, clouds = 0, resync_bytes = 0;
  std::string first_error;

  bool troubled() const { return unknown || errors || out_of_order || resync_bytes; }
  std::string line() const {
    std::uint64_t total = 0;
    std::string types;
    for (const auto& [type, n] : per_type) {
      total += n;
      types += (types.empty() ? "" : ", ") + type_text(type) + " " + std::to_string(n);
    }
    std::string s = std::to_string(total) + " messages";
    if (!types.empty()) s += " (" + types + ")";
    s += "; emitted " + std::to_string(objects) + " OBJECTS, " + std::to_string(clouds) + " CLOUD";
    s += "; skipped " + std::to_string(unknown) + " of unknown type, " + std::to_string(unrouted) +
         " for unconnected ports, " + std::to_string(other_device) + " of other devices";
    s += "; " + std::to_string(errors) + " errors";
    if (errors) s += " (first: " + first_error + ")";
    s += ", " + std::to_string(out_of_order) + " out of stamp order, " + std::to_string(resync_bytes) + " resync bytes";
    return s;
  }
};

// Which port a message of the wanted devices goes to; counts the ones that go nowhere.
const char* route(std::uint16_t type, const SourceConfig& cfg, Tally& tally) {
  ++tally.per_type[type];
  if (!ibeo::is_known_data_type(type)) {
    ++tally.unknown;
    return nullptr;
  }
  if (is_object_type(type)) {
    if (cfg.objects) return "OBJECTS";
  } else if (type == std::uint16_t(ibeo::DataType::kScanLux)) {
    if (cfg.clouds) return "CLOUD";
  }
  ++tally.unrouted;
  return nullptr;
}

// Decodes a routed message. On failure `why` says what, `payload_offset` where in the payload (or
// npos for a value that decoded but cannot be used).
bool decode(const ibeo::Message& m, const SourceConfig& cfg, Decoded* out, std::string* why, std::size_t* payload_offset) {
  *payload_offset = std::string::npos;
  const std::uint16_t type = m.header.data_type;
  if (is_object_type(type)) {
    auto list = ibeo::decode_objects(type, m.payload.data(), m.payload.size());
    if (!list.ok()) {
      *why = list.error.what;
      *payload_offset = list.error.offset;
      return false;
    }
    if (!ibeo::to_lidar_objects(*list.value, &out->objects, why)) return false;
    out->port = "OBJECTS";
    out->unix_ns = ibeo::unix_ns_of(m.header.time);
    return true;
  }
  auto scan = ibeo::decode_scan_lux(m.payload.data(), m.payload.size());
  if (!scan.ok()) {
    *why = scan.error.what;
    *payload_offset = scan.error.offset;
    return false;
  }
  ibeo::CloudOptions options = cfg.cloud;
  if (cfg.mount_from_scan) options.mount = ibeo::mount_of(*scan.value);
  if (!ibeo::to_point_cloud(*scan.value, options, &out->cloud, why)) return false;
  out->port = "CLOUD";
  // The scan's start, as a POINT_CLOUD is stamped; a LUX that leaves it unset gets the header's.
  out->unix_ns = ibeo::unix_ns_of(scan.value->start.raw ? scan.value->start : m.header.time);
  return true;
}

// Emits a decoded message at `stamp` unless that would go back in time on its port.
bool emit_decoded(Context& ctx, Decoded& d, Timestamp stamp, std::map<std::string, Timestamp>& last, Tally& tally) {
  auto it = last.find(d.port);
  if (it != last.end() && stamp < it->second) {
    ++tally.out_of_order;
    return false;
  }
  last[d.port] = stamp;
  if (std::strcmp(d.port, "OBJECTS") == 0) {
    d.objects.scan_number = std::uint32_t(tally.objects++);  // the wire has none: the list's position
    ctx.emit("OBJECTS", stamp, std::move(d.objects));
  } else {
    ++tally.clouds;
    ctx.emit("CLOUD", stamp, std::move(d.cloud));
  }
  return true;
}

// ------------------------------------------------------------------ ibeo.idc_reader

class IdcReader : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.source();
    source_outputs(c);
    c.option_path("file").mandatory().existing().describe("IDC recording: Ibeo messages back to back");
    c.option_string("timing", "fast").one_of({"fast", "recorded"}).describe(
        "fast: as fast as the graph goes in a deterministic run, and paced by the stamps at --speed in a --realtime "
        "run, as bag.player; recorded: the reader itself also holds each message until its header time has come on "
        "the wall clock (1x from its first message), in any run: an IDC file standing in for a live ECU in a "
        "--realtime --speed 0 graph");
    c.option_double("start_s", 0.0).range(0.0, 1e9).describe("skip to this many seconds after the file's first message");
    c.option_int("loop", 1).at_least(0).describe(
        "play the file this many times (0: until stopped), each pass later by the played span and one message gap");
    c.option_string("on_error", "stop").one_of({"stop", "skip"}).describe(
        "a message that does not decode (or a file cut off mid-message): stop with an error naming the file, "
        "message index, byte offset and reason, or skip it and count");
    source_options(c);
  }

  Status open(OpenContext& ctx) override {
    ROADWORK_RETURN_IF_ERROR(load_source_config(ctx, &cfg_));
    const auto& o = ctx.options();
    auto file = ibeo::IdcFile::open(o.get_path("file"));
    if (!file.ok()) return Status::not_found(file.error.what);
    file_.emplace(std::move(*file.value));
    skip_errors_ = o.get_string("on_error") == "skip";
    recorded_timing_ = o.get_string("timing") == "recorded";
    loops_ = o.get_int("loop");
    const auto& index = file_->index();
    base_ns_ = ns_at(0);
    // IdcFile::seek works in double seconds; the two loops make the cut exact to the nanosecond.
    const std::int64_t target = base_ns_ + roadwork::from_seconds(o.get_double("start_s"));
    std::size_t i = file_->seek(double(target / 1000000000) + double(target % 1000000000) * 1e-9);
    while (i > 0 && ns_at(i - 1) >= target) --i;
    while (i < index.size() && ns_at(i) < target) ++i;
    if (i == index.size())
      return Status::out_of_range(file_->path() + ": start_s " + seconds_text(o.get_double("start_s")) +
                                  " is past the last message, " +
                                  seconds_text(double(ns_at(index.size() - 1) - base_ns_) * 1e-9) + " after the first");
    first_ = next_ = i;
    std::int64_t last = ns_at(first_);
    for (std::size_t k = first_; k < index.size(); ++k) last = std::max(last, ns_at(k));
    const std::size_t played = index.size() - first_;
    const std::int64_t span = last - ns_at(first_);
    pass_offset_ = span + (played > 1 ? span / std::int64_t(played - 1) : kEcuCycleNs);
    std::string damage;
    if (file_->skipped_bytes()) damage = std::to_string(file_->skipped_bytes()) + " bytes of garbage between messages";
    if (file_->truncated_tail()) damage += (damage.empty() ? "" : "; ") + std::string("the file ends inside a message");
    if (!damage.empty()) ctx.log(roadwork::LogLevel::kWarning, file_->path() + ": " + damage);
    tally_.resync_bytes = file_->skipped_bytes();
    return Status::ok();
  }

  Status process(Context& ctx) override {
    const auto& index = file_->index();
    while (!ctx.stop_requested()) {
      if (next_ == index.size()) {
        ROADWORK_RETURN_IF_ERROR(end_of_pass());
        // A pass that emitted nothing would spin forever when looping: it ends the replay.
        const bool again = (loops_ == 0 || pass_ + 1 < loops_) && emitted_in_pass_ > 0;
        if (!again) {
          ctx.finish();
          return Status::ok();
        }
        ++pass_;
        next_ = first_;
        offset_ += pass_offset_;
        emitted_in_pass_ = 0;
        continue;
      }
      const std::size_t i = next_++;
      const ibeo::IndexEntry& entry = index[i];
      if (!cfg_.device[entry.header.device_id]) {
        ++tally_.other_device;
        continue;
      }
      const char* port = route(entry.header.data_type, cfg_, tally_);
      if (!port) continue;
      auto message = file_->read(i);
      if (!message.ok()) return Status::internal(message.error.what, port);
      Decoded d;
      std::string why;
      std::size_t at = 0;
      if (!decode(*message.value, cfg_, &d, &why, &at)) {
        std::string where = file_->path() + ": message " + std::to_string(i) + " at offset " +
                            std::to_string(entry.offset) + " (" + type_text(entry.header.data_type) + ", device " +
                            std::to_string(entry.header.device_id) + "): " + why;
        if (at != std::string::npos)
          where += " (file offset " + std::to_string(entry.offset + ibeo::kHeaderSize + at) + ")";
        if (!skip_errors_) return Status::invalid(where + "; on_error: skip to go on", port);
        if (tally_.errors++ == 0) tally_.first_error = where;
        continue;
      }
      const Timestamp stamp = (cfg_.absolute ? d.unix_ns : d.unix_ns - base_ns_) + offset_;
      if (recorded_timing_ && !wait_until_due(ctx, stamp)) return Status::ok();
      if (emit_decoded(ctx, d, stamp, last_stamp_, tally_)) {
        ++emitted_in_pass_;
        return Status::ok();
      }
    }
    return Status::ok();
  }

  Status close(Context& ctx) override {
    if (!file_) return Status::ok();
    std::string line = file_->path() + ": " + tally_.line();
    if (pass_ > 0) line += "; " + std::to_string(pass_ + 1) + " passes";
    ctx.log(tally_.troubled() || tail_skipped_ ? roadwork::LogLevel::kWarning : roadwork::LogLevel::kInfo,
            line + (tail_skipped_ ? "; a message cut off by the end of the file was skipped" : ""));
    return Status::ok();
  }

 private:
  std::int64_t ns_at(std::size_t i) const { return ibeo::unix_ns_of(file_->index()[i].header.time); }

  // timing: recorded. Sleeps in short steps so that a stop request is honoured at once; false
  // when one came.
  bool wait_until_due(Context& ctx, Timestamp stamp) {
    if (!paced_) {
      paced_ = true;
      pace_stamp_ = stamp;
      pace_start_ = Clock::now();
    }
    const auto due = pace_start_ + std::chrono::nanoseconds(stamp - pace_stamp_);
    for (auto now = Clock::now(); now < due; now = Clock::now()) {
      if (ctx.stop_requested()) return false;
      std::this_thread::sleep_for(std::min<Clock::duration>(due - now, std::chrono::milliseconds(50)));
    }
    return true;
  }

  // A file cut off mid-message (a recording that never finished) is reported once, at its end.
  Status end_of_pass() {
    if (pass_ > 0 || !file_->truncated_tail() || tail_skipped_) return Status::ok();
    const ibeo::IndexEntry& last = file_->index().back();
    const std::uint64_t end = last.offset + ibeo::kHeaderSize + last.header.payload_size;
    if (!skip_errors_)
      return Status::invalid(file_->path() + ": the file (" + std::to_string(file_->file_size()) +
                             " bytes) ends inside a message after offset " + std::to_string(end) +
                             ", the end of message " + std::to_string(file_->index().size() - 1) +
                             "; on_error: skip to play what is complete");
    tail_skipped_ = true;
    return Status::ok();
  }

  SourceConfig cfg_;
  std::optional<ibeo::IdcFile> file_;
  Tally tally_;
  std::map<std::string, Timestamp> last_stamp_;
  bool skip_errors_ = false, tail_skipped_ = false, recorded_timing_ = false, paced_ = false;
  Timestamp pace_stamp_ = 0;
  Clock::time_point pace_start_;
  std::int64_t loops_ = 1, pass_ = 0, emitted_in_pass_ = 0;
  std::int64_t base_ns_ = 0, offset_ = 0, pass_offset_ = 0;
  std::size_t first_ = 0, next_ = 0;
};

// ------------------------------------------------------------------ ibeo.tcp_client

// A live ECU (or LUX) on TCP (ibeo_tcp.h keeps the connection up). A process() call waits at most
// kSlice, so a stop request is seen at once. Not a live source in the SDK's sense, as the DDS
// subscribers are not: it also runs deterministic (the scheduler waits for it); in a car, run it
// with --realtime --speed 0 so that nothing paces what arrives.
class TcpClient : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.source();
    source_outputs(c);
    c.option_string("host", "127.0.0.1").describe("the ECU's address or host name");
    c.option_int("port", 12002).range(1, 65535).describe("the ECU's TCP port (Ibeo ECUs serve 12002)");
    c.option_double("connect_timeout_s", 2.0).range(0.01, 600).describe("give a connection attempt up after this long (s)");
    c.option_double("reconnect_initial_s", 0.5).range(0.001, 600).describe(
        "after a failed attempt or a dropped connection, wait this long before the next (s) ...");
    c.option_double("reconnect_max_s", 10.0).range(0.001, 3600).describe(
        "... doubling the wait after each further failure up to this (s); a message resets it");
    c.option_double("idle_timeout_s", 0.0).at_least(0).describe(
        "finish when no complete message has arrived for this long (s), connected or not; an error instead "
        "when none ever arrived; 0: wait until stopped");
    c.option_int("max_messages", 0).at_least(0).describe("finish after this many messages received (any type); 0: no limit");
    c.option_string("on_error", "skip").one_of({"stop", "skip"}).describe(
        "a message that does not decode: skip it and count (a live car goes on), or stop with an error naming it");
    source_options(c);
  }

  Status open(OpenContext& ctx) override {
    ROADWORK_RETURN_IF_ERROR(load_source_config(ctx, &cfg_));
    const auto& o = ctx.options();
    ibeo::TcpOptions t;
    t.host = o.get_string("host");
    t.port = int(o.get_int("port"));
    t.connect_timeout_s = o.get_double("connect_timeout_s");
    t.reconnect_initial_s = o.get_double("reconnect_initial_s");
    t.reconnect_max_s = o.get_double("reconnect_max_s");
    std::string why;
    if (!stream_.open(t, &why)) return Status::invalid("host: " + why);
    idle_timeout_ = o.get_double("idle_timeout_s");
    max_messages_ = std::uint64_t(o.get_int("max_messages"));
    skip_errors_ = o.get_string("on_error") == "skip";
    last_message_ = Clock::now();
    return Status::ok();
  }

  Status process(Context& ctx) override {
    messages_.clear();
    const std::size_t left = max_messages_ > 0 ? std::size_t(max_messages_ - received_) : 0;
    stream_.poll(kSlice, &messages_, left);
    for (const ibeo::Message& m : messages_) ROADWORK_RETURN_IF_ERROR(take(ctx, m));
    if (max_messages_ > 0 && received_ >= max_messages_) {
      ctx.finish();
      return Status::ok();
    }
    if (idle_timeout_ > 0 && since(last_message_) > idle_timeout_) {
      const ibeo::TcpStats s = stream_.stats();
      if (received_ == 0)
        return Status::error(StatusCode::kUnavailable,
                             "no message from " + stream_.endpoint() + " in " + seconds_text(idle_timeout_) + " (" +
                                 std::to_string(s.attempts) + " connection attempts" +
                                 (s.last_failure.empty() ? "" : "; last: " + s.last_failure) + ")");
      ctx.finish();
    }
    return Status::ok();
  }

  Status close(Context& ctx) override {
    stream_.close();
    const ibeo::TcpStats s = stream_.stats();
    tally_.resync_bytes = s.resync_bytes;
    std::string line = stream_.endpoint() + ": " + tally_.line() + "; " + std::to_string(s.attempts) +
                       " connection attempts, " + std::to_string(s.connections) + " connected, " +
                       std::to_string(s.drops) + " dropped, " + std::to_string(s.lost_bytes) +
                       " bytes of cut-off messages lost with them";
    if (!s.last_failure.empty()) line += " (last: " + s.last_failure + ")";
    ctx.log(tally_.troubled() || s.drops ? roadwork::LogLevel::kWarning : roadwork::LogLevel::kInfo, line);
    return Status::ok();
  }

 private:
  static constexpr std::chrono::milliseconds kSlice{50};

  // One received message: the time base, the device filter, decoding, emitting.
  Status take(Context& ctx, const ibeo::Message& m) {
    ++received_;
    last_message_ = Clock::now();
    if (received_ == 1) base_ns_ = ibeo::unix_ns_of(m.header.time);
    if (!cfg_.device[m.header.device_id]) {
      ++tally_.other_device;
      return Status::ok();
    }
    const char* port = route(m.header.data_type, cfg_, tally_);
    if (!port) return Status::ok();
    Decoded d;
    std::string why;
    std::size_t at = 0;
    if (!decode(m, cfg_, &d, &why, &at)) {
      const std::string where = stream_.endpoint() + ": message " + std::to_string(received_ - 1) + " (" +
                                type_text(m.header.data_type) + ", device " + std::to_string(m.header.device_id) +
                                "): " + why;
      if (!skip_errors_) return Status::invalid(where + "; on_error: skip to go on", port);
      if (tally_.errors++ == 0) tally_.first_error = where;
      return Status::ok();
    }
    emit_decoded(ctx, d, cfg_.absolute ? d.unix_ns : d.unix_ns - base_ns_, last_stamp_, tally_);
    return Status::ok();
  }

  SourceConfig cfg_;
  ibeo::TcpStream stream_;
  std::vector<ibeo::Message> messages_;
  double idle_timeout_ = 0;
  std::uint64_t max_messages_ = 0, received_ = 0;
  bool skip_errors_ = true;
  Clock::time_point last_message_;
  std::int64_t base_ns_ = 0;
  Tally tally_;
  std::map<std::string, Timestamp> last_stamp_;
};

// ------------------------------------------------------------------ ibeo.idc_writer

class IdcWriterNode : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<LidarObjects>("OBJECTS").describe("each packet becomes one 0x2280 message, header time its timestamp");
    c.option_string("file", "objects.idc").describe(
        "IDC file in the run's output folder; written as FILE.part and renamed at the end, never overwritten");
    c.option_int("device_id", 1).range(0, 255).describe("device id in the data headers");
    c.option_double("start_unix_s", 1704067200.0).range(0, 2000000000).describe(
        "unix time of timestamp 0 (s): header time = this + the packet's timestamp; default 2024-01-01 00:00 UTC");
  }

  Status open(OpenContext& ctx) override {
    const auto& o = ctx.options();
    auto writer = ibeo::IdcWriter::create(ctx.output_path(o.get_string("file")));
    if (!writer.ok()) return Status::precondition(writer.error.what);
    writer_.emplace(std::move(*writer.value));
    device_ = std::uint8_t(o.get_int("device_id"));
    // Whole seconds and the fraction apart, so that the nanoseconds are not lost to the double.
    const double start = o.get_double("start_unix_s"), whole = std::floor(start);
    start_ns_ = std::int64_t(whole) * 1000000000 + std::llround((start - whole) * 1e9);
    return Status::ok();
  }

  Status process(Context& ctx) override {
    const auto* objects = ctx.get<LidarObjects>("OBJECTS");
    if (!objects) return Status::precondition("no LIDAR_OBJECTS packet at this time", "OBJECTS");
    const ibeo::NtpTime time = ibeo::ntp_of_unix_ns(start_ns_ + ctx.timestamp());
    ibeo::ObjectList list;
    std::string why;
    if (!ibeo::to_object_list(*objects, time, &list, &why, &loss_))
      return Status::invalid("packet at " + std::to_string(ctx.timestamp()) + " ns: " + why, "OBJECTS");
    if (auto error = writer_->write(device_, std::uint16_t(ibeo::DataType::kObjectsEcuEt), time,
                                    ibeo::encode_objects_ecu_et(list)))
      return Status::internal(error->what, "OBJECTS");
    ++messages_;
    objects_ += list.objects.size();
    return Status::ok();
  }

  Status close(Context& ctx) override {
    if (!writer_) return Status::ok();
    if (auto error = writer_->close()) return Status::internal(error->what);
    std::string line = std::to_string(messages_) + " object lists (" + std::to_string(objects_) + " objects, " +
                       std::to_string(writer_->bytes_written()) + " bytes) written to " + writer_->path();
    const bool lossy = loss_.wide_ids || loss_.cut_contours || loss_.wide_classes;
    if (lossy)
      line += "; narrowed for the wire: " + std::to_string(loss_.wide_ids) + " ids above 65535 (low 16 bits kept), " +
              std::to_string(loss_.cut_contours) + " contours over 255 points (cut), " +
              std::to_string(loss_.wide_classes) + " classes above 255 (written as 0)";
    ctx.log(lossy ? roadwork::LogLevel::kWarning : roadwork::LogLevel::kInfo, line);
    return Status::ok();
  }

 private:
  std::optional<ibeo::IdcWriter> writer_;
  std::uint8_t device_ = 1;
  std::int64_t start_ns_ = 0;
  std::uint64_t messages_ = 0, objects_ = 0;
  ibeo::WireLoss loss_;
};

}  // namespace

ROADWORK_PLUGIN("roadwork_ibeo", "1.0.0",
                roadwork::node_type<IdcReader>("ibeo.idc_reader", roadwork::kind::kSensor,
                                               "Plays an Ibeo IDC recording: ECU/LUX object lists and LUX scans"),
                roadwork::node_type<TcpClient>("ibeo.tcp_client", roadwork::kind::kSensor,
                                               "Object lists and scans from a live Ibeo ECU or LUX over TCP"),
                roadwork::node_type<IdcWriterNode>("ibeo.idc_writer", roadwork::kind::kOutput,
                                                   "Writes LiDAR objects into an IDC file as 0x2280 ECU object lists"))
