# A continuous barrier row right beside the ego lane, 0.8 m from the car's side: close by it
# runs out of the camera's view, the case where contour projection interpolates a point at the
# image border.
name: barrier_row_close
description: 80 m barrier row closing the right lane, right next to the car
seed: 91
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
    segments: [{straight: 280}]
route: {road: main, lane: 2, from: 10, to: 270, speed_kmh: 50}
sites:
  - name: barrier_row
    type: lane_closure
    generator: lane_closure
    side: right
    from: 90
    length: 80
    taper: 10
    element: barrier
    offset: 0.2
