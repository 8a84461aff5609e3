description: A recorded drive (rosbag2, sqlite3 or MCAP) through the paper's fusion, to GeoJSON and summary
# roadwork run graphs/bag_oracle.yaml --set bag=DIR/drive --out DIR2
# Recorded rate instead of as fast as possible: add --realtime (--speed 1).
progress: lidar/objects
parameters:
  bag: ../out/sim_record/drive
  # The camera's mount in the vehicle frame, which CameraInfo does not carry (a ROS 2 car keeps
  # it in TF): here the simulator's MadeInGermany rig.
  mount_position: [1.60, 0.0, 1.40]
  mount_angles_deg: [0.0, 2.0, 0.0]   # yaw, pitch (down +), roll
nodes:
  - name: player
    type: bag.player
    options: {bag: $(bag), mount_position: $(mount_position), mount_angles_deg: $(mount_angles_deg)}
    outputs: {OBJECTS: lidar/objects, DETECTIONS: detections, INFO: camera/info, ODOM: odom, ORIGIN: geo/origin}
  - name: fusion
    subgraph: subgraphs/fusion.yaml
    options: {iou_kind: width}
    inputs: {OBJECTS: lidar/objects, DETECTIONS: detections, INFO: camera/info, ODOM: odom, ORIGIN: geo/origin}
    outputs: {CONTOURS: contours, MATCHES: matches, TRACKED: tracked, ACTIVE: roadworks/active,
              FINISHED: roadworks/finished}
  - name: geojson
    type: output.geojson
    inputs: {FINISHED: roadworks/finished}
  # Where and when the car drove (its stamps are UTC): `roadwork map ingest` needs it for gone sites.
  - name: track
    type: output.track
    inputs: {ODOM: odom, ORIGIN: geo/origin}
  - name: summary
    type: output.summary
    inputs: {ACTIVE: roadworks/active, FINISHED: roadworks/finished}
