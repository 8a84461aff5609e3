#include "dataset_classes.h"

#include <cctype>
#include <filesystem>

#include <yaml-cpp/yaml.h>

namespace roadwork::evaldet {
namespace {

std::string squash(const std::string& s) {
  std::string out;
  for (char c : s)
    if (std::isalnum(static_cast<unsigned char>(c))) out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

int model_class_for_name(const std::string& name) {
  const std::string n = squash(name);
  for (int c = 0; c < kNumClasses; ++c)
    if (n == squash(class_name(c))) return c;
  static const char* const kCone[] = {"cone", "roadcone", "safetycone", "trafficcone", "pylon", "trafficpylon"};
  for (const char* k : kCone)
    if (n == k) return kTrafficCone;
  return -1;
}

bool read_class_map(const std::string& file, ClassMap* map, std::string* err) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    *err = file + ": " + e.what();
    return false;
  }
  const YAML::Node names = root["names"];
  if (!names || !(names.IsSequence() || names.IsMap())) {
    *err = file + ": no `names:` list or map (expected the class names of a YOLO data.yaml)";
    return false;
  }
  *map = ClassMap{};
  map->source = file;
  auto add = [&](int id, const YAML::Node& v) -> bool {
    if (!v.IsScalar()) {
      *err = file + ": class " + std::to_string(id) + " has no name";
      return false;
    }
    map->names[id] = v.as<std::string>();
    const int c = model_class_for_name(map->names[id]);
    if (c >= 0) {
      map->to_model[id] = c;
      map->labelled[static_cast<std::size_t>(c)] = true;
    }
    return true;
  };
  try {
    if (names.IsSequence()) {
      for (std::size_t i = 0; i < names.size(); ++i)
        if (!add(static_cast<int>(i), names[i])) return false;
    } else {
      for (const auto& kv : names)
        if (!add(kv.first.as<int>(), kv.second)) return false;
    }
  } catch (const YAML::Exception& e) {
    *err = file + ": `names:` keys must be class ids (" + std::string(e.what()) + ")";
    return false;
  }
  return true;
}

bool class_map_for_set(const std::string& dir, ClassMap* map, std::string* err) {
  namespace fs = std::filesystem;
  std::string d = dir;
  while (d.size() > 1 && d.back() == '/') d.pop_back();  // "set/test/" names the same folder as "set/test"
  for (const fs::path& p : {fs::path(d) / "data.yaml", fs::path(d).parent_path() / "data.yaml"})
    if (fs::is_regular_file(p)) return read_class_map(p.string(), map, err);
  *map = ClassMap{};
  for (int c = 0; c < kNumClasses; ++c) {
    map->to_model[c] = c;
    map->names[c] = class_name(c);
    map->labelled[static_cast<std::size_t>(c)] = true;
  }
  return true;
}

}  // namespace roadwork::evaldet
