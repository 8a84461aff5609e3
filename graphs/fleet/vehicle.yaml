description: A fleet vehicle - a simulated drive (oracle detector, the paper's fusion) that keeps its own outputs and publishes its finished roadworks, odometry and geo origin to the map service over DDS
# Each vehicle publishes in its own DDS partition (its name), so one map service tells them apart:
#   roadwork run --realtime graphs/fleet/map_service.yaml --out out/fleet/map &
#   roadwork run graphs/fleet/vehicle.yaml --out out/fleet/car-a --set vehicle=car-a
# docs/map-service.md has the whole workflow.
progress: lidar/objects
parameters:
  scenario: ../../scenarios/urban_lane_closure.yaml
  speed_kmh: 0
  vehicle: car-a          # the DDS partition and the name in its own output files
  drive_start_utc: ""     # UTC of the drive's start; "" = when the run started
  domain: 0
  transport: default      # loopback: this machine only; shm: shared memory
  wait_s: 120             # how long the publishers wait for the map service
nodes:
  - name: rig
    subgraph: ../subgraphs/sim_rig.yaml
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), render: false}
    outputs: {IMAGE: camera/image, INFO: camera/info, TRUTH: camera/truth, OBJECTS: lidar/objects, ODOM: odom,
              ORIGIN: geo/origin}
  - name: detector
    subgraph: ../subgraphs/detect_oracle.yaml
    inputs: {IMAGE: camera/image, TRUTH: camera/truth, TRIGGER: lidar/objects}
    outputs: {DETECTIONS: detections}
  - name: fusion
    subgraph: ../subgraphs/fusion.yaml
    options: {iou_kind: width}
    inputs: {OBJECTS: lidar/objects, DETECTIONS: detections, INFO: camera/info, ODOM: odom, ORIGIN: geo/origin}
    outputs: {CONTOURS: contours, MATCHES: matches, TRACKED: tracked, ACTIVE: roadworks/active,
              FINISHED: roadworks/finished}
  - name: geojson
    type: output.geojson
    options: {vehicle: $(vehicle), drive_start_utc: $(drive_start_utc)}
    inputs: {FINISHED: roadworks/finished}
  - name: track
    type: output.track
    options: {vehicle: $(vehicle), drive_start_utc: $(drive_start_utc)}
    inputs: {ODOM: odom, ORIGIN: geo/origin}
  # To the map service. Every publisher keeps all it sent (transient local, keep all), waits for
  # its reader and, at the end, until the reader has it: no roadwork is lost whoever starts first.
  - name: finished_out
    type: dds.finished_roadworks_out
    options: {domain: $(domain), transport: $(transport), partition: $(vehicle), depth: 0, transient_local: true,
              wait_for_readers: 1, wait_for_readers_s: $(wait_s)}
    inputs: {ROADWORKS: roadworks/finished}
  - name: odom_out
    type: dds.odometry_out
    options: {domain: $(domain), transport: $(transport), partition: $(vehicle), depth: 0, transient_local: true,
              wait_for_readers: 1, wait_for_readers_s: $(wait_s)}
    inputs: {ODOM: odom}
  - name: origin_out
    type: dds.geo_origin_out
    options: {domain: $(domain), transport: $(transport), partition: $(vehicle), depth: 0, transient_local: true,
              wait_for_readers: 1, wait_for_readers_s: $(wait_s)}
    inputs: {ORIGIN: geo/origin}
