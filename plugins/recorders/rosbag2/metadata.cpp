// metadata.yaml as rosbag2 writes it (format version 5, the one ROS 2 Humble writes and later
// distributions read), written atomically (roadwork/output_file.h).
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include <roadwork/output_file.h>

#include "storage.h"

namespace roadwork::bag {

bool write_metadata(const std::string& folder, const BagSummary& s, const std::string& file_name, std::string* error) {
  const std::int64_t duration = s.message_count ? s.end_ns - s.start_ns : 0;
  YAML::Emitter y;
  y << YAML::BeginMap << YAML::Key << "rosbag2_bagfile_information" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "version" << YAML::Value << 5;
  y << YAML::Key << "storage_identifier" << YAML::Value << storage_name(s.storage);
  y << YAML::Key << "duration" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds" << YAML::Value << duration
    << YAML::EndMap;
  y << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds_since_epoch"
    << YAML::Value << s.start_ns << YAML::EndMap;
  y << YAML::Key << "message_count" << YAML::Value << s.message_count;
  y << YAML::Key << "topics_with_message_count" << YAML::Value << YAML::BeginSeq;
  for (const TopicInfo& t : s.topics) {
    y << YAML::BeginMap << YAML::Key << "topic_metadata" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "name" << YAML::Value << t.name;
    y << YAML::Key << "type" << YAML::Value << t.type;
    y << YAML::Key << "serialization_format" << YAML::Value << t.serialization_format;
    y << YAML::Key << "offered_qos_profiles" << YAML::Value << YAML::DoubleQuoted << t.offered_qos_profiles;
    y << YAML::EndMap << YAML::Key << "message_count" << YAML::Value << t.message_count << YAML::EndMap;
  }
  y << YAML::EndSeq;
  y << YAML::Key << "compression_format" << YAML::Value << YAML::DoubleQuoted << "";
  y << YAML::Key << "compression_mode" << YAML::Value << YAML::DoubleQuoted << "";
  y << YAML::Key << "relative_file_paths" << YAML::Value << YAML::BeginSeq << file_name << YAML::EndSeq;
  y << YAML::Key << "files" << YAML::Value << YAML::BeginSeq << YAML::BeginMap;
  y << YAML::Key << "path" << YAML::Value << file_name;
  y << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds_since_epoch"
    << YAML::Value << s.start_ns << YAML::EndMap;
  y << YAML::Key << "duration" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds" << YAML::Value << duration
    << YAML::EndMap;
  y << YAML::Key << "message_count" << YAML::Value << s.message_count;
  y << YAML::EndMap << YAML::EndSeq;
  y << YAML::EndMap << YAML::EndMap;
  const Status st = write_file_atomically(folder + "/metadata.yaml", std::string(y.c_str()) + "\n");
  if (!st.is_ok()) {
    *error = st.message();
    return false;
  }
  return true;
}

bool read_metadata(const std::string& folder, std::string* storage, std::vector<std::string>* files,
                   std::string* error) {
  const std::string path = folder + "/metadata.yaml";
  if (!std::filesystem::exists(path)) return false;
  try {
    const YAML::Node root = YAML::LoadFile(path)["rosbag2_bagfile_information"];
    if (!root) {
      *error = path + ": no rosbag2_bagfile_information";
      return false;
    }
    *storage = root["storage_identifier"] ? root["storage_identifier"].as<std::string>() : "";
    const std::string compression = root["compression_format"] ? root["compression_format"].as<std::string>() : "";
    if (!compression.empty()) {
      *error = path + ": compression_format '" + compression +
               "' (whole-file compression) is not supported; MCAP chunk compression is";
      return false;
    }
    if (const YAML::Node f = root["relative_file_paths"])
      for (const auto& n : f) files->push_back(n.as<std::string>());
    return true;
  } catch (const YAML::Exception& e) {
    *error = path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg;
    return false;
  }
}

}  // namespace roadwork::bag
