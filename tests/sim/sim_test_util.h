// Helpers shared by the simulator tests.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "roadwork_sim/world.h"

namespace roadwork::sim::testing {

inline std::string source_path(const std::string& rel) { return std::string(ROADWORK_SOURCE_DIR) + "/" + rel; }

// Builds a world from scenario text; fails the test with all diagnostics when it is invalid.
inline std::unique_ptr<World> world_from_text(const std::string& yaml, BuildOptions options = {}) {
  Diagnostics diag("test.yaml");
  Scenario sc = parse_scenario_text(yaml, "test.yaml", diag);
  auto w = build_world(sc, options, diag);
  EXPECT_TRUE(w != nullptr) << diag.to_string();
  return w;
}

inline Diagnostics diagnose(const std::string& yaml) {
  Diagnostics diag("bad.yaml");
  Scenario sc = parse_scenario_text(yaml, "bad.yaml", diag);
  if (diag.empty()) build_world(sc, BuildOptions{}, diag);
  return diag;
}

// A straight one-way road with one lane, ego at 50 km/h, no scenery; `extra` adds top-level keys.
inline std::string straight_road(const std::string& extra, double length = 200.0, int lanes = 1,
                                 double verge = 6.0) {
  return "name: test\nseed: 5\nrig: {preset: madeingermany}\n"
         "lighting: {variation: 0.0, noise: 0.0}\n"
         "roads:\n  - id: main\n    lanes_right: " + std::to_string(lanes) +
         "\n    lanes_left: 0\n    lane_width: 3.5\n    verge_right: " + std::to_string(verge) +
         "\n    verge_left: " + std::to_string(verge) + "\n    segments: [{straight: " + std::to_string(length) +
         "}]\n"
         "route: {road: main, lane: 1, from: 0, to: " + std::to_string(length - 20) + ", speed_kmh: 50}\n" + extra;
}

}  // namespace roadwork::sim::testing
