#include "roadwork_map/merge.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <roadwork/geometry.h>

#include "roadwork_map/geometry.h"

namespace roadwork::map {
namespace {

// A UTC time before 1980 is a time since the start of some run that was never made absolute.
constexpr UtcMicros kEarliestPlausible = 315'532'800LL * kMicrosPerSecond;  // 1980-01-01

// Strict UTF-8 (no overlongs, no surrogates): names end up in JSON feeds and web pages.
bool valid_utf8(const std::string& s) {
  static const unsigned kMin[] = {0, 0x80, 0x800, 0x10000};
  size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    size_t n;
    unsigned cp;
    if (c < 0x80) {
      ++i;
      continue;
    }
    if ((c & 0xE0) == 0xC0) {
      n = 1;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3;
      cp = c & 0x07;
    } else {
      return false;
    }
    if (i + n >= s.size()) return false;  // cut short
    for (size_t k = 1; k <= n; ++k) {
      const unsigned char cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3F);
    }
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += n + 1;
  }
  return true;
}

std::string track_problem(const Track& t) {
  if (t.points.size() != t.times.size()) return "points and times differ in number";
  for (size_t i = 0; i < t.points.size(); ++i) {
    const LonLat& p = t.points[i];
    if (!std::isfinite(p.lon) || !std::isfinite(p.lat) || std::abs(p.lat) > 90.0 || std::abs(p.lon) > 180.0)
      return "point " + std::to_string(i) + " is not a finite lon/lat";
    if (i > 0 && t.times[i] < t.times[i - 1]) return "time goes backwards at point " + std::to_string(i);
  }
  if (!t.times.empty() && t.times.front() < kEarliestPlausible)
    return "times are not absolute UTC (" + format_utc(t.times.front()) + ")";
  return {};
}

bool same_drive(const Report& a, const std::string& vehicle, const std::string& drive) {
  return a.vehicle == vehicle && a.drive == drive;
}

Ring hull_of_both(const Ring& a, const Ring& b) {
  const MetricFrame frame(centroid(a));
  Polyline pts = frame.to_metres(a);
  const Polyline pb = frame.to_metres(b);
  pts.insert(pts.end(), pb.begin(), pb.end());
  Ring out;
  for (const auto& p : geometry::convex_hull(pts)) out.push_back(frame.to_lonlat(p));
  return out;
}

void take_current(Site* s, const Report& r) {
  s->outline = r.outline;
  s->start = r.start;
  s->end = r.end;
  s->far_corner = r.far_corner;
  s->length_m = r.length_m;
  s->depth_m = r.depth_m;
  s->objects = r.objects;
}

Site site_from(const Report& r) {
  Site s;
  s.state = SiteState::kNew;
  take_current(&s, r);
  s.first_seen = r.first_seen;
  s.last_seen = r.last_seen;
  s.observation_count = 1;
  s.drive_count = 1;
  s.last_vehicle = r.vehicle;
  return s;
}

BBox drive_area(const DriveReport& d) {
  std::vector<LonLat> pts;
  for (const auto& r : d.reports) pts.insert(pts.end(), r.outline.begin(), r.outline.end());
  if (d.track) pts.insert(pts.end(), d.track->points.begin(), d.track->points.end());
  return bbox_of(pts);
}

// The best matching stored site for a report, or nullptr.
const Site* best_match(const std::vector<Site>& candidates, const Report& r, const MergeOptions& o, Overlap* ov) {
  const Site* best = nullptr;
  for (const auto& s : candidates) {
    const Overlap x = buffered_overlap(r.outline, s.outline, o.match_buffer_m);
    if (x.share_of_smaller < o.match_min_overlap) continue;
    if (!best || x.share_of_smaller > ov->share_of_smaller ||
        (x.share_of_smaller == ov->share_of_smaller && x.iou > ov->iou)) {
      best = &s;
      *ov = x;
    }
  }
  return best;
}

// Whether track `t` passed site `s` within range after its last sighting without reporting it;
// if so the pass is recorded and the site becomes gone (once per drive).
bool check_pass(Store& store, const Site& s, const Track& t, const MergeOptions& o) {
  if (s.outline.empty() || t.points.size() < 2) return false;
  const MetricFrame frame(t.points.front());
  const Polyline path = frame.to_metres(Ring(t.points.begin(), t.points.end()));
  const Polyline outline = frame.to_metres(s.outline);
  const bool all_in_range = std::all_of(outline.begin(), outline.end(), [&](const Vec2& p) {
    return distance_to_polyline(p, path) <= o.pass_range_m;
  });
  if (!all_in_range) return false;
  // When the car was closest to the site.
  const Vec2 c = frame.to_metres(centroid(s.outline));
  size_t best = 0;
  for (size_t i = 1; i < path.size(); ++i)
    if ((path[i] - c).squaredNorm() < (path[best] - c).squaredNorm()) best = i;
  const UtcMicros when = t.times[best];
  if (when <= s.last_seen) return false;  // a drive older than the last sighting says nothing
  const auto history = store.observations(s.id);
  if (std::any_of(history.begin(), history.end(),
                  [&](const Observation& h) { return same_drive(h.report, t.vehicle, t.drive); }))
    return false;  // this drive did report it
  for (const Pass& p : store.passes(s.id))
    if (p.vehicle == t.vehicle && p.drive == t.drive) return false;
  store.insert_pass(Pass{s.id, t.vehicle, t.drive, when});
  if (s.state == SiteState::kGone) return false;
  Site g = s;
  g.state = SiteState::kGone;
  g.gone_since = when;
  store.update_site(g);
  return true;
}

}  // namespace

std::string report_problem(const Report& r) {
  if (r.vehicle.empty()) return "no vehicle name";
  if (r.drive.empty()) return "no drive name";
  if (!valid_utf8(r.vehicle) || !valid_utf8(r.drive)) return "vehicle or drive name is not UTF-8 text";
  const std::string ring = ring_problem(r.outline);
  if (!ring.empty()) return ring;
  for (const LonLat* p : {&r.start, &r.end, &r.far_corner})
    if (!std::isfinite(p->lon) || !std::isfinite(p->lat)) return "a reference point is not finite";
  if (r.first_seen < kEarliestPlausible || r.last_seen < kEarliestPlausible)
    return "observation times are not absolute UTC (" + format_utc(r.first_seen) +
           "); give the drive's start time";
  if (r.last_seen < r.first_seen) return "last seen before first seen";
  if (r.last_seen > utc_now() + 86400 * kMicrosPerSecond)
    return "observed in the future (" + format_utc(r.last_seen) + ")";
  if (!std::isfinite(r.length_m) || !std::isfinite(r.depth_m) || r.length_m < 0 || r.depth_m < 0)
    return "length or depth is not a finite, non-negative number";
  return {};
}

IngestSummary ingest_drive(Store& store, const DriveReport& drive, const MergeOptions& o) {
  IngestSummary sum;
  for (const auto& r : drive.reports) {
    const std::string why = report_problem(r);
    if (!why.empty()) throw MapError(r.source + ": " + why);
    if (r.vehicle != drive.vehicle || r.drive != drive.drive)
      throw MapError(r.source + ": reported by " + r.vehicle + " on " + r.drive + ", but ingested as part of " +
                     drive.vehicle + " " + drive.drive);
  }
  if (drive.track) {
    const std::string why = track_problem(*drive.track);
    if (!why.empty()) throw MapError("track of " + drive.vehicle + " " + drive.drive + ": " + why);
  }

  std::vector<const Report*> order;
  for (const auto& r : drive.reports) order.push_back(&r);
  std::stable_sort(order.begin(), order.end(),
                   [](const Report* a, const Report* b) { return a->first_seen < b->first_seen; });

  WriteTransaction txn(store, expand(drive_area(drive), o.match_buffer_m + o.pass_range_m));
  std::set<std::int64_t> seen_by_drive;  // sites this drive reported
  std::map<std::int64_t, Ring> sites_by_id;  // their outlines, to find them again
  for (const Report* rp : order) {
    const Report& r = *rp;
    ++sum.reports;
    if (store.has_observation(r.vehicle, r.drive, r.roadwork_id)) {
      ++sum.duplicates;
      sum.site_ids.push_back(0);
      continue;
    }
    // Both outlines are grown before they are compared: a site up to twice the buffer away counts.
    const auto candidates = store.sites_in(expand(bbox_of(r.outline), 2 * o.match_buffer_m));
    Overlap ov;
    const Site* match = best_match(candidates, r, o, &ov);
    if (!match) {
      const std::int64_t id = store.insert_site(site_from(r));
      store.insert_observation(id, r);
      ++sum.new_sites;
      sum.site_ids.push_back(id);
      seen_by_drive.insert(id);
      sites_by_id[id] = r.outline;
      continue;
    }
    Site s = *match;
    const auto history = store.observations(s.id);
    const bool drive_seen_it = std::any_of(history.begin(), history.end(), [&](const Observation& h) {
      return same_drive(h.report, r.vehicle, r.drive);
    });
    // A drive from before the site was found gone (uploaded late) is history: it must not
    // bring the site back.
    const bool before_gone = s.state == SiteState::kGone && s.gone_since && r.last_seen <= *s.gone_since;
    const bool is_latest = r.last_seen >= s.last_seen && !before_gone;
    if (drive_seen_it) {
      // A second piece of the same site on the same drive (a split site): the site is both.
      s.outline = hull_of_both(s.outline, r.outline);
      for (int c = 0; c < kNumClasses; ++c) s.objects[c] += r.objects[c];
    } else {
      ++s.drive_count;
      const bool changed = ov.iou < o.changed_below_iou;
      if (is_latest) {
        if (changed) {
          s.state = SiteState::kChanged;
          ++sum.changed;
        } else {
          s.state = SiteState::kConfirmed;
          ++sum.confirmed;
        }
        take_current(&s, r);
        s.gone_since.reset();
        s.last_vehicle = r.vehicle;
      } else if (!changed && !before_gone && (s.state == SiteState::kNew || s.state == SiteState::kChanged)) {
        // An older drive that saw the current outline confirms it: two drives saw it.
        s.state = SiteState::kConfirmed;
        ++sum.confirmed;
      }
    }
    s.first_seen = std::min(s.first_seen, r.first_seen);
    s.last_seen = std::max(s.last_seen, r.last_seen);
    ++s.observation_count;
    store.update_site(s);
    store.insert_observation(s.id, r);
    sum.site_ids.push_back(s.id);
    seen_by_drive.insert(s.id);
    sites_by_id[s.id] = s.outline;
  }

  if (drive.track && drive.track->points.size() >= 2) {
    const Track& t = *drive.track;
    for (const Site& s : store.sites_in(expand(bbox_of(t.points), o.pass_range_m)))
      if (!seen_by_drive.count(s.id)) sum.gone += check_pass(store, s, t, o) ? 1 : 0;
    store.put_track(t);
  }
  // Drives uploaded out of order: a track stored earlier, from after a sighting this drive just
  // added, may have passed the site and seen nothing. The map comes out the same in any order.
  if (!seen_by_drive.empty()) {
    const auto stored = store.tracks();
    for (const std::int64_t id : seen_by_drive) {
      const auto now = store.sites_in(expand(bbox_of(sites_by_id.at(id)), 0.0));
      for (const Site& s : now) {
        if (s.id != id) continue;
        for (const Track& t : stored) {
          if (s.state == SiteState::kGone) break;
          if ((t.vehicle == drive.vehicle && t.drive == drive.drive) || t.points.size() < 2) continue;
          if (!expand(bbox_of(t.points), o.pass_range_m).intersects(bbox_of(s.outline))) continue;
          if (check_pass(store, s, t, o)) {
            ++sum.gone;
            break;
          }
        }
      }
    }
  }
  txn.commit();
  return sum;
}

}  // namespace roadwork::map
