// The compiled world of a scenario: roads as paths in the local ENU frame (origin = ego start),
// every object with its solids and faces, the sites, the ego route, and a spatial index. Built once
// per node from the scenario file; deterministic for a given (file, seed, variation).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "roadwork_sim/diagnostics.h"
#include "roadwork_sim/object_model.h"
#include "roadwork_sim/path.h"
#include "roadwork_sim/randomise.h"
#include "roadwork_sim/scenario.h"

namespace roadwork::sim {

struct Road {
  RoadSpec spec;
  Path ref;  // reference line (between the two directions), local frame

  double lanes_right_edge() const { return -spec.lanes_right * spec.lane_width; }
  double lanes_left_edge() const { return spec.lanes_left * spec.lane_width; }
  // Carriageway including shoulders.
  double paved_right() const { return lanes_right_edge() - spec.shoulder_right; }
  double paved_left() const { return lanes_left_edge() + spec.shoulder_left; }
  // Outer edges including sidewalks and verges: the surface objects may stand on.
  double outer_right() const { return paved_right() - spec.sidewalk_right - spec.verge_right; }
  double outer_left() const { return paved_left() + spec.sidewalk_left + spec.verge_left; }
  // Centre of route lane `lane` (1 = rightmost lane in the road's direction).
  double lane_center(int lane) const { return -(spec.lanes_right - lane + 0.5) * spec.lane_width; }
  // Whether p lies on this road's surface (within `tolerance` of it).
  bool on_surface(const Vec2& p, double tolerance = 1e-6, double* d_out = nullptr) const;
};

struct WorldObject {
  std::uint32_t id = 0;  // 1-based simulator object id
  ObjectKind kind = ObjectKind::kUnknown;
  int class_id = -1;     // ObjectClass for roadwork objects, -1 for distractors and scenery
  int site = -1;         // index into World::sites
  int line = 0;          // scenario line it came from (0 for generated scenery)
  int group = 0;         // objects of one continuous row (walls) share a group; 0 = none
  Pose2 pose;
  ObjectModel model;
  Vec2 center{0, 0};     // bounding circle of the footprint-plus-faces in the plane
  double radius = 0.0;
  std::optional<DeviceAppearance> appearance;  // roadwork devices of a randomised world
  bool scenery() const { return is_scenery_kind(kind); }
};

struct Site {
  int index = 0;
  std::uint32_t id = 0;  // 1-based
  std::string name;
  std::string type;
  int line = 0;
  std::vector<std::uint32_t> object_ids;
};

// The ego route: a lane of one road driven from `from` for `distance` metres (loops wrap).
struct Route {
  int road = 0;
  int lane = 1;
  double lateral = 0.0;  // lane centre offset on the road
  Path lane_path;        // lane centre line, local frame
  double start_u = 0.0;  // station on lane_path where the drive starts
  double distance = 0.0; // metres driven
  bool loop = false;
  // Speed profile over the road station: (station on the lane path, m/s), increasing stations.
  std::vector<std::pair<double, double>> speed;

  // Lane-path station after `q` metres of driving (wrapped on loops).
  double station(double q) const;
  Pose2 pose(double q) const { return lane_path.pose(station(q)); }
  // The driven path as a polyline (one lap at most), for ground truth.
  Polyline polyline(double step = 1.0) const;
};

struct GroundPatch {
  Polyline polygon;  // convex, on the ground plane
  Rgb color;
  int layer = 0;     // draw order: 0 verge, 1 sidewalk, 2 carriageway, 3 patches, 4 markings
  Vec2 center{0, 0};
  double radius = 0.0;
};

// Uniform hash grid over bounding circles.
class SpatialIndex {
 public:
  explicit SpatialIndex(double cell = 20.0) : cell_(cell) {}
  void insert(int item, const Vec2& center, double radius);
  // Items whose bounding circle may intersect the circle (c, r). Sorted, unique.
  void query(const Vec2& c, double r, std::vector<int>* out) const;
  void clear() { cells_.clear(); }

 private:
  static std::int64_t key(std::int64_t ix, std::int64_t iy) { return (ix << 32) ^ (iy & 0xffffffff); }
  double cell_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
  mutable std::vector<int> scratch_;
};

struct BuildOptions {
  std::int64_t seed = -1;          // -1: the scenario's seed
  double speed_kmh = 0.0;          // > 0: constant speed instead of the scenario's profile
  bool variation = false;          // dataset mode: randomise lighting, textures, scenery, distractors
  std::uint64_t variation_seed = 0;
  // Dataset mode: weights of a clear, overcast and dusk sky (normalised). Changing them changes the
  // sky and its light only; every other draw of the drive stays the same.
  std::array<double, 3> sky_weights{0.55, 0.30, 0.15};
  double noise_m = -1.0;           // >= 0: LiDAR contour noise instead of the scenario's
  // Dataset mode: domain randomisation of the roadwork devices' materials (`materials`, drawn per
  // object from variation_seed; `camera` is applied by the dataset's renderer, not here).
  RandomiseOptions randomise;
};

struct World {
  std::string file;
  std::string name;
  std::vector<std::string> tags;
  std::uint64_t seed = 0;
  GeoOrigin origin;
  Rig rig;
  LightingSpec lighting;
  ScenerySpec scenery;
  Vec2 scenario_offset{0, 0};  // local = scenario frame - scenario_offset
  std::vector<Road> roads;
  std::vector<WorldObject> objects;  // index = id - 1
  std::vector<Site> sites;
  Route route;
  std::vector<GroundPatch> ground;
  Rgb ground_color{95, 105, 70};  // beyond the roads
  Rgb sky_top{110, 150, 205}, sky_horizon{190, 205, 220};
  Vec3 sun_direction{0, 0, 1};  // unit, towards the sun
  SpatialIndex object_index{20.0};
  SpatialIndex ground_index{25.0};

  const WorldObject* object(std::uint32_t id) const {
    return id >= 1 && id <= objects.size() ? &objects[id - 1] : nullptr;
  }
  void objects_near(const Vec2& c, double r, std::vector<int>* out) const { object_index.query(c, r, out); }
};

// Builds the world. Returns null when any error was found (all reported in `diag`).
std::unique_ptr<World> build_world(const Scenario& scenario, const BuildOptions& options, Diagnostics& diag);

// Parse + build in one step (validation entry point).
std::unique_ptr<World> load_world(const std::string& path, const BuildOptions& options, Diagnostics& diag);

}  // namespace roadwork::sim
