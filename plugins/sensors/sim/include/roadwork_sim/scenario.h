// Scenario files as parsed: roads, sites, distractors, route, lighting and the sensor rig, each
// item remembering the line it came from. World building (world.h) turns this into geometry and
// reports the problems only geometry can reveal (objects off the road, overlaps, a blocked route).
// The file format is documented in docs/simulator.md.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <roadwork/messages.h>

#include "roadwork_sim/diagnostics.h"

namespace roadwork::sim {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kKmhToMs = 1.0 / 3.6;

// ------------------------------------------------------------------ rig
struct CameraRig {
  int width = 1820;
  int height = 940;
  double fps = 20.0;
  double fx = 1580.0, fy = 1580.0, cx = 910.0, cy = 470.0;
  std::array<double, 5> distortion{{-0.10, 0.02, 0.0, 0.0, 0.0}};  // k1 k2 p1 p2 k3, mild barrel
  Vec3 position{1.60, 0.0, 1.40};  // behind the windscreen, metres in the vehicle frame
  double yaw_deg = 0.0, pitch_deg = 2.0, roll_deg = 0.0;  // pitch down positive
};

struct LuxSensor {
  std::string name;
  Vec3 position{0, 0, 0.4};
  double yaw_deg = 0.0;    // mount direction, left positive
  double pitch_deg = 0.0;  // down positive
};

struct LidarRig {
  std::vector<LuxSensor> sensors;
  int layers = 8;
  double layer_spacing_deg = 0.8;
  double fov_deg = 110.0;
  double step_deg = 0.25;
  double range_m = 200.0;
};

// The ECU's fusion, object extraction and tracking (see docs/simulator.md, "LUX ECU").
struct EcuParams {
  double rate_hz = 12.5;
  double noise_m = 0.10;              // SD of contour point noise, per axis
  double ground_filter_m = 0.10;      // echoes below this height are labelled ground and dropped
  double cluster_gap_m = 0.5;         // points closer than this join one object ...
  double cluster_gap_beams = 2.5;     // ... or than this many beam spacings at their range
  int min_points = 2;                 // objects with fewer echoes are not reported
  double small_object_size_m = 0.5;   // "small": longest side below this ...
  double small_object_height_m = 0.8; // ... and no echo above this height
  double small_object_range_m = 20.0; // small objects are dropped beyond this range
  int coast_scans = 3;                // a track survives this many scans without echoes
  double track_gate_m = 1.0;          // association distance between scans
  int max_contour_points = 32;
  double contour_tolerance_m = 0.03;  // polyline simplification of the raw echoes
};

struct VehicleRig {
  double length = 4.80;        // VW Passat
  double width = 1.85;
  double rear_overhang = 1.05; // rear bumper behind the rear axle
  double wheelbase = 2.79;
};

struct Rig {
  CameraRig camera;
  LidarRig lidar;
  EcuParams ecu;
  double odometry_rate_hz = 50.0;
  double gnss_rate_hz = 10.0;
  double gnss_noise_m = 0.3;
  VehicleRig vehicle;
};

// The rig of the paper's test vehicle with plausible values where the paper gives none.
Rig default_rig();

// ------------------------------------------------------------------ roads
struct SegmentSpec {
  double length = 0.0;
  double curvature = 0.0;  // 1/R, positive = left turn
  int line = 0;
};

struct RoadSpec {
  std::string id;
  int line = 0;
  Vec2 start{0, 0};   // scenario frame; ignored when `branch_of` is set
  double yaw_deg = 0.0;
  std::string branch_of;  // starts at the carriageway edge of this road ...
  double branch_s = 0.0;  // ... at this station ...
  std::string branch_side = "right";  // ... on this side, perpendicular to it
  std::vector<SegmentSpec> segments;
  int lanes_right = 1;  // lanes in the road's direction (right of the reference line)
  int lanes_left = 1;   // oncoming lanes
  double lane_width = 3.25;
  double shoulder_right = 0.0, shoulder_left = 0.0;
  double sidewalk_right = 0.0, sidewalk_left = 0.0;
  double verge_right = 2.0, verge_left = 2.0;
  std::string marking = "urban";  // urban (3 m dash / 6 m gap) or motorway (6 / 12)
};

// ------------------------------------------------------------------ objects
// One placement entry: a single object (s/d or xy), a row along the road (from/to at offset d),
// or a straight row between two road points (between).
struct PlacementSpec {
  std::string cls;  // object class name (see object_kind_from_name)
  int line = 0;
  std::string road;            // "" = the first road
  std::optional<Vec2> xy;      // scenario frame position
  double s = 0.0, d = 0.0;
  std::optional<double> from, to;  // row along the road at offset d
  std::optional<std::array<Vec2, 2>> between;  // straight row between (s, d) points
  std::optional<double> spacing;  // centre-to-centre along a row; barriers/walls default continuous
  double yaw_deg = 0.0;        // relative to the road direction (absolute with xy)
  double length = 0.0, width = 0.0, height = 0.0;  // 0 = the class default
  bool light = false;          // panels: warning light on top
  std::string color;           // distractors: named colour, "" = varied
};

struct SiteSpec {
  std::string name;
  std::string type;       // site_type in the ground truth (lane_closure, excavation, ...)
  std::string generator;  // "" = objects only
  int line = 0;
  std::string road;
  // Generator parameters (which apply depends on the generator; see docs/simulator.md).
  double from = 0.0;
  double length = 0.0;
  std::string side = "right";
  int lanes = 1;
  double taper = 20.0;
  double end_taper = 0.0;
  std::string element;  // panel | barrier | cone
  double spacing = 0.0; // 0 = element default
  double offset = 0.3;
  bool lights = false;
  std::string work_area = "none";  // none | barrier
  std::string end_row = "none";    // none | barrier
  std::optional<std::array<double, 2>> lateral;  // [d_min, d_max] for excavation / road_block
  std::vector<std::string> enclosure_sides{"front", "back", "left", "right"};
  double jitter_m = 0.03;
  double jitter_yaw_deg = 2.0;
  std::vector<PlacementSpec> objects;
};

// ------------------------------------------------------------------ route, lighting, scenery
struct SpeedKnot {
  double s = 0.0;    // road station
  double kmh = 0.0;
  int line = 0;
};

struct RouteSpec {
  int line = 0;
  std::string road;
  int lane = 1;  // 1 = rightmost lane in the road's direction
  double from = 0.0;
  std::optional<double> to;  // default: road end
  int laps = 1;              // closed roads only
  std::vector<SpeedKnot> speed;  // piecewise linear over the station; one knot = constant
};

struct LightingSpec {
  double brightness = 1.0;   // overall exposure factor
  double variation = 0.08;   // relative slow brightness drift over the drive
  double sun_azimuth_deg = 150.0;   // compass, clockwise from north
  double sun_elevation_deg = 35.0;
  double noise = 3.0;        // pixel noise SD (grey levels)
  double hue_shift = 0.0;    // -1..1 tint of the whole scene (warm/cool)
  std::string sky = "clear"; // clear | overcast | dusk
};

struct ScenerySpec {
  std::string style = "none";  // none | urban | suburban | rural | motorway
  double density = 1.0;
};

struct Scenario {
  std::string file;
  std::string name;
  std::string description;
  std::vector<std::string> tags;  // e.g. "long": left out of `render-dataset --all`
  std::uint64_t seed = 1;
  GeoOrigin origin{52.5125, 13.3270, 40.0};  // Berlin, Strasse des 17. Juni
  LightingSpec lighting;
  ScenerySpec scenery;
  Rig rig = default_rig();
  std::vector<RoadSpec> roads;
  RouteSpec route;
  std::vector<SiteSpec> sites;
  std::vector<PlacementSpec> distractors;
};

// Reads a scenario file. Every problem is added to `diag`; the result is usable only when none
// were added. Parsing never throws.
Scenario parse_scenario_file(const std::string& path, Diagnostics& diag);
Scenario parse_scenario_text(const std::string& text, const std::string& file_name, Diagnostics& diag);

}  // namespace roadwork::sim
