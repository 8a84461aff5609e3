description: An IDC recording of the ECU's objects replayed against the simulated drive it came from, through the same detector, fusion and outputs
# roadwork run tests/ibeo/graphs/idc_replay.yaml --set idc=DIR/objects.idc --out DIR2
# The recording is graphs/sim_record_idc.yaml's: the LiDAR objects come from ibeo.idc_reader instead of
# sim.lux_ecu; camera (truth for the oracle), odometry and ground truth are simulated from the same
# scenario, speed and seed, so the roadworks match the recording run's (tests/ibeo/ibeo_graph_test.cpp).
# Relative paths resolve here first, then in the shipped graphs folder (docs/graph-files.md).
progress: lidar/objects
parameters:
  idc: ../out/sim_record_idc/objects.idc
  scenario: ../scenarios/urban_lane_closure.yaml
  speed_kmh: 0
  seed: -1
  render: false         # the oracle needs no frames
  video: ""             # no frames, so no video
  detector_seed: 0
  iou_kind: width
  box_margin: 0.0
  # relative: header time minus the first message's, which is the recording's timestamp 0
  time: relative
nodes:
  - name: camera
    type: sim.camera
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed), render: $(render)}
    outputs: {IMAGE: camera/image, INFO: camera/info, TRUTH: camera/truth}
  - name: lux
    type: ibeo.idc_reader
    options: {file: $(idc), time: $(time)}
    outputs: {OBJECTS: lidar/objects}
  - name: odometry
    type: sim.odometry
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed)}
    outputs: {ODOM: odom, ORIGIN: geo/origin}
  - name: truth
    type: sim.ground_truth
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed)}

  - name: detector
    type: detector.oracle
    options: {seed: $(detector_seed)}
    inputs: {TRUTH: camera/truth, TRIGGER: lidar/objects}
    outputs: {DETECTIONS: detections}

  - name: fusion
    subgraph: subgraphs/fusion.yaml
    options: {iou_kind: $(iou_kind), box_margin: $(box_margin)}
    inputs: {OBJECTS: lidar/objects, DETECTIONS: detections, INFO: camera/info, ODOM: odom, ORIGIN: geo/origin}
    outputs: {CONTOURS: contours, MATCHES: matches, TRACKED: tracked, ACTIVE: roadworks/active,
              FINISHED: roadworks/finished}

  - name: outputs
    subgraph: subgraphs/outputs.yaml
    options: {video: $(video)}
    inputs: {ACTIVE: roadworks/active, FINISHED: roadworks/finished, DETECTIONS: detections, CONTOURS: contours,
             IMAGE: camera/image, INFO: camera/info, ODOM: odom,
             ORIGIN: geo/origin}
