description: A simulated drive (oracle detector) recorded into a rosbag2 bag, with the fusion's roadworks
# roadwork run graphs/sim_record.yaml --out DIR  ->  DIR/drive (the bag), DIR/roadworks.geojson, summary.txt
# Replay it: roadwork run graphs/bag_oracle.yaml --set bag=DIR/drive --out DIR2 (the same roadworks)
progress: lidar/objects
parameters:
  scenario: ../scenarios/urban_lane_closure.yaml
  speed_kmh: 0
  storage: mcap         # or sqlite3
  compression: zstd     # MCAP chunks: none, zstd or lz4 (sqlite3: none)
  bag: drive            # bag folder in the output folder
  render: false         # true also records the camera images (large: 5 MB a frame)
nodes:
  - name: rig
    subgraph: subgraphs/sim_rig.yaml
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), render: $(render)}
    outputs: {IMAGE: camera/image, INFO: camera/info, TRUTH: camera/truth, OBJECTS: lidar/objects, ODOM: odom,
              ORIGIN: geo/origin}
  - name: detector
    type: detector.oracle
    inputs: {TRUTH: camera/truth, TRIGGER: lidar/objects}
    outputs: {DETECTIONS: detections}
  - name: fusion
    subgraph: subgraphs/fusion.yaml
    options: {iou_kind: width}
    inputs: {OBJECTS: lidar/objects, DETECTIONS: detections, INFO: camera/info, ODOM: odom, ORIGIN: geo/origin}
    outputs: {CONTOURS: contours, MATCHES: matches, TRACKED: tracked, ACTIVE: roadworks/active,
              FINISHED: roadworks/finished}
  - name: geojson
    type: output.geojson
    inputs: {FINISHED: roadworks/finished}
  - name: summary
    type: output.summary
    inputs: {ACTIVE: roadworks/active, FINISHED: roadworks/finished}
  - name: recorder
    type: bag.recorder
    options: {bag: $(bag), storage: $(storage), compression: $(compression)}
    inputs: {IMAGE: camera/image, OBJECTS: lidar/objects, DETECTIONS: detections, INFO: camera/info, ODOM: odom,
             ORIGIN: geo/origin, TRACKED: tracked, FINISHED: roadworks/finished}
