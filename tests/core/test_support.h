// Helpers shared by the runtime tests.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include <unistd.h>

#include "roadwork_core/diagnostics.h"

namespace rwtest {

// A fresh folder for one test, removed when the test program exits (unless
// ROADWORK_KEEP_TEST_OUTPUT is set, to look at what a failing test wrote).
inline std::string temp_dir(const std::string& name) {
  struct Made {
    std::vector<std::filesystem::path> dirs;
    ~Made() {
      if (std::getenv("ROADWORK_KEEP_TEST_OUTPUT")) return;
      std::error_code ec;
      for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
    }
  };
  static Made made;
  auto dir = std::filesystem::temp_directory_path() / ("roadwork-core-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  made.dirs.push_back(dir);
  return dir.string();
}

inline std::string write_file(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path) << text;
  return path;
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// True if some diagnostic contains all the given fragments.
inline bool has_diag(const roadwork::core::Diagnostics& d, std::initializer_list<std::string> parts, int line = -1) {
  for (const auto& item : d.items()) {
    const std::string s = item.to_string();
    bool all = true;
    for (const auto& p : parts) all = all && s.find(p) != std::string::npos;
    if (all && (line < 0 || item.loc.line == line)) return true;
  }
  return false;
}

}  // namespace rwtest

namespace rwtest {
inline bool ends_with_file(const std::string& path, const std::string& name) {
  return path.size() >= name.size() && path.compare(path.size() - name.size(), name.size(), name) == 0;
}
}  // namespace rwtest
