# A 100 m barrier row closing the right lane of a straight road, for bench_fusion_replay: the
# per-frame cost of tracker and aggregator beside it is the baseline barrier_row_1km.yaml is held
# to (the same site, ten times as long, must cost the same per frame).
name: barrier_row_100m
description: 100 m barrier row closing the right lane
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
    segments: [{straight: 300}]
route: {road: main, lane: 2, from: 10, to: 290, speed_kmh: 50}
sites:
  - name: barrier_row
    type: lane_closure
    generator: lane_closure
    side: right
    from: 90
    length: 100
    taper: 10
    element: barrier
    offset: 0.2
