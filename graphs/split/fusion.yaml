description: The fusion and outputs of the split drive (third of three processes; see sensors.yaml)
progress: lidar/objects
parameters:
  domain: 0
  transport: default
  wait_s: 120
nodes:
  - name: objects_in
    type: dds.lidar_objects_in
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, queue: 0,
              end_with_publisher: true, wait_for_publisher_s: $(wait_s)}
    outputs: {OBJECTS: lidar/objects}
  - name: detections_in
    type: dds.detections_in
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, queue: 0,
              end_with_publisher: true, wait_for_publisher_s: $(wait_s)}
    outputs: {DETECTIONS: detections}
  - name: info_in
    type: dds.camera_info_in
    # The simulator's MadeInGermany camera mount (CameraInfo does not carry it).
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, queue: 0,
              end_with_publisher: true, wait_for_publisher_s: $(wait_s), mount_position: [1.60, 0.0, 1.40],
              mount_angles_deg: [0.0, 2.0, 0.0]}
    outputs: {INFO: camera/info}
  - name: odom_in
    type: dds.odometry_in
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, queue: 0,
              end_with_publisher: true, wait_for_publisher_s: $(wait_s)}
    outputs: {ODOM: odom}
  - name: origin_in
    type: dds.geo_origin_in
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, queue: 0,
              end_with_publisher: true, wait_for_publisher_s: $(wait_s)}
    outputs: {ORIGIN: geo/origin}
  - name: fusion
    subgraph: ../subgraphs/fusion.yaml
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
