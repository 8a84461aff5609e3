# The 100 m row of barrier_row_100m.yaml, ten times as long, for bench_fusion_replay: per-frame
# work must depend on the objects near the car, not on how far the open site has grown.
name: barrier_row_1km
description: 1 km barrier row closing the right lane
seed: 93
origin: {latitude: 52.47720, longitude: 13.43510, altitude: 40}
scenery: {style: urban}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 2
    lanes_left: 0
    lane_width: 3.25
    sidewalk_right: 3.0
    sidewalk_left: 3.0
    verge_right: 1.0
    verge_left: 1.0
    segments: [{straight: 1200}]
route: {road: main, lane: 2, from: 10, to: 1190, speed_kmh: 50}
sites:
  - name: barrier_row
    type: lane_closure
    generator: lane_closure
    side: right
    from: 90
    length: 1000
    taper: 10
    element: barrier
    offset: 0.2
