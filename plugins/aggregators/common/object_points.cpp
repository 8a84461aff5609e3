#include "object_points.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <roadwork/geometry.h>

namespace roadwork::aggregation {

void ObjectPoints::add(const Polyline& contour) {
  if (contour.empty()) return;
  ++observations_;
  latest_ = contour;
  dirty_ = true;
  history_.push_back(contour);
  while (static_cast<int>(history_.size()) > params_.window) history_.pop_front();
  const double r = params_.merge_radius, r2 = r * r;
  double x0 = contour[0].x(), x1 = x0, y0 = contour[0].y(), y1 = y0;
  for (const Vec2& p : contour) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  pairs_.clear();
  for (size_t j = 0; j < clusters_.size(); ++j) {
    const Vec2& m = clusters_[j].mean;
    if (m.x() < x0 - r || m.x() > x1 + r || m.y() < y0 - r || m.y() > y1 + r) continue;
    for (size_t i = 0; i < contour.size(); ++i) {
      const double d2 = (contour[i] - m).squaredNorm();
      if (d2 <= r2) pairs_.push_back(Pair{d2, static_cast<int>(i), static_cast<int>(j)});
    }
  }
  std::sort(pairs_.begin(), pairs_.end(), [](const Pair& a, const Pair& b) {
    if (a.d2 != b.d2) return a.d2 < b.d2;
    if (a.point != b.point) return a.point < b.point;
    return a.cluster < b.cluster;
  });
  // point_state: 0 far from every averaged point, 1 joined one, 2 near one already taken.
  point_state_.assign(contour.size(), 0);
  taken_.assign(clusters_.size(), 0);
  for (const Pair& pr : pairs_) {
    char& ps = point_state_[pr.point];
    if (ps == 1) continue;
    if (taken_[pr.cluster]) {
      ps = 2;
      continue;
    }
    Cluster& c = clusters_[pr.cluster];
    c.weight = std::min(c.weight + 1.0, static_cast<double>(params_.max_weight));
    c.mean += (contour[pr.point] - c.mean) / c.weight;
    ++c.hits;
    taken_[pr.cluster] = 1;
    ps = 1;
  }
  // A point near an averaged point that another point of this frame took is dropped: starting
  // a point there would put one between two real ones. Only points away from all start one.
  for (size_t i = 0; i < contour.size(); ++i)
    if (point_state_[i] == 0) clusters_.push_back(Cluster{contour[i], 1.0, 1});
  enforce_bound();
}

void ObjectPoints::add_cluster(const Vec2& p, double weight, int hits) {
  const double r2 = params_.merge_radius * params_.merge_radius;
  for (Cluster& c : clusters_) {
    if ((c.mean - p).squaredNorm() > r2) continue;
    const double w = c.weight + weight;
    c.mean = (c.mean * c.weight + p * weight) / w;
    c.weight = std::min(w, static_cast<double>(params_.max_weight));
    c.hits += hits;
    return;
  }
  clusters_.push_back(Cluster{p, weight, hits});
}

void ObjectPoints::enforce_bound() {
  // Over the bound, merge the closest pair of neighbours in creation order (neighbours along the
  // contour): linear per merge, and the object's extent is kept.
  while (static_cast<int>(clusters_.size()) > params_.max_points && clusters_.size() >= 2) {
    size_t best = 0;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i + 1 < clusters_.size(); ++i) {
      const double d2 = (clusters_[i].mean - clusters_[i + 1].mean).squaredNorm();
      if (d2 < best_d2) { best_d2 = d2; best = i; }
    }
    Cluster& a = clusters_[best];
    const Cluster& b = clusters_[best + 1];
    const double w = a.weight + b.weight;
    a.mean = (a.mean * a.weight + b.mean * b.weight) / w;
    a.weight = std::min(w, static_cast<double>(params_.max_weight));
    a.hits += b.hits;
    clusters_.erase(clusters_.begin() + static_cast<long>(best + 1));
  }
}

void ObjectPoints::absorb(const ObjectPoints& other) {
  for (const Cluster& c : other.clusters_) add_cluster(c.mean, c.weight, c.hits);
  std::deque<Polyline> merged(other.history_.begin(), other.history_.end());
  merged.insert(merged.end(), history_.begin(), history_.end());
  while (static_cast<int>(merged.size()) > params_.window) merged.pop_front();
  history_ = std::move(merged);
  observations_ += other.observations_;
  if (latest_.empty()) latest_ = other.latest_;
  enforce_bound();
  dirty_ = true;
}

const Polyline& ObjectPoints::points() const {
  if (!dirty_) return cache_;
  dirty_ = false;
  cluster_points(&cache_);
  const Box b = geometry::bounding_box(cache_);
  if (!history_.empty() && std::hypot(b.width(), b.height()) <= params_.compact_extent) {
    // A compact object (board, cone): its few points are the same physical points every frame,
    // and the recent frames average best point by point.
    Polyline t;
    template_points(&t);
    if (!t.empty()) cache_ = std::move(t);
  }
  if (cache_.empty()) cache_ = latest_;
  return cache_;
}

void ObjectPoints::cluster_points(Polyline* out) const {
  out->clear();
  // Noise that lands a point away from every averaged point starts a stray one; it stays poorly
  // supported next to the points every frame feeds, and must not become an extreme of a site.
  int best_hits = 0;
  for (const Cluster& c : clusters_) best_hits = std::max(best_hits, c.hits);
  const double need = std::max(static_cast<double>(params_.min_support), params_.min_support_share * best_hits);
  for (const Cluster& c : clusters_)
    if (c.hits >= need) out->push_back(c.mean);
}

void ObjectPoints::template_points(Polyline* out) const {
  // The latest frame is the template; every kept observed point within merge_radius joins its
  // nearest template point (one vote per frame: the mean of what joined), and a few passes let
  // each point settle on the mean of the observations that belong to it. Warm-started from the
  // previous estimate where that matches one to one.
  out->clear();
  const Polyline& tmpl = history_.back();
  const double r2 = params_.merge_radius * params_.merge_radius;
  const int need = std::min(params_.min_support, static_cast<int>(history_.size()));
  const size_t k = tmpl.size();
  centre_.assign(tmpl.begin(), tmpl.end());
  int passes = 4;
  if (!previous_.empty()) {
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
      if (mutual) centre_[i] = previous_[near];
      else all_warm = false;
    }
    if (all_warm) passes = 1;
  }
  sum_.resize(k);
  obs_sum_.resize(k);
  found_.resize(k);
  in_obs_.resize(k);
  for (int pass = 0; pass < passes; ++pass) {
    std::fill(sum_.begin(), sum_.end(), Vec2(0, 0));
    std::fill(found_.begin(), found_.end(), 0);
    for (const Polyline& obs : history_) {
      std::fill(obs_sum_.begin(), obs_sum_.end(), Vec2(0, 0));
      std::fill(in_obs_.begin(), in_obs_.end(), 0);
      for (const Vec2& p : obs) {
        double best = r2;
        int bi = -1;
        for (size_t i = 0; i < k; ++i) {
          const double d2 = (p - centre_[i]).squaredNorm();
          if (d2 <= best) { best = d2; bi = static_cast<int>(i); }
        }
        if (bi >= 0) { obs_sum_[bi] += p; ++in_obs_[bi]; }
      }
      for (size_t i = 0; i < k; ++i)
        if (in_obs_[i] > 0) {
          sum_[i] += obs_sum_[i] / static_cast<double>(in_obs_[i]);
          ++found_[i];
        }
    }
    for (size_t i = 0; i < k; ++i)
      if (found_[i] > 0) centre_[i] = sum_[i] / static_cast<double>(found_[i]);
  }
  for (size_t i = 0; i < k; ++i)
    if (found_[i] >= need) out->push_back(centre_[i]);
  previous_ = *out;
}

Vec2 ObjectPoints::centroid() const {
  const Polyline& pts = points();
  Vec2 c(0, 0);
  if (pts.empty()) return c;
  for (const Vec2& p : pts) c += p;
  return c / static_cast<double>(pts.size());
}

}  // namespace roadwork::aggregation
