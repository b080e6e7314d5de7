name: C
description: Ackermann car (wheelbase 1 m) past four obstacles, minimum time (reference problem C).
# shared/benchmarks/planner-problems.md, problem C. State (x, y, yaw, v, steer).
world:
  bounds: [-20, 20, -20, 20]
  body_radius_m: 0.5
  circles:
    - [-3.0, -4.0, 1.5]
    - [2.0, 3.0, 2.0]
    - [4.0, -3.0, 1.2]
    - [-4.0, 3.0, 1.8]
robot:
  model: ackermann
  wheelbase_m: 1.0
  speed_limits_mps: [0.0, 5.0]
  max_steer_rad: "pi/6"
  max_lateral_accel_mps2: 10.0
start: [-10.0, -10.0, "pi/4", 0.0, 0.0]
goal: {center: [10.0, 10.0], radius: 0.5}
cost: time
tie_break: distance
samples:
  grid:
    - [2.5, 0.0, -1.25]                    # dv/dt [m/s^2]
    - [0.523, 0.0, -0.523]                 # dsteer/dt [rad/s]
  duration_s: 0.5
planner:
  resolution: [0.1, 0.1, 0.015, 0, 0]      # v and steer not gridded
  max_expansions: 50000
  max_generations: 50
  cost_quantum: {time: 0.5}   # every edge lasts T = 0.5 s
