# A long lane closure whose panel line runs round a barrier bulge: from afar the bulge hides the
# panels right behind it, so the site first looks like two; the gap fills as the car gets close.
name: long_split_site
description: 160 m closure of the right lane; a barrier bulge hides the panels behind it until near
seed: 51
origin: {latitude: 52.52010, longitude: 13.36880, altitude: 35}
scenery: {style: urban, density: 0.8}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 3
    lanes_left: 0
    lane_width: 3.25
    sidewalk_right: 3.0
    sidewalk_left: 3.0
    verge_right: 1.0
    verge_left: 1.0
    segments: [{straight: 330}]
route: {road: main, lane: 3, from: 10, to: 320, speed_kmh: 50}
sites:
  - name: long_closure
    type: lane_closure
    objects:
      - {class: panel_pass_left, between: [[80, -9.45], [95, -6.8]], spacing: 5, light: true}
      - {class: panel_pass_left, from: 105, to: 145, d: -6.8, spacing: 10}
      # The bulge: a barrier enclosure reaching 1.5 m into lane 2.
      - {class: barrier, between: [[150, -9.3], [150, -5.3]]}
      - {class: barrier, from: 150.12, to: 161.88, d: -5.3}
      - {class: barrier, between: [[162, -9.3], [162, -5.3]]}
      - {class: panel_pass_left, from: 167.5, to: 237.5, d: -6.8, spacing: 10}
