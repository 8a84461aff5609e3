description: The simulated drive's finished roadworks as geometry_msgs/PolygonStamped hulls over DDS (tests/dds)
parameters:
  domain: 0
  scenario: ../../../scenarios/urban_lane_closure.yaml
nodes:
  - name: rig
    subgraph: ../../../graphs/subgraphs/sim_rig.yaml
    options: {scenario: $(scenario), render: false}
    outputs: {IMAGE: camera/image, INFO: camera/info, TRUTH: camera/truth, OBJECTS: lidar/objects, ODOM: odom,
              ORIGIN: geo/origin}
  - name: detector
    type: detector.oracle
    inputs: {TRUTH: camera/truth, TRIGGER: lidar/objects}
    outputs: {DETECTIONS: detections}
  - name: fusion
    subgraph: ../../../graphs/subgraphs/fusion.yaml
    options: {iou_kind: width}
    inputs: {OBJECTS: lidar/objects, DETECTIONS: detections, INFO: camera/info, ODOM: odom, ORIGIN: geo/origin}
    outputs: {CONTOURS: contours, MATCHES: matches, TRACKED: tracked, ACTIVE: roadworks/active,
              FINISHED: roadworks/finished}
  - name: hulls
    type: dds.roadwork_hulls_out
    options: {domain: $(domain), transport: loopback, depth: 0}
    inputs: {ROADWORKS: roadworks/finished}
