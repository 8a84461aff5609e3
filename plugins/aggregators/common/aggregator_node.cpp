#include "aggregator_node.h"

namespace roadwork::aggregation {

void aggregator_contract(Contract& c) {
  c.input<TrackedObjects>("TRACKED").sync().describe("tracked objects of this frame (confirmed ones are grouped)");
  c.input<Odometry>("ODOM").sample().optional_port().describe("speed and yaw rate (curvature, T(v) speed)");
  c.input<GeoOrigin>("ORIGIN").sample().optional_port().describe(
      "WGS84 origin of the local frame, copied into the roadworks for UTM output");
  c.output<Roadworks>("ACTIVE").describe("the sites being built, every firing, ghost objects flagged");
  c.output<Roadworks>("FINISHED").describe(
      "sites as they finish (50 m without objects) and every open site at the end of the drive");

  c.option_double("gap_panel_panel", 12.0).range(0.0, 200.0).describe(
      "longitudinal gap allowed between two vertical panels of one site (m)");
  c.option_double("gap_barrier_barrier", 2.0).range(0.0, 200.0).describe(
      "longitudinal gap allowed between two barriers of one site (m)");
  c.option_double("gap_barrier_other", 6.0).range(0.0, 200.0).describe(
      "longitudinal gap allowed between a barrier and any other object (m)");
  c.option_double("gap_other", 12.0).range(0.0, 200.0).describe(
      "longitudinal gap for pairs the paper does not name: cone-cone, cone-panel (m)");
  c.option_double("lateral_gap", 1.5).range(0.0, 50.0).describe("lateral gap allowed between objects of one site (m)");
  c.option_double("finish_distance", 50.0).range(0.0, 10000.0).describe(
      "a site is finished after this distance driven without detecting one of its objects (m)");
  c.option_string("later_points", "full").one_of({"last", "full", "extended"}).describe(
      "outline points of objects after the first: full (every averaged point), last (the paper's "
      "rule), or extended (last point, but every point of objects longer than extended_length)");
  c.option_double("extended_length", 3.0).range(0.0, 1000.0).describe(
      "objects longer than this (m) count as extended for later_points");
  c.option_double("point_merge_radius", 0.35).range(0.01, 5.0).describe(
      "an observed contour point this close to an object's averaged point refines it (m)");
  c.option_int("point_mean_window", 64).range(1, 100000).describe(
      "observations an averaged point of an extended object is a running mean over at most");
  c.option_double("compact_extent", 1.0).range(0.0, 100.0).describe(
      "objects no larger than this (m: boards, cones) are averaged point by point over recent frames");
  c.option_int("compact_window", 32).range(1, 10000).describe("recent frames a compact object is averaged over");
  c.option_int("min_point_support", 3).range(1, 1000).describe(
      "frames an averaged point must be seen in to count (rejects spurious returns) ...");
  c.option_double("min_point_share", 0.03).range(0.0, 1.0).describe(
      "... and at least this share of the frames of the object's best-seen point");
  c.option_int("max_points_per_object", 256).range(2, 100000).describe(
      "averaged points per object still matched against new frames (neighbours merge beyond it)");
  c.option_int("point_settle_frames", 32).range(1, 100000).describe(
      "frames without a match after which an extended object's averaged point is settled: kept, no "
      "longer matched (the part of a long row the car has passed)");
  c.option_double("duplicate_radius", 0.3).range(0.0, 10.0).describe(
      "a new ECU id whose points lie within this of a known object's points ... (m)");
  c.option_double("duplicate_overlap", 0.5).range(0.0, 1.0).describe(
      "... in more than this share is that object again, not a new one");
  c.option_bool("fuse_pieces", true).describe(
      "fuse the pieces the ECU reports one long object in (ids that come and go at speed): an object "
      "whose contour lies on the cells another of its class was seen on is that object; false: one "
      "object per ECU id, as in the paper");
  c.option_double("fuse_radius", 0.3).range(0.01, 5.0).describe(
      "a piece's contour lies on another object's cells when within this of them (m) ...");
  c.option_double("fuse_overlap", 0.5).range(0.0, 1.0).describe("... for more than this share of it");
  c.option_double("coverage_cell", 0.25).range(0.05, 5.0).describe(
      "grid size of the cells an object's contours were seen on (m)");
  c.option_double("ghost_max_distance", 12.0).range(0.0, 1000.0).describe(
      "ghost objects continue a site at most this far beyond its last object (m)");
  c.option_double("view_half_angle_deg", 30.0).range(1.0, 89.0).describe(
      "camera half field of view used to tell when a site's last object has left the view (deg)");
  c.option_bool("remove_contained", true).describe("remove sites lying inside a larger site's hull ...");
  c.option_double("contain_distance", 5.0).range(0.0, 1000.0).describe(
      "... and within this distance of its outline points (m; a bend's hull spans the road)");
  c.option_double("retire_after_s", 5.0).range(0.0, 3600.0).describe(
      "ECU ids of finished sites are ignored until they have been gone this long (s)");
  c.option_double("forget_after_s", 2.0).range(0.0, 3600.0).describe(
      "objects in no site that have not been seen this long are forgotten (s)");
  c.option_double("trail_margin", 60.0).range(0.0, 10000.0).describe(
      "ego trail kept before the oldest open site, for its driving frame (m)");
  c.queue(16, DropPolicy::kBlock);
}

Status read_aggregator_params(const Options& o, AggregatorParams* p) {
  p->gaps.panel_panel = o.get_double("gap_panel_panel");
  p->gaps.barrier_barrier = o.get_double("gap_barrier_barrier");
  p->gaps.barrier_other = o.get_double("gap_barrier_other");
  p->gaps.other = o.get_double("gap_other");
  p->gaps.lateral = o.get_double("lateral_gap");
  p->finish_distance = o.get_double("finish_distance");
  const std::string later = o.get_string("later_points");
  if (later == "last") p->later_points = LaterPoints::kLast;
  else if (later == "full") p->later_points = LaterPoints::kFull;
  else if (later == "extended") p->later_points = LaterPoints::kExtended;
  else return Status::invalid("later_points must be last, full or extended");
  p->extended_length = o.get_double("extended_length");
  p->points.merge_radius = o.get_double("point_merge_radius");
  p->points.max_weight = static_cast<int>(o.get_int("point_mean_window"));
  p->points.compact_extent = o.get_double("compact_extent");
  p->points.window = static_cast<int>(o.get_int("compact_window"));
  p->points.min_support = static_cast<int>(o.get_int("min_point_support"));
  p->points.min_support_share = o.get_double("min_point_share");
  p->points.max_points = static_cast<int>(o.get_int("max_points_per_object"));
  p->points.settle_frames = static_cast<int>(o.get_int("point_settle_frames"));
  p->duplicate_radius = o.get_double("duplicate_radius");
  p->duplicate_overlap = o.get_double("duplicate_overlap");
  p->fuse_pieces = o.get_bool("fuse_pieces");
  p->fuse_radius = o.get_double("fuse_radius");
  p->fuse_overlap = o.get_double("fuse_overlap");
  p->coverage_cell = o.get_double("coverage_cell");
  p->ghost_max_distance = o.get_double("ghost_max_distance");
  p->view_half_angle_deg = o.get_double("view_half_angle_deg");
  p->remove_contained = o.get_bool("remove_contained");
  p->contain_distance = o.get_double("contain_distance");
  p->retire_after_s = o.get_double("retire_after_s");
  p->forget_after_s = o.get_double("forget_after_s");
  p->trail_margin = o.get_double("trail_margin");
  return Status::ok();
}

}  // namespace roadwork::aggregation
