description: all simulator sources on one scenario (tests and smoke runs)
progress: camera/info
parameters:
  scenario: ../../../scenarios/urban_lane_closure.yaml
  speed_kmh: 0
  render: false
nodes:
  - name: camera
    type: sim.camera
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), render: $(render)}
    outputs: {IMAGE: camera/image, INFO: camera/info, TRUTH: camera/truth}
  - name: lux
    type: sim.lux_ecu
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh)}
    outputs: {OBJECTS: lidar/objects}
  - name: odometry
    type: sim.odometry
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh)}
    outputs: {ODOM: odom, ORIGIN: geo/origin}
  - name: gnss
    type: sim.gnss
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh)}
    outputs: {FIX: gnss/fix}
  - name: truth
    type: sim.ground_truth
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), topdown_png: topdown.png}
