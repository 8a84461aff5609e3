// matcher.paper and matcher.hungarian: CNN boxes x contour boxes -> matched LiDAR objects.
#include <string>

#include <roadwork/plugin.h>

#include "box_matching.h"

namespace {

using roadwork::Context;
using roadwork::Contract;
using roadwork::OpenContext;
using roadwork::Status;
namespace m = roadwork::matching;

void common_contract(Contract& c, const char* default_iou_kind) {
  c.input<roadwork::Detections>("DETECTIONS").sync().describe("CNN boxes, stamped with the LiDAR time");
  c.input<roadwork::ContourBoxes>("CONTOURS").sync().describe("contour boxes, stamped with the LiDAR time");
  c.output<roadwork::Matches>("MATCHES").describe(
      "matched LiDAR objects, one packet per firing, with the DETECTIONS and CONTOURS packets attached "
      "(Matches::contour_of, detection_of)");
  c.option_double("iou_threshold", 0.5).range(0.0, 1.0).describe("a match needs IoU above this");
  c.option_string("iou_kind", default_iou_kind).one_of({"full", "width"}).describe(
      "full: box IoU (paper); width: horizontal extents only (Autoware's iou_x)");
  c.option_double("max_size_ratio", 2.0).at_least(1.0).describe(
      "panels and cones: contour box at most this times the CNN box (walls excluded); barriers exempt");
  c.option_string("size_measure", "width").one_of({"width", "area"}).describe(
      "what max_size_ratio compares: box widths (heights of contour boxes are assumed) or areas");
  c.option_double("bottom_tolerance", 0.25).range(0.0, 10.0).describe(
      "iou_kind width: the contour's ground line must lie within this share of the CNN box height of "
      "its bottom edge (rejects objects behind); 0: off");
  c.option_double("max_distance", 50.0).range(0.0, 1000.0).describe(
      "only LiDAR objects within this distance of the vehicle are matched (m)");
  c.option_doubles("max_heights", {1.8, 1.8, 2.1, 2.1}).describe(
      "barrier, cone, pass-left and pass-right panel boxes match no LiDAR object measured taller (m); "
      "objects without a measured height (ECU lists) are not checked");
}

Status read_common(const roadwork::Options& o, m::MatchParams* p) {
  p->iou_threshold = o.get_double("iou_threshold");
  p->max_size_ratio = o.get_double("max_size_ratio");
  p->max_distance = o.get_double("max_distance");
  p->bottom_tolerance = o.get_double("bottom_tolerance");
  const auto heights = o.get_doubles("max_heights");
  if (heights.size() != static_cast<size_t>(roadwork::kNumClasses))
    return Status::invalid("max_heights needs one height per class (barrier, cone, pass-left, pass-right), got " +
                           std::to_string(heights.size()));
  for (size_t i = 0; i < heights.size(); ++i) {
    if (!(heights[i] > 0))
      return Status::invalid("max_heights[" + std::to_string(i) + "] is " + std::to_string(heights[i]) +
                             ": heights must be positive (m)");
    p->max_height[i] = heights[i];
  }
  if (!m::parse_iou_kind(o.get_string("iou_kind"), &p->iou_kind))
    return Status::invalid("iou_kind must be full or width");
  if (!m::parse_size_measure(o.get_string("size_measure"), &p->size_measure))
    return Status::invalid("size_measure must be width or area");
  return Status::ok();
}

Status read_inputs(Context& ctx, const roadwork::Detections** dets, const roadwork::ContourBoxes** contours) {
  *dets = ctx.get<roadwork::Detections>("DETECTIONS");
  *contours = ctx.get<roadwork::ContourBoxes>("CONTOURS");
  if (!*dets) return Status::precondition("no DETECTIONS packet at this time", "DETECTIONS");
  if (!*contours) return Status::precondition("no CONTOUR_BOXES packet at this time", "CONTOURS");
  return Status::ok();
}

// Attaches the two packets the matches index into, so consumers need MATCHES alone.
roadwork::Matches joined(Context& ctx, roadwork::Matches m) {
  m.detections = ctx.share<roadwork::Detections>("DETECTIONS");
  m.contours = ctx.share<roadwork::ContourBoxes>("CONTOURS");
  return m;
}

class PaperMatcher : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    common_contract(c, "full");
    c.option_string("candidate_choice", "bottom_line").one_of({"bottom_line", "highest_iou"}).describe(
        "among several candidates: bottom line closest to the CNN box bottom (paper) or highest IoU");
    c.option_bool("group_barriers", true).describe(
        "barrier boxes left unmatched are matched as a group to the long contour they lie on "
        "(the ECU fuses abutting barriers; the CNN boxes each element)");
    c.option_double("group_overlap", 0.5).range(0.0, 1.0).describe(
        "share of a barrier box's width that must lie on a contour box to join its group");
    c.option_double("group_iou", 0.7).range(0.0, 1.0).describe(
        "IoU a group's union must exceed against its contour box (a wall behind a row overlaps half of it)");
  }
  Status open(OpenContext& ctx) override {
    ROADWORK_RETURN_IF_ERROR(read_common(ctx.options(), &params_));
    if (!m::parse_candidate_choice(ctx.options().get_string("candidate_choice"), &params_.choice))
      return Status::invalid("candidate_choice must be bottom_line or highest_iou");
    params_.group_barriers = ctx.options().get_bool("group_barriers");
    params_.group_overlap = ctx.options().get_double("group_overlap");
    params_.group_iou = ctx.options().get_double("group_iou");
    return Status::ok();
  }
  Status process(Context& ctx) override {
    const roadwork::Detections* dets = nullptr;
    const roadwork::ContourBoxes* contours = nullptr;
    ROADWORK_RETURN_IF_ERROR(read_inputs(ctx, &dets, &contours));
    ctx.emit("MATCHES", ctx.timestamp(), joined(ctx, m::match_paper(*dets, *contours, params_)));
    return Status::ok();
  }

 private:
  m::MatchParams params_;
};

class HungarianMatcher : public roadwork::Node {
 public:
  static void contract(Contract& c) { common_contract(c, "width"); }
  Status open(OpenContext& ctx) override { return read_common(ctx.options(), &params_); }
  Status process(Context& ctx) override {
    const roadwork::Detections* dets = nullptr;
    const roadwork::ContourBoxes* contours = nullptr;
    ROADWORK_RETURN_IF_ERROR(read_inputs(ctx, &dets, &contours));
    ctx.emit("MATCHES", ctx.timestamp(), joined(ctx, m::match_hungarian(*dets, *contours, params_)));
    return Status::ok();
  }

 private:
  m::MatchParams params_;
};

}  // namespace

ROADWORK_PLUGIN("roadwork_matchers", "1.0.0",
                roadwork::node_type<PaperMatcher>(
                    "matcher.paper", roadwork::kind::kMatcher,
                    "Paper's matcher: IoU > 0.5, bottom-line tie-break, 2x size rule, 50 m range"),
                roadwork::node_type<HungarianMatcher>(
                    "matcher.hungarian", roadwork::kind::kMatcher,
                    "One-to-one Hungarian assignment on width-only IoU, for comparison"))
