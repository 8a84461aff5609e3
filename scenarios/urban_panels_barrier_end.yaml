# Short urban closure: panels along the closed lane and a barrier row across its end
# (excavation-style lane end), on a two-way street with parked cars.
name: urban_panels_barrier_end
description: Right lane closed by panels, barrier row across the lane end, parked cars around
seed: 151
origin: {latitude: 52.50970, longitude: 13.31260, altitude: 38}
lighting: {sky: overcast, brightness: 0.9}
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
    segments: [{straight: 250}]
route: {road: main, lane: 2, from: 10, to: 240, speed_kmh: 50}
sites:
  - name: closure
    type: lane_closure
    generator: lane_closure
    from: 90
    length: 45
    taper: 12
    spacing: 8
    end_row: barrier
distractors:
  - {class: parked_car, from: 40, to: 75, d: -8.0, spacing: 6}
  - {class: parked_car, from: 170, to: 210, d: -8.0, spacing: 6.5}
