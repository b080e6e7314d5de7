name: A
description: Unicycle around one obstacle, minimum distance, grid (0.25, 0.25, pi/32) (reference problem A).
# shared/benchmarks/planner-problems.md, problem A. Other resolutions of the sheet:
# r in {0.10, 0.15, 0.20, 0.25, 0.30} (edit planner.resolution). No limits are specified.
world:
  bounds: [-10, 10, -10, 10]
  body_radius_m: 0.125
  circles: [[0.0, 0.0, 2.5]]
robot:
  model: unicycle
  check_spacing_m: 0.05
start: [-5.0, -5.0, 0.0]
goal: {center: [5.0, 5.0], radius: 0.5}
cost: distance
tie_break: time
samples:
  grid:
    - [0.5, 0.75, 1.0]                     # speed [m/s]
    - ["-4*pi/16", "-3*pi/16", "-2*pi/16", "-pi/16", 0, "pi/16", "2*pi/16", "3*pi/16", "4*pi/16"]
  duration_s: 0.5
planner:
  resolution: [0.25, 0.25, "pi/32"]
  max_expansions: 200000
  max_generations: 10000
  cost_quantum: {distance: 0.125, time: 0.5}   # edges |v| T in {0.25, 0.375, 0.5} m, T = 0.5 s
