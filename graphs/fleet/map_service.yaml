description: The fleet map service - three vehicles' finished roadworks and tracks over DDS (one partition each, graphs/fleet/vehicle.yaml) merged into one map store
# roadwork run --realtime graphs/fleet/map_service.yaml --out out/fleet/map [--set store=postgres:...]
# For another fleet, add or remove vehicle_feed nodes. Each vehicle's track is checked for gone
# sites when the service ends. Simulated vehicles count time from 0, so their drives' start
# times are given here; a ROS 2 vehicle's stamps are UTC already ("").
progress: car_a/finished
parameters:
  store: map.gpkg         # relative to --out, or postgresql://... / postgres:KEY=VALUE ...
  domain: 0
  transport: default
  wait_s: 600             # how long a vehicle may take to appear
  car_a: car-a
  car_b: car-b
  car_c: car-c
  car_a_start: ""
  car_b_start: ""
  car_c_start: ""
nodes:
  - name: car_a
    subgraph: vehicle_feed.yaml
    options: {vehicle: $(car_a), drive_start_utc: $(car_a_start), store: $(store), domain: $(domain),
              transport: $(transport), wait_s: $(wait_s)}
  - name: car_b
    subgraph: vehicle_feed.yaml
    options: {vehicle: $(car_b), drive_start_utc: $(car_b_start), store: $(store), domain: $(domain),
              transport: $(transport), wait_s: $(wait_s)}
  - name: car_c
    subgraph: vehicle_feed.yaml
    options: {vehicle: $(car_c), drive_start_utc: $(car_c_start), store: $(store), domain: $(domain),
              transport: $(transport), wait_s: $(wait_s)}
