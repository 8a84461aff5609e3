# A long lane closure whose middle stretch is marked by cones. The LUX reports cones only near,
# so the panel groups before and after are confirmed first and the site looks split in two; the
# gap fills as the car reaches the cones.
name: long_split_site
description: 155 m closure of the right lane; a cone stretch in the middle is seen only near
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
    segments: [{straight: 320}]
route: {road: main, lane: 2, from: 10, to: 310, speed_kmh: 50}
sites:
  - name: long_closure
    type: lane_closure
    objects:
      - {class: panel_pass_left, between: [[80, -9.45], [95, -6.8]], spacing: 5, light: true}
      - {class: panel_pass_left, from: 105, to: 145, d: -6.8, spacing: 10}
      - {class: traffic_cone, from: 149, to: 182, d: -6.8, spacing: 3}
      - {class: panel_pass_left, from: 186, to: 236, d: -6.8, spacing: 10}
