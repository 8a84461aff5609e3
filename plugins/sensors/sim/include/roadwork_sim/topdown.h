// Top-down picture of a scenario for people: road surfaces and markings, objects coloured by
// class, site outlines with their reference points, the ego path and a legend.
#pragma once

#include <opencv2/core.hpp>

#include "roadwork_sim/truth.h"
#include "roadwork_sim/world.h"

namespace roadwork::sim {

struct TopdownOptions {
  int max_size = 2400;       // longest image side, pixels
  double margin_m = 15.0;    // around the route and the objects
  bool legend = true;
  bool scenery = true;
};

cv::Mat render_topdown(const World& world, const GroundTruth* truth, const TopdownOptions& options = {});

}  // namespace roadwork::sim
