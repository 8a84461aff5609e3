// aggregator.curve_aware: the paper's aggregation with a grouping rule that follows the road's
// curvature (ego trail and yaw rate) and the panels' pass direction, so panels on opposite sides
// of a bend are not merged.
#include <roadwork/plugin.h>

#include "aggregator_node.h"

namespace {

namespace agg = roadwork::aggregation;

struct CurveAwareRule {
  static void options(roadwork::Contract& c) {
    c.option_double("curvature_time_constant_s", 0.5).range(0.0, 60.0).describe(
        "low-pass time constant of the road curvature estimate yaw_rate / speed (s)");
    c.option_double("curvature_min_speed", 1.0).range(0.0, 100.0).describe(
        "below this speed (m/s) the curvature estimate is held");
    c.option_double("max_curvature", 0.1).range(0.0, 10.0).describe("curvature estimate clamp (1/m)");
    c.option_bool("panel_direction", true).describe(
        "never group a pass-left with a pass-right panel directly (opposite sides of the traffic)");
  }
  static std::unique_ptr<agg::GroupingRule> make(const roadwork::Options& o, const agg::GapParams& gaps) {
    agg::CurveParams c;
    c.curvature_time_constant_s = o.get_double("curvature_time_constant_s");
    c.min_speed = o.get_double("curvature_min_speed");
    c.max_curvature = o.get_double("max_curvature");
    c.panel_direction = o.get_bool("panel_direction");
    return agg::make_curve_aware_rule(gaps, c);
  }
};

using CurveAwareAggregator = agg::AggregatorNode<CurveAwareRule>;

}  // namespace

ROADWORK_PLUGIN("roadwork_aggregator_curve_aware", "1.0.0",
                roadwork::node_type<CurveAwareAggregator>(
                    "aggregator.curve_aware", roadwork::kind::kAggregator,
                    "Roadwork aggregation that follows road curvature and panel direction"))
