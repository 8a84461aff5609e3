description: nav_msgs/Odometry from one DDS topic to another through the graph (tests/dds)
parameters:
  domain: 0
  transport: loopback
  count: 10
  transient_local: false  # true: messages sent before this graph's reader matched still arrive
  partition: ""
nodes:
  - name: odom_in
    type: dds.odometry_in
    options: {domain: $(domain), transport: $(transport), topic: /vehicle/odom, max_messages: $(count),
              idle_timeout_s: 15, transient_local: $(transient_local),
              partition: $(partition)}
    outputs: {ODOM: odom}
  - name: odom_out
    type: dds.odometry_out
    options: {domain: $(domain), transport: $(transport), topic: /roadwork/odom, frame_id: map,
              transient_local: $(transient_local), wait_for_readers: 1}
    inputs: {ODOM: odom}
