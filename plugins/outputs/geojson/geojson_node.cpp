// output.geojson: every finished roadwork lands in the GeoJSON file as soon as it arrives.
#include <memory>

#include <roadwork/plugin.h>

#include "finished_roadworks_file.h"

namespace {

using roadwork::Context;
using roadwork::Contract;
using roadwork::OpenContext;
using roadwork::Status;

class GeoJsonOutput : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<roadwork::Roadworks>("FINISHED").describe("finished roadworks (each written once it arrives)");
    c.option_string("file", "roadworks.geojson").describe("output file, relative to the run's output folder");
    c.option_bool("allow_local", false)
        .describe("write roadworks without a geo origin in local metres (not RFC 7946) instead of failing");
    c.option_double("degenerate_buffer_m", 0.05)
        .range(0.001, 1.0)
        .describe("half-width of the polygon around an outline with < 3 distinct points (m)");
    c.option_string("vehicle", "")
        .describe("vehicle name written into the file, for the map service (\"\" = this computer's host name)");
    c.option_string("drive", "").describe("drive name (\"\" = the run's start time, UTC)");
    c.option_string("drive_start_utc", "")
        .describe("UTC of sensor time 0, e.g. 2026-05-04T08:00:00Z (\"\": sensor time if it counts from the "
                  "epoch, else the run's start)");
    // A finished site must never be dropped by a full queue.
    c.queue(64, roadwork::DropPolicy::kBlock);
  }

  Status open(OpenContext& ctx) override {
    roadwork::outputs::GeoJsonOptions o;
    o.allow_local = ctx.options().get_bool("allow_local");
    o.degenerate_buffer_m = ctx.options().get_double("degenerate_buffer_m");
    roadwork::outputs::DriveClock clock;
    Status st = clock.open(ctx.options().get_string("vehicle"), ctx.options().get_string("drive"),
                           ctx.options().get_string("drive_start_utc"));
    if (!st.is_ok()) return st;
    file_ = std::make_unique<roadwork::outputs::FinishedRoadworksFile>(
        ctx.output_path(ctx.options().get_string("file")), o, std::move(clock));
    return file_->open();
  }

  Status process(Context& ctx) override {
    const auto* finished = ctx.get<roadwork::Roadworks>("FINISHED");
    if (!finished) return Status::precondition("no ROADWORKS packet", "FINISHED");
    for (const auto& rw : finished->sites) {
      Status st = file_->add(rw);
      if (!st.is_ok()) return st.with_port("FINISHED");
      ctx.log(roadwork::LogLevel::kDebug,
              "roadwork #" + std::to_string(rw.id) + " written to " + file_->path());
    }
    return Status::ok();
  }

 private:
  std::unique_ptr<roadwork::outputs::FinishedRoadworksFile> file_;
};

}  // namespace

ROADWORK_PLUGIN("roadwork_output_geojson", "1.0.0",
                roadwork::node_type<GeoJsonOutput>("output.geojson", roadwork::kind::kOutput,
                                                   "Finished roadworks as GeoJSON (lon/lat + UTM), written durably"))
