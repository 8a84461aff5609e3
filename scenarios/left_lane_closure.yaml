# The left lane of a two-lane one-way street is closed by pass-right panels (traffic passes on
# their right) with a barrier work area behind them; the ego keeps to the right lane.
name: left_lane_closure
description: Left lane closed by pass-right panels with a barrier work area
seed: 111
origin: {latitude: 52.51660, longitude: 13.38860, altitude: 36}
scenery: {style: urban}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 2
    lanes_left: 0
    lane_width: 3.5
    sidewalk_right: 3.0
    sidewalk_left: 3.0
    verge_right: 1.0
    verge_left: 1.0
    segments: [{straight: 280}]
route: {road: main, lane: 1, from: 10, to: 270, speed_kmh: 50}
sites:
  - name: left_closure
    type: lane_closure
    generator: lane_closure
    side: left
    from: 95
    length: 70
    taper: 12
    spacing: 10
    work_area: barrier
