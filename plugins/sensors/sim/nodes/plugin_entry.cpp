// Entry point of the simulator plugin library; the node classes live in roadwork_simcore so that
// tests can run them in process.
#include <roadwork/plugin.h>

#include "roadwork_sim/nodes.h"

using namespace roadwork;

ROADWORK_PLUGIN("roadwork_sim", "1.0.0",
                node_type<sim::CameraNode>("sim.camera", kind::kSensor,
                                           "Simulated camera: rendered frames, camera info, ground-truth boxes"),
                node_type<sim::LuxEcuNode>("sim.lux_ecu", kind::kSensor,
                                           "Simulated Ibeo LUX ECU: six 8-layer scanners, fused tracked contours"),
                node_type<sim::SpinningLidarNode>("sim.spinning_lidar", kind::kSensor,
                                                  "Simulated spinning LiDAR: 64 or 128 beams, 360-degree point clouds"),
                node_type<sim::OdometryNode>("sim.odometry", kind::kSensor, "Simulated odometry and the GNSS origin"),
                node_type<sim::GnssNode>("sim.gnss", kind::kSensor, "Simulated GNSS fixes with noise"),
                node_type<sim::GroundTruthNode>("sim.ground_truth", kind::kSensor,
                                                "Writes the drive's ground truth (truth.geojson) at open"))
