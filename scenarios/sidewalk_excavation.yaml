# Excavation on the sidewalk along the kerb, fenced by barriers; a red/white bollard row and a
# wall behind it make the scene busy.
name: sidewalk_excavation
description: Barrier enclosure on the sidewalk of a two-way street
seed: 121
origin: {latitude: 52.48880, longitude: 13.42430, altitude: 39}
scenery: {style: urban}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 1
    lanes_left: 1
    lane_width: 3.25
    sidewalk_right: 4.0
    sidewalk_left: 3.0
    verge_right: 1.0
    verge_left: 1.0
    segments: [{straight: 260}]
route: {road: main, lane: 1, from: 10, to: 250, speed_kmh: 50}
sites:
  - name: sidewalk_pit
    type: excavation
    generator: excavation
    from: 100
    length: 24
    lateral: [-7.0, -3.45]
distractors:
  - {class: wall, from: 60, to: 200, d: -8.1, height: 2.0}
  - {class: post, from: 140, to: 160, d: -3.5, spacing: 2}
