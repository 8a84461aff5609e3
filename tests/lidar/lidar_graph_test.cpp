// Both vehicles through the same drives of the scenario suite, oracle detector, curve-aware
// grouping: the LUX-ECU rig (graphs/sim_oracle_curve_aware.yaml) and the car with one spinning
// LiDAR (graphs/pointcloud_vehicle.yaml, 128 beams, 3 cm range noise). Each must find every site,
// report none false and localize to the targets (reference points mean <= 0.15 m, max <= 0.5 m);
// per site, the two vehicles' start/end/far-corner points must agree within 0.5 m. One drive has
// an explicit allowance for the point-cloud car (below).
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <sstream>

#include "suite_drive.h"

namespace {

using namespace roadwork::suite;

const std::string kLux = kRoot + "/graphs/sim_oracle_curve_aware.yaml";
const std::string kPointCloud = kRoot + "/graphs/pointcloud_vehicle.yaml";

Drive point_cloud_drive(const std::string& scenario, const char* preset = "128") {
  return drive(kPointCloud, scenario,
               {{"detector", "oracle"}, {"fusion", "subgraphs/fusion_curve_aware.yaml"}, {"preset", preset}});
}

struct Summary {
  double mean = 0, max = 0;
};

// Where the point-cloud car does not reach the LUX graph's targets yet, what it does reach; every
// other drive must meet them. Open (docs/lidar.md, "Known limits"):
//  - intersection_blockage: the enclosure's far left corner is hidden behind its left side; the
//    hull is cut there and the far-corner point slides 0.77 m along the back edge.
struct Allowance {
  int false_sites = 0;
  double max_error = 0.5;
};
Allowance allowance(const std::string& who, const std::string& sc) {
  if (who != "point cloud") return {};
  if (sc == "intersection_blockage") return {0, 0.85};
  return {};
}

Summary check(const std::string& who, const std::string& sc, const Score& s) {
  const Allowance a = allowance(who, sc);
  EXPECT_EQ(s.found, s.truth) << who << " " << sc << ": a site was missed";
  EXPECT_LE(s.false_sites, a.false_sites) << who << " " << sc << ": roadworks away from every true site";
  Summary out;
  for (const auto& e : s.errors) {
    out.mean += e.error / static_cast<double>(s.errors.size());
    out.max = std::max(out.max, e.error);
    EXPECT_LE(e.error, a.max_error) << who << " " << sc << " " << e.site << " " << e.point;
  }
  return out;
}

class BothVehicles : public ::testing::TestWithParam<std::vector<std::string>> {};

TEST_P(BothVehicles, FindTheSameSitesAndLocalizeThemAlike) {
  std::ostringstream table;
  std::vector<double> lux_errors, pc_errors;
  for (const std::string& sc : GetParam()) {
    const Drive lux = drive(kLux, sc);
    const Drive pc = point_cloud_drive(sc);
    const Score ls = score(sc, lux), ps = score(sc, pc);
    const Summary a = check("LUX", sc, ls), b = check("point cloud", sc, ps);
    for (const auto& e : ls.errors) lux_errors.push_back(e.error);
    for (const auto& e : ps.errors) pc_errors.push_back(e.error);
    std::map<std::string, size_t> in_pc(ps.matched.begin(), ps.matched.end());
    double apart = 0;
    for (const auto& [site, li] : ls.matched) {
      auto it = in_pc.find(site);
      if (it == in_pc.end()) continue;  // reported as a miss above
      const Roadwork* r = &lux.finished[li];
      const Roadwork& q = pc.finished[it->second];
      for (const auto& [name, d] : {std::pair<const char*, double>{"start", (r->start_world - q.start_world).norm()},
                                    {"end", (r->end_world - q.end_world).norm()},
                                    {"far corner", (r->far_corner_world - q.far_corner_world).norm()}}) {
        // The allowed drive's far corner may be off by its allowance plus the LUX's own error.
        EXPECT_LE(d, sc == "intersection_blockage" ? 1.05 : 0.5)
            << sc << " " << site << " " << name << ": the two vehicles disagree";
        apart = std::max(apart, d);
      }
    }
    for (const auto& [site, share] : ps.coverage)
      EXPECT_GE(share, 0.95) << sc << " " << site << ": point-cloud outline coverage";
    char line[200];
    std::snprintf(line, sizeof line, "%-28s LUX %d/%d mean %.3f max %.3f | point cloud %d/%d mean %.3f max %.3f | apart %.3f\n",
                  sc.c_str(), ls.found, ls.truth, a.mean, a.max, ps.found, ps.truth, b.mean, b.max, apart);
    table << line;
  }
  auto mean = [](const std::vector<double>& v) {
    double m = 0;
    for (double x : v) m += x / static_cast<double>(v.size());
    return m;
  };
  ASSERT_FALSE(pc_errors.empty());
  std::printf("%sall: LUX mean %.3f m over %zu points, point cloud mean %.3f m over %zu points\n", table.str().c_str(),
              mean(lux_errors), lux_errors.size(), mean(pc_errors), pc_errors.size());
  EXPECT_LE(mean(lux_errors), 0.15);
  EXPECT_LE(mean(pc_errors), 0.15);
}

INSTANTIATE_TEST_SUITE_P(
    Scenarios, BothVehicles,
    ::testing::ValuesIn(kSuiteGroups));

// The 64-beam preset on one drive: coarser beams, the same site.
TEST(PointCloudVehicle, The64BeamPresetFindsTheSiteToo) {
  const Drive d = point_cloud_drive("urban_lane_closure", "64");
  const Score s = score("urban_lane_closure", d);
  check("64 beams", "urban_lane_closure", s);
  EXPECT_EQ(s.found, 1);
}

}  // namespace
