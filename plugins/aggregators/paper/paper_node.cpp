// aggregator.paper: roadwork aggregation with the paper's grouping rule (gaps measured along and
// across the vehicle's current heading).
#include <roadwork/plugin.h>

#include "aggregator_node.h"

namespace {

namespace agg = roadwork::aggregation;

struct PaperRule {
  static void options(roadwork::Contract&) {}
  static std::unique_ptr<agg::GroupingRule> make(const roadwork::Options&, const agg::GapParams& gaps) {
    return agg::make_paper_rule(gaps);
  }
};

using PaperAggregator = agg::AggregatorNode<PaperRule>;

}  // namespace

ROADWORK_PLUGIN("roadwork_aggregator_paper", "1.0.0",
                roadwork::node_type<PaperAggregator>(
                    "aggregator.paper", roadwork::kind::kAggregator,
                    "Groups tracked objects into roadworks with the paper's rules; finishes them after 50 m"))
