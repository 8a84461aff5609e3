#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "cli.h"

namespace roadwork::cli {

bool wants_help(const Args& args) {
  return std::any_of(args.begin(), args.end(), [](const std::string& a) { return a == "--help" || a == "-h"; });
}

std::string executable_dir() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

std::vector<std::string> external_commands() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(executable_dir(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("roadwork-", 0) == 0 && e.is_regular_file(ec) && access(e.path().c_str(), X_OK) == 0)
      out.push_back(name.substr(9));
  }
  std::sort(out.begin(), out.end());
  return out;
}

int run_external(const std::string& name, const Args& args) {
  const std::string path = executable_dir() + "/roadwork-" + name;
  std::vector<char*> argv;
  std::string arg0 = "roadwork " + name;
  argv.push_back(arg0.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(path.c_str(), argv.data());
  std::fprintf(stderr, "roadwork: cannot run %s: %s\n", path.c_str(), std::strerror(errno));
  return 1;
}

}  // namespace roadwork::cli
