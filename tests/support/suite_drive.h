// The scenario suite as graph tests see it: a drive through a graph file with its finished
// roadworks and the simulator's true sites, and the score of one against the other (found,
// fragments, false sites, start/end/far-corner errors in metres, outline coverage).
#pragma once

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <roadwork/geo.h>
#include <roadwork/geometry.h>
#include <roadwork/messages.h>
#include <roadwork/testing.h>

#include "eval_outline.h"

namespace roadwork::suite {

using roadwork::Roadwork;
using roadwork::Roadworks;
using roadwork::Vec2;

inline const std::string kRoot = ROADWORK_SOURCE_DIR;

// The suite's drives in three groups, so that CTest can run them side by side.
inline const std::vector<std::vector<std::string>> kSuiteGroups = {
    {"urban_lane_closure", "left_lane_closure", "urban_panels_barrier_end", "long_split_site", "multi_site_drive"},
    {"excavation_barriers", "sidewalk_excavation", "hidden_far_end", "intersection_blockage", "barrier_row_close"},
    {"motorway_shoulder_closure", "motorway_lane_closure", "bend_both_sides", "curve_barrier_closure", "cone_temporary"}};

struct TrueSite {
  std::string name;
  Vec2 start, end, far;
  roadwork::Polyline hull;  // outline of all the site's footprints, local frame
};

struct Drive {
  std::vector<TrueSite> truth;
  std::vector<Roadwork> finished;
};

inline Vec2 point_of(const nlohmann::json& p) { return Vec2(p.at("x").get<double>(), p.at("y").get<double>()); }

inline Drive drive(const std::string& graph, const std::string& scenario,
            const std::vector<std::pair<std::string, std::string>>& sets = {}) {
  Drive d;
  roadwork::testing::GraphRunner g(graph);
  g.set("scenario", kRoot + "/scenarios/" + scenario + ".yaml").set("render", "false").set("video", "\"\"");
  for (const auto& [k, v] : sets) g.set(k, v);
  g.collect("roadworks/finished");
  const roadwork::Status st = g.run();
  EXPECT_TRUE(st.is_ok()) << scenario << ": " << g.errors();
  if (!st.is_ok()) return d;
  for (const auto& packet : g.packets_as<Roadworks>("roadworks/finished"))
    for (const Roadwork& r : packet->sites) d.finished.push_back(r);
  std::ifstream in(g.out_dir() + "/truth.geojson");
  EXPECT_TRUE(in.good()) << "no truth.geojson in " << g.out_dir();
  const nlohmann::json truth = nlohmann::json::parse(in);
  roadwork::GeoOrigin origin;
  origin.latitude = truth.at("roadwork").at("origin").at("latitude").get<double>();
  origin.longitude = truth.at("roadwork").at("origin").at("longitude").get<double>();
  origin.altitude = truth.at("roadwork").at("origin").at("altitude").get<double>();
  const roadwork::geo::LocalFrame frame(origin);
  for (const auto& f : truth.at("features")) {
    const auto& p = f.at("properties");
    if (p.at("kind") != "site") continue;
    TrueSite t{p.at("name").get<std::string>(), point_of(p.at("start")), point_of(p.at("end")),
               point_of(p.at("far_corner")), {}};
    for (const auto& c : f.at("geometry").at("coordinates").at(0))
      t.hull.push_back(frame.from_lonlat(roadwork::geo::LonLat{c.at(0).get<double>(), c.at(1).get<double>()}));
    if (t.hull.size() > 1 && t.hull.front() == t.hull.back()) t.hull.pop_back();
    d.truth.push_back(std::move(t));
  }
  return d;
}

inline double distance_to(const Vec2& p, const roadwork::Polyline& pts) {
  double best = std::numeric_limits<double>::infinity();
  for (const Vec2& q : pts) best = std::min(best, (p - q).norm());
  return best;
}

struct PointError {
  std::string scenario, site, point;
  double error;
};

struct Score {
  int truth = 0, found = 0;
  int fragments = 0;    // unmatched roadworks lying on a true site: a part the rules left apart
  int false_sites = 0;  // unmatched roadworks anywhere else
  std::vector<PointError> errors;
  std::vector<std::pair<std::string, double>> coverage;  // per found site: outline share within 0.5 m
  std::vector<std::pair<std::string, size_t>> matched;   // per found site: its Drive::finished index
};

inline bool on_site(const Roadwork& r, const TrueSite& t) {
  roadwork::Polyline ring = t.hull;
  if (ring.size() < 3) return false;
  ring.push_back(ring.front());
  for (const Vec2& p : r.outline_world)
    if (!roadwork::geometry::point_in_polygon(p, t.hull) && roadwork::geometry::point_polyline_distance(p, ring) > 1.0)
      return false;
  return true;
}

// A finished roadwork is the detection of a true site when the site's start and end both lie
// within 3 m of its outline; among several, the one with the smallest reference-point errors.
// Another finished roadwork lying on a true site (within 1 m of its footprints' hull) is a
// fragment; any other is false.
inline Score score(const std::string& scenario, const Drive& d) {
  Score s;
  s.truth = static_cast<int>(d.truth.size());
  std::vector<char> used(d.finished.size(), 0);
  for (const TrueSite& t : d.truth) {
    int best = -1;
    double best_sum = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < d.finished.size(); ++i) {
      const Roadwork& r = d.finished[i];
      if (used[i] || distance_to(t.start, r.outline_world) > 3.0 || distance_to(t.end, r.outline_world) > 3.0) continue;
      const double sum = (r.start_world - t.start).norm() + (r.end_world - t.end).norm() +
                         (r.far_corner_world - t.far).norm();
      if (sum < best_sum) { best_sum = sum; best = static_cast<int>(i); }
    }
    if (best < 0) continue;
    used[best] = 1;
    ++s.found;
    s.matched.emplace_back(t.name, static_cast<size_t>(best));
    const Roadwork& r = d.finished[best];
    s.errors.push_back({scenario, t.name, "start", (r.start_world - t.start).norm()});
    s.errors.push_back({scenario, t.name, "end", (r.end_world - t.end).norm()});
    s.errors.push_back({scenario, t.name, "far_corner", (r.far_corner_world - t.far).norm()});
    s.coverage.emplace_back(t.name, roadwork::eval::measure_outline(t.hull, r.hull_world, 0.5).coverage);
  }
  for (size_t i = 0; i < d.finished.size(); ++i) {
    if (used[i]) continue;
    bool fragment = false;
    for (const TrueSite& t : d.truth) fragment = fragment || on_site(d.finished[i], t);
    (fragment ? s.fragments : s.false_sites) += 1;
  }
  return s;
}

}  // namespace roadwork::suite
