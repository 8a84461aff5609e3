description: The simulated drive's sensors, published over DDS (first of three processes; see detector.yaml, fusion.yaml)
# One drive over three processes joined by topics (docs/graph-files.md, "Graphs over several processes"):
#   roadwork run graphs/split/sensors.yaml  --out out/split/sensors  &
#   roadwork run graphs/split/detector.yaml --out out/split/detector &
#   roadwork run graphs/split/fusion.yaml   --out out/split/fusion
# in any order, on one machine or several (same `domain`). fusion's roadworks.geojson is what
# graphs/sim_oracle.yaml writes in one process. Every publisher waits for its readers, keeps all
# it sent (transient local, keep all) and waits at the end until they have it, so no message
# is lost whichever process starts last.
progress: lidar/objects
parameters:
  scenario: ../../scenarios/urban_lane_closure.yaml
  speed_kmh: 0
  domain: 0
  transport: default   # loopback: this machine only; shm: shared memory
  wait_s: 120          # how long a publisher waits for its readers
nodes:
  - name: rig
    subgraph: ../subgraphs/sim_rig.yaml
    options: {scenario: $(scenario), speed_kmh: $(speed_kmh), render: false}
    outputs: {IMAGE: camera/image, INFO: camera/info, TRUTH: camera/truth, OBJECTS: lidar/objects, ODOM: odom,
              ORIGIN: geo/origin}
  # LiDAR objects go to the detector (trigger) and the fusion: two readers.
  - name: objects_out
    type: dds.lidar_objects_out
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, wait_for_readers: 2,
              wait_for_readers_s: $(wait_s)}
    inputs: {OBJECTS: lidar/objects}
  - name: truth_out
    type: dds.truth_out
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, wait_for_readers: 1,
              wait_for_readers_s: $(wait_s)}
    inputs: {TRUTH: camera/truth}
  - name: info_out
    type: dds.camera_info_out
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, wait_for_readers: 1,
              wait_for_readers_s: $(wait_s)}
    inputs: {INFO: camera/info}
  - name: odom_out
    type: dds.odometry_out
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, wait_for_readers: 1,
              wait_for_readers_s: $(wait_s)}
    inputs: {ODOM: odom}
  - name: origin_out
    type: dds.geo_origin_out
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, wait_for_readers: 1,
              wait_for_readers_s: $(wait_s)}
    inputs: {ORIGIN: geo/origin}
