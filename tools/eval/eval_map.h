// PNG map of an evaluation, in the manner of the paper's QGIS figures: the road (route and
// object footprints from the truth), true outlines in blue, detected raw and hull polygons in
// red, reference points with their errors. One overview panel, then one panel per true site
// and per false detection.
#pragma once

#include <string>

#include "eval_match.h"

namespace roadwork::eval {

// Writes the map; false with `error` set when the file cannot be written.
bool write_map(const std::string& png_path, const TruthFile& truth, const DetectedFile& detected, const Evaluation& ev,
               std::string* error);

}  // namespace roadwork::eval
