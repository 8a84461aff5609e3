# Trap: no roadwork. Long walls on both sides (long LiDAR contours) and rows of parked cars.
name: trap_walls_parked_cars
description: No roadwork; walls along both sides and rows of parked cars
seed: 221
origin: {latitude: 52.47010, longitude: 13.32770, altitude: 41}
lighting: {sky: overcast}
scenery: {style: none}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 1
    lanes_left: 1
    lane_width: 3.25
    shoulder_right: 2.2
    shoulder_left: 2.2
    sidewalk_right: 2.5
    sidewalk_left: 2.5
    verge_right: 2.5
    verge_left: 2.5
    segments:
      - straight: 120
      - arc: {length: 60, radius: 200, turn: left}
      - straight: 100
route: {road: main, lane: 1, from: 10, to: 270, speed_kmh: 50}
distractors:
  - {class: wall, from: 20, to: 260, d: -10.0, height: 2.5}
  - {class: wall, from: 40, to: 240, d: 10.0, height: 3.0}
  - {class: parked_car, from: 50, to: 110, d: -4.4, spacing: 6}
  - {class: parked_car, from: 140, to: 200, d: 4.4, spacing: 6.5, yaw_deg: 180}
