description: Simulator (MadeInGermany rig) + oracle detector + the paper's fusion, with the ECU's objects recorded as an IDC file
# roadwork run graphs/sim_record_idc.yaml --out DIR  ->  DIR/objects.idc, roadworks.geojson, summary.txt, annotated.avi,
#   truth.geojson: graphs/sim_oracle.yaml plus an ibeo.idc_writer on lidar/objects (what an Ibeo ECU records)
# Replay it: roadwork run tests/ibeo/graphs/idc_replay.yaml --set idc=DIR/objects.idc --out DIR2 (the same roadworks)
# Fast runs (tests): --set render=false --set video=""
progress: lidar/objects
parameters:
  scenario: ../scenarios/urban_lane_closure.yaml
  speed_kmh: 0          # 0: the scenario's speed profile; the study drives 30/50/80/100
  seed: -1              # simulator seed; -1: the scenario's
  noise_m: -1           # LiDAR contour noise SD (m); -1: the scenario's (0.10)
  render: true          # false: no camera frames (the oracle needs none), no video frames
  video: annotated.avi  # "" = no video
  detector_seed: 0
  # As in sim_oracle.yaml: width-only IoU with the ground line checked (docs/pipeline.md).
  iou_kind: width
  box_margin: 0.0
  idc: objects.idc      # the recording, in the output folder
  device_id: 1          # device id of the ECU in the data headers
  # NTP time of the drive's timestamp 0 (unix s): a fixed date, so that a scenario always records
  # the same bytes. 2024-01-01 00:00 UTC.
  start_unix_s: 1704067200
nodes:
  - name: rig
    subgraph: subgraphs/sim_rig.yaml
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed), noise_m: $(noise_m), render: $(render)}
    outputs: {IMAGE: camera/image, INFO: camera/info, TRUTH: camera/truth, OBJECTS: lidar/objects, ODOM: odom,
              ORIGIN: geo/origin}

  # The paper's camera processing: one detection pass per LiDAR scan, on the latest frame.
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

  # Every ECU scan as one 0x2280 message (floats: contour points keep about 1e-6 m at 50 m).
  - name: idc
    type: ibeo.idc_writer
    options: {file: $(idc), device_id: $(device_id), start_unix_s: $(start_unix_s)}
    inputs: {OBJECTS: lidar/objects}
