// Runs a shell command line for a CLI test: its exit code and what it printed on stdout and
// stderr together, kept in `log_path` as well (the file a failing test can be read from).
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace rwtest {

struct CommandRun {
  int code = -1;       // exit status; -1 when the command did not exit (killed by a signal)
  std::string output;  // stdout and stderr together
};

inline CommandRun run_command(const std::string& command, const std::string& log_path) {
  const int rc = std::system((command + " > " + log_path + " 2>&1").c_str());
  CommandRun r;
  r.code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::stringstream text;
  text << std::ifstream(log_path).rdbuf();
  r.output = text.str();
  return r;
}

}  // namespace rwtest
