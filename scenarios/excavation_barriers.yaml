# Barrier-enclosed excavation in the right lane of a two-way street: a closed rectangle of
# barrier elements (front row across the lane end), announced by a short panel taper.
name: excavation_barriers
description: Excavation in the right lane enclosed by barriers, panel taper in front
seed: 21
origin: {latitude: 52.50610, longitude: 13.33250, altitude: 38}
lighting: {brightness: 1.05, sun_azimuth_deg: 200, sun_elevation_deg: 40}
scenery: {style: urban}
rig: {preset: madeingermany}
roads:
  - id: main
    lanes_right: 2
    lanes_left: 1
    lane_width: 3.25
    sidewalk_right: 3.5
    sidewalk_left: 3.0
    verge_right: 1.0
    verge_left: 1.0
    segments: [{straight: 280}]
route: {road: main, lane: 2, from: 10, to: 270, speed_kmh: 50}
sites:
  - name: excavation
    type: excavation
    generator: excavation
    from: 100
    length: 18
    lateral: [-6.2, -3.75]
    objects:
      - {class: panel_pass_left, between: [[82, -6.2], [94, -3.75]], spacing: 4, light: true}
distractors:
  - {class: parked_car, s: 60, d: -8.3, yaw_deg: 0}
  - {class: post, from: 150, to: 170, d: -6.75, spacing: 2}
  - {class: pole, s: 130, d: -9.6}
