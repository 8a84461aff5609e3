# A deep barrier enclosure over the right lane and the sidewalk: its back row and its outer row
# stay hidden behind its own front and near rows, so only what a car-mounted sensor sees counts
# for the ground-truth reference points.
name: hidden_far_end
description: Deep excavation enclosure whose far end is hidden behind its own barriers
seed: 71
origin: {latitude: 52.53040, longitude: 13.41120, altitude: 34}
scenery: {style: urban}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 2
    lanes_left: 0
    lane_width: 3.25
    sidewalk_right: 3.5
    sidewalk_left: 3.0
    verge_right: 1.0
    verge_left: 1.0
    segments: [{straight: 290}]
route: {road: main, lane: 2, from: 10, to: 280, speed_kmh: 50}
sites:
  - name: deep_excavation
    type: excavation
    generator: excavation
    from: 100
    length: 30
    lateral: [-9.6, -3.7]
    objects:
      - {class: panel_pass_left, between: [[84, -6.2], [95, -3.7]], spacing: 3.7}
distractors:
  - {class: bin, s: 70, d: -8.5}
  - {class: parked_car, s: 170, d: -7.6}
