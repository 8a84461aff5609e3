// Detector training data from simulated drives (`roadwork-sim render-dataset`): JPEG frames and
// YOLO labels of the roadwork objects an annotator would box (within 50 m, at least half of the
// object seen: neither mostly hidden behind others nor mostly beyond the image border), with
// randomised appearance per (scenario, speed, seed), and a chosen share of background frames
// (distractors only). The same rule makes training and evaluation sets. Optionally per-object
// masks (`masks/<name>.png`) and domain randomisation of camera and device materials.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "roadwork_sim/randomise.h"

namespace roadwork::sim {

struct World;

struct DatasetOptions {
  std::string out_dir;
  std::vector<std::string> scenarios;
  std::vector<double> speeds_kmh{30, 50, 80};
  int every = 10;                   // every N-th camera frame
  std::int64_t seed = 0;            // variation seed (appearance, jitter, scenery, distractors)
  int width = 640, height = 352;    // output size; 0 = the camera's full size
  double background_fraction = -1;  // share of background frames to keep; < 0 keeps all
  double max_distance_m = 50.0;     // label objects up to this distance
  double min_visible = 0.5;         // and at least this share of the whole object visible
                                    // (occlusion times the share inside the image)
  double min_box_px = 4.0;          // box side in camera pixels, whatever the output size
  int jpeg_quality = 92;
  bool variation = true;
  std::array<double, 3> sky_weights{0.55, 0.30, 0.15};  // clear, overcast, dusk (with variation)
  // Also write masks/<name>.png per frame: 16-bit object ids of the roadwork objects in the
  // frame's truth, at the image's size (nearest neighbour), 0 elsewhere.
  bool masks = false;
  // Domain randomisation (camera per drive, device materials per object), seeded from the
  // variation seed of each drive; off: the stock renders, byte for byte.
  RandomiseOptions randomise;
};

struct DatasetStats {
  int frames = 0;
  int labelled = 0;
  int background = 0;
  int background_dropped = 0;
  int labels[4] = {0, 0, 0, 0};
};

// Renders the dataset; returns false with `error` set on a bad scenario or an unwritable folder,
// or (with masks) a roadwork object id that does not fit a 16-bit mask.
bool render_dataset(const DatasetOptions& options, DatasetStats* stats, std::string* error, std::ostream& log);

// The mask of one frame from the renderer's id image (`ids`: world.objects index + 1 per pixel):
// the WorldObject::id of the roadwork object drawn at each pixel when that id is among
// `truth_ids`, 0 elsewhere (ground, sky, scenery, distractors, objects outside the truth); CV_16UC1
// of the id image's size. False with `error` set when such an id exceeds 65535.
bool roadwork_id_mask(const World& world, const cv::Mat& ids, const std::vector<std::uint32_t>& truth_ids, cv::Mat* mask,
                      std::string* error);

}  // namespace roadwork::sim
