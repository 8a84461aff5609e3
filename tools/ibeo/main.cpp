// roadwork ibeo info FILE: what an IDC recording holds: size, messages per data type, devices,
// time span, garbage skipped between messages, a cut-off last message, messages that do not decode.
// roadwork ibeo dump FILE [--json]: every message: data type, header time, device; objects with
// id, class, box and contour points (m); the point count of each scan.
// Exit 0; 1 when some message did not decode (the output is still complete); 2 for a usage error
// or a file that cannot be read as IDC.
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <ctime>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ibeo_convert.h"
#include "ibeo_protocol.h"
#include "idc_file.h"

namespace {

namespace ibeo = roadwork::ibeo;
using nlohmann::json;

int usage(FILE* f, int code) {
  std::fprintf(f,
               "usage: roadwork ibeo info FILE\n"
               "       roadwork ibeo dump FILE [--json]\n"
               "\n"
               "FILE is an Ibeo IDC recording (data header + payload, back to back).\n"
               "  info   size, message counts per data type, devices, time span, garbage bytes skipped\n"
               "         between messages, a cut-off last message, messages that do not decode\n"
               "  dump   every message: index, offset, data type, header time, device; objects with id,\n"
               "         class, box and contour points in metres; scans with their point count.\n"
               "         --json prints one JSON document on one line (metres, radians, m/s; times in\n"
               "         unix ns; pipe it to jq to read it)\n"
               "\n"
               "Exit status: 0 ok; 1 some message did not decode (reported, the rest is printed);\n"
               "2 usage error or a file that cannot be read as IDC.\n");
  return code;
}

std::string hex16(std::uint16_t v) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%04X", unsigned(v));
  return text;
}

std::int64_t unix_ns(ibeo::NtpTime t) { return ibeo::unix_ns_of(t); }

std::string utc(std::int64_t ns) {
  std::int64_t s = ns / 1000000000, rest = ns % 1000000000;
  if (rest < 0) rest += 1000000000, s -= 1;
  const std::time_t t = static_cast<std::time_t>(s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S", &tm);
  char out[64];
  std::snprintf(out, sizeof out, "%s.%09" PRId64 " UTC", date, rest);
  return out;
}

std::string size_text(std::uint64_t b) {
  char buf[48];
  if (b >= (1ull << 20)) std::snprintf(buf, sizeof buf, "%.1f MiB (%" PRIu64 " bytes)", b / double(1ull << 20), b);
  else if (b >= 1024) std::snprintf(buf, sizeof buf, "%.1f KiB (%" PRIu64 " bytes)", b / 1024.0, b);
  else std::snprintf(buf, sizeof buf, "%" PRIu64 " bytes", b);
  return buf;
}

const char* class_name(std::uint16_t c) {
  static const char* const kNames[] = {"unclassified", "unknown_small", "unknown_big", "pedestrian",
                                       "bike",         "car",           "truck"};
  return c < 7 ? kNames[c] : "other";
}

// One message decoded for a report: objects, a scan, nothing (unknown type) or an error.
struct Decoded {
  bool known = false;
  std::optional<ibeo::ObjectList> objects;
  std::optional<ibeo::Scan> scan;
  std::string error;
};

Decoded decode(const ibeo::Message& m) {
  Decoded d;
  const std::uint16_t type = m.header.data_type;
  d.known = ibeo::is_known_data_type(type);
  if (!d.known) return d;
  if (type == std::uint16_t(ibeo::DataType::kScanLux)) {
    auto scan = ibeo::decode_scan_lux(m.payload.data(), m.payload.size());
    if (scan.ok()) d.scan = std::move(*scan.value);
    else d.error = scan.error.what;
  } else {
    auto list = ibeo::decode_objects(type, m.payload.data(), m.payload.size());
    if (list.ok()) d.objects = std::move(*list.value);
    else d.error = list.error.what;
  }
  return d;
}

int info(const ibeo::IdcFile& file) {
  struct TypeRow {
    std::uint64_t messages = 0, items = 0, errors = 0;
  };
  std::map<std::uint16_t, TypeRow> types;
  std::map<unsigned, std::uint64_t> devices;
  std::uint64_t errors = 0, unknown = 0;
  std::string first_error;
  const auto& index = file.index();
  std::int64_t first = unix_ns(index.front().header.time), last = first;
  for (std::size_t i = 0; i < index.size(); ++i) {
    const ibeo::Header& h = index[i].header;
    first = std::min(first, unix_ns(h.time));
    last = std::max(last, unix_ns(h.time));
    ++devices[h.device_id];
    TypeRow& row = types[h.data_type];
    ++row.messages;
    auto m = file.read(i);
    if (!m.ok()) {
      std::fprintf(stderr, "roadwork ibeo: %s\n", m.error.what.c_str());
      return 2;
    }
    const Decoded d = decode(*m.value);
    if (!d.known) ++unknown;
    if (d.objects) row.items += d.objects->objects.size();
    if (d.scan) row.items += d.scan->points.size();
    if (!d.error.empty()) {
      ++row.errors;
      if (errors++ == 0) first_error = "message " + std::to_string(i) + " at offset " + std::to_string(index[i].offset) + ": " + d.error;
    }
  }
  std::printf("File:            %s\n", file.path().c_str());
  std::printf("Size:            %s\n", size_text(file.file_size()).c_str());
  std::printf("Messages:        %zu\n", index.size());
  std::printf("Start:           %s\n", utc(first).c_str());
  std::printf("End:             %s\n", utc(last).c_str());
  std::printf("Duration:        %.3f s\n", double(last - first) * 1e-9);
  std::string device_list;
  for (const auto& [id, n] : devices) device_list += (device_list.empty() ? "" : ", ") + std::to_string(id) + " (" + std::to_string(n) + ")";
  std::printf("Devices:         %s\n", device_list.c_str());
  std::printf("Data types:\n");
  for (const auto& [type, row] : types) {
    std::string what;
    if (!ibeo::is_known_data_type(type)) what = "skipped (unknown type)";
    else if (type == std::uint16_t(ibeo::DataType::kScanLux)) what = std::to_string(row.items) + " points";
    else what = std::to_string(row.items) + " objects";
    if (row.errors) what += ", " + std::to_string(row.errors) + " do not decode";
    std::printf("  %s %-13s %8" PRIu64 " messages  %s\n", hex16(type).c_str(), ibeo::data_type_name(type), row.messages,
                what.c_str());
  }
  std::printf("Skipped:         %" PRIu64 " messages of unknown type\n", unknown);
  std::printf("Garbage:         %" PRIu64 " bytes between messages\n", file.skipped_bytes());
  std::printf("Truncated tail:  %s\n", file.truncated_tail() ? "yes (the file ends inside a message)" : "no");
  std::printf("Decode errors:   %" PRIu64 "%s\n", errors, errors ? (" (first: " + first_error + ")").c_str() : "");
  return errors ? 1 : 0;
}

json point(const ibeo::Point2& p) { return json::array({p.x, p.y}); }

int dump(const ibeo::IdcFile& file, bool as_json) {
  const auto& index = file.index();
  json messages = json::array();
  std::uint64_t errors = 0, unknown = 0;
  for (std::size_t i = 0; i < index.size(); ++i) {
    auto m = file.read(i);
    if (!m.ok()) {
      std::fprintf(stderr, "roadwork ibeo: %s\n", m.error.what.c_str());
      return 2;
    }
    const ibeo::Header& h = m.value->header;
    const Decoded d = decode(*m.value);
    if (!d.known) ++unknown;
    if (!d.error.empty()) ++errors;
    if (!as_json) {
      std::printf("%6zu @%-10" PRIu64 " %s %s %-12s device %u  ", i, index[i].offset, utc(unix_ns(h.time)).c_str(),
                  hex16(h.data_type).c_str(), ibeo::data_type_name(h.data_type), unsigned(h.device_id));
      if (d.objects) std::printf("%zu objects\n", d.objects->objects.size());
      else if (d.scan) std::printf("%zu points\n", d.scan->points.size());
      else if (!d.error.empty()) std::printf("does not decode: %s\n", d.error.c_str());
      else std::printf("%u bytes, skipped\n", h.payload_size);
      continue;
    }
    json j = {{"index", i},
              {"offset", index[i].offset},
              {"data_type", hex16(h.data_type)},
              {"type_name", ibeo::data_type_name(h.data_type)},
              {"device", h.device_id},
              {"time_ntp", h.time.raw},
              {"time_ns", unix_ns(h.time)},
              {"payload_size", h.payload_size}};
    if (!d.known) j["skipped"] = true;
    if (!d.error.empty()) j["error"] = d.error;
    if (d.objects) {
      json objects = json::array();
      for (const ibeo::Object& o : d.objects->objects) {
        json contour = json::array();
        for (const ibeo::Point2& p : o.contour) contour.push_back(point(p));
        objects.push_back({{"id", o.id},
                           {"age", o.age},
                           {"class", o.classification},
                           {"class_name", class_name(o.classification)},
                           {"flags", o.flags},
                           {"box", {{"center", point(o.box_center)}, {"size", point(o.box_size)}, {"yaw", o.yaw}}},
                           {"reference", point(o.reference)},
                           {"velocity", point(o.velocity)},
                           {"contour", contour}});
      }
      j["scan_start_ns"] = unix_ns(d.objects->scan_start);
      j["objects"] = std::move(objects);
    }
    if (d.scan) {
      j["scan_number"] = d.scan->scan_number;
      j["scan_start_ns"] = unix_ns(d.scan->start);
      j["scan_end_ns"] = unix_ns(d.scan->end);
      j["points"] = d.scan->points.size();
    }
    messages.push_back(std::move(j));
  }
  if (as_json) {
    const json out = {{"file", file.path()},
                      {"size", file.file_size()},
                      {"messages", std::move(messages)},
                      {"skipped_messages", unknown},
                      {"decode_errors", errors},
                      {"garbage_bytes", file.skipped_bytes()},
                      {"truncated_tail", file.truncated_tail()}};
    std::printf("%s\n", out.dump().c_str());
  } else {
    std::printf("%zu messages, %" PRIu64 " skipped (unknown type), %" PRIu64 " do not decode\n", index.size(), unknown,
                errors);
  }
  return errors ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  for (const auto& a : args)
    if (a == "-h" || a == "--help") return usage(stdout, 0);
  if (args.size() < 2) return usage(stderr, 2);
  const std::string command = args[0];
  bool as_json = false;
  std::string path;
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (args[i] == "--json" && command == "dump") {
      as_json = true;
    } else if (!args[i].empty() && args[i][0] == '-') {
      std::fprintf(stderr, "roadwork ibeo %s: unknown option '%s'\n", command.c_str(), args[i].c_str());
      return usage(stderr, 2);
    } else if (path.empty()) {
      path = args[i];
    } else {
      std::fprintf(stderr, "roadwork ibeo %s: expected one FILE, got '%s' and '%s'\n", command.c_str(), path.c_str(),
                   args[i].c_str());
      return 2;
    }
  }
  if ((command != "info" && command != "dump") || path.empty()) return usage(stderr, 2);
  auto file = ibeo::IdcFile::open(path);
  if (!file.ok()) {
    std::fprintf(stderr, "roadwork ibeo: %s\n", file.error.what.c_str());
    return 2;
  }
  return command == "info" ? info(*file.value) : dump(*file.value, as_json);
}
