# Memory benchmark drive: a 2.2 km ring road with three sites, driven for 47 laps (about 2 h at
# 50 km/h). The simulator builds the world once; nothing grows with the laps.
name: long_loop_2h
description: Ring road with three sites, 47 laps (~102 km, ~2 h at 50 km/h)
tags: [long]
seed: 301
origin: {latitude: 52.43010, longitude: 13.52950, altitude: 45}
scenery: {style: suburban, density: 0.6}
rig: {preset: madeingermany}
roads:
  - id: ring
    lanes_right: 2
    lanes_left: 0
    lane_width: 3.25
    sidewalk_right: 3.0
    verge_right: 1.5
    verge_left: 2.0
    segments:
      - straight: 300
      - arc: {angle_deg: 90, radius: 150, turn: left}
      - straight: 300
      - arc: {angle_deg: 90, radius: 150, turn: left}
      - straight: 300
      - arc: {angle_deg: 90, radius: 150, turn: left}
      - straight: 300
      - arc: {angle_deg: 90, radius: 150, turn: left}
route: {road: ring, lane: 2, from: 0, laps: 47, speed_kmh: 50}
sites:
  - name: closure
    type: lane_closure
    generator: lane_closure
    from: 120
    length: 70
    taper: 15
    lights: true
  - name: excavation
    type: excavation
    generator: excavation
    from: 600
    length: 16
    lateral: [-9.2, -6.9]
  - name: cones
    type: cone_closure
    generator: cone_closure
    from: 1250
    length: 24
    taper: 9
distractors:
  - {class: parked_car, s: 900, d: -8.0}
  - {class: bin, s: 1600, d: -8.6}
