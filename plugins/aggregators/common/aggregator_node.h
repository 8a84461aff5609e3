// The node around RoadworkAggregator, shared by aggregator.paper and aggregator.curve_aware.
// `Rule` provides: static void options(Contract&) (its extra options) and
// static std::unique_ptr<GroupingRule> make(const Options&, const GapParams&).
#pragma once

#include <memory>

#include <roadwork/node.h>

#include "roadwork_aggregator.h"

namespace roadwork::aggregation {

void aggregator_contract(Contract& c);
Status read_aggregator_params(const Options& o, AggregatorParams* p);

template <class Rule>
class AggregatorNode : public Node {
 public:
  static void contract(Contract& c) {
    aggregator_contract(c);
    Rule::options(c);
  }

  Status open(OpenContext& ctx) override {
    AggregatorParams p;
    ROADWORK_RETURN_IF_ERROR(read_aggregator_params(ctx.options(), &p));
    engine_ = std::make_unique<RoadworkAggregator>(p, Rule::make(ctx.options(), p.gaps));
    return Status::ok();
  }

  Status process(Context& ctx) override {
    const auto* tracked = ctx.get<TrackedObjects>("TRACKED");
    if (!tracked) return Status::precondition("no TRACKED_OBJECTS packet at this time", "TRACKED");
    Roadworks active, finished;
    engine_->update(ctx.timestamp(), *tracked, ctx.get<Odometry>("ODOM"), ctx.get<GeoOrigin>("ORIGIN"),
                    &active, &finished);
    last_t_ = ctx.timestamp();
    ctx.emit("ACTIVE", last_t_, std::move(active));
    if (!finished.sites.empty()) ctx.emit("FINISHED", last_t_, std::move(finished));
    return Status::ok();
  }

  // End of the drive or a stop request: nothing open may be lost.
  Status close(Context& ctx) override {
    if (!engine_) return Status::ok();
    Roadworks finished;
    engine_->finish_all(&finished);
    if (!finished.sites.empty()) ctx.emit("FINISHED", last_t_, std::move(finished));
    return Status::ok();
  }

 private:
  std::unique_ptr<RoadworkAggregator> engine_;
  Timestamp last_t_ = 0;
};

}  // namespace roadwork::aggregation
