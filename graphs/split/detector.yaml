description: The detector of the split drive (second of three processes; see sensors.yaml)
parameters:
  domain: 0
  transport: default
  wait_s: 120   # how long to wait for the sensors process to appear
nodes:
  - name: truth_in
    type: dds.truth_in
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, queue: 0,
              end_with_publisher: true, wait_for_publisher_s: $(wait_s)}
    outputs: {TRUTH: camera/truth}
  - name: objects_in
    type: dds.lidar_objects_in
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, queue: 0,
              end_with_publisher: true, wait_for_publisher_s: $(wait_s)}
    outputs: {OBJECTS: lidar/objects}
  - name: detector
    type: detector.oracle
    inputs: {TRUTH: camera/truth, TRIGGER: lidar/objects}
    outputs: {DETECTIONS: detections}
  - name: detections_out
    type: dds.detections_out
    options: {domain: $(domain), transport: $(transport), depth: 0, transient_local: true, wait_for_readers: 1,
              wait_for_readers_s: $(wait_s)}
    inputs: {DETECTIONS: detections}
