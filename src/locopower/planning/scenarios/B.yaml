name: B
description: Unicycle through five obstacles, minimum distance (reference problem B).
# shared/benchmarks/planner-problems.md, problem B (no map bounds are specified).
world:
  body_radius_m: 0.125
  circles:
    - [0.0, 0.0, 0.5]
    - [-1.5, 1.0, 0.4]
    - [1.2, -1.3, 0.45]
    - [1.5, 1.5, 0.4]
    - [-1.0, -1.8, 0.35]
robot:
  model: unicycle
  check_spacing_m: 0.05
start: [-3.0, -3.0, 0.0]
goal: {center: [3.0, 3.0], radius: 0.5}
cost: distance
tie_break: time
samples:
  grid:
    - [0.5, 1.0]
    - [-0.3927, -0.1963, 0.0, 0.1963, 0.3927]
  duration_s: 0.5
planner:
  resolution: [0.1, 0.1, "pi/36"]
  max_expansions: 5000
  max_generations: 100
  cost_quantum: {distance: 0.25, time: 0.5}   # edges |v| T in {0.25, 0.5} m, T = 0.5 s
