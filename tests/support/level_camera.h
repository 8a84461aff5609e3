// The camera the unit tests and benchmarks reason about by hand: the paper's 1820x940 frame,
// fx = fy = 1580 px, principal point at the centre, level, 1.5 m ahead of the rear axle and
// 1.4 m high, no distortion. A vehicle point (x, y, z) lands at
//   u = 910 - 1580 y / (x - 1.5),  v = 470 + 1580 (1.4 - z) / (x - 1.5).
#pragma once

#include <roadwork/messages.h>

namespace roadwork::test_support {

inline CameraInfo level_camera() {
  CameraInfo c;
  c.width = 1820;
  c.height = 940;
  c.fx = c.fy = 1580.0;
  c.cx = 910.0;
  c.cy = 470.0;
  c.position = Vec3(1.5, 0.0, 1.4);
  return c;
}

}  // namespace roadwork::test_support
