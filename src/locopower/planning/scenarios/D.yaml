name: D
description: 1-D double integrator to rest at the origin, minimum time, bang-bang heuristic (reference problem D).
# shared/benchmarks/planner-problems.md, problem D. State (x, v); goal |dx| <= 0.05, |dv| <= 0.05.
robot:
  model: double-integrator
  check_spacing_m: 0.05
start: [-10.0, 0.0]
goal: {center: [0.0, 0.0], tolerance: [0.05, 0.05]}
cost: time
samples:
  grid:
    - {linspace: [-1, 1, 7]}               # acceleration [m/s^2]
  duration_s: 0.25
planner:
  resolution: [0.01, 0.025]
  max_expansions: 50000
  max_generations: 100
  cost_quantum: {time: 0.25}   # every edge lasts T = 0.25 s
