name: E
description: XRL hexapod crossing a cluttered field (34 m), published power model; the energy vs distance benchmark.
# Reference problem E of shared/benchmarks/planner-problems.md, defined by this project.
world:
  bounds: [-4, 40, -8, 28]
  body_radius_m: 0.3
  circles:                      # (x, y, r) [m]
    - [7.0, 1.0, 2.0]
    - [13.0, 8.0, 2.5]
    - [19.0, 2.0, 1.8]
    - [24.0, 12.0, 2.2]
    - [9.0, 13.0, 1.5]
    - [28.0, 5.0, 1.5]
    - [31.0, 15.0, 1.2]
  polygons:
    - [[15.0, 14.0], [19.0, 14.0], [19.0, 19.0], [15.0, 19.0]]
robot:
  model: xrl                    # published XRL model (xrl-hexapod.md sections 4 and 7)
  straight: limit               # straight motion = the power model's rho -> inf limit
  check_spacing_m: 0.15
start: [0.0, 0.0, 0.0]          # x [m], y [m], yaw [rad]
goal: {center: [32.0, 10.0], radius: 1.0}
cost: energy
samples:
  frequencies_hz: [0.5, 0.8, 1.1]
  turn_gains: [0.0, 0.04, 0.2, 0.6]
  straight: true
  step_length_m: 1.0            # every edge is 1 m of arc, so slow gaits leave their cell
planner:
  resolution: [0.5, 0.5, "pi/16"]
  max_expansions: 50000
battery:
  capacity_wh: 1.0
  usable_fraction: 0.8
