# Motorway: the right lane is closed by lit panels after a 60 m taper, with a barrier row across
# the lane end behind the last panel.
name: motorway_lane_closure
description: Two-lane motorway, right lane closed by lit panels, barrier row across the lane end
seed: 131
origin: {latitude: 52.43950, longitude: 13.22880, altitude: 50}
lighting: {brightness: 1.1, sun_azimuth_deg: 180, sun_elevation_deg: 50}
scenery: {style: motorway}
rig: {preset: madeingermany}
roads:
  - id: a115
    lanes_right: 2
    lanes_left: 0
    lane_width: 3.75
    shoulder_right: 2.5
    shoulder_left: 0.75
    verge_right: 3.0
    verge_left: 2.0
    marking: motorway
    segments: [{straight: 420}]
route: {road: a115, lane: 2, from: 10, to: 410, speed_kmh: 100}
sites:
  - name: lane_closure
    type: lane_closure
    generator: lane_closure
    from: 100
    length: 200
    taper: 60
    spacing: 10
    lights: true
    end_row: barrier
