description: A car without an ECU in simulation - camera, one roof-mounted spinning LiDAR turned into objects on PCL, odometry - and the ground-truth writer
# Same outputs as subgraphs/sim_rig.yaml (plus CLOUD), so the fusion graph downstream runs unchanged.
parameters:
  scenario: ../../scenarios/urban_lane_closure.yaml
  speed_kmh: 0      # 0: the scenario's own speed profile
  seed: -1          # -1: the scenario's seed
  render: true      # false: no camera frames (fast runs, tests); INFO and TRUTH still flow
  preset: "128"     # 128 or 64 beams (docs/lidar.md)
  range_noise_m: 0.03  # range noise SD along each beam (m)
outputs:
  IMAGE: camera/image
  INFO: camera/info
  TRUTH: camera/truth
  CLOUD: lidar/cloud
  OBJECTS: lidar/objects
  ODOM: odom
  ORIGIN: geo/origin
nodes:
  - name: camera
    type: sim.camera
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed), render: $(render)}
    outputs: {IMAGE: camera/image, INFO: camera/info, TRUTH: camera/truth}
  - name: lidar
    type: sim.spinning_lidar
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed), preset: $(preset),
              range_noise_m: $(range_noise_m), mount_position: [1.2, 0.0, 1.9]}
    outputs: {CLOUD: lidar/cloud}
  # The ECU's job in software: clusters with stable ids and ordered outlines.
  - name: objects
    type: pointcloud.objects
    options: {sensor_position: [1.2, 0.0, 1.9]}
    inputs: {CLOUD: lidar/cloud, ODOM: odom}
    outputs: {OBJECTS: lidar/objects}
  - name: odometry
    type: sim.odometry
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed)}
    outputs: {ODOM: odom, ORIGIN: geo/origin}
  - name: truth
    type: sim.ground_truth
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed)}
