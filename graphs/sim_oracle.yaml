description: Simulator (MadeInGermany rig) + oracle detector + the paper's fusion + GeoJSON, summary and video
# roadwork run graphs/sim_oracle.yaml --out DIR  ->  DIR/roadworks.geojson, summary.txt, annotated.avi, truth.geojson
# Fast runs (tests): --set render=false --set video=""
progress: lidar/objects
parameters:
  scenario: ../scenarios/urban_lane_closure.yaml
  speed_kmh: 0          # 0: the scenario's speed profile; the study drives 30/50/80/100
  seed: -1              # simulator seed; -1: the scenario's
  noise_m: -1           # LiDAR contour noise SD (m); -1: the scenario's (0.10)
  render: true          # false: no camera frames (the oracle needs none), no video frames
  video: annotated.avi  # "" = no video
  vehicle: ""           # vehicle name for the map service; "" = this computer's host name
  drive_start_utc: ""   # UTC of the drive's start, e.g. 2026-05-04T08:00:00Z; "" = when the run started
  detector_seed: 0
  # The paper's full IoU against the assumed 1.60 m contour box can never match a 0.75 m cone
  # (IoU ~0.47 < 0.5); width-only IoU, with the ground line checked, finds them and adds no false
  # roadwork on the suite (docs/pipeline.md). --set iou_kind=full gives the paper's matcher.
  iou_kind: width
  box_margin: 0.0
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
    options: {video: $(video), vehicle: $(vehicle), drive_start_utc: $(drive_start_utc)}
    inputs: {ACTIVE: roadworks/active, FINISHED: roadworks/finished, DETECTIONS: detections, CONTOURS: contours,
             IMAGE: camera/image, INFO: camera/info, ODOM: odom,
             ORIGIN: geo/origin}
