# A barrier-only closure of the right lane through a right bend, with the row following the
# curve: long fused LiDAR contours that bend.
name: curve_barrier_closure
description: Right bend (R 120 m), right lane closed by a continuous barrier row
seed: 141
origin: {latitude: 52.46310, longitude: 13.38340, altitude: 44}
scenery: {style: suburban}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 2
    lanes_left: 1
    lane_width: 3.25
    sidewalk_right: 2.5
    verge_right: 2.0
    verge_left: 2.5
    segments:
      - straight: 100
      - arc: {length: 120, radius: 120, turn: right}
      - straight: 100
route: {road: main, lane: 2, from: 10, to: 310, speed_kmh: 50}
sites:
  - name: curved_barriers
    type: lane_closure
    generator: lane_closure
    from: 95
    length: 100
    taper: 12
    element: barrier
distractors:
  - {class: parked_car, s: 250, d: -7.6}
