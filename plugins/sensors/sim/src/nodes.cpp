#include "roadwork_sim/nodes.h"

#include <opencv2/imgcodecs.hpp>

#include <roadwork/geo.h>

#include <cmath>
#include <filesystem>

#include "roadwork_sim/random.h"
#include "roadwork_sim/topdown.h"
#include "roadwork_sim/truth.h"

namespace roadwork::sim {

void SimSource::common_contract(Contract& c) {
  c.source();
  c.option_path("scenario").mandatory().existing().describe("scenario file (docs/simulator.md)");
  c.option_double("speed_kmh", 0.0).range(0.0, 250.0).describe("constant ego speed in km/h; 0 = the scenario's speed profile");
  c.option_int("seed", -1).at_least(-1).describe("random seed; -1 = the scenario's seed");
}

Status SimSource::load(OpenContext& ctx, double noise_m) {
  const Options& o = ctx.options();
  BuildOptions bo;
  bo.seed = o.get_int("seed");
  bo.speed_kmh = o.get_double("speed_kmh");
  bo.noise_m = noise_m;
  const std::string file = o.get_path("scenario");
  Diagnostics diag(file);
  world_ = load_world(file, bo, diag);
  if (!world_) return Status::invalid("scenario '" + file + "' is invalid:\n" + diag.to_string());
  trajectory_ = std::make_unique<Trajectory>(world_->route);
  return Status::ok();
}

// ---------------------------------------------------------------- camera
void CameraNode::contract(Contract& c) {
  common_contract(c);
  c.output<Image>("IMAGE").describe("rendered frames, bgr8 at the rig's size (1820x940)");
  c.output<CameraInfo>("INFO").describe("intrinsics, distortion and mount; same timestamp as each frame");
  c.output<TruthBoxes>("TRUTH").describe("every scenario object in view: true box, distance, visible share, class (-1: distractor)");
  c.option_bool("render", true).describe("render images; false (or IMAGE unconnected) emits INFO and TRUTH only");
  c.option_bool("distortion", true).describe("apply the rig's lens distortion (false: ideal pinhole)");
  c.option_double("truth_range_m", 120.0).range(1.0, 1000.0).describe("objects farther than this are left out of TRUTH");
  c.queue(4, DropPolicy::kDropOldest);
}

Status CameraNode::open(OpenContext& ctx) {
  ROADWORK_RETURN_IF_ERROR(load(ctx));
  RenderOptions ro;
  ro.distortion = ctx.options().get_bool("distortion");
  ro.truth_range_m = ctx.options().get_double("truth_range_m");
  render_ = ctx.options().get_bool("render") && ctx.connected("IMAGE");
  truth_ = ctx.connected("TRUTH");
  renderer_ = std::make_unique<Renderer>(*world_, ro);
  fps_ = world_->rig.camera.fps;
  return Status::ok();
}

Status CameraNode::process(Context& ctx) {
  const double t = frame_ / fps_;
  if (t > trajectory_->duration() + 1e-9) {
    ctx.finish();
    return Status::ok();
  }
  const Timestamp stamp = from_seconds(t);
  const EgoState st = trajectory_->at(t);
  const CameraInfo& info = renderer_->info();
  TruthBoxes truth;
  Image image;
  cv::Mat view;
  if (render_) {
    image.width = info.width;
    image.height = info.height;
    image.encoding = "bgr8";
    image.step = info.width * 3;
    image.sequence = frame_;
    image.data.resize(static_cast<size_t>(image.step) * static_cast<size_t>(image.height));
    view = cv::Mat(image.height, image.width, CV_8UC3, image.data.data(), static_cast<size_t>(image.step));
  }
  renderer_->render(st.pose, t, frame_, render_ ? &view : nullptr, truth_ ? &truth : nullptr);
  if (render_) ctx.emit("IMAGE", stamp, std::move(image));
  ctx.emit("INFO", stamp, info);
  if (truth_) ctx.emit("TRUTH", stamp, std::move(truth));
  ++frame_;
  return Status::ok();
}

// ---------------------------------------------------------------- LUX ECU
void LuxEcuNode::contract(Contract& c) {
  common_contract(c);
  c.output<LidarObjects>("OBJECTS").describe("fused, tracked LUX-ECU objects with ordered contours, vehicle frame");
  c.option_double("noise_m", -1.0).range(-1.0, 2.0).describe("contour point noise SD per axis (m); -1 = the scenario's (0.10)");
  c.option_int("min_points", -1).range(-1, 1000).describe("echoes an object needs to be reported; -1 = the scenario's (2)");
  c.option_double("small_object_range_m", -1.0).range(-1.0, 500.0)
      .describe("small low objects (cones) are dropped beyond this range; -1 = the scenario's (20 m)");
  c.queue(16, DropPolicy::kDropOldest);
}

Status LuxEcuNode::open(OpenContext& ctx) {
  ROADWORK_RETURN_IF_ERROR(load(ctx, ctx.options().get_double("noise_m")));
  EcuParams p = world_->rig.ecu;
  if (ctx.options().get_int("min_points") >= 0) p.min_points = static_cast<int>(ctx.options().get_int("min_points"));
  if (ctx.options().get_double("small_object_range_m") >= 0) p.small_object_range_m = ctx.options().get_double("small_object_range_m");
  ecu_ = std::make_unique<LuxEcu>(*world_, p, world_->seed);
  rate_ = p.rate_hz;
  return Status::ok();
}

Status LuxEcuNode::process(Context& ctx) {
  const double t = scan_ / rate_;
  if (t > trajectory_->duration() + 1e-9) {
    ctx.finish();
    return Status::ok();
  }
  LidarObjects objects = ecu_->scan(scan_, trajectory_->at(t).pose);
  ctx.emit("OBJECTS", from_seconds(t), std::move(objects));
  ++scan_;
  return Status::ok();
}

// ---------------------------------------------------------------- spinning LiDAR
void SpinningLidarNode::contract(Contract& c) {
  common_contract(c);
  c.output<PointCloud>("CLOUD").describe("one 360-degree revolution per packet, vehicle frame, stamped at its start");
  c.option_string("preset", "128").one_of({"64", "128"}).describe(
      "beam layout: 64 beams -24.8..+2 deg, or 128 beams -25..+15 deg with 0.1 deg around the horizon");
  c.option_double("azimuth_step_deg", 0.0).range(0.0, 10.0).describe("horizontal step; 0 = the preset's (0.2)");
  c.option_double("range_m", 0.0).range(0.0, 1000.0).describe("slant range limit; 0 = the preset's (120 / 245 m)");
  c.option_double("range_noise_m", 0.03).range(0.0, 2.0).describe("range noise SD along the beam (m)");
  c.option_double("rate_hz", 10.0).range(0.1, 100.0).describe("revolutions per second");
  c.option_doubles("mount_position", {1.2, 0.0, 1.9}).describe("sensor position in the vehicle frame: x, y, z (m)");
  c.option_double("mount_yaw_deg", 0.0).range(-180.0, 180.0).describe("azimuth 0 relative to vehicle forward");
  c.queue(4, DropPolicy::kDropOldest);
}

Status SpinningLidarNode::open(OpenContext& ctx) {
  ROADWORK_RETURN_IF_ERROR(load(ctx));
  const Options& o = ctx.options();
  SpinningLidarParams p;
  if (!SpinningLidarParams::preset(o.get_string("preset"), &p))
    return Status::invalid("preset must be 64 or 128, not '" + o.get_string("preset") + "'");
  if (o.get_double("azimuth_step_deg") > 0) p.azimuth_step_deg = o.get_double("azimuth_step_deg");
  if (o.get_double("range_m") > 0) p.range_m = o.get_double("range_m");
  p.range_noise_m = o.get_double("range_noise_m");
  p.rate_hz = o.get_double("rate_hz");
  const auto mount = o.get_doubles("mount_position");
  if (mount.size() != 3)
    return Status::invalid("mount_position needs x, y, z (3 numbers), got " + std::to_string(mount.size()));
  if (mount[2] <= 0.0) return Status::invalid("mount_position z must be above the ground (> 0 m)");
  p.position = Vec3(mount[0], mount[1], mount[2]);
  p.yaw_deg = o.get_double("mount_yaw_deg");
  rate_ = p.rate_hz;
  lidar_ = std::make_unique<SpinningLidar>(*world_, p, world_->seed);
  return Status::ok();
}

Status SpinningLidarNode::process(Context& ctx) {
  const double t = scan_ / rate_;
  if (t > trajectory_->duration() + 1e-9) {
    ctx.finish();
    return Status::ok();
  }
  ctx.emit("CLOUD", from_seconds(t), lidar_->scan(scan_, trajectory_->at(t).pose));
  ++scan_;
  return Status::ok();
}

// ---------------------------------------------------------------- odometry
void OdometryNode::contract(Contract& c) {
  common_contract(c);
  c.output<Odometry>("ODOM").describe("vehicle pose in the local frame, speed, yaw rate");
  c.output<GeoOrigin>("ORIGIN").describe("latitude/longitude of the local frame origin, once at t = 0");
  c.option_double("rate_hz", 0.0).range(0.0, 1000.0).describe("odometry rate; 0 = the rig's (50 Hz)");
  c.queue(64, DropPolicy::kBlock);
}

Status OdometryNode::open(OpenContext& ctx) {
  ROADWORK_RETURN_IF_ERROR(load(ctx));
  rate_ = ctx.options().get_double("rate_hz") > 0 ? ctx.options().get_double("rate_hz") : world_->rig.odometry_rate_hz;
  return Status::ok();
}

Status OdometryNode::process(Context& ctx) {
  const double t = sample_ / rate_;
  if (t > trajectory_->duration() + 1e-9) {
    ctx.finish();
    return Status::ok();
  }
  const EgoState st = trajectory_->at(t);
  if (sample_ == 0) ctx.emit("ORIGIN", Timestamp{0}, world_->origin);
  Odometry odom;
  odom.pose = st.pose;
  odom.speed = st.speed;
  odom.yaw_rate = st.yaw_rate;
  ctx.emit("ODOM", from_seconds(t), odom);
  ++sample_;
  return Status::ok();
}

// ---------------------------------------------------------------- GNSS
void GnssNode::contract(Contract& c) {
  common_contract(c);
  c.output<GnssFix>("FIX").describe("WGS84 fixes of the vehicle origin with noise");
  c.option_double("rate_hz", 0.0).range(0.0, 100.0).describe("fix rate; 0 = the rig's (10 Hz)");
  c.option_double("noise_m", -1.0).range(-1.0, 100.0).describe("horizontal noise SD per axis (m); -1 = the rig's (0.3 m)");
}

Status GnssNode::open(OpenContext& ctx) {
  ROADWORK_RETURN_IF_ERROR(load(ctx));
  rate_ = ctx.options().get_double("rate_hz") > 0 ? ctx.options().get_double("rate_hz") : world_->rig.gnss_rate_hz;
  noise_ = ctx.options().get_double("noise_m") >= 0 ? ctx.options().get_double("noise_m") : world_->rig.gnss_noise_m;
  return Status::ok();
}

Status GnssNode::process(Context& ctx) {
  const double t = sample_ / rate_;
  if (t > trajectory_->duration() + 1e-9) {
    ctx.finish();
    return Status::ok();
  }
  const EgoState st = trajectory_->at(t);
  Rng rng(world_->seed, Stream::kGnss, sample_);
  const Vec2 p = st.pose.position() + Vec2(rng.normal(0, noise_), rng.normal(0, noise_));
  const geo::LocalFrame frame(world_->origin);
  const auto ll = frame.to_lonlat(p);
  GnssFix fix;
  fix.latitude = ll.lat;
  fix.longitude = ll.lon;
  fix.altitude = world_->origin.altitude;
  fix.horizontal_sigma = noise_;
  ctx.emit("FIX", from_seconds(t), fix);
  ++sample_;
  return Status::ok();
}

// ---------------------------------------------------------------- ground truth
void GroundTruthNode::contract(Contract& c) {
  common_contract(c);
  c.option_string("file", "truth.geojson").describe("ground-truth GeoJSON, relative to the run's output folder");
  c.option_string("topdown_png", "").describe("also write a top-down picture of the scenario under this name; \"\" = none");
}

Status GroundTruthNode::open(OpenContext& ctx) {
  ROADWORK_RETURN_IF_ERROR(load(ctx));
  const GroundTruth gt = compute_ground_truth(*world_);
  const std::string path = ctx.output_path(ctx.options().get_string("file"));
  std::string error;
  if (!write_truth_geojson(*world_, gt, path, &error)) return Status::not_found(error);
  const std::string png = ctx.options().get_string("topdown_png");
  if (!png.empty()) {
    const std::string out = ctx.output_path(png);
    const std::string tmp = out + ".tmp.png";
    if (!cv::imwrite(tmp, render_topdown(*world_, &gt))) return Status::not_found("cannot write " + tmp);
    std::error_code ec;
    std::filesystem::rename(tmp, out, ec);
    if (ec) return Status::not_found("cannot rename " + tmp + " to " + out + ": " + ec.message());
  }
  return Status::ok();
}

Status GroundTruthNode::process(Context& ctx) {
  ctx.finish();
  return Status::ok();
}

}  // namespace roadwork::sim
