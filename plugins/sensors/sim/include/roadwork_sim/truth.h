// Ground truth of a simulated drive: each site's true outline (convex hull of its objects'
// footprints) and its reference points (start, end, far corner) computed with the same SDK
// functions the pipeline's aggregator uses (geometry::driving_frame + reference_points), but on
// the footprint vertices a forward-looking LUX sensor on the car can actually see from the
// driven path. Vertices hidden behind the site's own objects do not count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <roadwork/geometry.h>

#include "roadwork_sim/world.h"

namespace roadwork::sim {

struct TruthOptions {
  double view_range_m = 50.0;  // the pipeline tracks objects within 50 m
  double path_step_m = 1.0;    // viewpoints along the route
  double max_sensor_yaw_deg = 60.0;  // sensors looking forward (front corners and centre)
  double max_bearing_deg = 90.0;     // ahead of or abreast the car: nothing seen looking back
  // Negative: any bearing within the scanners' fields of view. Otherwise also require the vertex
  // within the camera's half field of view plus this margin.
  double camera_margin_deg = -1.0;
};

struct SiteTruth {
  std::uint32_t site_id = 0;
  std::string name;
  std::string type;
  std::vector<std::uint32_t> object_ids;
  Polyline hull;              // convex hull of all footprints, local frame
  Polyline visible_vertices;  // footprint vertices seen from the driven path
  Vec2 path_point{0, 0}, heading{1, 0};  // driving frame at the site
  geometry::ReferencePoints reference;
  double length_m = 0.0, depth_m = 0.0;  // geometry::measure_site from the start point
};

struct GroundTruth {
  std::vector<SiteTruth> sites;
  Polyline route;  // driven path (one lap)
};

GroundTruth compute_ground_truth(const World& world, const TruthOptions& options = {});

// Whether the segment a-b passes through the interior of convex polygon `poly` (touching or
// grazing its boundary does not count).
bool segment_crosses_interior(const Vec2& a, const Vec2& b, const Polyline& poly);

// truth.geojson per docs/formats.md, written atomically (temporary file + rename).
bool write_truth_geojson(const World& world, const GroundTruth& truth, const std::string& path, std::string* error);

}  // namespace roadwork::sim
