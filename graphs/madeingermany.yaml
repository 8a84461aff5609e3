description: The paper's vehicle - camera, six LUX LiDARs fused by the ECU, odometry - with the YOLO detector, the paper's fusion and outputs
# Sources: the `rig` node stands for the car's sensors and is the only part to swap. Here it is
# the simulated MadeInGermany rig; for recorded or live data replace it by nodes producing the
# same streams (see docs/pipeline.md, "Swapping the sources"):
#   camera/image   IMAGE          1820x940 frames          (camera driver, rosbag2 or DDS reader)
#   camera/info    CAMERA_INFO    calibration, stamped with each frame
#   lidar/objects  LIDAR_OBJECTS  LUX ECU object lists     (Ibeo ECU reader, rosbag2 or DDS reader)
#   odom           ODOMETRY       pose in the local frame, speed, yaw rate
#   geo/origin     GEO_ORIGIN     WGS84 of the local frame's origin (first GNSS fix)
# and drop the simulator's ground-truth writer that comes with the rig subgraph.
# Needs the embedded model models/roadwork_yolo_raw.onnx (docs/detector.md).
progress: lidar/objects
parameters:
  scenario: ../scenarios/urban_lane_closure.yaml   # only while the rig is simulated
  speed_kmh: 0
  model: ../models/roadwork_yolo_raw.onnx  # raw head maps, decoded in C++: faster than the decoded graph (models/README.md)
  video: annotated.avi
  iou_kind: width   # see sim_oracle.yaml; full = the paper's matcher exactly
  box_margin: 0.0
nodes:
  - name: rig
    subgraph: subgraphs/sim_rig.yaml
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh)}
    outputs: {IMAGE: camera/image, INFO: camera/info, TRUTH: camera/truth, OBJECTS: lidar/objects, ODOM: odom,
              ORIGIN: geo/origin}

  # The camera frame is processed only when a LiDAR scan arrives (the paper's dataflow).
  - name: detector
    type: detector.yolo_opencv
    options: {model: $(model)}
    inputs: {IMAGE: camera/image, TRIGGER: lidar/objects}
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
