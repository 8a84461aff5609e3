// The oracle detector's model: simulator ground-truth boxes turned into plausible CNN output
// (misses growing with distance, box jitter, false positives at random places and on
// distractors, class confusion, scores in the range a real detector reports). Deterministic:
// the same truth, options and frame seed give the same boxes.
#pragma once

#include <cstdint>

#include <roadwork/messages.h>

namespace roadwork::oracle {

struct OracleConfig {
  double miss_rate = 0.05;           // near objects
  double far_miss_rate = 0.30;       // at max_distance, linear in between
  double max_distance = 60.0;        // m; objects farther are never reported
  double min_visible_fraction = 0.3;
  double min_box_px = 4.0;           // both sides, source pixels
  double jitter_px = 2.0;            // SD of each box edge, scaled by box size up to 2x
  // The paper's final detector left two genuine false positives on its whole test set (a few
  // hundred images, 60 % background): a few per thousand frames, not per cent.
  double false_positive_rate = 0.004;  // random boxes per frame (Poisson mean)
  double distractor_fp_rate = 0.005;   // chance per visible distractor and frame of being reported as roadwork
  double confusion_rate = 0.02;       // chance of a wrong class (panels: the other direction)
  double score_min = 0.76;            // true positives score in [score_min, score_max], higher when near
  double score_max = 0.98;
  double fp_score_min = 0.70;         // false positives score in [fp_score_min, fp_score_max]
  double fp_score_max = 0.85;
};

// One frame. `frame_seed` should mix the node seed with the frame's time.
Detections oracle_detect(const TruthBoxes& truth, const OracleConfig& cfg, std::uint64_t frame_seed);

std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b);

}  // namespace roadwork::oracle
