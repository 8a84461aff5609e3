# Trap: no roadwork. Orange waste bins along the sidewalks and at the kerb, a few bollards.
name: trap_orange_bins
description: No roadwork; orange waste bins on the sidewalks, bollards, parked cars
seed: 211
origin: {latitude: 52.49210, longitude: 13.39080, altitude: 37}
scenery: {style: urban}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 1
    lanes_left: 1
    lane_width: 3.25
    sidewalk_right: 3.5
    sidewalk_left: 3.5
    verge_right: 1.0
    verge_left: 1.0
    segments: [{straight: 240}]
route: {road: main, lane: 1, from: 10, to: 230, speed_kmh: 50}
distractors:
  - {class: bin, from: 70, to: 130, d: -4.0, spacing: 12}
  - {class: bin, from: 90, to: 150, d: 4.0, spacing: 15}
  - {class: bin, s: 170, d: -6.2}
  - {class: bin, s: 171, d: -5.4}
  - {class: post, from: 180, to: 190, d: -3.6, spacing: 2}
  - {class: parked_car, s: 60, d: 4.6}
