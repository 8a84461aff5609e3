# A narrowing in a left bend with panels on both sides of the road: pass-left panels close the
# right lane, pass-right panels the left lane. The paper's rule merges panels across the road in
# a bend into one roadwork; these are two sites.
name: bend_both_sides
description: Left bend (R 70 m), right and left lanes closed by panels on both sides of the road
seed: 61
origin: {latitude: 52.45120, longitude: 13.29350, altitude: 48}
lighting: {brightness: 0.95, sun_azimuth_deg: 250, sun_elevation_deg: 30}
scenery: {style: suburban}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 3
    lanes_left: 0
    lane_width: 3.25
    verge_right: 2.5
    verge_left: 2.5
    segments:
      - straight: 100
      - arc: {angle_deg: 90, radius: 70, turn: left}
      - straight: 100
route: {road: main, lane: 2, from: 10, to: 300, speed_kmh: 50}
sites:
  - name: right_side
    type: lane_closure
    generator: lane_closure
    side: right
    from: 95
    length: 100
    taper: 10
    spacing: 10
  - name: left_side
    type: lane_closure
    generator: lane_closure
    side: left
    from: 110
    length: 90
    taper: 10
    spacing: 10
