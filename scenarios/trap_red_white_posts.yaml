# Trap: no roadwork. Red/white bollard rows along both kerbs, a red parked car and poles:
# red/white things that are not roadwork objects.
name: trap_red_white_posts
description: No roadwork; red/white bollards along the kerbs, a red car, poles
seed: 201
origin: {latitude: 52.52630, longitude: 13.40270, altitude: 36}
scenery: {style: urban}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 2
    lanes_left: 1
    lane_width: 3.25
    sidewalk_right: 3.0
    sidewalk_left: 3.0
    verge_right: 1.0
    verge_left: 1.0
    segments: [{straight: 260}]
route: {road: main, lane: 2, from: 10, to: 250, speed_kmh: 50}
distractors:
  - {class: post, from: 80, to: 120, d: -6.8, spacing: 2.5}
  - {class: post, from: 150, to: 175, d: 3.6, spacing: 2.5}
  - {class: post, from: 190, to: 200, d: -6.8, spacing: 1.5}
  - {class: parked_car, s: 140, d: -8.0, color: red}
  - {class: pole, from: 60, to: 230, d: -9.3, spacing: 30}
