# Fleet map test drive (day 3: the excavation is gone; another vehicle enters the street at 60 m). The three days share the street, the
# origin and the sites' places; tests/map/fleet_test.cpp drives them with three vehicles.
name: fleet_day3
description: "day 3: the excavation is gone; another vehicle enters the street at 60 m"
seed: 303
# The ego starts 50 m further along the street, so its start (the origin) is 50 m further east.
origin: {latitude: 52.52010, longitude: 13.4102366, altitude: 40}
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
route: {road: main, lane: 2, from: 60, to: 410, speed_kmh: 50}
sites:
  - name: closure
    type: lane_closure
    generator: lane_closure
    from: 90
    length: 80
    side: right
    taper: 10
    element: panel
    spacing: 10
