// roadwork eval --truth TRUTH --detected DETECTED [--json] [--map PNG] [--outline-tolerance M]
//
// Exit status: 0 evaluated, 1 the map could not be written, 2 bad usage or bad input file.
#include <cstdio>
#include <iostream>
#include <string>

#include <roadwork/parse.h>

#include "eval_input.h"
#include "eval_map.h"
#include "eval_match.h"
#include "eval_report.h"

namespace {

const char* kUsage =
    "usage: roadwork eval --truth TRUTH.geojson --detected ROADWORKS.geojson [--json] [--map MAP.png]\n"
    "                     [--outline-tolerance M]\n"
    "\n"
    "Matches detected roadworks (hull polygons) to the true sites by overlap in UTM and reports the\n"
    "Euclidean error of each matched site's start, end and far-corner points: mean, SD, max, site\n"
    "recall and precision, missed and false sites; and how completely each hull covers its true\n"
    "outline: the share of the outline within the tolerance of the hull, and the distance from the\n"
    "hull's boundary to the outline (mean, max).\n"
    "\n"
    "  --truth FILE     truth.geojson written by the simulator (sim.ground_truth)\n"
    "  --detected FILE  roadworks.geojson written by output.geojson\n"
    "  --json           print one JSON object instead of the table\n"
    "  --map FILE       also draw a PNG map: road, true outlines, detected raw and hull polygons,\n"
    "                   the parts of true outlines the hulls do not cover\n"
    "  --outline-tolerance M  how far (m) a true outline may lie from its hull and count as covered\n"
    "                   (default 0.5)\n";

int usage_error(const std::string& msg) {
  std::cerr << "roadwork eval: " << msg << "\n\n" << kUsage;
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string truth_path, detected_path, map_path, tolerance_text;
  bool json = false;
  double tolerance = 0.5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) return false;
      *out = argv[++i];
      return true;
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--truth") {
      if (!value(&truth_path)) return usage_error("--truth needs a file");
    } else if (a == "--detected") {
      if (!value(&detected_path)) return usage_error("--detected needs a file");
    } else if (a == "--map") {
      if (!value(&map_path)) return usage_error("--map needs a file");
    } else if (a == "--outline-tolerance") {
      if (!value(&tolerance_text)) return usage_error("--outline-tolerance needs a distance in metres");
      if (!roadwork::parse_number(tolerance_text, &tolerance) || tolerance < 0.0)
        return usage_error("--outline-tolerance expects a number >= 0, got '" + tolerance_text + "'");
    } else if (a == "--json") {
      json = true;
    } else {
      return usage_error("unknown argument '" + a + "'");
    }
  }
  if (truth_path.empty()) return usage_error("--truth is required");
  if (detected_path.empty()) return usage_error("--detected is required");

  roadwork::eval::TruthFile truth;
  roadwork::eval::DetectedFile detected;
  try {
    truth = roadwork::eval::load_truth(truth_path);
    detected = roadwork::eval::load_detected(detected_path);
  } catch (const roadwork::eval::InputError& e) {
    std::cerr << "roadwork eval: " << e.what() << "\n";
    return 2;
  }
  if (!truth.utm_zone.empty() && !detected.utm_zone.empty() && truth.utm_zone != detected.utm_zone) {
    std::cerr << "roadwork eval: truth is in UTM zone " << truth.utm_zone << " but detected file '" << detected_path
              << "' in zone " << detected.utm_zone << "\n";
    return 2;
  }

  const auto ev = roadwork::eval::evaluate(truth, detected, tolerance);
  if (json)
    std::cout << roadwork::eval::json_report(truth, detected, ev).dump(2) << "\n";
  else
    std::cout << roadwork::eval::human_report(truth, detected, ev);

  if (!map_path.empty()) {
    std::string err;
    if (!roadwork::eval::write_map(map_path, truth, detected, ev, &err)) {
      std::cerr << "roadwork eval: " << err << "\n";
      return 1;
    }
    if (!json) std::cout << "map: " << map_path << "\n";
  }
  return 0;
}
