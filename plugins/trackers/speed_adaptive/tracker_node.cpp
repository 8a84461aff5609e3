// tracker.speed_adaptive: matches -> tracked roadwork objects with the speed-adaptive threshold.
#include <roadwork/plugin.h>

#include "object_tracker.h"

namespace {

using roadwork::Context;
using roadwork::Contract;
using roadwork::OpenContext;
using roadwork::Status;
namespace tr = roadwork::tracking;

class SpeedAdaptiveTracker : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<roadwork::Matches>("MATCHES").sync().describe("matched LiDAR objects of this frame");
    c.input<roadwork::ContourBoxes>("CONTOURS").sync().describe("the contour boxes the matches index");
    c.input<roadwork::Odometry>("ODOM").sample().optional_port().describe(
        "speed for T(v); without it the strictest threshold applies");
    c.output<roadwork::TrackedObjects>("TRACKED").describe(
        "dictionary objects present in this frame, confirmed ones included when the CNN misses them");
    c.option_double("a", 5.0).range(0.0, 100.0).describe("T(v) = round(a ln((d/v fps)/b)): gain a");
    c.option_double("b", 12.5).range(1e-3, 1e4).describe("T(v): divisor b");
    c.option_double("range_m", 50.0).range(1.0, 1000.0).describe("T(v): scanner range d (m)");
    c.option_double("fps", 10.0).range(0.1, 1000.0).describe("T(v): expected processing rate (frames/s)");
    c.option_int("min_threshold", 2).range(1, 100).describe("lower clamp of T(v)");
    c.option_int("max_threshold", 5).range(1, 100).describe("upper clamp of T(v); also used at standstill");
    c.option_double("min_speed", 0.5).range(0.0, 100.0).describe(
        "below this speed (m/s) the upper clamp applies instead of T(v)");
    c.option_double("max_distance", 50.0).range(0.0, 1000.0).describe(
        "matches of objects farther than this (m) are not counted");
    c.option_double("min_hit_ratio", 0.2).range(0.0, 1.0).describe(
        "confirmation needs the T(v) detections within the last T(v)/min_hit_ratio frames in view "
        "(rejects distractors the CNN mistakes now and then); 0: the paper's plain count");
    c.option_double("forget_after_s", 1.0).range(0.0, 3600.0).describe(
        "an object whose ECU id has not been seen for this long is forgotten (s)");
  }

  Status open(OpenContext& ctx) override {
    const auto& o = ctx.options();
    tr::TrackerParams p;
    p.threshold.a = o.get_double("a");
    p.threshold.b = o.get_double("b");
    p.threshold.range_m = o.get_double("range_m");
    p.threshold.fps = o.get_double("fps");
    p.threshold.min_threshold = static_cast<int>(o.get_int("min_threshold"));
    p.threshold.max_threshold = static_cast<int>(o.get_int("max_threshold"));
    p.threshold.min_speed = o.get_double("min_speed");
    p.max_distance = o.get_double("max_distance");
    p.forget_after_s = o.get_double("forget_after_s");
    p.min_hit_ratio = o.get_double("min_hit_ratio");
    if (p.threshold.min_threshold > p.threshold.max_threshold)
      return Status::invalid("min_threshold must not exceed max_threshold");
    tracker_ = tr::ObjectTracker(p);
    return Status::ok();
  }

  Status process(Context& ctx) override {
    const auto* matches = ctx.get<roadwork::Matches>("MATCHES");
    const auto* contours = ctx.get<roadwork::ContourBoxes>("CONTOURS");
    if (!matches) return Status::precondition("no MATCHES packet at this time", "MATCHES");
    if (!contours) return Status::precondition("no CONTOUR_BOXES packet at this time", "CONTOURS");
    const auto* odom = ctx.get<roadwork::Odometry>("ODOM");
    ctx.emit("TRACKED", ctx.timestamp(),
             tracker_.update(ctx.timestamp(), *matches, *contours, odom ? odom->speed : 0.0));
    return Status::ok();
  }

 private:
  tr::ObjectTracker tracker_;
};

}  // namespace

ROADWORK_PLUGIN("roadwork_trackers", "1.0.0",
                roadwork::node_type<SpeedAdaptiveTracker>(
                    "tracker.speed_adaptive", roadwork::kind::kTracker,
                    "Detection counts per LiDAR object against the speed-adaptive threshold T(v)"))
