description: A car with a camera and one spinning LiDAR (no ECU) - point clouds to objects on PCL, the paper's fusion, GeoJSON, summary and video
# roadwork run graphs/pointcloud_vehicle.yaml --out DIR [--set detector=oracle] [--set preset=64]
# The fusion and outputs are those of graphs/sim_demo.yaml; only the rig differs (docs/lidar.md).
progress: lidar/objects
parameters:
  scenario: ../scenarios/urban_lane_closure.yaml
  speed_kmh: 0          # 0: the scenario's speed profile
  seed: -1              # simulator seed; -1: the scenario's
  preset: "128"         # spinning LiDAR: 128 or 64 beams
  range_noise_m: 0.03   # range noise SD along each beam (m)
  detector: model       # model: the embedded YOLO network; oracle: ground truth + noise (no frames needed)
  model: ../models/roadwork_yolo_raw.onnx
  render: true          # false: no camera frames (only with detector=oracle)
  video: annotated.avi  # "" = no video
  detector_seed: 0
  fusion: subgraphs/fusion.yaml  # the paper's grouping; subgraphs/fusion_curve_aware.yaml: curve-aware
  iou_kind: width       # as in graphs/sim_demo.yaml
  box_margin: 0.0
nodes:
  - name: rig
    subgraph: subgraphs/sim_pointcloud_rig.yaml
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), seed: $(seed), render: $(render), preset: $(preset),
              range_noise_m: $(range_noise_m)}
    outputs: {IMAGE: camera/image, INFO: camera/info, TRUTH: camera/truth, CLOUD: lidar/cloud,
              OBJECTS: lidar/objects, ODOM: odom, ORIGIN: geo/origin}

  # One detection pass per LiDAR scan, on the latest frame.
  - name: detector
    subgraph: subgraphs/detect_$(detector).yaml
    options: {seed: $(detector_seed), model: $(model)}
    inputs: {IMAGE: camera/image, TRUTH: camera/truth, TRIGGER: lidar/objects}
    outputs: {DETECTIONS: detections}

  - name: fusion
    subgraph: $(fusion)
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
