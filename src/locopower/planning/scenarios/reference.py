"""The reference problems A-D of ``shared/benchmarks/planner-problems.md``, exactly as specified.

Each constructor returns ``(Problem, PlannerConfig)``. Where the sheet leaves a limit open
(problem A: none given) a generous one is used and stated here.

Each config also states the common step of its problem's edge costs
(:attr:`PlannerConfig.cost_quantum`: ``|v| T`` on a speed lattice, or the sampling period for
time costs). This is a property of the problem, not a tuning knob: the search rounds its
heuristic up to whole steps and needs far fewer expansions; on A-D it returns the same costs
as without (tested; set ``cost_quantum=0`` to compare).
"""

from __future__ import annotations

import math

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.config import PlannerConfig
from locopower.planning.core.double_integrator_time import DoubleIntegratorTimeObjective
from locopower.planning.core.interfaces import GoalRegion
from locopower.planning.core.objectives import DistanceObjective, TimeObjective
from locopower.planning.core.problem import Problem
from locopower.planning.core.samplers import GridSampler
from locopower.planning.core.world import FreeSpace, PlanarWorld
from locopower.planning.models import AckermannCar, DoubleIntegrator, Unicycle

#: Problem A's shortest path to the goal disc [m] (a lower bound no result may beat).
PROBLEM_A_LOWER_BOUND_M = 14.628
#: Problem D's continuous minimum time [s]: 2 sqrt(10).
PROBLEM_D_OPTIMUM_S = 2.0 * math.sqrt(10.0)
PROBLEM_A_RESOLUTIONS_M = (0.10, 0.15, 0.20, 0.25, 0.30)


def problem_a(resolution_m: float = 0.25) -> tuple[Problem, PlannerConfig]:
    """A: unicycle, one obstacle, distance cost; grid ``(r, r, pi/32)``.

    No limits are specified: 200 000 expansions, 10 000 generations.
    """
    if not resolution_m > 0:
        raise ConfigError(f"resolution_m={resolution_m!r} must be > 0 (sheet: 0.10 .. 0.30).")
    model = Unicycle(check_spacing_m=0.05)
    yaw_rates = np.arange(-4, 5) * math.pi / 16
    sampler = GridSampler([[0.5, 0.75, 1.0], yaw_rates], durations_s=0.5)
    world = PlanarWorld(
        bounds_m=(-10.0, 10.0, -10.0, 10.0), circles=((0.0, 0.0, 2.5),), body_radius_m=0.125
    )
    problem = Problem(
        model=model,
        start=np.array([-5.0, -5.0, 0.0]),
        goal=GoalRegion(center=(5.0, 5.0, 0.0), radius=0.5),
        world=world,
        objective=DistanceObjective((0, 1), length_fn=model.edge_lengths_m, tie_break="time"),
        sampler=sampler,
        name=f"A (r={resolution_m:g})",
    )
    config = PlannerConfig(
        grid_resolution=(resolution_m, resolution_m, math.pi / 32),
        max_expansions=200_000,
        max_generations=10_000,
        cost_quantum=0.125,  # every edge is |v| T in {0.25, 0.375, 0.5} m
    )
    return problem, config


def problem_b() -> tuple[Problem, PlannerConfig]:
    """B: unicycle, five obstacles, distance cost; no map bounds are specified (none used)."""
    model = Unicycle(check_spacing_m=0.05)
    sampler = GridSampler([[0.5, 1.0], [-0.3927, -0.1963, 0.0, 0.1963, 0.3927]], durations_s=0.5)
    circles = (
        (0.0, 0.0, 0.5),
        (-1.5, 1.0, 0.4),
        (1.2, -1.3, 0.45),
        (1.5, 1.5, 0.4),
        (-1.0, -1.8, 0.35),
    )
    problem = Problem(
        model=model,
        start=np.array([-3.0, -3.0, 0.0]),
        goal=GoalRegion(center=(3.0, 3.0, 0.0), radius=0.5),
        world=PlanarWorld(circles=circles, body_radius_m=0.125),
        objective=DistanceObjective((0, 1), length_fn=model.edge_lengths_m, tie_break="time"),
        sampler=sampler,
        name="B",
    )
    config = PlannerConfig(
        grid_resolution=(0.1, 0.1, math.pi / 36),
        max_expansions=5_000,
        max_generations=100,
        cost_quantum=0.25,  # every edge is |v| T in {0.25, 0.5} m
    )
    return problem, config


def problem_c() -> tuple[Problem, PlannerConfig]:
    """C: Ackermann car (wheelbase 1 m), four obstacles, time cost.

    Heuristic: the time to cover the straight-line gap from the current speed, accelerating at
    most 2.5 m/s^2 up to 5 m/s (the sheet's "distance / v_max" ignores the start from rest).
    Ties between equally fast paths go to the shorter one (exact length ``int |v| dt``).
    """
    model = AckermannCar(wheelbase_m=1.0)
    sampler = GridSampler([[2.5, 0.0, -1.25], [0.523, 0.0, -0.523]], durations_s=0.5)
    circles = ((-3.0, -4.0, 1.5), (2.0, 3.0, 2.0), (4.0, -3.0, 1.2), (-4.0, 3.0, 1.8))
    problem = Problem(
        model=model,
        start=np.array([-10.0, -10.0, math.pi / 4, 0.0, 0.0]),
        goal=GoalRegion(center=(10.0, 10.0, 0.0, 0.0, 0.0), radius=0.5),
        world=PlanarWorld(bounds_m=(-20.0, 20.0, -20.0, 20.0), circles=circles, body_radius_m=0.5),
        # Heuristic: gap covered from the current speed at <= 2.5 m/s^2 (the largest dv/dt of
        # the control box) up to 5 m/s; admissible, and tighter than gap / 5 m/s from rest.
        objective=TimeObjective(
            max_speed_mps=model.speed_limits_mps[1],
            tie_break="distance",
            speed_dim=3,
            max_accel_mps2=2.5,
            length_fn=model.edge_lengths_m,  # tie-break: exact path length
        ),
        sampler=sampler,
        name="C",
    )
    config = PlannerConfig(
        grid_resolution=(0.1, 0.1, 0.015, 0.0, 0.0),
        max_expansions=50_000,
        max_generations=50,
        cost_quantum=0.5,  # time cost, every edge lasts T = 0.5 s
    )
    return problem, config


def problem_d() -> tuple[Problem, PlannerConfig]:
    """D: 1-D double integrator to a box, time cost, bang-bang heuristic (|a| <= 1)."""
    model = DoubleIntegrator(check_spacing_m=0.05)
    sampler = GridSampler([np.linspace(-1.0, 1.0, 7)], durations_s=0.25)
    problem = Problem(
        model=model,
        start=np.array([-10.0, 0.0]),
        goal=GoalRegion(center=(0.0, 0.0), box_tolerance=(0.05, 0.05)),
        world=FreeSpace(),
        objective=DoubleIntegratorTimeObjective(max_accel_mps2=1.0),
        sampler=sampler,
        name="D",
    )
    config = PlannerConfig(
        grid_resolution=(0.01, 0.025),
        max_expansions=50_000,
        max_generations=100,
        cost_quantum=0.25,  # time cost, every edge lasts T = 0.25 s
    )
    return problem, config


REFERENCE_PROBLEMS = {"A": problem_a, "B": problem_b, "C": problem_c, "D": problem_d}
