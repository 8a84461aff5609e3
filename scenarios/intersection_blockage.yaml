# Intersection blockage: the mouth of a side street on the right is closed by a barrier
# enclosure; the ego drives straight past on the main street.
name: intersection_blockage
description: Side street closed at the junction by a barrier enclosure
seed: 41
origin: {latitude: 52.49870, longitude: 13.34610, altitude: 36}
scenery: {style: urban}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 1
    lanes_left: 1
    lane_width: 3.25
    sidewalk_right: 3.0
    sidewalk_left: 3.0
    verge_right: 1.0
    verge_left: 1.0
    segments: [{straight: 300}]
  - id: side
    branch: {road: main, s: 150, side: right}
    lanes_right: 1
    lanes_left: 1
    lane_width: 3.0
    sidewalk_right: 2.5
    sidewalk_left: 2.5
    segments: [{straight: 80}]
route: {road: main, lane: 1, from: 10, to: 290, speed_kmh: 50}
sites:
  - name: junction
    type: intersection_blockage
    generator: excavation
    road: side
    from: 4
    length: 8
    lateral: [-2.8, 2.8]
distractors:
  - {class: parked_car, s: 110, d: -4.4}
  - {class: bin, s: 175, d: -5.4}
  - {class: post, s: 146, d: -3.6}
