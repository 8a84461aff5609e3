// output.map: each finished roadwork of this vehicle goes into the fleet map as it arrives (one
// transaction each, so a crash loses none that was reported); at the end of the drive its track
// marks the sites it passed without seeing them as gone. One node per vehicle: a fleet graph
// subscribes to each vehicle's finished roadworks (dds.finished_roadworks_in) and gives each
// stream its own output.map, all on the same store.
#include <memory>
#include <string>

#include <roadwork/geo.h>
#include <roadwork/plugin.h>
#include <roadwork_map/merge.h>
#include <roadwork_map/store.h>

#include "map_reports.h"

namespace {

using roadwork::Context;
using roadwork::Contract;
using roadwork::OpenContext;
using roadwork::Status;
namespace rmap = roadwork::map;

class MapOutput : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<roadwork::Roadworks>("FINISHED").trigger().describe("finished roadworks of one vehicle");
    c.input<roadwork::Odometry>("ODOM").trigger().optional_port().describe("the vehicle's poses: its track, for gone sites");
    c.input<roadwork::GeoOrigin>("ORIGIN").sample().optional_port().describe("lon/lat of the local frame of ODOM");
    c.option_string("store", "map.gpkg")
        .describe("map store: a GeoPackage (relative to the output folder) or postgresql://... / postgres:KEY=VALUE ...");
    c.option_string("vehicle", "").describe("vehicle name (\"\" = this computer's host name)");
    c.option_string("drive", "").describe("drive name (\"\" = the run's start time, UTC)");
    c.option_string("drive_start_utc", "").describe("UTC of sensor time 0 (as output.geojson's)");
    c.option_double("match_buffer_m", 1.0).range(0.0, 50.0).describe("outlines grown by this before overlap (m)");
    c.option_double("pass_range_m", 30.0).range(1.0, 500.0).describe("a site is passed when all of it came this near (m)");
    c.option_double("track_spacing_m", 2.0).range(0.1, 100.0).describe("track points kept this far apart (m)");
    c.queue(64, roadwork::DropPolicy::kBlock);
  }

  Status open(OpenContext& ctx) override {
    Status st = clock_.open(ctx.options().get_string("vehicle"), ctx.options().get_string("drive"),
                            ctx.options().get_string("drive_start_utc"));
    if (!st.is_ok()) return st;
    merge_.match_buffer_m = ctx.options().get_double("match_buffer_m");
    merge_.pass_range_m = ctx.options().get_double("pass_range_m");
    spacing_m_ = ctx.options().get_double("track_spacing_m");
    std::string location = ctx.options().get_string("store");
    if (!rmap::is_database_location(location)) location = ctx.output_path(location);
    try {
      store_ = rmap::open_store(location, true);
    } catch (const rmap::MapError& e) {
      return Status::invalid(e.what());
    }
    track_.vehicle = clock_.vehicle();
    track_.drive = clock_.drive();
    return Status::ok();
  }

  Status process(Context& ctx) override {
    if (ctx.fired("ODOM")) {
      const auto* odom = ctx.get<roadwork::Odometry>("ODOM");
      const auto* origin = ctx.get<roadwork::GeoOrigin>("ORIGIN");
      if (odom && origin) add_pose(ctx.timestamp(), odom->pose.position(), *origin);
    }
    if (!ctx.fired("FINISHED")) return Status::ok();
    const auto* finished = ctx.get<roadwork::Roadworks>("FINISHED");
    if (!finished) return Status::precondition("no ROADWORKS packet", "FINISHED");
    // One vehicle's bad report, or a store that fails once, must not stop a fleet service:
    // it is logged with the vehicle and roadwork, counted, and the service goes on.
    for (const auto& rw : finished->sites) {
      const std::string who = clock_.vehicle() + " roadwork #" + std::to_string(rw.id);
      if (!rw.has_origin) {
        refuse(ctx, who + " has no geo origin (wire GEO_ORIGIN into the aggregator)");
        continue;
      }
      rmap::DriveReport d;
      d.reports.push_back(roadwork::outputs::map_report(rw, clock_, kDegenerateBufferM));
      d.vehicle = d.reports[0].vehicle;
      d.drive = d.reports[0].drive;  // after the report: its time may name the drive
      try {
        const auto s = rmap::ingest_drive(*store_, d, merge_);
        const char* what = s.duplicates ? "already in the map"
                           : s.new_sites ? "new site"
                           : s.changed   ? "changed"
                           : s.confirmed ? "confirmed"
                                         : "observed";
        ctx.log(roadwork::LogLevel::kInfo,
                who + ": " + what + (s.duplicates ? "" : " (site " + std::to_string(s.site_ids[0]) + ")") + " in " +
                    store_->describe());
      } catch (const rmap::MapError& e) {
        refuse(ctx, who + " not stored: " + e.what());
      }
    }
    return Status::ok();
  }

  Status close(Context& ctx) override {
    if (!store_) return Status::ok();
    if (track_.points.size() < 2) {
      track_.points.clear();
      track_.times.clear();
    }
    if (track_.points.empty()) {
      ctx.log(roadwork::LogLevel::kWarning, clock_.vehicle() + ": no track (no odometry with a geo origin): gone sites not checked");
      return lost_reports();
    }
    rmap::DriveReport d;
    d.vehicle = clock_.vehicle();
    d.drive = clock_.drive();
    track_.vehicle = d.vehicle;
    track_.drive = d.drive;
    d.track = track_;
    try {
      const auto s = rmap::ingest_drive(*store_, d, merge_);
      ctx.log(roadwork::LogLevel::kInfo, "track of " + std::to_string(track_.points.size()) + " points stored; " +
                                             std::to_string(s.gone) + " sites passed and not seen: gone");
    } catch (const rmap::MapError& e) {
      return Status::internal(clock_.vehicle() + "'s track not stored: " + e.what());
    }
    return lost_reports();
  }

 private:
  static constexpr double kDegenerateBufferM = 0.05;  // as output.geojson's default

  // The run's outcome for the reports refuse() counted: ok when none was lost.
  Status lost_reports() const {
    if (refused_ == 0) return Status::ok();
    return Status::internal(clock_.vehicle() + ": " + std::to_string(refused_) +
                            " finished roadworks could not be stored (see the errors above)");
  }

  void refuse(Context& ctx, const std::string& why) {
    ++refused_;
    ctx.log(roadwork::LogLevel::kError, why);
  }

  void add_pose(roadwork::Timestamp t, const roadwork::Vec2& p, const roadwork::GeoOrigin& origin) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return;
    if (!last_ || (p - *last_).norm() >= spacing_m_) {
      // One local frame per origin, not one per pose (odometry comes at 50 Hz).
      if (!frame_ || frame_->origin().latitude != origin.latitude || frame_->origin().longitude != origin.longitude)
        frame_.emplace(origin);
      track_.points.push_back(frame_->to_lonlat(p));
      track_.times.push_back(clock_.utc_micros(t));
      last_ = p;
    }
  }

  roadwork::outputs::DriveClock clock_;
  rmap::MergeOptions merge_;
  std::unique_ptr<rmap::Store> store_;
  rmap::Track track_;
  std::optional<roadwork::Vec2> last_;
  std::optional<roadwork::geo::LocalFrame> frame_;
  double spacing_m_ = 2.0;
  int refused_ = 0;
};

}  // namespace

ROADWORK_PLUGIN("roadwork_output_map", "1.0.0",
                roadwork::node_type<MapOutput>("output.map", roadwork::kind::kOutput,
                                               "Finished roadworks of one vehicle into the fleet map store, with its track"))
