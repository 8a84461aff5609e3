// Load, validate and run a graph file: the one path shared by `roadwork run`, `roadwork
// validate` and the test harness.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "roadwork_core/diagnostics.h"
#include "roadwork_core/graph_builder.h"
#include "roadwork_core/graph_file.h"
#include "roadwork_core/registry.h"
#include "roadwork_core/runtime.h"

namespace roadwork::core {

enum ExitCode { kExitOk = 0, kExitRuntime = 1, kExitUsage = 2, kExitInterrupted = 130 };

struct LoadedGraph {
  GraphSpec spec;
  BuiltGraph graph;
  Diagnostics diags;
  bool ok() const { return diags.empty(); }
};

LoadedGraph load_and_validate(const std::string& file, const std::vector<Override>& overrides, const Registry& registry);

struct RunRequest {
  std::string graph_file;
  std::vector<Override> overrides;
  std::string out_dir;  // "" = out/<graph file stem>
  Mode mode = Mode::kDeterministic;
  double speed = 1.0;
  std::vector<std::string> collect;
  LogLevel log_level = LogLevel::kInfo;
  bool progress = false;     // progress lines on stderr
  bool print_stats = false;  // per-node table on stderr at the end
  bool write_stats = true;   // DIR/stats.json
  std::function<void(Runtime&)> on_started;  // e.g. to hook Ctrl-C to the runtime's stop flag
};

struct RunOutcome {
  int exit_code = kExitOk;
  Status status;
  Diagnostics diags;
  RunStats stats;
  std::string out_dir;
  std::map<std::string, std::vector<Packet>> collected;
};

RunOutcome run_graph(const RunRequest& request, const Registry& registry);

// "out/<stem of graph file>"
std::string default_out_dir(const std::string& graph_file);

}  // namespace roadwork::core
