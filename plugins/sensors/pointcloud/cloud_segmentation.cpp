#include "cloud_segmentation.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/common/eigen.h>  // polygon_operations.hpp uses eigen22 without including it
#include <pcl/filters/voxel_grid.h>
#include <pcl/geometry/polygon_operations.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <chrono>
#include <cmath>
#include <cstdint>

namespace roadwork::pointcloud {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Clock = std::chrono::steady_clock;

double us_since(Clock::time_point* t) {
  const auto now = Clock::now();
  const double us = std::chrono::duration<double, std::micro>(now - *t).count();
  *t = now;
  return us;
}

// Fits the ground plane (normal up) to a sample of the kept points: the plane needs a few
// thousand points, not every return.
bool fit_ground(const Cloud::Ptr& sample, const SegmentParams& p, Eigen::Vector4d* plane) {
  if (sample->size() < 3) return false;
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setOptimizeCoefficients(true);
  sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setAxis(Eigen::Vector3f(0, 0, 1));
  sac.setEpsAngle(static_cast<float>(p.ground_max_tilt_deg * M_PI / 180.0));
  sac.setDistanceThreshold(p.ground_threshold_m);
  sac.setMaxIterations(p.ground_iterations);
  sac.setInputCloud(sample);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coef;
  sac.segment(inliers, coef);
  if (coef.values.size() != 4 || inliers.indices.size() < 3) return false;
  Eigen::Vector4d c(coef.values[0], coef.values[1], coef.values[2], coef.values[3]);
  const double n = c.head<3>().norm();
  if (!(n > 0) || !std::isfinite(n)) return false;
  c /= n;
  if (c.z() < 0) c = -c;
  *plane = c;
  return true;
}

}  // namespace

void segment(const std::vector<CloudPoint>& points, const SegmentParams& p, Segmentation* out, std::size_t* dropped) {
  *out = Segmentation{};
  *dropped = 0;
  auto t = Clock::now();
  out->input = points.size();
  // The band the objects live in: finite, within range, between the heights.
  const double r2 = p.max_range_m * p.max_range_m;
  std::vector<std::uint32_t> kept;
  kept.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const CloudPoint& q = points[i];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) { ++*dropped; continue; }
    const double dx = q.x - p.sensor.x(), dy = q.y - p.sensor.y();
    if (dx * dx + dy * dy > r2 || q.z < p.min_z_m || q.z > p.max_z_m) continue;
    kept.push_back(static_cast<std::uint32_t>(i));
  }
  out->kept = kept.size();
  out->us_crop = us_since(&t);
  if (kept.empty()) return;

  // Ground: a plane fitted on an even sample; everything within the threshold of it, or below,
  // goes. What stays has its z replaced by the height above that plane.
  Cloud::Ptr sample(new Cloud);
  const std::size_t stride = std::max<std::size_t>(1, (kept.size() + 3999) / 4000);
  for (std::size_t k = 0; k < kept.size(); k += stride) {
    const CloudPoint& q = points[kept[k]];
    sample->push_back(pcl::PointXYZ(q.x, q.y, q.z));
  }
  out->ground_found = fit_ground(sample, p, &out->ground);
  Cloud::Ptr above(new Cloud);
  above->reserve(kept.size() / 2);
  const Eigen::Vector4d g = out->ground_found ? out->ground : Eigen::Vector4d(0, 0, 1, 0);
  for (std::uint32_t i : kept) {
    const CloudPoint& q = points[i];
    const double h = g.x() * q.x + g.y() * q.y + g.z() * q.z + g.w();
    if (h > p.ground_threshold_m && h <= p.max_height_m) above->push_back(pcl::PointXYZ(q.x, q.y, static_cast<float>(h)));
  }
  out->ground_points = kept.size() - above->size();  // (and what is above max_height_m)
  out->us_ground = us_since(&t);
  if (above->empty()) return;

  // The voxel grid is one cell high: an ECU reports footprints, and a wall's thousand returns
  // become a line of cells to cluster. The leaf layout maps each return back to its cell.
  Cloud::Ptr cells = above;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  if (p.voxel_m > 0) {
    cells.reset(new Cloud);
    grid.setInputCloud(above);
    const float leaf = static_cast<float>(p.voxel_m);
    grid.setLeafSize(leaf, leaf, static_cast<float>(p.max_height_m + 1.0));
    grid.setSaveLeafLayout(true);
    grid.filter(*cells);
    // PCL copies the input and keeps no layout when the grid would have too many cells (the node
    // refuses such options; this keeps a library caller safe): then cells are the returns.
    if (grid.getLeafLayout().empty()) cells = above;
  }
  out->voxels = cells->size();
  out->us_voxel = us_since(&t);

  // Clustering in the plane, as the ECU links echoes: a sign above a barrier joins it.
  Cloud::Ptr flat(new Cloud(*cells));
  for (auto& q : flat->points) q.z = 0.0f;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(flat);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(p.cluster_tolerance_m);
  ec.setMinClusterSize(p.min_cluster_points);
  ec.setMaxClusterSize(p.max_cluster_points);
  ec.setSearchMethod(tree);
  ec.setInputCloud(flat);
  ec.extract(clusters);

  // Every return of a clustered cell goes to its cluster: outlines and heights come from the
  // returns themselves, not from cell centroids half a cell inside the object's edge.
  std::vector<int> label(cells->size(), -1);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (int i : clusters[c].indices) label[static_cast<std::size_t>(i)] = static_cast<int>(c);
  out->clusters.assign(clusters.size(), {});
  out->cells.assign(clusters.size(), {});
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (int i : clusters[c].indices) {
      const auto& q = (*cells)[static_cast<std::size_t>(i)];
      out->cells[c].emplace_back(q.x, q.y, q.z);
    }
  for (std::size_t i = 0; i < above->size(); ++i) {
    const auto& q = (*above)[i];
    const int cell = cells != above ? grid.getCentroidIndex(q) : static_cast<int>(i);
    if (cell < 0 || static_cast<std::size_t>(cell) >= label.size() || label[static_cast<std::size_t>(cell)] < 0) continue;
    out->clusters[static_cast<std::size_t>(label[static_cast<std::size_t>(cell)])].emplace_back(q.x, q.y, q.z);
  }
  out->us_cluster = us_since(&t);
}

Polyline simplify_polyline(const Polyline& line, double tolerance) {
  if (line.size() <= 2) return line;
  pcl::PointCloud<pcl::PointXYZ>::VectorType in, out;
  in.reserve(line.size());
  for (const Vec2& v : line) in.emplace_back(static_cast<float>(v.x()), static_cast<float>(v.y()), 0.0f);
  pcl::approximatePolygon2D<pcl::PointXYZ>(in, out, static_cast<float>(tolerance), false, false);
  // For an open polyline PCL returns every kept vertex but the first.
  Polyline result;
  result.reserve(out.size() + 1);
  result.push_back(line.front());
  for (const auto& q : out) result.emplace_back(q.x, q.y);
  return result;
}

}  // namespace roadwork::pointcloud
