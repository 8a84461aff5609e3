// Point clouds -> LiDAR objects, per scan, on one core: the simulated spinning LiDAR's scans of a
// suite drive are cast first (not timed), then each goes through CloudObjects::process. Prints
// median, p99 and mean per scan, and the median of every stage, for the 64- and 128-beam presets.
//   bench_pointcloud_objects [--scenario NAME] [--scans N] [--presets 64,128] [--step DEG]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "cloud_objects.h"
#include "roadwork_sim/spinning_lidar.h"
#include "roadwork_sim/trajectory.h"

namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario = "urban_lane_closure", presets = "64,128";
  int scans = 100;
  double step = 0.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) { std::fprintf(stderr, "%s needs a value\n", a.c_str()); std::exit(2); }
      return argv[++i];
    };
    if (a == "--scenario") scenario = value();
    else if (a == "--scans") scans = std::atoi(value().c_str());
    else if (a == "--presets") presets = value();
    else if (a == "--step") step = std::atof(value().c_str());
    else { std::fprintf(stderr, "usage: bench_pointcloud_objects [--scenario NAME] [--scans N] [--presets 64,128] [--step DEG]\n"); return 2; }
  }
  using namespace roadwork;
  sim::Diagnostics diag;
  auto world = sim::load_world(std::string(ROADWORK_SOURCE_DIR) + "/scenarios/" + scenario + ".yaml", sim::BuildOptions{}, diag);
  if (!world) { std::fprintf(stderr, "%s\n", diag.to_string().c_str()); return 1; }
  const sim::Trajectory traj(world->route);
  std::printf("%s, %d scans spread over the drive (%.0f s), one core\n", scenario.c_str(), scans, traj.duration());
  std::printf("%-7s %9s %9s %9s %9s | %8s %8s %8s %8s %8s | %7s %7s %6s\n", "preset", "points", "median", "p99", "mean",
              "crop", "voxel", "ground", "cluster", "objects", "cells", "clusters", "objs");
  std::stringstream list(presets);
  std::string name;
  while (std::getline(list, name, ',')) {
    sim::SpinningLidarParams p;
    if (!sim::SpinningLidarParams::preset(name, &p)) { std::fprintf(stderr, "unknown preset %s\n", name.c_str()); return 2; }
    if (step > 0) p.azimuth_step_deg = step;
    sim::SpinningLidar lidar(*world, p, world->seed);
    std::vector<PointCloud> clouds;
    std::vector<Pose2> poses;
    for (int k = 0; k < scans; ++k) {
      const double t = traj.duration() * k / std::max(1, scans);
      poses.push_back(traj.at(t).pose);
      clouds.push_back(lidar.scan(static_cast<std::uint32_t>(k), poses.back()));
    }
    pointcloud::ObjectParams op;
    op.segment.sensor = p.position;
    pointcloud::CloudObjects objects(op);
    std::vector<double> total, crop, voxel, ground, cluster, rest, nvox, nclu, nobj, npts;
    for (std::size_t k = 0; k < clouds.size(); ++k) {
      pointcloud::ScanStats st;
      const auto t0 = std::chrono::steady_clock::now();
      const LidarObjects out = objects.process(clouds[k], poses[k], 0.1, &st);
      total.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      crop.push_back(st.us_crop / 1000);
      voxel.push_back(st.us_voxel / 1000);
      ground.push_back(st.us_ground / 1000);
      cluster.push_back(st.us_cluster / 1000);
      rest.push_back(st.us_objects / 1000);
      nvox.push_back(static_cast<double>(st.voxels));
      nclu.push_back(static_cast<double>(st.clusters));
      nobj.push_back(static_cast<double>(out.objects.size()));
      npts.push_back(static_cast<double>(clouds[k].points.size()));
    }
    double mean = 0;
    for (double v : total) mean += v;
    mean /= static_cast<double>(std::max<std::size_t>(1, total.size()));
    std::printf("%-7s %9.0f %7.2fms %7.2fms %7.2fms | %6.2fms %6.2fms %6.2fms %6.2fms %6.2fms | %7.0f %7.0f %6.0f\n",
                name.c_str(), quantile(npts, 0.5), quantile(total, 0.5), quantile(total, 0.99), mean,
                quantile(crop, 0.5), quantile(voxel, 0.5), quantile(ground, 0.5), quantile(cluster, 0.5),
                quantile(rest, 0.5), quantile(nvox, 0.5), quantile(nclu, 0.5), quantile(nobj, 0.5));
  }
  return 0;
}
