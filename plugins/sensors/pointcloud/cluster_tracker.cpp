#include "cluster_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roadwork::pointcloud {

namespace {

std::vector<Vec2> subsample(const std::vector<Vec2>& pts, std::size_t max_n) {
  if (pts.size() <= max_n) return pts;
  std::vector<Vec2> out;
  out.reserve(max_n);
  for (std::size_t i = 0; i < max_n; ++i) out.push_back(pts[i * (pts.size() - 1) / (max_n - 1)]);
  return out;
}

}  // namespace

std::vector<TrackedCluster> ClusterTracker::update(const std::vector<Polyline>& footprints, const Pose2& pose,
                                                   double dt) {
  const std::size_t n = footprints.size();
  std::vector<std::vector<Vec2>> world(n);
  std::vector<Vec2> centers(n, Vec2(0, 0));
  std::vector<double> radii(n, 0.0);
  for (std::size_t c = 0; c < n; ++c) {
    std::vector<Vec2> w;
    w.reserve(footprints[c].size());
    for (const Vec2& p : footprints[c]) w.push_back(pose.to_world(p));
    if (w.empty()) continue;
    Vec2 lo = w.front(), hi = w.front();
    for (const Vec2& p : w) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
    centers[c] = 0.5 * (lo + hi);
    radii[c] = 0.5 * (hi - lo).norm();
    world[c] = subsample(w, 64);
  }
  struct Pair { int shared; double cost; std::size_t cluster, track; };
  std::vector<Pair> pairs;
  const double g2 = p_.gate_m * p_.gate_m;
  for (std::size_t c = 0; c < n; ++c) {
    if (world[c].empty()) continue;
    for (std::size_t t = 0; t < tracks_.size(); ++t) {
      const Track& tr = tracks_[t];
      if ((tr.center - centers[c]).norm() > tr.radius + radii[c] + p_.gate_m) continue;
      double best = std::numeric_limits<double>::infinity();
      int shared = 0;
      for (const Vec2& a : world[c]) {
        double nearest = std::numeric_limits<double>::infinity();
        for (const Vec2& b : tr.points) nearest = std::min(nearest, (a - b).squaredNorm());
        best = std::min(best, nearest);
        if (nearest <= g2) ++shared;
      }
      if (best <= g2) pairs.push_back(Pair{shared, std::sqrt(best), c, t});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [&](const Pair& a, const Pair& b) {
    if (a.shared != b.shared) return a.shared > b.shared;
    if (a.cost != b.cost) return a.cost < b.cost;
    if (tracks_[a.track].id != tracks_[b.track].id) return tracks_[a.track].id < tracks_[b.track].id;
    return a.cluster < b.cluster;
  });
  std::vector<int> track_of(n, -1);
  std::vector<bool> used(tracks_.size(), false);
  for (const Pair& pr : pairs) {
    if (track_of[pr.cluster] >= 0 || used[pr.track]) continue;
    track_of[pr.cluster] = static_cast<int>(pr.track);
    used[pr.track] = true;
  }
  for (std::size_t t = 0; t < tracks_.size(); ++t)
    if (!used[t]) ++tracks_[t].missed;
  std::vector<TrackedCluster> out(n);
  for (std::size_t c = 0; c < n; ++c) {
    if (world[c].empty()) continue;
    int t = track_of[c];
    if (t < 0) {
      Track nt;
      nt.id = next_id_++;
      nt.center = centers[c];
      tracks_.push_back(nt);
      t = static_cast<int>(tracks_.size() - 1);
    } else if (dt > 0) {
      Track& tr = tracks_[static_cast<std::size_t>(t)];
      const Vec2 v = (centers[c] - tr.center) / (dt * (tr.missed + 1));  // coasted scans too
      tr.velocity = tr.age == 0 ? v : 0.7 * tr.velocity + 0.3 * v;
      ++tr.age;
    }
    Track& tr = tracks_[static_cast<std::size_t>(t)];
    tr.points = std::move(world[c]);
    tr.center = centers[c];
    tr.radius = radii[c];
    tr.missed = 0;
    out[c] = TrackedCluster{tr.id, tr.age, tr.velocity};
  }
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& t) { return t.missed > p_.coast_scans; }),
                tracks_.end());
  return out;
}

}  // namespace roadwork::pointcloud
