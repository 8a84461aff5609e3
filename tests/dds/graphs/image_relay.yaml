description: sensor_msgs/Image from one DDS topic to another through the graph (tests/dds)
parameters:
  domain: 0
  transport: loopback
  count: 10
  transient_local: false  # true: messages sent before this graph's reader matched still arrive
nodes:
  - name: camera_in
    type: dds.image_in
    options: {domain: $(domain), transport: $(transport), topic: /vehicle/image, max_messages: $(count),
              idle_timeout_s: 15, transient_local: $(transient_local)}
    outputs: {IMAGE: image}
  - name: camera_out
    type: dds.image_out
    options: {domain: $(domain), transport: $(transport), topic: /roadwork/image,
              transient_local: $(transient_local), wait_for_readers: 1}
    inputs: {IMAGE: image}
