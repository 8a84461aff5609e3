// The simulator's node types (all sources, deterministic by seed):
//   sim.camera        IMAGE, INFO, TRUTH at the rig's frame rate
//   sim.lux_ecu       OBJECTS: LUX-ECU object lists at ~12.5 Hz
//   sim.spinning_lidar CLOUD: 360-degree point clouds of a 64- or 128-beam LiDAR at 10 Hz
//   sim.odometry      ODOM at 50 Hz, ORIGIN once at t = 0
//   sim.gnss          FIX at 10 Hz with noise
//   sim.ground_truth  writes truth.geojson (and optionally a top-down PNG) at open
// Every one takes `scenario`, `speed_kmh` (0 = the scenario's profile) and `seed` (-1 = the
// scenario's), and builds the same world from them, so their outputs agree.
#pragma once

#include <memory>

#include <roadwork/node.h>

#include "roadwork_sim/lux_ecu.h"
#include "roadwork_sim/renderer.h"
#include "roadwork_sim/spinning_lidar.h"
#include "roadwork_sim/trajectory.h"
#include "roadwork_sim/world.h"

namespace roadwork::sim {

// Options and world loading shared by all simulator sources.
class SimSource : public Node {
 public:
  static void common_contract(Contract& c);

 protected:
  Status load(OpenContext& ctx, double noise_m = -1.0);
  std::unique_ptr<World> world_;
  std::unique_ptr<Trajectory> trajectory_;
};

class CameraNode : public SimSource {
 public:
  static void contract(Contract& c);
  Status open(OpenContext& ctx) override;
  Status process(Context& ctx) override;

 private:
  std::unique_ptr<Renderer> renderer_;
  bool render_ = true;
  bool truth_ = true;
  double fps_ = 20.0;
  std::uint64_t frame_ = 0;
};

class LuxEcuNode : public SimSource {
 public:
  static void contract(Contract& c);
  Status open(OpenContext& ctx) override;
  Status process(Context& ctx) override;

 private:
  std::unique_ptr<LuxEcu> ecu_;
  double rate_ = 12.5;
  std::uint32_t scan_ = 0;
};

class SpinningLidarNode : public SimSource {
 public:
  static void contract(Contract& c);
  Status open(OpenContext& ctx) override;
  Status process(Context& ctx) override;

 private:
  std::unique_ptr<SpinningLidar> lidar_;
  double rate_ = 10.0;
  std::uint32_t scan_ = 0;
};

class OdometryNode : public SimSource {
 public:
  static void contract(Contract& c);
  Status open(OpenContext& ctx) override;
  Status process(Context& ctx) override;

 private:
  double rate_ = 50.0;
  std::uint64_t sample_ = 0;
};

class GnssNode : public SimSource {
 public:
  static void contract(Contract& c);
  Status open(OpenContext& ctx) override;
  Status process(Context& ctx) override;

 private:
  double rate_ = 10.0;
  double noise_ = 0.3;
  std::uint64_t sample_ = 0;
};

class GroundTruthNode : public SimSource {
 public:
  static void contract(Contract& c);
  Status open(OpenContext& ctx) override;
  Status process(Context& ctx) override;
};

}  // namespace roadwork::sim
