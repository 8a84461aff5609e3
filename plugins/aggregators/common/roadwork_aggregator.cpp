#include "roadwork_aggregator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <roadwork/geometry.h>

namespace roadwork::aggregation {

namespace {

Box points_box(const Polyline& pts, double margin) {
  Box b = geometry::bounding_box(pts);
  b.x0 -= margin;
  b.y0 -= margin;
  b.x1 += margin;
  b.y1 += margin;
  return b;
}

bool boxes_touch(const Box& a, const Box& b) {
  return a.x0 <= b.x1 && b.x0 <= a.x1 && a.y0 <= b.y1 && b.y0 <= a.y1;
}

}  // namespace

RoadworkAggregator::RoadworkAggregator(const AggregatorParams& params, std::unique_ptr<GroupingRule> rule)
    : params_(params), rule_(std::move(rule)) {}

AggregatorStats RoadworkAggregator::stats() const {
  AggregatorStats s;
  s.objects = objects_.size();
  s.sites = sites_.size();
  s.aliases = alias_.size();
  s.retired = retired_.size();
  s.trail_points = path_.points().size();
  s.fused = fused_;
  return s;
}

// ------------------------------------------------------------------ objects

std::uint32_t RoadworkAggregator::find_duplicate(const Polyline& contour) const {
  if (contour.empty()) return 0;
  const Box cb = points_box(contour, params_.duplicate_radius);
  const double r2 = params_.duplicate_radius * params_.duplicate_radius;
  std::uint32_t best = 0;
  double best_share = 0.0;
  for (const auto& [key, st] : objects_) {
    const Polyline& pts = st.points.points();
    if (pts.empty() || !boxes_touch(cb, geometry::bounding_box(pts))) continue;
    int near = 0;
    for (const Vec2& p : contour)
      for (const Vec2& q : pts)
        if ((p - q).squaredNorm() <= r2) { ++near; break; }
    const double share = static_cast<double>(near) / static_cast<double>(contour.size());
    if (share > params_.duplicate_overlap && share > best_share) {
      best_share = share;
      best = key;
    }
  }
  return best;
}

std::uint32_t RoadworkAggregator::resolve(const TrackedObject& o, Timestamp t) {
  auto it = alias_.find(o.lidar_id);
  if (it != alias_.end()) return it->second;
  // A new ECU id. The same physical object seen again (the ECU lost it and gave a new id) must
  // not become a second object.
  if (const std::uint32_t dup = find_duplicate(o.contour_world)) {
    alias_[o.lidar_id] = dup;
    objects_.at(dup).ecu_ids.push_back(o.lidar_id);
    return dup;
  }
  const std::uint32_t key = next_key_++;
  ObjectState st;
  st.key = key;
  st.ecu_ids = {o.lidar_id};
  st.class_id = o.class_id;
  st.points = ObjectPoints(params_.points);
  st.seen = Coverage(params_.coverage_cell);
  st.first_seen = o.first_seen > 0 ? std::min(o.first_seen, t) : t;
  alias_[o.lidar_id] = key;
  objects_.emplace(key, std::move(st));
  return key;
}

void RoadworkAggregator::place(ObjectState& st, bool alongside_only) {
  // Position along the drive: odometer plus the distance ahead along the current heading.
  // Measured again once the vehicle is beside the object, where that projection is exact even in
  // a bend; until then it is an estimate good enough to order the objects of a site.
  const Pose2& pose = path_.pose();
  const Vec2 c = st.points.centroid();
  const double ahead = (c - pose.position()).dot(pose.heading());
  const bool alongside = std::abs(ahead) < 3.0;
  if (alongside_only && (st.s_alongside || !alongside)) return;
  st.s = path_.odometer() + ahead;
  st.frame_dir = pose.heading();
  st.frame_origin = pose.position() + ahead * pose.heading();
  st.s_alongside = alongside;
}

const Polyline& RoadworkAggregator::ordered_points(const ObjectState& st) const {
  const bool same_frame = st.ordered_dir == st.frame_dir && st.ordered_origin == st.frame_origin;
  if (same_frame && st.ordered_version == st.points.version()) return st.ordered;
  const Vec2 h = st.frame_dir, o = st.frame_origin;
  const auto before = [&](const Vec2& a, const Vec2& b) {
    const double sa = (a - o).dot(h), sb = (b - o).dot(h);
    if (sa != sb) return sa < sb;
    return std::abs(geometry::cross(h, a - o)) < std::abs(geometry::cross(h, b - o));
  };
  // The settled points (the first settled_size() of points(), only ever added to) are kept in
  // order, each new one put in its place; the points still in view, few, are sorted and merged
  // in. The same order as a stable sort of points(): ties keep the settled point first.
  const Polyline& pts = st.points.points();
  const size_t ns = st.points.settled_size();
  Polyline& settled = st.ordered_settled;
  if (!same_frame || ns < st.ordered_settled_n) {
    settled.clear();
    st.ordered_settled_n = 0;
  }
  for (size_t i = st.ordered_settled_n; i < ns; ++i)
    settled.insert(std::upper_bound(settled.begin(), settled.end(), pts[i], before), pts[i]);
  st.ordered_settled_n = ns;
  rest_.assign(pts.begin() + static_cast<long>(ns), pts.end());
  std::stable_sort(rest_.begin(), rest_.end(), before);
  Polyline& out = st.ordered;
  out.clear();
  out.reserve(pts.size());
  auto from = settled.begin();
  for (const Vec2& q : rest_) {
    const auto to = std::upper_bound(from, settled.end(), q, before);
    out.insert(out.end(), from, to);
    out.push_back(q);
    from = to;
  }
  out.insert(out.end(), from, settled.end());
  st.ordered_version = st.points.version();
  st.ordered_dir = st.frame_dir;
  st.ordered_origin = st.frame_origin;
  return out;
}

double RoadworkAggregator::extent(const ObjectState& st) const {
  const Box b = geometry::bounding_box(st.points.points());
  return std::hypot(b.width(), b.height());
}

Vec2 RoadworkAggregator::later_point(const ObjectState& st) const {
  // The last point in driving order, preferring the traffic side on near-ties (the same
  // weighting reference_points uses for a site's end).
  const Polyline& pts = st.points.points();
  const Vec2 h = st.frame_dir, o = st.frame_origin;
  Vec2 best = pts.empty() ? Vec2(0, 0) : pts[0];
  double best_key = -std::numeric_limits<double>::infinity();
  for (const Vec2& p : pts) {
    const double key = (p - o).dot(h) - 0.5 * std::abs(geometry::cross(h, p - o));
    if (key > best_key) { best_key = key; best = p; }
  }
  return best;
}

void RoadworkAggregator::fuse(std::uint32_t survivor, std::uint32_t other) {
  ObjectState& s = objects_.at(survivor);
  ObjectState& o = objects_.at(other);
  for (std::uint32_t id : o.ecu_ids) {
    s.ecu_ids.push_back(id);
    alias_[id] = survivor;
  }
  s.points.absorb(o.points);
  s.seen.absorb(o.seen);
  s.first_seen = std::min(s.first_seen, o.first_seen);
  s.last_seen = std::max(s.last_seen, o.last_seen);
  s.confirmed = s.confirmed || o.confirmed;
  if (s.class_id < 0) s.class_id = o.class_id;
  if (o.site != 0) {
    Site& from = sites_.at(o.site);
    const bool member = std::find(from.members.begin(), from.members.end(), other) != from.members.end();
    from.members.erase(std::remove(from.members.begin(), from.members.end(), other), from.members.end());
    from.absorbed.erase(std::remove(from.absorbed.begin(), from.absorbed.end(), other), from.absorbed.end());
    from.dirty = true;
    if (s.site == 0) {
      s.site = o.site;
      s.absorbed = !member;
      (member ? from.members : from.absorbed).push_back(survivor);
      sort_members(from);
    } else if (s.site != o.site) {
      Site& into = sites_.at(s.site);
      if (member && s.absorbed) {
        // The piece measured its site; the survivor now does so in the merged site.
        into.absorbed.erase(std::remove(into.absorbed.begin(), into.absorbed.end(), survivor), into.absorbed.end());
        into.members.push_back(survivor);
        s.absorbed = false;
      }
      merge_into(into, from);
      sort_members(into);
      sites_.erase(from.id);
    } else if (member && s.absorbed) {
      from.absorbed.erase(std::remove(from.absorbed.begin(), from.absorbed.end(), survivor), from.absorbed.end());
      from.members.push_back(survivor);
      s.absorbed = false;
      sort_members(from);
    }
    membership_changed_ = true;
  }
  objects_.erase(other);
  fused_into_[other] = survivor;
  ++fused_;
}

void RoadworkAggregator::fuse_pieces() {
  // Each object seen now against the known objects near it: fused when its contour of this firing
  // lies on the other's cells, or the other's points on its cells.
  std::sort(observed_.begin(), observed_.end());
  for (const auto& [key, contour] : observed_) {
    auto kit = objects_.find(key);
    if (kit == objects_.end()) continue;  // fused already
    const ObjectState& k = kit->second;
    if (k.seen.empty()) continue;
    const double r = params_.fuse_radius;
    const Box& kb = k.seen.bounds();
    const Box reach{kb.x0 - r, kb.y0 - r, kb.x1 + r, kb.y1 + r};
    std::uint32_t partner = 0;
    for (const auto& [j, other] : objects_) {
      if (j == key || other.seen.empty()) continue;
      if (k.class_id >= 0 && other.class_id >= 0 && k.class_id != other.class_id) continue;
      if (!boxes_touch(reach, other.seen.bounds())) continue;
      if (other.seen.share_covered(*contour, r) > params_.fuse_overlap ||
          k.seen.share_covered(other.points.points(), r, false) > params_.fuse_overlap) {
        partner = j;
        break;
      }
    }
    if (partner == 0) continue;
    // The object already measuring a site survives; between equals, the older one.
    const ObjectState& a = objects_.at(key);
    const ObjectState& b = objects_.at(partner);
    const bool a_first = (a.site != 0) != (b.site != 0) ? a.site != 0 : key < partner;
    if (a_first) fuse(key, partner);
    else fuse(partner, key);
  }
}

// ------------------------------------------------------------------ sites

void RoadworkAggregator::sort_members(Site& site) {
  std::stable_sort(site.members.begin(), site.members.end(), [&](std::uint32_t a, std::uint32_t b) {
    const double sa = objects_.at(a).s, sb = objects_.at(b).s;
    if (sa != sb) return sa < sb;
    return a < b;
  });
}

void RoadworkAggregator::merge_into(Site& target, Site& other) {
  for (std::uint32_t k : other.members) {
    target.members.push_back(k);
    objects_.at(k).site = target.id;
  }
  for (std::uint32_t k : other.absorbed) {
    target.absorbed.push_back(k);
    objects_.at(k).site = target.id;
  }
  target.created_odo = std::min(target.created_odo, other.created_odo);
  target.last_activity_odo = std::max(target.last_activity_odo, other.last_activity_odo);
  target.dirty = true;
}

void RoadworkAggregator::assign(std::uint32_t key) {
  ObjectState& st = objects_.at(key);
  const ObjectView view{st.class_id, &st.points.points()};
  if (view.points->empty()) return;
  const double reach = std::max({params_.gaps.panel_panel, params_.gaps.barrier_other, params_.gaps.other,
                                 params_.gaps.barrier_barrier, params_.gaps.lateral});
  const Box ob = points_box(*view.points, reach);
  std::vector<std::uint64_t> hits;
  for (auto& [id, site] : sites_) {
    for (std::uint32_t m : site.members) {
      const ObjectState& ms = objects_.at(m);
      const Polyline& mp = ms.points.points();
      if (mp.empty() || !boxes_touch(ob, geometry::bounding_box(mp))) continue;
      if (rule_->compatible(view, ObjectView{ms.class_id, &mp})) {
        hits.push_back(id);
        break;
      }
    }
  }
  const double odo = path_.odometer();
  membership_changed_ = true;
  if (hits.empty()) {
    Site site;
    site.id = next_site_++;
    site.members.push_back(key);
    site.created_odo = odo;
    site.last_activity_odo = odo;
    st.site = site.id;
    sites_.emplace(site.id, std::move(site));
    return;
  }
  // Joining several sites: they were one site split by objects not yet confirmed in between.
  Site& target = sites_.at(hits.front());
  for (size_t i = 1; i < hits.size(); ++i) {
    merge_into(target, sites_.at(hits[i]));
    sites_.erase(hits[i]);
  }
  target.members.push_back(key);
  st.site = target.id;
  target.last_activity_odo = odo;
  target.dirty = true;
  sort_members(target);
}

bool RoadworkAggregator::sites_compatible(const Site& a, const Site& b) const {
  const double reach = std::max({params_.gaps.panel_panel, params_.gaps.barrier_other, params_.gaps.other,
                                 params_.gaps.barrier_barrier, params_.gaps.lateral});
  for (std::uint32_t ka : a.members) {
    const ObjectState& oa = objects_.at(ka);
    const Polyline& pa = oa.points.points();
    if (pa.empty()) continue;
    const Box ba = points_box(pa, reach);
    for (std::uint32_t kb : b.members) {
      const ObjectState& ob = objects_.at(kb);
      const Polyline& pb = ob.points.points();
      if (pb.empty() || !boxes_touch(ba, geometry::bounding_box(pb))) continue;
      if (rule_->compatible(ObjectView{oa.class_id, &pa}, ObjectView{ob.class_id, &pb})) return true;
    }
  }
  return false;
}

void RoadworkAggregator::merge_compatible_sites() {
  // Sites formed apart can turn out to be one: the object between them was confirmed late (the
  // paper's split site), or the road frame they were judged in has since become clear (a bend
  // seen from its straight approach). Only pairs with a site observed in this firing are checked.
  bool merged = true;
  while (merged && sites_.size() > 1) {
    merged = false;
    for (auto a = sites_.begin(); a != sites_.end() && !merged; ++a) {
      for (auto b = std::next(a); b != sites_.end(); ++b) {
        if (!a->second.dirty && !b->second.dirty) continue;
        if (!sites_compatible(a->second, b->second)) continue;
        merge_into(a->second, b->second);
        sort_members(a->second);
        sites_.erase(b);
        membership_changed_ = true;
        merged = true;
        break;
      }
    }
  }
}

void RoadworkAggregator::remove_contained_sites() {
  if (sites_.size() < 2) return;
  // Largest first: a site may only be removed by a larger one.
  std::vector<Site*> order;
  for (auto& [id, site] : sites_) {
    if (site.dirty) rebuild(site);
    order.push_back(&site);
  }
  std::stable_sort(order.begin(), order.end(), [](const Site* a, const Site* b) {
    return geometry::area(a->msg.hull_world) > geometry::area(b->msg.hull_world);
  });
  std::vector<std::uint64_t> removed;
  for (size_t i = 0; i < order.size(); ++i) {
    Site* big = order[i];
    if (std::find(removed.begin(), removed.end(), big->id) != removed.end()) continue;
    if (big->msg.hull_world.size() < 3) continue;
    for (size_t j = i + 1; j < order.size(); ++j) {
      Site* small = order[j];
      if (std::find(removed.begin(), removed.end(), small->id) != removed.end()) continue;
      // Inside the hull, or on its edge within the lateral gap (a single-point site at the
      // enclosure's boundary, seen through a gap between its elements).
      bool inside = true;
      Polyline ring = big->msg.hull_world;
      ring.push_back(ring.front());
      for (const Vec2& p : small->msg.outline_world)
        if (!geometry::point_in_polygon(p, big->msg.hull_world) &&
            geometry::point_polyline_distance(p, ring) > params_.gaps.lateral) {
          inside = false;
          break;
        }
      if (!inside) continue;
      // The hull of a site along a bend spans the inside of the bend, the road and its other
      // side included: inside, the smaller site must also lie near the larger one's objects.
      bool near = true;
      for (const Vec2& p : small->msg.outline_world) {
        double best = std::numeric_limits<double>::infinity();
        for (const Vec2& q : big->msg.outline_world) best = std::min(best, (p - q).squaredNorm());
        if (best > params_.contain_distance * params_.contain_distance) { near = false; break; }
      }
      if (!near) continue;
      // Keep only the larger site; the smaller one's objects stay known (so their ids do not
      // start a new site) but add nothing to the measurement.
      for (std::uint32_t k : small->members) {
        ObjectState& o = objects_.at(k);
        o.site = big->id;
        o.absorbed = true;
        big->absorbed.push_back(k);
      }
      for (std::uint32_t k : small->absorbed) {
        objects_.at(k).site = big->id;
        big->absorbed.push_back(k);
      }
      big->last_activity_odo = std::max(big->last_activity_odo, small->last_activity_odo);
      removed.push_back(small->id);
    }
  }
  for (std::uint64_t id : removed) sites_.erase(id);
}

void RoadworkAggregator::rebuild(Site& site) {
  site.dirty = false;
  Roadwork& r = site.msg;
  r.id = site.id;
  r.objects.clear();
  r.outline_world.clear();
  r.class_counts = {{0, 0, 0, 0}};
  r.first_seen = std::numeric_limits<Timestamp>::max();
  r.last_seen = 0;
  // The hull is kept in two parts: the hull of the members not seen for settle_after_s, whose
  // points no longer change (built up as members settle), and the points of the live ones. The
  // hull of both is the site's hull (the hull of a set is the hull of the hull of a part of it
  // and the rest), so a frame sorts the live points and a few vertices, not the whole site.
  // Anything that breaks the cache (a settled member changed, left or joined from elsewhere)
  // starts it again from the members.
  const Timestamp settled_before = last_t_ - from_seconds(params_.settle_after_s);
  size_t still_settled = 0;
  bool cache_ok = true;
  live_points_.clear();
  settling_points_.clear();
  settling_.clear();
  full_.clear();
  for (size_t i = 0; i < site.members.size(); ++i) {
    ObjectState& st = objects_.at(site.members[i]);
    RoadworkObject ro;
    ro.lidar_id = st.ecu_ids.back();
    ro.class_id = st.class_id;
    ro.last_seen = st.last_seen;
    const bool full = i == 0 || params_.later_points == LaterPoints::kFull ||
                      (params_.later_points == LaterPoints::kExtended && extent(st) > params_.extended_length);
    full_.push_back(full);
    if (full) ro.points_world = ordered_points(st);
    else if (!st.points.points().empty()) ro.points_world = {later_point(st)};
    r.outline_world.insert(r.outline_world.end(), ro.points_world.begin(), ro.points_world.end());
    const bool old = st.last_seen < settled_before;
    if (st.settled_site == site.id) {
      if (old && st.settled_version == st.points.version() && st.settled_full == full) ++still_settled;
      else cache_ok = false;
    }
    if (!old) {
      // A long live member: the hull of its settled part stands for that part's points.
      const size_t n_settled = full ? st.points.settled_size() : 0;
      if (n_settled > 0) {
        const Polyline& pts = st.points.points();
        const Polyline& sh = st.points.settled_hull();
        live_points_.insert(live_points_.end(), sh.begin(), sh.end());
        live_points_.insert(live_points_.end(), pts.begin() + static_cast<long>(n_settled), pts.end());
      } else {
        live_points_.insert(live_points_.end(), ro.points_world.begin(), ro.points_world.end());
      }
    }
    else if (st.settled_site != site.id) settling_.push_back(i);
    if (st.class_id >= 0 && st.class_id < kNumClasses) ++r.class_counts[st.class_id];
    r.first_seen = std::min(r.first_seen, st.first_seen);
    r.last_seen = std::max(r.last_seen, st.last_seen);
    r.objects.push_back(std::move(ro));
  }
  if (r.first_seen == std::numeric_limits<Timestamp>::max()) r.first_seen = 0;
  if (!cache_ok || still_settled != site.settled_count) {
    site.settled_hull.clear();
    site.settled_count = 0;
    settling_.clear();
    for (size_t i = 0; i < site.members.size(); ++i) {
      ObjectState& st = objects_.at(site.members[i]);
      if (st.settled_site == site.id) st.settled_site = 0;
      if (st.last_seen < settled_before) settling_.push_back(i);
    }
  }
  if (!settling_.empty()) {
    settling_points_ = site.settled_hull;
    for (size_t i : settling_) {
      ObjectState& st = objects_.at(site.members[i]);
      const Polyline& pts = r.objects[i].points_world;
      settling_points_.insert(settling_points_.end(), pts.begin(), pts.end());
      st.settled_site = site.id;
      st.settled_version = st.points.version();
      st.settled_full = full_[i];
      ++site.settled_count;
    }
    site.settled_hull = geometry::convex_hull(settling_points_);
  }
  live_points_.insert(live_points_.end(), site.settled_hull.begin(), site.settled_hull.end());
  r.hull_world = geometry::convex_hull(live_points_);
  const geometry::SiteMeasure m = geometry::measure_site(r.outline_world);
  r.length_m = m.length;
  r.depth_m = m.depth;
  // Reference points in the driving frame at the site, on the trail driven past it.
  Vec2 path_point = path_.pose().position(), heading = path_.pose().heading();
  path_.driving_frame(site.created_odo - params_.trail_margin, r.outline_world, &path_point, &heading);
  const geometry::ReferencePoints ref = geometry::reference_points(r.outline_world, r.hull_world, path_point, heading);
  r.start_world = ref.start;
  r.end_world = ref.end;
  r.far_corner_world = ref.far_corner;
  r.has_origin = has_origin_;
  r.origin = origin_;
}

void RoadworkAggregator::add_ghosts(const Site& site, Roadwork* out) const {
  if (site.members.empty() || out->objects.empty()) return;
  // The site's last real object; once it is out of the camera's view a ghost stands in for the
  // site's continuation just inside the view, at the same lateral offset, up to
  // ghost_max_distance beyond it. Visual only: never part of outline, hull or measures.
  const RoadworkObject& last = out->objects.back();
  if (last.points_world.empty()) return;
  const Pose2& pose = path_.pose();
  const Vec2 q = pose.to_vehicle(last.points_world.back());
  const double tan_half = std::tan(params_.view_half_angle_deg * M_PI / 180.0);
  if (tan_half <= 0) return;
  const double visible_from = std::abs(q.y()) / tan_half;  // forward distance where the view begins
  if (q.x() >= visible_from) return;                      // still in view
  const double ghost_x = visible_from + 1.0;
  if (ghost_x - q.x() > params_.ghost_max_distance) return;
  RoadworkObject g;
  g.lidar_id = 0;
  g.class_id = last.class_id;
  g.ghost = true;
  g.last_seen = last.last_seen;
  g.points_world = {pose.to_world(Vec2(ghost_x, q.y()))};
  out->objects.push_back(std::move(g));
}

void RoadworkAggregator::finish(Site& site, const char* reason, Timestamp t, Roadworks* finished) {
  if (site.dirty) rebuild(site);
  Roadwork r = site.msg;
  r.finished = true;
  r.close_reason = reason;
  r.has_origin = has_origin_;
  r.origin = origin_;
  finished->sites.push_back(std::move(r));
  // The tracker keeps reporting these objects while the LiDAR sees them; their ids must not
  // start a new site behind the vehicle.
  auto retire = [&](std::uint32_t key) {
    auto it = objects_.find(key);
    if (it == objects_.end()) return;
    for (std::uint32_t id : it->second.ecu_ids) {
      alias_.erase(id);
      retired_[id] = t;
    }
    objects_.erase(it);
  };
  for (std::uint32_t k : site.members) retire(k);
  for (std::uint32_t k : site.absorbed) retire(k);
}

void RoadworkAggregator::prune(Timestamp t) {
  const Timestamp forget_before = t - from_seconds(params_.forget_after_s);
  for (auto it = objects_.begin(); it != objects_.end();) {
    if (it->second.site == 0 && it->second.last_seen < forget_before) {
      for (std::uint32_t id : it->second.ecu_ids) alias_.erase(id);
      it = objects_.erase(it);
    } else {
      ++it;
    }
  }
  const Timestamp retire_before = t - from_seconds(params_.retire_after_s);
  for (auto it = retired_.begin(); it != retired_.end();) {
    if (it->second < retire_before) it = retired_.erase(it);
    else ++it;
  }
  double keep_from = path_.odometer();
  for (const auto& [id, site] : sites_) keep_from = std::min(keep_from, site.created_odo);
  path_.prune_before(keep_from - params_.trail_margin - 10.0);
}

// ------------------------------------------------------------------ firing

void RoadworkAggregator::update(Timestamp t, const TrackedObjects& tracked, const Odometry* odom,
                                const GeoOrigin* origin, Roadworks* active, Roadworks* finished) {
  last_t_ = t;
  if (origin) {
    has_origin_ = true;
    origin_ = *origin;
  }
  path_.add(tracked.vehicle_pose);
  FrameContext frame;
  frame.t = t;
  frame.pose = tracked.vehicle_pose;
  frame.speed = odom ? odom->speed : tracked.speed;
  frame.yaw_rate = odom ? odom->yaw_rate : 0.0;
  frame.path = &path_;
  rule_->begin_frame(frame);
  const double odo = path_.odometer();
  membership_changed_ = false;

  // Observations, in ECU id order so the result does not depend on the scan's order.
  order_.resize(tracked.objects.size());
  for (size_t i = 0; i < order_.size(); ++i) order_[i] = i;
  std::sort(order_.begin(), order_.end(), [&](size_t a, size_t b) {
    return tracked.objects[a].lidar_id < tracked.objects[b].lidar_id;
  });
  pending_.clear();
  observed_.clear();
  fused_into_.clear();
  for (size_t i : order_) {
    const TrackedObject& o = tracked.objects[i];
    if (o.contour_world.empty()) continue;
    auto rit = retired_.find(o.lidar_id);
    if (rit != retired_.end()) {
      rit->second = t;
      continue;
    }
    const std::uint32_t key = resolve(o, t);
    ObjectState& st = objects_.at(key);
    const bool fresh = st.points.empty();
    st.points.add(o.contour_world);
    st.seen.add(o.contour_world);
    st.last_seen = t;
    if (o.class_id >= 0) st.class_id = o.class_id;
    st.confirmed = st.confirmed || o.confirmed;
    place(st, !fresh);
    observed_.emplace_back(key, &o.contour_world);
    if (st.site != 0) {
      Site& site = sites_.at(st.site);
      site.dirty = true;
      if (o.detected_now) site.last_activity_odo = odo;
    }
  }
  if (params_.fuse_pieces) fuse_pieces();
  for (const auto& [observed, contour] : observed_) {
    std::uint32_t key = observed;
    for (auto f = fused_into_.find(key); f != fused_into_.end(); f = fused_into_.find(key)) key = f->second;
    auto it = objects_.find(key);
    if (it == objects_.end()) continue;
    if (it->second.site == 0 && it->second.confirmed) pending_.push_back(key);
  }
  std::sort(pending_.begin(), pending_.end());
  pending_.erase(std::unique(pending_.begin(), pending_.end()), pending_.end());
  for (std::uint32_t key : pending_) assign(key);
  for (auto& [id, site] : sites_)
    if (site.dirty) sort_members(site);
  merge_compatible_sites();
  if (params_.remove_contained) remove_contained_sites();

  // Sites the vehicle has driven finish_distance past without detecting one of their objects.
  for (auto it = sites_.begin(); it != sites_.end();) {
    if (odo - it->second.last_activity_odo >= params_.finish_distance) {
      finish(it->second, "distance", t, finished);
      it = sites_.erase(it);
    } else {
      ++it;
    }
  }
  prune(t);

  active->vehicle_pose = tracked.vehicle_pose;
  finished->vehicle_pose = tracked.vehicle_pose;
  active->sites.reserve(sites_.size());
  for (auto& [id, site] : sites_) {
    if (site.dirty) rebuild(site);
    active->sites.push_back(site.msg);
    add_ghosts(site, &active->sites.back());
  }
}

void RoadworkAggregator::finish_all(Roadworks* finished) {
  finished->vehicle_pose = path_.pose();
  for (auto& [id, site] : sites_) finish(site, "end_of_drive", last_t_, finished);
  sites_.clear();
}

}  // namespace roadwork::aggregation
