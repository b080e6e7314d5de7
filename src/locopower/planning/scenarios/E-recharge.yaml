name: E-recharge
description: XRL on a 60 m field with a 0.6 Wh battery, too small for the direct trip; plans through charging stations.
world:
  bounds: [-4, 64, -10, 26]
  body_radius_m: 0.3
  circles:
    - [7.0, 1.0, 2.0]
    - [13.0, 8.0, 2.5]
    - [19.0, 2.0, 1.8]
    - [24.0, 12.0, 2.2]
    - [38.0, 4.0, 2.0]
    - [45.0, 12.0, 2.5]
    - [52.0, 5.0, 1.8]
  polygons:
    - [[28.0, -6.0], [33.0, -6.0], [33.0, -1.0], [28.0, -1.0]]
robot:
  model: xrl
  straight: limit
  check_spacing_m: 0.15
start: [0.0, 0.0, 0.0]
goal: {center: [60.0, 8.0], radius: 1.0}
cost: energy
samples:
  frequencies_hz: [0.5, 0.8, 1.1]
  turn_gains: [0.0, 0.04, 0.2, 0.6]
  step_length_m: 1.0
planner:
  resolution: [0.5, 0.5, "pi/16"]
  max_expansions: 50000
battery:
  capacity_wh: 0.6              # 2160 J: about 36 m at the cheapest gait (59.2 J/m)
  usable_fraction: 1.0
stations:
  - {name: S1, xy_m: [30.0, 3.0], charge_power_w: 20.0}
  - {name: S2, xy_m: [31.0, 18.0], charge_power_w: 50.0}
  - {name: S3, xy_m: [12.0, 20.0]}
recharge:
  minimise: energy              # total motor energy of the legs
