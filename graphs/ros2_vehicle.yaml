description: A ROS 2 car's topics (camera, calibration, odometry, ECU objects, geo origin) through the YOLO detector and the paper's fusion
# The car publishes its ROS 2 topics; this graph needs no ROS installed (docs/ros2.md):
#   /camera/image_raw        sensor_msgs/msg/Image (bgr8, rgb8, mono8)
#   /camera/camera_info      sensor_msgs/msg/CameraInfo (the mount: the parameters below)
#   /odom                    nav_msgs/msg/Odometry, pose in the local frame
#   /lux/objects             roadwork_msgs/msg/LidarObjects (the Ibeo ECU's object lists)
#   /roadwork/geo_origin     roadwork_msgs/msg/GeoOrigin (latched)
# and gets back /roadwork/finished (roadwork_msgs/msg/Roadworks, latched) and /roadwork/hulls
# (geometry_msgs/msg/PolygonStamped, one a site, for RViz) besides the files.
#   roadwork run graphs/ros2_vehicle.yaml --realtime --speed 0 --out out/car     (Ctrl-C ends it)
# A car with a compressed camera stream: type dds.compressed_image_in, topic /camera/image_raw/compressed.
progress: lidar/objects
parameters:
  domain: 0                 # ROS_DOMAIN_ID
  transport: default        # UDP and shared memory, as ROS 2
  model: ../models/roadwork_yolo_raw.onnx
  mount_position: [1.60, 0.0, 1.40]   # camera in the vehicle frame (m): x forward, y left, z up
  mount_angles_deg: [0.0, 2.0, 0.0]   # yaw (left +), pitch (down +), roll
nodes:
  - name: camera
    type: dds.image_in
    options: {domain: $(domain), transport: $(transport), topic: /camera/image_raw, queue: 4}
    outputs: {IMAGE: camera/image}
  - name: calibration
    type: dds.camera_info_in
    options: {domain: $(domain), transport: $(transport), topic: /camera/camera_info,
              mount_position: $(mount_position), mount_angles_deg: $(mount_angles_deg)}
    outputs: {INFO: camera/info}
  - name: odometry
    type: dds.odometry_in
    options: {domain: $(domain), transport: $(transport), topic: /odom}
    outputs: {ODOM: odom}
  - name: ecu
    type: dds.lidar_objects_in
    options: {domain: $(domain), transport: $(transport), topic: /lux/objects}
    outputs: {OBJECTS: lidar/objects}
  - name: origin
    type: dds.geo_origin_in
    options: {domain: $(domain), transport: $(transport), topic: /roadwork/geo_origin}
    outputs: {ORIGIN: geo/origin}

  - name: detector
    type: detector.yolo_opencv
    options: {model: $(model)}
    inputs: {IMAGE: camera/image, TRIGGER: lidar/objects}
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
  # Where and when the car drove (its stamps are UTC): `roadwork map ingest` needs it for gone sites.
  - name: track
    type: output.track
    inputs: {ODOM: odom, ORIGIN: geo/origin}
  - name: summary
    type: output.summary
    inputs: {ACTIVE: roadworks/active, FINISHED: roadworks/finished}
  - name: report
    type: dds.finished_roadworks_out
    options: {domain: $(domain), transport: $(transport)}
    inputs: {ROADWORKS: roadworks/finished}
  - name: hulls
    type: dds.roadwork_hulls_out
    options: {domain: $(domain), transport: $(transport)}
    inputs: {ROADWORKS: roadworks/finished}
