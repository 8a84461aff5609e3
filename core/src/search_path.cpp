#include "roadwork_core/search_path.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "roadwork_core/text.h"

namespace roadwork::core {

namespace fs = std::filesystem;

namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

}  // namespace

std::string runtime_library_dir() {
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&runtime_library_dir), &info) && info.dli_fname)
    return fs::path(info.dli_fname).parent_path().string();
  return {};
}

std::string plugin_path_file() {
  if (const std::string d = env("ROADWORK_CONFIG_DIR"); !d.empty()) return (fs::path(d) / "plugin-path").string();
  if (const std::string d = env("XDG_CONFIG_HOME"); !d.empty()) return (fs::path(d) / "roadwork" / "plugin-path").string();
  if (const std::string h = env("HOME"); !h.empty()) return (fs::path(h) / ".config" / "roadwork" / "plugin-path").string();
  return {};
}

std::vector<std::string> configured_plugin_dirs() {
  std::vector<std::string> out;
  const std::string file = plugin_path_file();
  if (file.empty()) return out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    const auto first = line.find_first_not_of(" \t\r");
    const auto last = line.find_last_not_of(" \t\r");
    line = first == std::string::npos ? std::string() : line.substr(first, last - first + 1);
    if (!line.empty()) out.push_back(absolute_path(line, parent_dir(file)));
  }
  return out;
}

std::vector<std::string> graph_search_path() {
  std::vector<std::string> out;
  for (const auto& p : split(env("ROADWORK_GRAPH_PATH"), ':'))
    if (!p.empty()) out.push_back(absolute_path(p, current_dir()));
  std::error_code ec;
  const std::string lib = runtime_library_dir();
  const fs::path installed = fs::path(lib) / ".." / "share" / "roadwork" / "graphs";
  if (!lib.empty() && fs::is_directory(installed, ec)) {
    out.push_back(installed.lexically_normal().string());
  } else {
#ifdef ROADWORK_SOURCE_GRAPHS_DIR
    out.push_back(ROADWORK_SOURCE_GRAPHS_DIR);
#endif
  }
  return out;
}

std::string resolve_graph_path(const std::string& path, const std::string& base_dir, std::vector<std::string>* looked) {
  const std::string primary = absolute_path(path, base_dir);
  if (looked) looked->push_back(primary);
  if (path.empty() || fs::path(path).is_absolute() || file_exists(primary)) return primary;
  for (const auto& dir : graph_search_path()) {
    const std::string candidate = absolute_path(path, dir);
    if (candidate == primary) continue;
    if (looked) looked->push_back(candidate);
    if (file_exists(candidate)) return candidate;
  }
  return primary;
}

}  // namespace roadwork::core
