#include "roadwork_sim/lux_ecu.h"

#include <roadwork/geometry.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "roadwork_sim/random.h"
#include "roadwork_sim/raycast.h"

namespace roadwork::sim {

namespace {

void douglas_peucker(const Polyline& pts, size_t a, size_t b, double tol, std::vector<bool>* keep) {
  if (b <= a + 1) return;
  double best = -1.0;
  size_t idx = a;
  for (size_t i = a + 1; i < b; ++i) {
    const double d = geometry::point_segment_distance(pts[i], pts[a], pts[b]);
    if (d > best) { best = d; idx = i; }
  }
  if (best > tol) {
    (*keep)[idx] = true;
    douglas_peucker(pts, a, idx, tol, keep);
    douglas_peucker(pts, idx, b, tol, keep);
  }
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[static_cast<size_t>(x)] != x) x = parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }
};

double min_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : a)
    for (const auto& q : b) best = std::min(best, (p - q).squaredNorm());
  return std::sqrt(best);
}

// Points of `a` within `gate` of some point of `b`.
int shared_points(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double gate) {
  int n = 0;
  const double g2 = gate * gate;
  for (const auto& p : a)
    for (const auto& q : b)
      if ((p - q).squaredNorm() <= g2) { ++n; break; }
  return n;
}

std::vector<Vec2> subsample(const std::vector<Vec2>& pts, size_t max_n) {
  if (pts.size() <= max_n) return pts;
  std::vector<Vec2> out;
  for (size_t i = 0; i < max_n; ++i) out.push_back(pts[i * (pts.size() - 1) / (max_n - 1)]);
  return out;
}

}  // namespace

Polyline order_contour(const std::vector<Vec2>& points, double tolerance, int max_points) {
  if (points.empty()) return {};
  // Bearing from the vehicle origin, unwrapped around the cluster's mean direction.
  Vec2 mean(0, 0);
  for (const auto& p : points) mean += p.normalized();
  const double ref = std::atan2(mean.y(), mean.x());
  std::vector<std::pair<double, size_t>> order;
  order.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    order.emplace_back(wrap_angle(std::atan2(points[i].y(), points[i].x()) - ref), i);
  std::sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return points[a.second].squaredNorm() < points[b.second].squaredNorm();
  });
  Polyline chain;
  for (const auto& o : order)
    if (chain.empty() || (points[o.second] - chain.back()).norm() > 0.01) chain.push_back(points[o.second]);
  if (chain.size() <= 2) return chain;
  double tol = std::max(tolerance, 1e-6);
  for (;;) {
    std::vector<bool> keep(chain.size(), false);
    keep.front() = keep.back() = true;
    douglas_peucker(chain, 0, chain.size() - 1, tol, &keep);
    Polyline out;
    for (size_t i = 0; i < chain.size(); ++i)
      if (keep[i]) out.push_back(chain[i]);
    if (static_cast<int>(out.size()) <= max_points || max_points < 2) return out;
    tol *= 1.5;
  }
}

LuxEcu::LuxEcu(const World& world, const EcuParams& params, std::uint64_t seed)
    : world_(world), p_(params), seed_(seed), dt_(1.0 / params.rate_hz) {}

void LuxEcu::cast(const Pose2& pose) {
  echoes_.clear();
  const LidarRig& rig = world_.rig.lidar;
  const double step = rig.step_deg * kDegToRad, fov = rig.fov_deg * kDegToRad;
  const int columns = static_cast<int>(std::lround(rig.fov_deg / rig.step_deg)) + 1;
  columns_.resize(static_cast<size_t>(columns));
  for (size_t si = 0; si < rig.sensors.size(); ++si) {
    const LuxSensor& s = rig.sensors[si];
    const Vec2 o = pose.to_world(s.position.head<2>());
    const double h = s.position.z();
    const double axis = pose.yaw + s.yaw_deg * kDegToRad;
    const double first = axis - fov / 2;
    for (auto& c : columns_) c.clear();
    world_.objects_near(o, rig.range_m, &near_);
    for (int oi : near_) {
      const WorldObject& obj = world_.objects[static_cast<size_t>(oi)];
      if ((obj.center - o).norm() - obj.radius > rig.range_m) continue;
      for (const auto& solid : obj.model.solids) {
        if (solid.z1 < p_.ground_filter_m) continue;  // echoes there are dropped anyway
        if (geometry::point_in_polygon(o, solid.footprint)) continue;
        // Bearing span of the solid relative to the first column, unwrapped.
        double lo, hi;
        bearing_span(o, axis, solid.footprint, &lo, &hi);
        for (double shift : {0.0, -2 * M_PI, 2 * M_PI}) {
          const double a0 = lo + shift + fov / 2, a1 = hi + shift + fov / 2;
          const int j0 = std::max(0, static_cast<int>(std::ceil(a0 / step - 1e-9)));
          const int j1 = std::min(columns - 1, static_cast<int>(std::floor(a1 / step + 1e-9)));
          for (int j = j0; j <= j1; ++j) {
            const double phi = first + j * step;
            const Vec2 dir(std::cos(phi), std::sin(phi));
            double t_in, t_out;
            if (ray_polygon(o, dir, solid.footprint, &t_in, &t_out) && t_in <= rig.range_m)
              columns_[static_cast<size_t>(j)].push_back(Hit{t_in, t_out, solid.z0, solid.z1, obj.id});
          }
        }
      }
    }
    for (int j = 0; j < columns; ++j) {
      auto& hits = columns_[static_cast<size_t>(j)];
      if (hits.empty()) continue;
      std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.t_in < b.t_in; });
      const double phi = first + j * step;
      const Vec2 dir(std::cos(phi), std::sin(phi));
      for (int k = 0; k < rig.layers; ++k) {
        // Each layer is a beam spanning one layer spacing vertically (the fan has no gaps).
        const double ec = ((k - 0.5 * (rig.layers - 1)) * rig.layer_spacing_deg - s.pitch_deg) * kDegToRad;
        const double half = 0.5 * rig.layer_spacing_deg * kDegToRad;
        const double tz0 = std::tan(ec - half), tz1 = std::tan(ec + half);
        double best = std::numeric_limits<double>::infinity(), best_z = 0.0;
        std::uint32_t best_obj = 0;
        for (const auto& hit : hits) {
          if (hit.t_in >= best) break;
          // t in [t_in, t_out] with: beam top above the solid's bottom, beam bottom below its
          // top, and beam top not yet in the ground.
          double lo = hit.t_in, hi = hit.t_out;
          auto at_least = [&](double a, double b) {  // a + b t >= 0
            if (std::abs(b) < 1e-15) { if (a < 0) hi = -1; return; }
            const double t = -a / b;
            if (b > 0) lo = std::max(lo, t); else hi = std::min(hi, t);
          };
          at_least(h - hit.z0, tz1);
          at_least(hit.z1 - h, -tz0);
          at_least(h - 1e-6, tz1);
          if (lo > hi) continue;
          if (lo < best) {
            best = lo;
            best_obj = hit.object;
            // Height of the echo: middle of the lit part of the solid.
            const double zb = std::max(hit.z0, h + lo * tz0), zt = std::min(hit.z1, h + lo * tz1);
            best_z = 0.5 * (zb + zt);
          }
        }
        if (best_obj == 0) continue;
        if (best / std::cos(ec) > rig.range_m) continue;
        const double z = best_z;
        if (z < p_.ground_filter_m) continue;  // labelled ground by the ECU
        LidarEcho e;
        e.world = o + best * dir;
        e.vehicle = pose.to_vehicle(e.world);
        e.z = z;
        e.range = best;
        e.sensor = static_cast<int>(si);
        e.layer = k;
        e.column = j;
        e.object = best_obj;
        echoes_.push_back(e);
      }
    }
  }
}

void LuxEcu::cluster(std::vector<Cluster>* out) const {
  out->clear();
  const size_t n = echoes_.size();
  if (n == 0) return;
  const double step = world_.rig.lidar.step_deg * kDegToRad;
  // Layers of one column that hit the same vertical surface give the same point: keep one.
  std::vector<int> rep(n, -1);
  std::vector<int> uniq;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) {
      const auto& a = echoes_[i - 1];
      const auto& b = echoes_[i];
      const int r = rep[i - 1];
      if (a.sensor == b.sensor && a.column == b.column &&
          (echoes_[static_cast<size_t>(r)].vehicle - b.vehicle).norm() < 0.01) {
        rep[i] = r;
        continue;
      }
    }
    rep[i] = static_cast<int>(i);
    uniq.push_back(static_cast<int>(i));
  }
  // Link points closer than the gap, which grows with the beam spacing at their range.
  const double cell = p_.cluster_gap_m;
  std::unordered_map<std::int64_t, std::vector<int>> grid;
  auto key = [&](std::int64_t ix, std::int64_t iy) { return (ix << 32) ^ (iy & 0xffffffff); };
  for (size_t k = 0; k < uniq.size(); ++k) {
    const Vec2& p = echoes_[static_cast<size_t>(uniq[k])].vehicle;
    grid[key(static_cast<std::int64_t>(std::floor(p.x() / cell)), static_cast<std::int64_t>(std::floor(p.y() / cell)))].push_back(static_cast<int>(k));
  }
  UnionFind uf(uniq.size());
  for (size_t k = 0; k < uniq.size(); ++k) {
    const LidarEcho& e = echoes_[static_cast<size_t>(uniq[k])];
    const double gap = std::max(p_.cluster_gap_m, p_.cluster_gap_beams * e.range * step);
    const int reach = static_cast<int>(std::ceil(gap / cell));
    const auto ix = static_cast<std::int64_t>(std::floor(e.vehicle.x() / cell));
    const auto iy = static_cast<std::int64_t>(std::floor(e.vehicle.y() / cell));
    for (int dx = -reach; dx <= reach; ++dx)
      for (int dy = -reach; dy <= reach; ++dy) {
        auto it = grid.find(key(ix + dx, iy + dy));
        if (it == grid.end()) continue;
        for (int m : it->second) {
          if (m <= static_cast<int>(k)) continue;
          const LidarEcho& f = echoes_[static_cast<size_t>(uniq[static_cast<size_t>(m)])];
          const double g = std::max(p_.cluster_gap_m, p_.cluster_gap_beams * std::min(e.range, f.range) * step);
          if ((e.vehicle - f.vehicle).squaredNorm() <= g * g) uf.unite(static_cast<int>(k), m);
        }
      }
  }
  // One object per linked set. Its outline keeps, per scanner column, only the nearest echo:
  // upper layers that pass over a low part (a car's bonnet) and hit a higher part behind it (the
  // windscreen) would otherwise zig-zag the contour.
  std::vector<int> index_of(uniq.size(), -1);
  std::vector<int> root_cluster(uniq.size(), -1);
  std::vector<std::unordered_map<std::int64_t, size_t>> nearest;  // per cluster: column -> point
  for (size_t k = 0; k < uniq.size(); ++k) {
    const int r = uf.find(static_cast<int>(k));
    if (root_cluster[static_cast<size_t>(r)] < 0) {
      root_cluster[static_cast<size_t>(r)] = static_cast<int>(out->size());
      out->emplace_back();
      nearest.emplace_back();
    }
    index_of[k] = root_cluster[static_cast<size_t>(r)];
    Cluster& c = (*out)[static_cast<size_t>(index_of[k])];
    const LidarEcho& e = echoes_[static_cast<size_t>(uniq[k])];
    const std::int64_t column = static_cast<std::int64_t>(e.sensor) * 100000 + e.column;
    auto& near = nearest[static_cast<size_t>(index_of[k])];
    auto it = near.find(column);
    if (it == near.end()) {
      near.emplace(column, c.points.size());
      c.points.push_back(e.vehicle);
      c.ranges.push_back(e.range);
    } else if (e.range < c.ranges[it->second]) {
      c.points[it->second] = e.vehicle;
      c.ranges[it->second] = e.range;
    }
  }
  // Echo counts and heights include every layer.
  std::vector<int> uniq_slot(n, -1);
  for (size_t k = 0; k < uniq.size(); ++k) uniq_slot[static_cast<size_t>(uniq[k])] = static_cast<int>(k);
  for (size_t i = 0; i < n; ++i) {
    Cluster& c = (*out)[static_cast<size_t>(index_of[static_cast<size_t>(uniq_slot[static_cast<size_t>(rep[i])])])];
    ++c.echoes;
    c.z_max = std::max(c.z_max, echoes_[i].z);
  }
}

void LuxEcu::track(const Pose2& pose, std::vector<Cluster>& clusters, std::vector<TrackState>* state) {
  // Associate in the local frame: the ECU knows the ego motion, the world is static.
  struct Pair {
    int shared;   // cluster points within the gate of the track's points
    double cost;  // closest distance
    size_t cluster, track;
  };
  std::vector<std::vector<Vec2>> world_pts(clusters.size());
  std::vector<Vec2> centers(clusters.size());
  std::vector<double> radii(clusters.size());
  for (size_t c = 0; c < clusters.size(); ++c) {
    std::vector<Vec2> w;
    for (const auto& p : clusters[c].points) w.push_back(pose.to_world(p));
    Vec2 lo = w.front(), hi = w.front();
    for (const auto& p : w) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
    centers[c] = 0.5 * (lo + hi);
    radii[c] = 0.5 * (hi - lo).norm();
    world_pts[c] = subsample(w, 64);
  }
  std::vector<Pair> pairs;
  for (size_t c = 0; c < clusters.size(); ++c)
    for (size_t t = 0; t < tracks_.size(); ++t) {
      const Track& tr = tracks_[t];
      if ((tr.center_world - centers[c]).norm() > tr.radius + radii[c] + p_.track_gate_m) continue;
      const double d = min_distance(world_pts[c], tr.points_world);
      if (d <= p_.track_gate_m) pairs.push_back(Pair{shared_points(world_pts[c], tr.points_world, p_.track_gate_m), d, c, t});
    }
  // When an object splits or two merge, the id goes with the larger shared part.
  std::sort(pairs.begin(), pairs.end(), [&](const Pair& a, const Pair& b) {
    if (a.shared != b.shared) return a.shared > b.shared;
    if (a.cost != b.cost) return a.cost < b.cost;
    if (tracks_[a.track].id != tracks_[b.track].id) return tracks_[a.track].id < tracks_[b.track].id;
    return a.cluster < b.cluster;
  });
  std::vector<int> track_of(clusters.size(), -1);
  std::vector<bool> track_used(tracks_.size(), false);
  for (const auto& pr : pairs) {
    if (track_of[pr.cluster] >= 0 || track_used[pr.track]) continue;
    track_of[pr.cluster] = static_cast<int>(pr.track);
    track_used[pr.track] = true;
  }
  for (size_t t = 0; t < tracks_.size(); ++t)
    if (!track_used[t]) ++tracks_[t].missed;
  // New objects in the order the clusters were found (deterministic).
  for (size_t c = 0; c < clusters.size(); ++c) {
    int t = track_of[c];
    if (t < 0) {
      Track nt;
      nt.id = next_id_++;
      nt.center_world = centers[c];
      tracks_.push_back(nt);
      t = static_cast<int>(tracks_.size() - 1);
      track_of[c] = t;
    } else {
      Track& tr = tracks_[static_cast<size_t>(t)];
      const Vec2 v = (centers[c] - tr.center_world) / dt_;
      tr.velocity_world = tr.age == 0 ? v : 0.7 * tr.velocity_world + 0.3 * v;
      ++tr.age;
    }
    Track& tr = tracks_[static_cast<size_t>(t)];
    tr.points_world = world_pts[c];
    tr.center_world = centers[c];
    tr.radius = radii[c];
    tr.missed = 0;
  }
  state->resize(clusters.size());
  for (size_t c = 0; c < clusters.size(); ++c) {
    const Track& tr = tracks_[static_cast<size_t>(track_of[c])];
    (*state)[c] = TrackState{tr.id, tr.age, tr.velocity_world};
  }
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(), [&](const Track& t) { return t.missed > p_.coast_scans; }),
                tracks_.end());
}

LidarObjects LuxEcu::scan(std::uint32_t n, const Pose2& pose) {
  cast(pose);
  std::vector<Cluster> clusters;
  cluster(&clusters);
  // The ECU's object filter: enough echoes; small low objects only near.
  std::vector<Cluster> kept;
  for (auto& c : clusters) {
    if (c.echoes < p_.min_points) continue;
    Vec2 center, size;
    double yaw;
    geometry::min_area_box(c.points, &center, &size, &yaw);
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& p : c.points) nearest = std::min(nearest, p.norm());
    const bool small = size.x() < p_.small_object_size_m && c.z_max < p_.small_object_height_m;
    if (small && nearest > p_.small_object_range_m) continue;
    kept.push_back(std::move(c));
  }
  std::vector<TrackState> state;
  track(pose, kept, &state);
  LidarObjects out;
  out.scan_number = n;
  clean_.clear();
  Rng rng(seed_, Stream::kLidar, n);
  std::vector<size_t> order(kept.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return state[a].id < state[b].id; });
  for (size_t c : order) {
    const Cluster& cl = kept[c];
    const TrackState& tr = state[c];
    LidarObject obj;
    obj.id = tr.id;
    const Polyline clean = order_contour(cl.points, p_.contour_tolerance_m, p_.max_contour_points);
    Polyline noisy = clean;
    for (auto& p : noisy) p += Vec2(rng.normal(0.0, p_.noise_m), rng.normal(0.0, p_.noise_m));
    obj.contour = noisy;
    Vec2 center, size;
    double yaw;
    geometry::min_area_box(noisy, &center, &size, &yaw);
    obj.reference = center;
    obj.size = size;
    obj.yaw = yaw;
    const double c0 = std::cos(pose.yaw), s0 = std::sin(pose.yaw);
    obj.velocity = Vec2(c0 * tr.velocity_world.x() + s0 * tr.velocity_world.y(),
                        -s0 * tr.velocity_world.x() + c0 * tr.velocity_world.y());
    obj.age = tr.age;
    Vec2 ccenter, csize;
    double cyaw;
    geometry::min_area_box(cl.points, &ccenter, &csize, &cyaw);
    obj.classification = ecu_class_by_size(csize);
    out.objects.push_back(std::move(obj));
    clean_.push_back(clean);
  }
  return out;
}

}  // namespace roadwork::sim
