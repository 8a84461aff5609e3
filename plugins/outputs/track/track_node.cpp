// output.track: the vehicle's path as GeoJSON with UTC times (track.geojson), for the map service.
#include <memory>

#include <roadwork/plugin.h>

#include "track_file.h"

namespace {

using roadwork::Context;
using roadwork::Contract;
using roadwork::OpenContext;
using roadwork::Status;

class TrackOutput : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<roadwork::Odometry>("ODOM").describe("vehicle pose in the local frame");
    c.input<roadwork::GeoOrigin>("ORIGIN").sample().describe("lon/lat of the local frame");
    c.option_string("file", "track.geojson").describe("output file, relative to the run's output folder");
    c.option_double("min_spacing_m", 2.0).range(0.0, 1000.0).describe("a point is kept once the vehicle moved this far (m)");
    c.option_double("rewrite_every_s", 5.0)
        .range(0.1, 3600.0)
        .describe("sensor seconds between durable rewrites while driving");
    c.option_string("vehicle", "").describe("vehicle name (\"\" = this computer's host name); as output.geojson's");
    c.option_string("drive", "").describe("drive name (\"\" = the run's start time, UTC); as output.geojson's");
    c.option_string("drive_start_utc", "").describe("UTC of sensor time 0; as output.geojson's");
    c.queue(256, roadwork::DropPolicy::kDropOldest);
  }

  Status open(OpenContext& ctx) override {
    roadwork::outputs::DriveClock clock;
    Status st = clock.open(ctx.options().get_string("vehicle"), ctx.options().get_string("drive"),
                           ctx.options().get_string("drive_start_utc"));
    if (!st.is_ok()) return st;
    roadwork::outputs::TrackOptions o;
    o.min_spacing_m = ctx.options().get_double("min_spacing_m");
    o.rewrite_every_s = ctx.options().get_double("rewrite_every_s");
    file_ = std::make_unique<roadwork::outputs::TrackFile>(ctx.output_path(ctx.options().get_string("file")), o,
                                                           std::move(clock));
    return file_->open();
  }

  Status process(Context& ctx) override {
    const auto* odom = ctx.get<roadwork::Odometry>("ODOM");
    const auto* origin = ctx.get<roadwork::GeoOrigin>("ORIGIN");
    if (!odom) return Status::precondition("no ODOMETRY packet", "ODOM");
    if (!origin) return Status::ok();  // no geo origin yet: nothing to place the pose with
    return file_->add(ctx.timestamp(), odom->pose.position(), *origin);
  }

  Status close(Context& ctx) override { return file_ ? file_->close() : Status::ok(); }

 private:
  std::unique_ptr<roadwork::outputs::TrackFile> file_;
};

}  // namespace

ROADWORK_PLUGIN("roadwork_output_track", "1.0.0",
                roadwork::node_type<TrackOutput>("output.track", roadwork::kind::kOutput,
                                                 "The vehicle's path as GeoJSON with UTC times, for the map service"))
