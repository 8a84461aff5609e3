// Domain randomisation for sim-to-real detector training (`roadwork-sim render-dataset
// --randomise`): the camera's mount and lens per drive, and the materials of the roadwork devices
// per object (sheeting colours within the devices' norms, wear, retroreflection, stripe widths).
// Everything is off by default; with it off the world and the renders are exactly the stock ones.
// Draws come from their own stream (Stream::kRandomise), so switching them on changes the camera
// and the devices' looks only, never the frames, the lighting, the scenery or the placement.
#pragma once

#include <array>
#include <cstdint>

#include "roadwork_sim/random.h"

namespace roadwork::sim {

struct RandomiseOptions {
  bool camera = false;     // per drive: mount height, pitch and focal length
  bool materials = false;  // per roadwork object: colours, wear, retroreflection, stripe widths
  // Ranges of the camera draws (uniform): factor on the mount height, offset added to the pitch
  // (degrees, down positive) and factor on fx and fy together (the principal point stays).
  std::array<double, 2> height_scale{0.85, 1.25};
  std::array<double, 2> pitch_deg{-1.5, 1.5};
  std::array<double, 2> focal_scale{0.9, 1.8};

  bool any() const { return camera || materials; }
};

// What the camera draw of one drive gave; the identity leaves the rig as it is.
struct CameraJitter {
  double height_scale = 1.0;
  double pitch_deg = 0.0;
  double focal_scale = 1.0;

  bool identity() const { return height_scale == 1.0 && pitch_deg == 0.0 && focal_scale == 1.0; }
};

// The camera draw of the drive keyed by `drive_seed` (the dataset's variation seed of one
// scenario x speed x seed); the identity when camera randomisation is off.
inline CameraJitter draw_camera_jitter(const RandomiseOptions& o, std::uint64_t drive_seed) {
  CameraJitter j;
  if (!o.camera) return j;
  Rng rng(drive_seed, Stream::kRandomise, 0);
  j.height_scale = rng.uniform(o.height_scale[0], o.height_scale[1]);
  j.pitch_deg = rng.uniform(o.pitch_deg[0], o.pitch_deg[1]);
  j.focal_scale = rng.uniform(o.focal_scale[0], o.focal_scale[1]);
  return j;
}

}  // namespace roadwork::sim
