#include "oracle.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <roadwork/geometry.h>

namespace roadwork::oracle {

std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b) {
  // splitmix64 of the combination: neighbouring frames get unrelated streams.
  std::uint64_t z = a ^ (b + 0x9e3779b97f4a7c15ULL + (a << 6) + (a >> 2));
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

namespace {

// Distributions written out so results do not depend on the standard library's algorithms.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  double uniform() { return static_cast<double>(gen_() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {
    const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  int poisson(double mean) {
    const double l = std::exp(-mean);
    int k = 0;
    for (double p = uniform(); p > l; p *= uniform()) ++k;
    return k;
  }
  int below(int n) { return std::min(n - 1, static_cast<int>(uniform() * n)); }

 private:
  std::mt19937_64 gen_;
};

int confuse(int c, Rng& rng) {
  if (c == kPanelPassLeft) return kPanelPassRight;
  if (c == kPanelPassRight) return kPanelPassLeft;
  int other = rng.below(kNumClasses - 1);
  return other >= c ? other + 1 : other;
}

Detection make(int c, float score, const Box& b) {
  Detection d;
  d.class_id = c;
  d.label = class_name(c);
  d.score = score;
  d.box = b;
  return d;
}

}  // namespace

Detections oracle_detect(const TruthBoxes& truth, const OracleConfig& cfg, std::uint64_t frame_seed) {
  Rng rng(frame_seed);
  Detections out;
  out.image_width = truth.image_width;
  out.image_height = truth.image_height;
  const double w = truth.image_width, h = truth.image_height;
  for (const auto& t : truth.items) {
    // Draw every random number of an object whether or not it is used, so that one option does
    // not shift the outcomes of the others.
    const double u_miss = rng.uniform(), u_conf = rng.uniform(), u_score = rng.uniform(), u_fp = rng.uniform();
    const double n0 = rng.normal(), n1 = rng.normal(), n2 = rng.normal(), n3 = rng.normal();
    const bool visible = t.distance <= cfg.max_distance && t.visible_fraction >= cfg.min_visible_fraction &&
                         t.box.width() >= cfg.min_box_px && t.box.height() >= cfg.min_box_px;
    if (!visible) continue;
    const double near = std::clamp(t.distance / std::max(cfg.max_distance, 1e-6), 0.0, 1.0);
    int c = t.class_id;
    float score;
    if (c < 0) {
      // A distractor mistaken for a roadwork object: red/white things look like barriers or panels.
      if (u_fp >= cfg.distractor_fp_rate) continue;
      c = static_cast<int>(u_conf * kNumClasses) % kNumClasses;
      score = static_cast<float>(cfg.fp_score_min + (cfg.fp_score_max - cfg.fp_score_min) * u_score);
    } else {
      const double p_miss = cfg.miss_rate + (cfg.far_miss_rate - cfg.miss_rate) * near;
      if (u_miss < p_miss) continue;
      if (u_conf < cfg.confusion_rate) c = confuse(c, rng);
      // Near objects score high, far ones nearer the bottom of the range.
      const double top = cfg.score_max - (cfg.score_max - cfg.score_min) * 0.6 * near;
      score = static_cast<float>(cfg.score_min + (top - cfg.score_min) * u_score);
    }
    const double s = cfg.jitter_px * std::clamp(std::sqrt(t.box.area()) / 100.0, 0.5, 2.0);
    Box b{t.box.x0 + s * n0, t.box.y0 + s * n1, t.box.x1 + s * n2, t.box.y1 + s * n3};
    b = geometry::clip(b, w, h);
    if (!b.valid()) continue;
    out.items.push_back(make(c, score, b));
  }
  const int n_fp = cfg.false_positive_rate > 0 ? rng.poisson(cfg.false_positive_rate) : 0;
  for (int i = 0; i < n_fp && w > 0 && h > 0; ++i) {
    // Somewhere near the horizon band, object-sized.
    const double bh = rng.uniform(20, 160), bw = bh * rng.uniform(0.25, 1.6);
    const double x0 = rng.uniform(0, std::max(1.0, w - bw)), y0 = rng.uniform(0.3 * h, std::max(0.3 * h + 1, 0.9 * h - bh));
    const int c = rng.below(kNumClasses);
    const float score = static_cast<float>(rng.uniform(cfg.fp_score_min, cfg.fp_score_max));
    const Box b = geometry::clip(Box{x0, y0, x0 + bw, y0 + bh}, w, h);
    if (b.valid()) out.items.push_back(make(c, score, b));
  }
  std::stable_sort(out.items.begin(), out.items.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
  return out;
}

}  // namespace roadwork::oracle
