// The roadwork aggregation engine shared by aggregator.paper and aggregator.curve_aware
// (DESIGN §4.6). The grouping rule is the only difference between the two.
//
// Hierarchy: site -> objects (by ECU id, re-appearing ids folded into one object) -> averaged
// contour points in the local world frame. A confirmed object joins every site it is compatible
// with (some object of the site within the class-pair gaps); joining several merges them (a site
// that had split in two), and two sites that become compatible later are merged too. Objects are kept in site order along the drive; the first object
// contributes its full contour to the outline, later ones their last point (the one farthest
// along the drive, on the traffic side; extended objects such as long barrier rows keep their
// contour, see LaterPoints). A site inside another's hull is dropped. A site is
// finished after `finish_distance` driven without one of its objects being detected, and at the
// end of the drive.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <unordered_map>
#include <vector>

#include <roadwork/messages.h>

#include "coverage.h"
#include "driven_path.h"
#include "grouping.h"
#include "object_points.h"

namespace roadwork::aggregation {

// Outline points of a site's objects after the first: kLast their last point (the paper's rule),
// kFull every averaged point (the default: a barrier row across the lane end keeps its kerb-side
// end), kExtended the last point of compact objects (boards, cones, single barrier elements) and
// every point of extended ones: the ECU reports a barrier row as one long, possibly curved
// object, which a single point would cut short.
enum class LaterPoints { kLast, kFull, kExtended };

struct AggregatorParams {
  GapParams gaps;
  PointParams points;
  double finish_distance = 50.0;    // m driven without a detected site object
  LaterPoints later_points = LaterPoints::kFull;
  double extended_length = 3.0;     // m: objects longer than this count as extended
  double duplicate_radius = 0.3;    // m; a new id whose points lie on an object's points ...
  double duplicate_overlap = 0.5;   // ... in more than this share is that object again
  // Pieces of one physical object under several ECU ids (the ECU reports a long row at speed in
  // pieces whose ids come and go): an object whose observed contour lies on the cells another of
  // the same class was seen on, within fuse_radius for more than fuse_overlap of it, is fused
  // into it. Off: every ECU id is an object of its own, as in the paper.
  bool fuse_pieces = true;
  double fuse_radius = 0.3;         // m
  double fuse_overlap = 0.5;
  double coverage_cell = 0.25;      // m, grid of the cells an object was seen on
  double ghost_max_distance = 12.0; // m beyond the site's last object a ghost may reach
  double view_half_angle_deg = 30.0;  // camera's horizontal half field of view, for ghosts
  bool remove_contained = true;
  double contain_distance = 5.0;    // m: a contained site lies within this of the larger's points
  double retire_after_s = 5.0;      // ids of finished sites are ignored until unseen this long
  double forget_after_s = 2.0;      // unassigned objects unseen this long are dropped
  double trail_margin = 60.0;       // m of trail kept before the oldest open site
  double settle_after_s = 1.0;      // a site object unseen this long is not expected to change
};

// Counters for tests and the memory benchmark.
struct AggregatorStats {
  size_t objects = 0;
  size_t sites = 0;
  size_t aliases = 0;
  size_t retired = 0;
  size_t trail_points = 0;
  size_t fused = 0;  // objects fused into another so far
};

class RoadworkAggregator {
 public:
  RoadworkAggregator(const AggregatorParams& params, std::unique_ptr<GroupingRule> rule);

  // One firing. `odom` (speed, yaw rate) and `origin` may be null. `active` receives every open
  // site, `finished` the sites finished in this firing (possibly none).
  void update(Timestamp t, const TrackedObjects& tracked, const Odometry* odom, const GeoOrigin* origin,
              Roadworks* active, Roadworks* finished);
  // End of the drive: every open site, finished with close_reason "end_of_drive".
  void finish_all(Roadworks* finished);

  AggregatorStats stats() const;
  const GroupingRule& rule() const { return *rule_; }

 private:
  struct ObjectState {
    std::uint32_t key = 0;
    std::vector<std::uint32_t> ecu_ids;
    int class_id = -1;
    ObjectPoints points;
    Coverage seen = Coverage();
    Timestamp first_seen = 0;
    Timestamp last_seen = 0;
    bool confirmed = false;
    std::uint64_t site = 0;  // 0: in no site yet
    bool absorbed = false;   // belonged to a site inside another: kept for its ids only
    // Position along the drive (odometer metres) and the local driving frame at the object.
    double s = 0.0;
    Vec2 frame_origin{0, 0};
    Vec2 frame_dir{1, 0};
    bool s_alongside = false;  // s measured while the vehicle was beside the object
    // ordered_points' result, kept while the points and the frame they are ordered in stay.
    mutable Polyline ordered;
    mutable unsigned ordered_version = ~0u;
    mutable Vec2 ordered_dir{0, 0}, ordered_origin{0, 0};
    mutable Polyline ordered_settled;  // its settled points in that order ...
    mutable size_t ordered_settled_n = 0;  // ... the first this many of them
    // In the settled part of its site's hull (Site::settled_hull), with these points.
    std::uint64_t settled_site = 0;
    unsigned settled_version = 0;
    bool settled_full = false;
  };

  struct Site {
    std::uint64_t id = 0;
    std::vector<std::uint32_t> members;   // object keys in site order
    std::vector<std::uint32_t> absorbed;  // keys of objects of removed contained sites
    double created_odo = 0.0;
    double last_activity_odo = 0.0;
    bool dirty = true;
    Roadwork msg;  // cached message form (without ghosts)
    Polyline settled_hull;     // hull of the outline points of the settled members
    size_t settled_count = 0;  // members in it
  };

  std::uint32_t resolve(const TrackedObject& o, Timestamp t);
  void fuse_pieces();
  void fuse(std::uint32_t survivor, std::uint32_t other);
  std::uint32_t find_duplicate(const Polyline& contour) const;
  void place(ObjectState& st, bool alongside_only);
  void assign(std::uint32_t key);
  void merge_into(Site& target, Site& other);
  void sort_members(Site& site);
  bool sites_compatible(const Site& a, const Site& b) const;
  void merge_compatible_sites();
  void remove_contained_sites();
  void rebuild(Site& site);
  Vec2 later_point(const ObjectState& st) const;
  double extent(const ObjectState& st) const;
  const Polyline& ordered_points(const ObjectState& st) const;
  void add_ghosts(const Site& site, Roadwork* out) const;
  void finish(Site& site, const char* reason, Timestamp t, Roadworks* finished);
  void prune(Timestamp t);

  AggregatorParams params_;
  std::unique_ptr<GroupingRule> rule_;
  DrivenPath path_;
  std::map<std::uint32_t, ObjectState> objects_;
  std::map<std::uint64_t, Site> sites_;
  std::unordered_map<std::uint32_t, std::uint32_t> alias_;     // ECU id -> object key
  std::unordered_map<std::uint32_t, Timestamp> retired_;       // ECU id -> last seen
  std::uint32_t next_key_ = 1;
  std::uint64_t next_site_ = 1;
  bool has_origin_ = false;
  GeoOrigin origin_;
  Timestamp last_t_ = 0;
  bool membership_changed_ = false;
  size_t fused_ = 0;
  std::vector<std::uint32_t> pending_;
  std::vector<std::pair<std::uint32_t, const Polyline*>> observed_;  // this firing: key, contour
  std::unordered_map<std::uint32_t, std::uint32_t> fused_into_;      // this firing: key -> survivor
  std::vector<size_t> order_;
  Polyline live_points_, settling_points_;  // scratch of rebuild
  mutable Polyline rest_;                   // scratch of ordered_points
  std::vector<size_t> settling_;
  std::vector<char> full_;  // per member: all its points in the outline (else its later point)
};

}  // namespace roadwork::aggregation
