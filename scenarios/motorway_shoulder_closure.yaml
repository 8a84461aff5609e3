# Motorway hard-shoulder closure: lit pass-left panels along the shoulder edge after a long taper.
name: motorway_shoulder_closure
description: Three-lane motorway, hard shoulder closed by panels with warning lights
seed: 31
origin: {latitude: 52.48530, longitude: 13.28120, altitude: 45}
lighting: {brightness: 1.0, variation: 0.05, sun_azimuth_deg: 120, sun_elevation_deg: 25}
scenery: {style: motorway, density: 0.8}
rig: {preset: madeingermany}
roads:
  - id: a100
    lanes_right: 3
    lanes_left: 0
    lane_width: 3.75
    shoulder_right: 3.0
    shoulder_left: 0.75
    verge_right: 3.0
    verge_left: 2.0
    marking: motorway
    segments: [{straight: 380}]
route: {road: a100, lane: 1, from: 10, to: 370, speed_kmh: 100}
sites:
  - name: shoulder
    type: shoulder_closure
    generator: shoulder_closure
    from: 100
    length: 160
    taper: 30
    spacing: 10
    lights: true
distractors:
  - {class: wall, from: 60, to: 340, d: -16.8, height: 3.0}
