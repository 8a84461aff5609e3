description: One vehicle's finished roadworks, odometry and geo origin from DDS (its partition) into the map store
parameters:
  vehicle: car-a          # the vehicle's DDS partition and its name in the map
  drive_start_utc: ""     # UTC of the vehicle's sensor time 0; "" = its stamps are UTC (ROS 2) or the run's start
  store: map.gpkg
  domain: 0
  transport: default
  wait_s: 600
nodes:
  - name: finished
    type: dds.finished_roadworks_in
    options: {domain: $(domain), transport: $(transport), partition: $(vehicle), depth: 0, transient_local: true,
              queue: 0, end_with_publisher: true, wait_for_publisher_s: $(wait_s)}
    outputs: {ROADWORKS: finished}
  - name: odom
    type: dds.odometry_in
    options: {domain: $(domain), transport: $(transport), partition: $(vehicle), depth: 0, transient_local: true,
              queue: 0, end_with_publisher: true, wait_for_publisher_s: $(wait_s)}
    outputs: {ODOM: odom}
  - name: origin
    type: dds.geo_origin_in
    options: {domain: $(domain), transport: $(transport), partition: $(vehicle), depth: 0, transient_local: true,
              queue: 0, end_with_publisher: true, wait_for_publisher_s: $(wait_s)}
    outputs: {ORIGIN: origin}
  - name: map
    type: output.map
    options: {store: $(store), vehicle: $(vehicle), drive_start_utc: $(drive_start_utc)}
    inputs: {FINISHED: finished, ODOM: odom, ORIGIN: origin}
