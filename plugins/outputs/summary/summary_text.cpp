#include "summary_text.h"

#include <algorithm>
#include <cstdio>

namespace roadwork::outputs {
namespace {

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Only what the summary reports: the object lists and polygons of a long drive are not kept.
Roadwork measures_only(const Roadwork& rw) {
  Roadwork m;
  m.id = rw.id;
  m.length_m = rw.length_m;
  m.depth_m = rw.depth_m;
  m.first_seen = rw.first_seen;
  m.last_seen = rw.last_seen;
  m.class_counts = rw.class_counts;
  m.finished = rw.finished;
  m.close_reason = rw.close_reason;
  int real = 0;
  for (const auto& o : rw.objects) real += o.ghost ? 0 : 1;
  // Keeps object_count() right for producers that leave class_counts empty.
  m.objects.resize(static_cast<size_t>(real));
  return m;
}

}  // namespace

int object_count(const Roadwork& rw) {
  int n = 0;
  for (int c : rw.class_counts) n += c;
  if (n > 0) return n;
  for (const auto& o : rw.objects) n += o.ghost ? 0 : 1;
  return n;
}

std::string roadworks_brief(const Roadworks& active) {
  std::string out;
  for (const auto& rw : active.sites) {
    if (!out.empty()) out += ' ';
    out += "[#" + std::to_string(rw.id) + " length=" + fixed(rw.length_m, 1) + "m depth=" + fixed(rw.depth_m, 1) +
           "m objects=" + std::to_string(object_count(rw)) + "]";
  }
  return out;
}

std::string frame_line(Timestamp t, const Roadworks& active) {
  std::string out = "t=" + fixed(to_seconds(t), 3) + "s roadworks=" + std::to_string(active.sites.size());
  const std::string brief = roadworks_brief(active);
  if (!brief.empty()) out += " " + brief;
  return out;
}

std::string roadwork_line(const Roadwork& rw) {
  std::string counts;
  for (int c = 0; c < kNumClasses; ++c)
    counts += std::string(c ? ", " : "") + class_name(c) + " " + std::to_string(rw.class_counts[c]);
  return "#" + std::to_string(rw.id) + " length=" + fixed(rw.length_m, 1) + "m depth=" + fixed(rw.depth_m, 1) +
         "m objects=" + std::to_string(object_count(rw)) + " (" + counts + ") first=" +
         fixed(to_seconds(rw.first_seen), 1) + "s last=" + fixed(to_seconds(rw.last_seen), 1) + "s";
}

std::string finished_notice(const Roadwork& rw) {
  return "roadwork #" + std::to_string(rw.id) + " finished (" + (rw.close_reason.empty() ? "distance" : rw.close_reason) +
         "): length " + fixed(rw.length_m, 1) + " m, depth " + fixed(rw.depth_m, 1) + " m, " +
         std::to_string(object_count(rw)) + " objects";
}

void SummaryTally::frame(const Roadworks& active) {
  ++frames_;
  if (!active.sites.empty()) ++frames_with_;
  max_concurrent_ = std::max(max_concurrent_, active.sites.size());
  if (!track_active_) return;
  for (const auto& rw : active.sites) {
    bool known = false;
    for (auto& s : seen_)
      if (s.id == rw.id) { s = measures_only(rw); known = true; break; }
    if (!known) seen_.push_back(measures_only(rw));
  }
}

bool SummaryTally::finished(const Roadwork& rw) {
  // Finished sites leave the ACTIVE bookkeeping.
  for (size_t i = 0; i < seen_.size(); ++i)
    if (seen_[i].id == rw.id) { seen_.erase(seen_.begin() + static_cast<std::ptrdiff_t>(i)); break; }
  for (auto& f : finished_)
    if (f.id == rw.id) { f = measures_only(rw); return false; }
  finished_.push_back(measures_only(rw));
  return true;
}

std::string SummaryTally::final_block() const {
  const bool finished_wired = !track_active_;
  const auto& list = finished_wired ? finished_ : seen_;
  std::string out = "== summary: " + std::to_string(list.size()) + (list.size() == 1 ? " roadwork " : " roadworks ") +
                    (finished_wired ? "finished" : "seen (FINISHED not wired)") + ", " + std::to_string(frames_) +
                    " frames, " + std::to_string(frames_with_) + " with roadworks, at most " +
                    std::to_string(max_concurrent_) + " at once\n";
  for (const auto& rw : list) out += roadwork_line(rw) + "\n";
  return out;
}

}  // namespace roadwork::outputs
