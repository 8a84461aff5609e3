# Urban lane closure: the right lane of a two-lane one-way street is closed with vertical panels
# (pass left) at RSA spacing, with a barrier-enclosed work area behind the panel line.
name: urban_lane_closure
description: Right lane closed by pass-left panels with warning lights, barrier work area behind
seed: 11
origin: {latitude: 52.51250, longitude: 13.32700, altitude: 40}
lighting: {brightness: 1.0, variation: 0.08, sun_azimuth_deg: 150, sun_elevation_deg: 35}
scenery: {style: urban, density: 1.0}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 2
    lanes_left: 0
    lane_width: 3.25
    sidewalk_right: 3.0
    sidewalk_left: 3.0
    verge_right: 1.5
    verge_left: 1.5
    segments:
      - straight: 270
route:
  road: main
  lane: 2
  from: 10
  to: 260
  speed_kmh: 50
sites:
  - name: closure
    type: lane_closure
    generator: lane_closure
    from: 90
    length: 70
    side: right
    taper: 15
    element: panel
    spacing: 10
    lights: true
    work_area: barrier
distractors:
  - {class: parked_car, s: 60, d: -7.1}
  - {class: bin, s: 200, d: -8.5}
  - {class: pole, s: 120, d: -10.3}
