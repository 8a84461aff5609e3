# A short temporary closure marked by traffic cones only (RSA: cones for short temporary sites).
# The LUX ECU reports cones only near, the paper's named limitation.
name: cone_temporary
description: 30 m right-lane closure with traffic cones, taper with 1 m lateral steps
seed: 81
origin: {latitude: 52.50120, longitude: 13.30470, altitude: 37}
scenery: {style: urban, density: 0.7}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 2
    lanes_left: 1
    lane_width: 3.25
    sidewalk_right: 3.0
    sidewalk_left: 3.0
    verge_right: 1.0
    verge_left: 1.0
    segments: [{straight: 240}]
route: {road: main, lane: 2, from: 10, to: 230, speed_kmh: 50}
sites:
  - name: cones
    type: cone_closure
    generator: cone_closure
    from: 100
    length: 30
    taper: 9
    spacing: 3
distractors:
  - {class: bin, s: 150, d: -8.6}
  - {class: parked_car, s: 70, d: -8.0}
