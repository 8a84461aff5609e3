description: Simulated spinning-LiDAR scans recorded into a bag as sensor_msgs/PointCloud2 (tests/dds)
parameters:
  scenario: ../../../scenarios/urban_lane_closure.yaml
  storage: mcap
  compression: none
  preset: "64"
nodes:
  - name: lidar
    type: sim.spinning_lidar
    # A short, coarse drive: 250 km/h through the scenario, 1-degree steps (a bag of ~20 MB).
    options: {scenario: $(scenario), preset: $(preset), speed_kmh: 250, azimuth_step_deg: 1.0}
    outputs: {CLOUD: lidar/cloud}
  - name: recorder
    type: bag.recorder
    options: {bag: clouds, storage: $(storage), compression: $(compression)}
    inputs: {CLOUD: lidar/cloud}
