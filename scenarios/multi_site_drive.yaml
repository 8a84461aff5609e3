# Three sites on one drive, far enough apart (> 50 m without objects) to be finished one by one:
# a panel closure, an excavation on the sidewalk and a short cone closure.
name: multi_site_drive
description: Three sites in a row on a two-lane street with a gentle right bend
seed: 101
origin: {latitude: 52.54210, longitude: 13.35020, altitude: 42}
scenery: {style: urban}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 2
    lanes_left: 1
    lane_width: 3.25
    sidewalk_right: 4.0
    sidewalk_left: 3.0
    verge_right: 1.0
    verge_left: 1.0
    segments:
      - straight: 260
      - arc: {length: 120, radius: 400, turn: right}
      - straight: 300
route: {road: main, lane: 2, from: 10, to: 670, speed_kmh: 50}
sites:
  - name: panels
    type: lane_closure
    generator: lane_closure
    from: 90
    length: 60
    taper: 15
    spacing: 10
    lights: true
  - name: sidewalk_pit
    type: excavation
    generator: excavation
    from: 280
    length: 14
    lateral: [-9.8, -6.9]
  - name: cones
    type: cone_closure
    generator: cone_closure
    from: 470
    length: 24
    taper: 9
    spacing: 3
distractors:
  - {class: parked_car, s: 220, d: -8.2}
  - {class: bin, s: 400, d: -9.4}
  - {class: post, from: 540, to: 556, d: -6.8, spacing: 2}
