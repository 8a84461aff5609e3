// detector.oracle: ground-truth boxes with noise, so fusion runs and is tested without a network.
#include <roadwork/plugin.h>

#include "oracle.h"

namespace roadwork::oracle {

class OracleNode final : public Node {
 public:
  static void contract(Contract& c) {
    c.input<TruthBoxes>("TRUTH").sample().describe("simulator ground truth per camera frame (sim.camera TRUTH)");
    c.input<LidarObjects>("TRIGGER").sync().describe("LiDAR scans: one DETECTIONS packet per scan, as the paper's camera processing");
    c.output<Detections>("DETECTIONS").describe("noisy truth boxes stamped at the trigger time; image_stamp = the truth frame's time");
    c.option_int("seed", 0).describe("random seed; the same seed gives the same detections");
    c.option_double("miss_rate", 0.05).range(0, 1).describe("chance a near, visible roadwork object is not reported in a frame");
    c.option_double("far_miss_rate", 0.30).range(0, 1).describe("miss chance at max_distance (linear from miss_rate)");
    c.option_double("max_distance", 60.0).range(0, 500).describe("objects farther than this (m) are never reported");
    c.option_double("min_visible_fraction", 0.3).range(0, 1).describe("objects less visible than this are not reported");
    c.option_double("min_box_px", 4.0).range(0, 1000).describe("objects whose box is smaller (either side, px) are not reported");
    c.option_double("jitter_px", 2.0).range(0, 100).describe("SD of each box edge (px), scaled with box size (0.5x..2x)");
    c.option_double("false_positive_rate", 0.004).range(0, 20).describe("mean number of random false boxes per frame");
    c.option_double("distractor_fp_rate", 0.005).range(0, 1).describe(
        "chance per visible distractor and frame of being reported as roadwork (the paper: ~2 genuine false positives on its test set)");
    c.option_double("confusion_rate", 0.02).range(0, 1).describe("chance of a wrong class (panels: the other direction)");
    c.option_double("score_min", 0.76).range(0, 1).describe("lowest score of a true detection");
    c.option_double("score_max", 0.98).range(0, 1).describe("highest score of a true detection (near objects)");
    c.option_double("fp_score_min", 0.70).range(0, 1).describe("lowest score of a false positive");
    c.option_double("fp_score_max", 0.85).range(0, 1).describe("highest score of a false positive");
  }

  Status open(OpenContext& ctx) override {
    const Options& o = ctx.options();
    seed_ = static_cast<std::uint64_t>(o.get_int("seed"));
    cfg_.miss_rate = o.get_double("miss_rate");
    cfg_.far_miss_rate = o.get_double("far_miss_rate");
    cfg_.max_distance = o.get_double("max_distance");
    cfg_.min_visible_fraction = o.get_double("min_visible_fraction");
    cfg_.min_box_px = o.get_double("min_box_px");
    cfg_.jitter_px = o.get_double("jitter_px");
    cfg_.false_positive_rate = o.get_double("false_positive_rate");
    cfg_.distractor_fp_rate = o.get_double("distractor_fp_rate");
    cfg_.confusion_rate = o.get_double("confusion_rate");
    cfg_.score_min = o.get_double("score_min");
    cfg_.score_max = o.get_double("score_max");
    cfg_.fp_score_min = o.get_double("fp_score_min");
    cfg_.fp_score_max = o.get_double("fp_score_max");
    if (cfg_.score_min > cfg_.score_max) return Status::invalid("score_min must not exceed score_max");
    if (cfg_.fp_score_min > cfg_.fp_score_max) return Status::invalid("fp_score_min must not exceed fp_score_max");
    return Status::ok();
  }

  Status process(Context& ctx) override {
    const Packet* in = ctx.input("TRUTH");
    const TruthBoxes* truth = in ? in->get<TruthBoxes>() : nullptr;
    Detections det;
    if (truth) {
      // Seeded by the truth frame, not the trigger: two scans sampling one frame see the same boxes.
      det = oracle_detect(*truth, cfg_, mix_seed(seed_, static_cast<std::uint64_t>(in->timestamp())));
      det.image_stamp = in->timestamp();
    }
    ctx.emit("DETECTIONS", ctx.timestamp(), std::move(det));
    return Status::ok();
  }

 private:
  OracleConfig cfg_;
  std::uint64_t seed_ = 0;
};

}  // namespace roadwork::oracle

ROADWORK_PLUGIN("roadwork_detector_oracle", "1.0.0",
                roadwork::node_type<roadwork::oracle::OracleNode>("detector.oracle", roadwork::kind::kDetector,
                                                                  "Ground-truth boxes with misses, jitter, false positives and confusion"))
