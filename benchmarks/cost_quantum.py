"""Cost quantum vs. the plain search on random unicycle problems with cell merging.

Usage::

    python benchmarks/cost_quantum.py                 # 150 random problems (seeds 0..149)
    python benchmarks/cost_quantum.py --seeds 0:500 --backend python

Each problem: a random circle field, start, goal, speed set on a 0.25 m/s lattice, yaw rates,
grid; distance cost (edge costs |v| T, multiples of 0.125 m) or time cost (T = 0.5 s). Both
searches run with the same settings except ``PlannerConfig.cost_quantum``. Prints how often the
costs agree, the differences in steps, and the total expansions and plan time of each. Without
cell merging the quantum search is exact (tests/planning/core/test_cost_quantum.py); this
script measures what merging does to it.
"""

from __future__ import annotations

import argparse
import dataclasses
import math

import numpy as np

from locopower.planning import GoalRegion, PlannerConfig, Problem, plan
from locopower.planning.core.objectives import DistanceObjective, TimeObjective
from locopower.planning.core.samplers import GridSampler
from locopower.planning.core.world import PlanarWorld
from locopower.planning.models import Unicycle

T_S = 0.5


def random_problem(seed: int) -> tuple[Problem, PlannerConfig, float] | None:
    """A random problem, its config and its cost quantum (``None``: invalid draw)."""
    rng = np.random.default_rng(seed)
    circles = tuple(
        (float(rng.uniform(-4, 4)), float(rng.uniform(-4, 4)), float(rng.uniform(0.2, 1.0)))
        for _ in range(int(rng.integers(0, 7)))
    )
    world = PlanarWorld(bounds_m=(-6, 6, -6, 6), circles=circles, body_radius_m=0.1)
    model = Unicycle(check_spacing_m=0.1)
    speeds = np.unique(rng.choice([0.25, 0.5, 0.75, 1.0], size=int(rng.integers(1, 4))))
    rates = np.linspace(-1.0, 1.0, int(rng.integers(2, 6)) * 2 + 1) * rng.uniform(0.2, 1.5)
    sampler = GridSampler([speeds, rates], durations_s=T_S)
    for _ in range(100):
        start = np.array([*rng.uniform(-5, 5, 2), rng.uniform(-math.pi, math.pi)])
        goal = rng.uniform(-5, 5, 2)
        if world.positions_free(start[None, :2])[0] and np.hypot(*(goal - start[:2])) > 2:
            break
    if rng.random() < 0.5:
        obj = DistanceObjective((0, 1), length_fn=model.edge_lengths_m, tie_break="time")
        quantum = 0.125  # |v| T with v on a 0.25 m/s lattice and T = 0.5 s
    else:
        obj = TimeObjective(max_speed_mps=float(speeds.max()), tie_break="none")
        quantum = T_S
    goal_region = GoalRegion(center=(*goal, 0.0), radius=0.3)
    problem = Problem(model, start, goal_region, world, obj, sampler)
    if problem.validate()[0] is not None:
        return None
    r = float(rng.uniform(0.1, 0.4))
    config = PlannerConfig(
        grid_resolution=(r, r, float(rng.uniform(0.05, 0.3))), max_expansions=100_000
    )
    return problem, config, quantum


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", default="0:150", help="seed range START:STOP")
    parser.add_argument("--backend", default="auto", help="auto, python or compiled")
    args = parser.parse_args(argv)
    lo, hi = (int(v) for v in args.seeds.split(":"))
    steps, exp_plain, exp_q, t_plain, t_q, skipped = [], 0, 0, 0.0, 0.0, 0
    warm = random_problem(0) or random_problem(1)
    if warm is not None:  # load the compiled kernel before timing
        plan(warm[0], dataclasses.replace(warm[1], backend=args.backend, max_expansions=1))
    for seed in range(lo, hi):
        drawn = random_problem(seed)
        if drawn is None:
            skipped += 1
            continue
        problem, config, quantum = drawn
        config = dataclasses.replace(config, backend=args.backend)
        a = plan(problem, config)
        b = plan(problem, dataclasses.replace(config, cost_quantum=quantum))
        if not (a.found and b.found):
            skipped += 1
            continue
        steps.append(round((b.cost - a.cost) / quantum, 6))
        exp_plain += a.expansions
        exp_q += b.expansions
        t_plain += a.plan_time_s
        t_q += b.plan_time_s
    d = np.asarray(steps)
    print(f"problems solved by both: {d.size} (skipped {skipped}: invalid draw or no path)")
    print(
        f"cost with quantum: equal {int(np.sum(d == 0))}, lower {int(np.sum(d < 0))}, "
        f"higher {int(np.sum(d > 0))}; differences in steps: {sorted(d[d != 0].tolist())}"
    )
    print(f"mean difference: {d.mean():+.3f} steps")
    print(
        f"expansions: plain {exp_plain}, quantum {exp_q} ({exp_q / max(exp_plain, 1):.2f}x); "
        f"plan time: plain {t_plain:.2f} s, quantum {t_q:.2f} s"
    )


if __name__ == "__main__":
    main()
