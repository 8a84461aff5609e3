# Fleet map test drive (day 1: a 40 m panel closure, a barrier excavation further on). The three days share the street, the
# origin and the sites' places; tests/map/fleet_test.cpp drives them with three vehicles.
name: fleet_day1
description: "day 1: a 40 m panel closure, a barrier excavation further on"
seed: 301
origin: {latitude: 52.52010, longitude: 13.40950, altitude: 40}
scenery: {style: urban}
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
    segments: [{straight: 420}]
route: {road: main, lane: 2, from: 10, to: 410, speed_kmh: 50}
sites:
  - name: closure
    type: lane_closure
    generator: lane_closure
    from: 90
    length: 40
    side: right
    taper: 10
    element: panel
    spacing: 10
  - name: excavation
    type: excavation
    generator: excavation
    from: 290
    length: 20
    lateral: [-7.0, -3.45]
