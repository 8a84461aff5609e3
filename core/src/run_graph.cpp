#include "roadwork_core/run_graph.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include <roadwork/output_file.h>

namespace roadwork::core {

LoadedGraph load_and_validate(const std::string& file, const std::vector<Override>& overrides, const Registry& registry) {
  LoadedGraph lg;
  lg.spec = load_graph_file(file, overrides, lg.diags);
  if (lg.spec.nodes.empty() && !lg.diags.empty()) return lg;
  lg.graph = build_graph(lg.spec, registry, lg.diags);
  return lg;
}

std::string default_out_dir(const std::string& graph_file) {
  return (std::filesystem::path("out") / std::filesystem::path(graph_file).stem()).string();
}

namespace {

void print_progress(const Progress& p, bool tty) {
  const double fps = p.wall_s > 0 ? static_cast<double>(p.frames) / p.wall_s : 0.0;
  std::fprintf(stderr, "%sroadwork: %llu frames, %.1f s sensor time, %.1f frames/s, %.0f s wall%s", tty ? "\r" : "",
               static_cast<unsigned long long>(p.frames), p.sim_s, fps, p.wall_s, tty ? "   " : "\n");
  std::fflush(stderr);
}

}  // namespace

RunOutcome run_graph(const RunRequest& req, const Registry& registry) {
  RunOutcome out;
  LoadedGraph lg = load_and_validate(req.graph_file, req.overrides, registry);
  if (!lg.ok()) {
    out.diags = lg.diags;
    out.exit_code = kExitUsage;
    out.status = Status::invalid("invalid graph");
    return out;
  }
  RuntimeOptions ro;
  ro.out_dir = req.out_dir.empty() ? default_out_dir(req.graph_file) : req.out_dir;
  out.out_dir = ro.out_dir;
  ro.log_level = req.log_level;
  ro.collect = req.collect;
  ro.speed = req.speed;
  const bool tty = isatty(STDERR_FILENO);
  if (req.progress) {
    ro.progress_interval_s = tty ? 1.0 : 10.0;
    ro.on_progress = [tty](const Progress& p) { print_progress(p, tty); };
  }
  Runtime rt(std::move(lg.graph), ro);
  if (req.on_started) req.on_started(rt);
  Status st = rt.open();
  if (st.is_ok()) st = rt.run(req.mode);
  if (req.progress && tty) std::fprintf(stderr, "\n");
  out.stats = rt.stats(req.mode);
  if (req.write_stats && !ro.out_dir.empty()) {
    const Status w = write_file_atomically(ro.out_dir + "/stats.json", out.stats.json());
    if (!w.is_ok()) std::fprintf(stderr, "roadwork: warning: %s\n", w.message().c_str());
  }
  if (req.print_stats) std::fprintf(stderr, "%s", out.stats.table().c_str());
  for (const auto& w : out.stats.queue_warnings()) std::fprintf(stderr, "roadwork: warning: %s\n", w.c_str());
  for (const auto& s : req.collect) out.collected[s] = rt.collected(s);
  out.status = st;
  if (!st.is_ok()) out.exit_code = kExitRuntime;
  else if (rt.stop_requested()) out.exit_code = kExitInterrupted;
  return out;
}

}  // namespace roadwork::core
