description: The MadeInGermany rig in simulation - camera, six-LUX ECU, odometry - and the ground-truth writer
# Outputs use the standard stream names. A recorded or live rig replaces this subgraph with nodes
# that produce the same ports (see docs/pipeline.md, "Swapping the sources").
parameters:
  scenario: ../../scenarios/urban_lane_closure.yaml
  speed_kmh: 0      # 0: the scenario's own speed profile
  seed: -1          # -1: the scenario's seed
  noise_m: -1       # LiDAR contour noise SD per axis; -1: the scenario's (0.10 m)
  render: true      # false: no camera frames (fast runs, tests); INFO and TRUTH still flow
outputs:
  IMAGE: camera/image
  INFO: camera/info
  TRUTH: camera/truth
  OBJECTS: lidar/objects
  ODOM: odom
  ORIGIN: geo/origin
nodes:
  - name: camera
    type: sim.camera
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed), render: $(render)}
    outputs: {IMAGE: camera/image, INFO: camera/info, TRUTH: camera/truth}
  - name: lux
    type: sim.lux_ecu
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed), noise_m: $(noise_m)}
    outputs: {OBJECTS: lidar/objects}
  - name: odometry
    type: sim.odometry
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed)}
    outputs: {ODOM: odom, ORIGIN: geo/origin}
  - name: truth
    type: sim.ground_truth
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed)}
