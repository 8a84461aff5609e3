#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>

#include <roadwork/parse.h>

#include "cli.h"
#include "roadwork_core/run_graph.h"
#include "roadwork_core/text.h"

namespace roadwork::cli {

namespace {

std::atomic<bool>* g_stop = nullptr;
volatile sig_atomic_t g_signals = 0;

// First Ctrl-C: ask the runtime to stop (sinks flush and close). Second: leave at once.
void on_signal(int) {
  if (++g_signals > 1) _exit(130);
  if (g_stop) g_stop->store(true);
  static const char msg[] = "\nroadwork: stopping (press Ctrl-C again to abort at once)\n";
  ssize_t r = write(STDERR_FILENO, msg, sizeof msg - 1);
  (void)r;
}

void usage(FILE* f) {
  std::fprintf(f,
               "usage: roadwork run GRAPH [options]\n"
               "\n"
               "Runs a graph file until its sources end (a replayed or simulated drive) or Ctrl-C.\n"
               "\n"
               "Options:\n"
               "  --set NODE.OPTION=VALUE  override a node's option (subgraph nodes: outer/inner.option)\n"
               "  --set PARAMETER=VALUE    set a graph parameter ($(name) in the file)\n"
               "  --out DIR                output folder (default out/<graph name>); stats.json goes there\n"
               "  --realtime               threads, bounded queues, sources paced to the wall clock\n"
               "  --speed X                real-time pace factor (1 = real time, 0 = as fast as possible)\n"
               "  --stats                  print the per-node statistics table at the end (default)\n"
               "  --quiet                  no progress line, no statistics table, warnings and errors only\n"
               "  --log-level LEVEL        debug, info, warning, error (default info)\n"
               "\n"
               "Default mode is deterministic: packets in timestamp order, the same input gives the same\n"
               "output bit for bit. Ctrl-C stops cleanly: what is in flight is delivered and every node\n"
               "is closed, so writers flush. Exit codes: 0 ok, 1 runtime failure, 2 usage or invalid\n"
               "graph, 130 interrupted.\n");
}

}  // namespace

int cmd_run(const Args& args) {
  if (wants_help(args)) {
    usage(stdout);
    return 0;
  }
  core::RunRequest req;
  req.progress = true;
  req.print_stats = true;
  auto need_value = [&](size_t i) {
    if (i + 1 >= args.size()) {
      std::fprintf(stderr, "roadwork run: %s needs a value\n", args[i].c_str());
      return false;
    }
    return true;
  };
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--set") {
      if (!need_value(i) || !parse_set(args[++i], &req.overrides)) return 2;
    } else if (core::starts_with(a, "--set=")) {
      if (!parse_set(a.substr(6), &req.overrides)) return 2;
    } else if (a == "--out") {
      if (!need_value(i)) return 2;
      req.out_dir = args[++i];
    } else if (core::starts_with(a, "--out=")) {
      req.out_dir = a.substr(6);
    } else if (a == "--realtime") {
      req.mode = core::Mode::kRealtime;
    } else if (a == "--speed") {
      if (!need_value(i)) return 2;
      if (!parse_number(args[++i], &req.speed) || req.speed < 0) {
        std::fprintf(stderr, "roadwork run: --speed expects a number >= 0\n");
        return 2;
      }
    } else if (a == "--stats") {
      req.print_stats = true;  // the default; kept so scripts can say it
    } else if (a == "--quiet") {
      req.progress = false;
      req.print_stats = false;
      req.log_level = LogLevel::kWarning;
    } else if (a == "--log-level") {
      if (!need_value(i)) return 2;
      const std::string l = args[++i];
      if (l == "debug") req.log_level = LogLevel::kDebug;
      else if (l == "info") req.log_level = LogLevel::kInfo;
      else if (l == "warning") req.log_level = LogLevel::kWarning;
      else if (l == "error") req.log_level = LogLevel::kError;
      else {
        std::fprintf(stderr, "roadwork run: unknown log level '%s'\n", l.c_str());
        return 2;
      }
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "roadwork run: unknown option '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    } else if (req.graph_file.empty()) {
      req.graph_file = a;
    } else {
      std::fprintf(stderr, "roadwork run: one graph file at a time\n");
      return 2;
    }
  }
  if (req.graph_file.empty()) {
    usage(stderr);
    return 2;
  }
  core::Registry registry;
  registry.load_default();
  req.on_started = [](core::Runtime& rt) {
    g_stop = rt.stop_flag();
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
  };
  core::RunOutcome out = core::run_graph(req, registry);
  g_stop = nullptr;
  if (!out.diags.empty()) {
    std::fprintf(stderr, "%s", out.diags.to_string().c_str());
    std::fprintf(stderr, "%s: %zu problem%s, not run\n", req.graph_file.c_str(), out.diags.size(),
                 out.diags.size() == 1 ? "" : "s");
    return out.exit_code;
  }
  if (!out.status.is_ok()) {
    std::fprintf(stderr, "roadwork: run failed: %s\n", out.status.to_string().c_str());
    return out.exit_code;
  }
  if (req.log_level <= LogLevel::kInfo)
    std::fprintf(stderr, "roadwork: %s, outputs in %s\n", out.exit_code == 130 ? "interrupted" : "done", out.out_dir.c_str());
  return out.exit_code;
}

}  // namespace roadwork::cli
