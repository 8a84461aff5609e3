#include "object_points.h"

#include <algorithm>
#include <limits>

namespace roadwork::aggregation {

namespace {

// Passes of the assignment: the template is one noisy frame; a few passes let each point settle
// on the mean of the observed points that belong to it.
constexpr int kPasses = 4;
constexpr int kWarmPasses = 1;

// Keeps at most `n` points of a contour, evenly picked, first and last always.
Polyline thin(const Polyline& in, int n) {
  if (static_cast<int>(in.size()) <= n || n < 2) return in;
  Polyline out;
  out.reserve(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) out.push_back(in[static_cast<size_t>(k) * (in.size() - 1) / (n - 1)]);
  return out;
}

}  // namespace

void ObjectPoints::add(const Polyline& contour) {
  if (contour.empty()) return;
  ++observations_;
  history_.push_back(thin(contour, params_.max_points));
  while (static_cast<int>(history_.size()) > params_.window) history_.pop_front();
  dirty_ = true;
}

void ObjectPoints::absorb(const ObjectPoints& other) {
  // Older observations first, so the latest template stays this object's latest view.
  std::deque<Polyline> merged(other.history_.begin(), other.history_.end());
  merged.insert(merged.end(), history_.begin(), history_.end());
  while (static_cast<int>(merged.size()) > params_.window) merged.pop_front();
  history_ = std::move(merged);
  observations_ += other.observations_;
  dirty_ = true;
}

const Polyline& ObjectPoints::points() const {
  if (!dirty_) return cache_;
  dirty_ = false;
  cache_.clear();
  if (history_.empty()) return cache_;
  const Polyline& tmpl = history_.back();
  const double r2 = params_.merge_radius * params_.merge_radius;
  const int need = std::min(params_.min_support, static_cast<int>(history_.size()));
  const size_t k = tmpl.size();
  Polyline& centre = centre_;
  Polyline& sum = sum_;
  centre.assign(tmpl.begin(), tmpl.end());
  sum.resize(k);
  // Warm start: a template point near the previous estimate starts from it, so one frame's noise
  // does not have to be iterated away again; the latest frame still decides which points exist.
  int passes = kPasses;
  if (!previous_.empty()) {
    // One-to-one (mutual nearest), so two template points never start from the same point.
    bool all_warm = true;
    for (size_t i = 0; i < k; ++i) {
      double best = r2;
      int near = -1;
      for (size_t j = 0; j < previous_.size(); ++j) {
        const double d2 = (previous_[j] - tmpl[i]).squaredNorm();
        if (d2 <= best) { best = d2; near = static_cast<int>(j); }
      }
      bool mutual = near >= 0;
      for (size_t i2 = 0; mutual && i2 < k; ++i2)
        if (i2 != i && (previous_[near] - tmpl[i2]).squaredNorm() < best) mutual = false;
      if (mutual) centre[i] = previous_[near];
      else all_warm = false;
    }
    if (all_warm) passes = kWarmPasses;
  }
  std::vector<int>& found = found_;
  std::vector<int>& in_obs = in_obs_;
  Polyline& obs_sum = obs_sum_;
  found.resize(k);
  in_obs.resize(k);
  obs_sum.resize(k);
  for (int pass = 0; pass < passes; ++pass) {
    std::fill(sum.begin(), sum.end(), Vec2(0, 0));
    std::fill(found.begin(), found.end(), 0);
    for (const Polyline& obs : history_) {
      // Each observed point goes to its nearest template point (k-means style), so the two ends
      // of a small board pull two separate points; a template point takes one vote per
      // observation, the mean of the points that chose it.
      std::fill(obs_sum.begin(), obs_sum.end(), Vec2(0, 0));
      std::fill(in_obs.begin(), in_obs.end(), 0);
      for (const Vec2& p : obs) {
        double best = r2;
        int bi = -1;
        for (size_t i = 0; i < k; ++i) {
          const double d2 = (p - centre[i]).squaredNorm();
          if (d2 <= best) { best = d2; bi = static_cast<int>(i); }
        }
        if (bi >= 0) { obs_sum[bi] += p; ++in_obs[bi]; }
      }
      for (size_t i = 0; i < k; ++i)
        if (in_obs[i] > 0) {
          sum[i] += obs_sum[i] / static_cast<double>(in_obs[i]);
          ++found[i];
        }
    }
    for (size_t i = 0; i < k; ++i)
      if (found[i] > 0) centre[i] = sum[i] / static_cast<double>(found[i]);
  }
  cache_.reserve(k);
  for (size_t i = 0; i < k; ++i)
    if (found[i] >= need) cache_.push_back(centre[i]);
  if (cache_.empty()) cache_ = tmpl;
  previous_ = cache_;
  return cache_;
}

Vec2 ObjectPoints::centroid() const {
  const Polyline& pts = points();
  Vec2 c(0, 0);
  if (pts.empty()) return c;
  for (const Vec2& p : pts) c += p;
  return c / static_cast<double>(pts.size());
}

}  // namespace roadwork::aggregation
