#include "object_points.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <roadwork/geometry.h>

namespace roadwork::aggregation {

// Order of candidate (point, averaged point) pairs: nearest first, ties by index, so the result
// does not depend on the sort.
bool ObjectPoints::nearest_first(const Pair& a, const Pair& b) {
  if (a.d2 != b.d2) return a.d2 < b.d2;
  if (a.point != b.point) return a.point < b.point;
  return a.cluster < b.cluster;
}

void ObjectPoints::add(const Polyline& contour) {
  if (contour.empty()) return;
  ++observations_;
  ++version_;
  latest_ = contour;
  dirty_ = true;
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
  std::sort(pairs_.begin(), pairs_.end(), nearest_first);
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
    best_hits_ = std::max(best_hits_, ++c.hits);
    c.last = observations_;
    taken_[pr.cluster] = 1;
    ps = 1;
  }
  // A point near an averaged point that another point of this frame took is dropped: starting
  // a point there would put one between two real ones. So is one near a settled point, which its
  // frames have averaged already (taking it back would rebuild the settled part each time the
  // sensor catches a glimpse of it). Only points away from all start one.
  for (size_t i = 0; i < contour.size(); ++i)
    if (point_state_[i] == 0 && (settled_.empty() || !near_settled(contour[i])))
      clusters_.push_back(Cluster{contour[i], 1.0, 1, observations_});
  enforce_bound();
  const bool extended = !settled_.empty() || !supported_compact();
  if (extended) settle_unmatched();

  history_.push_back(Frame{contour, {}});
  while (static_cast<int>(history_.size()) > params_.window) {
    if (compact_) release_slots(history_.front());
    history_.pop_front();
  }
  if (extended) {
    compact_ = false;
    slots_.clear();
    free_slots_.clear();
  } else if (compact_) {
    match_slots(history_.back());
  } else {
    compact_ = true;
    rebuild_slots();
  }
}

bool ObjectPoints::supported_compact() const {
  // The test points() makes, on the supported averaged points (none yet counts as compact),
  // stopping at the first pair that is too far apart: a long row answers in a few steps.
  const double need = support_needed();
  const double e2 = params_.compact_extent * params_.compact_extent;
  bool any = false;
  Box b;
  for (const Cluster& c : clusters_) {
    if (c.hits < need) continue;
    const Vec2& p = c.mean;
    if (!any) {
      b = Box{p.x(), p.y(), p.x(), p.y()};
      any = true;
      continue;
    }
    b.x0 = std::min(b.x0, p.x());
    b.y0 = std::min(b.y0, p.y());
    b.x1 = std::max(b.x1, p.x());
    b.y1 = std::max(b.y1, p.y());
    if (b.width() * b.width() + b.height() * b.height() > e2) return false;
  }
  return true;
}

double ObjectPoints::support_needed() const {
  return std::max(static_cast<double>(params_.min_support), params_.min_support_share * best_hits_);
}

void ObjectPoints::match_slots(Frame& f) {
  // The frame's points against the slots near them, as the one-to-one matching of least total
  // squared distance (a point left unmatched costs merge_radius²). Greedy nearest-pairs matching
  // would do for separated points, but the two ends of a 0.3 m board under 10 cm noise often
  // swap under it, and every swap pulls both slots toward the board's middle until they meet.
  // The joint optimum swaps only when the noise reverses the ends' order along the board.
  const double r2 = params_.merge_radius * params_.merge_radius;
  const size_t n = f.points.size();
  f.slot.assign(n, -1);
  candidates_.clear();
  for (size_t j = 0; j < slots_.size(); ++j) {
    if (slots_[j].frames == 0) continue;
    const Vec2 m = slots_[j].mean();
    for (const Vec2& p : f.points)
      if ((p - m).squaredNorm() <= r2) {
        candidates_.push_back(static_cast<int>(j));
        break;
      }
  }
  const size_t m = candidates_.size();
  if (m > 0 && n <= kExactPoints) {
    // Exact: the assignment problem with one "unmatched" column per point (cost merge_radius²),
    // solved by the Hungarian method with potentials, O(n² (m + n)). A slot out of reach costs
    // more than leaving the point unmatched, so it is never taken.
    const size_t cols = m + n;
    const double far = 4.0 * r2 + 1.0;
    dist_.assign(n * cols, r2);
    for (size_t k = 0; k < m; ++k) {
      const Vec2 mean = slots_[candidates_[k]].mean();
      for (size_t i = 0; i < n; ++i) {
        const double d2 = (f.points[i] - mean).squaredNorm();
        dist_[i * cols + k] = d2 <= r2 ? d2 : far;
      }
    }
    assign_rows(n, cols);
    for (size_t k = 0; k < m; ++k) {
      const int row = row_of_col_[k + 1];
      if (row > 0 && dist_[static_cast<size_t>(row - 1) * cols + k] <= r2) f.slot[row - 1] = candidates_[k];
    }
  } else if (m > 0) {
    // Larger frames (rare for a compact object): nearest pairs first.
    pairs_.clear();
    for (int j : candidates_) {
      const Vec2 mean = slots_[j].mean();
      for (size_t i = 0; i < n; ++i) {
        const double d2 = (f.points[i] - mean).squaredNorm();
        if (d2 <= r2) pairs_.push_back(Pair{d2, static_cast<int>(i), j});
      }
    }
    std::sort(pairs_.begin(), pairs_.end(), nearest_first);
    taken_.assign(slots_.size(), 0);
    for (const Pair& pr : pairs_) {
      if (f.slot[pr.point] >= 0 || taken_[pr.cluster]) continue;
      f.slot[pr.point] = pr.cluster;
      taken_[pr.cluster] = 1;
    }
  }
  // A point left over near a slot that another point of this frame took is dropped: a slot
  // started there would sit between two real ones and steal their matches. Only points away
  // from every slot start one.
  for (size_t i = 0; i < n; ++i) {
    if (f.slot[i] >= 0) continue;
    for (int j : candidates_)
      if ((f.points[i] - slots_[j].mean()).squaredNorm() <= r2) {
        f.slot[i] = kDropped;
        break;
      }
  }
  for (size_t i = 0; i < n; ++i) {
    int& j = f.slot[i];
    if (j == kDropped) continue;
    if (j < 0) {
      if (!free_slots_.empty()) {
        j = free_slots_.back();
        free_slots_.pop_back();
      } else {
        j = static_cast<int>(slots_.size());
        slots_.emplace_back();
      }
    }
    slots_[j].sum += f.points[i];
    ++slots_[j].frames;
  }
}

void ObjectPoints::assign_rows(size_t n, size_t cols) {
  // Minimum-cost assignment of every row of dist_ (n × cols, n <= cols) to its own column; the
  // classic potentials formulation, 1-based with column 0 as the entry. row_of_col_[j] is the
  // row (1-based, 0: none) that column j (1-based) went to.
  const double inf = std::numeric_limits<double>::infinity();
  pot_row_.assign(n + 1, 0.0);
  pot_col_.assign(cols + 1, 0.0);
  row_of_col_.assign(cols + 1, 0);
  way_.assign(cols + 1, 0);
  for (size_t i = 1; i <= n; ++i) {
    row_of_col_[0] = static_cast<int>(i);
    size_t j0 = 0;
    min_.assign(cols + 1, inf);
    used_.assign(cols + 1, 0);
    do {
      used_[j0] = 1;
      const size_t i0 = static_cast<size_t>(row_of_col_[j0]);
      double delta = inf;
      size_t j1 = 0;
      for (size_t j = 1; j <= cols; ++j) {
        if (used_[j]) continue;
        const double cur = dist_[(i0 - 1) * cols + (j - 1)] - pot_row_[i0] - pot_col_[j];
        if (cur < min_[j]) {
          min_[j] = cur;
          way_[j] = static_cast<int>(j0);
        }
        if (min_[j] < delta) {
          delta = min_[j];
          j1 = j;
        }
      }
      for (size_t j = 0; j <= cols; ++j) {
        if (used_[j]) {
          pot_row_[static_cast<size_t>(row_of_col_[j])] += delta;
          pot_col_[j] -= delta;
        } else {
          min_[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of_col_[j0] != 0);
    do {
      const size_t j1 = static_cast<size_t>(way_[j0]);
      row_of_col_[j0] = row_of_col_[j1];
      j0 = j1;
    } while (j0 != 0);
  }
}

void ObjectPoints::release_slots(const Frame& f) {
  for (size_t i = 0; i < f.slot.size(); ++i) {
    if (f.slot[i] == kDropped) continue;
    Slot& s = slots_[f.slot[i]];
    s.sum -= f.points[i];
    if (--s.frames == 0) {
      s.sum = Vec2(0, 0);
      free_slots_.push_back(f.slot[i]);
    }
  }
}

void ObjectPoints::rebuild_slots() {
  slots_.clear();
  free_slots_.clear();
  for (Frame& f : history_) match_slots(f);
}

void ObjectPoints::add_cluster(const Vec2& p, double weight, int hits) {
  // Taken in as if just seen: it settles again after settle_frames without a match. A point
  // where a settled one is adds nothing.
  const double r2 = params_.merge_radius * params_.merge_radius;
  if (!settled_.empty() && near_settled(p)) return;
  for (Cluster& c : clusters_) {
    if ((c.mean - p).squaredNorm() > r2) continue;
    const double w = c.weight + weight;
    c.mean = (c.mean * c.weight + p * weight) / w;
    c.weight = std::min(w, static_cast<double>(params_.max_weight));
    c.hits += hits;
    c.last = observations_;
    best_hits_ = std::max(best_hits_, c.hits);
    return;
  }
  clusters_.push_back(Cluster{p, weight, hits, observations_});
  best_hits_ = std::max(best_hits_, hits);
}

void ObjectPoints::settle_unmatched() {
  // In creation order, which along a sliding row is the order the car passes its points in.
  const double need = support_needed();
  size_t kept = 0;
  for (size_t i = 0; i < clusters_.size(); ++i) {
    const Cluster& c = clusters_[i];
    if (observations_ - c.last > params_.settle_frames) {
      if (c.hits >= need) settle(c);  // an unsupported one was a stray return
      continue;
    }
    clusters_[kept++] = c;
  }
  clusters_.resize(kept);
}

void ObjectPoints::settle(const Cluster& c) {
  const Vec2& q = c.mean;
  settled_cells_[cell_key(q, params_.merge_radius)].push_back(static_cast<int>(settled_.size()));
  settled_.push_back(c);
  if (settled_hull_.size() >= 3 && geometry::point_in_polygon(q, settled_hull_)) return;
  settled_hull_.push_back(q);
  settled_hull_ = geometry::convex_hull(settled_hull_);
}

std::uint64_t ObjectPoints::cell_key(const Vec2& p, double cell) {
  const auto ix = static_cast<std::int64_t>(std::floor(p.x() / cell));
  const auto iy = static_cast<std::int64_t>(std::floor(p.y() / cell));
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32) | static_cast<std::uint32_t>(iy);
}

bool ObjectPoints::near_settled(const Vec2& p) const {
  // Cells of merge_radius: every settled point within it lies in the 3 x 3 cells around p.
  const double r = params_.merge_radius, r2 = r * r;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy) {
      auto it = settled_cells_.find(cell_key(p + Vec2(dx * r, dy * r), r));
      if (it == settled_cells_.end()) continue;
      for (int i : it->second)
        if ((settled_[i].mean - p).squaredNorm() <= r2) return true;
    }
  return false;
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
    a.hits = std::max(a.hits, b.hits);
    a.last = std::max(a.last, b.last);
    best_hits_ = std::max(best_hits_, a.hits);
    clusters_.erase(clusters_.begin() + static_cast<long>(best + 1));
  }
}

void ObjectPoints::absorb(const ObjectPoints& other) {
  for (const Cluster& c : other.settled_) add_cluster(c.mean, c.weight, c.hits);
  for (const Cluster& c : other.clusters_) add_cluster(c.mean, c.weight, c.hits);
  std::deque<Frame> merged(other.history_.begin(), other.history_.end());
  merged.insert(merged.end(), history_.begin(), history_.end());
  while (static_cast<int>(merged.size()) > params_.window) merged.pop_front();
  history_ = std::move(merged);
  observations_ += other.observations_;
  ++version_;
  if (latest_.empty()) latest_ = other.latest_;
  enforce_bound();
  compact_ = settled_.empty() && supported_compact();
  slots_.clear();
  free_slots_.clear();
  if (compact_) rebuild_slots();
  dirty_ = true;
}

const Polyline& ObjectPoints::points() const {
  if (!dirty_) return cache_;
  dirty_ = false;
  cluster_points(&cache_);
  if (compact_ && !history_.empty()) {
    // A compact object (board, cone): its few points are the same physical points every frame,
    // and the recent frames average best point by point.
    Polyline t;
    slot_points(&t);
    if (!t.empty()) cache_ = std::move(t);
  }
  if (cache_.empty()) cache_ = latest_;
  return cache_;
}

void ObjectPoints::cluster_points(Polyline* out) const {
  out->clear();
  // Noise that lands a point away from every averaged point starts a stray one; it stays poorly
  // supported next to the points every frame feeds, and must not become an extreme of a site.
  const double need = support_needed();
  for (const Cluster& c : settled_) out->push_back(c.mean);
  for (const Cluster& c : clusters_)
    if (c.hits >= need) out->push_back(c.mean);
}

void ObjectPoints::slot_points(Polyline* out) const {
  // The best-supported slots, as many as the most points one frame of the window showed (the
  // object's points as the sensor resolves them; a slot that noise started early keeps stealing
  // matches from the real ones and would otherwise stay). Not only the latest frame's: a board
  // seen edge-on as the car passes it shows one point, and its other end must not go with that.
  out->clear();
  int best = 0;
  size_t most = 0;
  for (const Slot& s : slots_) best = std::max(best, s.frames);
  for (const Frame& f : history_) most = std::max(most, f.points.size());
  const int need = std::max(std::min(params_.min_support, static_cast<int>(history_.size())),
                            static_cast<int>(std::ceil(0.25 * best)));
  ranked_.clear();
  for (size_t j = 0; j < slots_.size(); ++j)
    if (slots_[j].frames >= need) ranked_.push_back(static_cast<int>(j));
  if (ranked_.size() > most) {
    std::stable_sort(ranked_.begin(), ranked_.end(), [&](int a, int b) { return slots_[a].frames > slots_[b].frames; });
    ranked_.resize(most);
    std::sort(ranked_.begin(), ranked_.end());
  }
  for (int j : ranked_) out->push_back(slots_[j].mean());
}

Vec2 ObjectPoints::centroid() const {
  const Polyline& pts = points();
  Vec2 c(0, 0);
  if (pts.empty()) return c;
  for (const Vec2& p : pts) c += p;
  return c / static_cast<double>(pts.size());
}

}  // namespace roadwork::aggregation
