// Text of summary.txt (docs/formats.md): per-frame lines, finish notices and the final block.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::outputs {

// Objects of a site: the class counts, or the non-ghost objects where no counts are filled.
int object_count(const Roadwork& rw);

// "[#1 length=38.2m depth=3.1m objects=5] [#2 ...]" (empty for no roadworks)
std::string roadworks_brief(const Roadworks& active);
// "t=12.300s roadworks=1 [#1 length=38.2m depth=3.1m objects=5]"
std::string frame_line(Timestamp t, const Roadworks& active);
// "#1 length=61.0m depth=3.2m objects=7 (barrier 0, traffic_cone 0, panel_pass_left 7,
//  panel_pass_right 0) first=4.1s last=13.9s"
std::string roadwork_line(const Roadwork& rw);
// One-line log notice for a roadwork that just finished.
std::string finished_notice(const Roadwork& rw);

// Collects what the final block reports.
class SummaryTally {
 public:
  // `track_active`: remember the roadworks seen on ACTIVE for the final block (only needed
  // when FINISHED is not wired; off, memory stays bounded by the finished sites).
  explicit SummaryTally(bool track_active = false) : track_active_(track_active) {}

  void frame(const Roadworks& active);
  // Records a finished roadwork; returns false when that id was already recorded (it replaces it).
  bool finished(const Roadwork& rw);

  // "== summary: ..." block: the finished roadworks, or (track_active) those seen on ACTIVE.
  std::string final_block() const;

  std::int64_t frames() const { return frames_; }
  std::int64_t frames_with_roadworks() const { return frames_with_; }
  size_t max_concurrent() const { return max_concurrent_; }
  const std::vector<Roadwork>& finished_roadworks() const { return finished_; }

 private:
  bool track_active_ = false;
  std::int64_t frames_ = 0, frames_with_ = 0;
  size_t max_concurrent_ = 0;
  std::vector<Roadwork> finished_;
  std::vector<Roadwork> seen_;  // last ACTIVE state of each id (without its object lists)
};

}  // namespace roadwork::outputs
