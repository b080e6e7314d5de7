"""SBMPO against an independent brute-force Dijkstra on the same lattice and grid.

The lattice: king moves of duration 1 s between the centres of a unit grid, grid resolution
1 m. Every reachable state is a cell centre, so each cell holds exactly one state and the merge
rule is unambiguous; edges between free cell centres never touch the (inset) blocked squares of
other cells, so edge validity equals "destination cell free and inside the map". The Euclidean
heuristic is consistent on this lattice, so A* (closed vertices never reopened) must reproduce
Dijkstra's optimum exactly.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from locopower.planning import PlannerStatus, plan


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_cost_equals_dijkstra_on_random_maps(seed, lattice, dijkstra):
    rng = np.random.default_rng(seed)
    blocked = rng.random((9, 8)) < 0.3
    start, goal = (0, 0), (8, 7)
    blocked[start] = blocked[goal] = False
    problem, config = lattice(blocked, start, goal)
    result = plan(problem, config)
    expected = dijkstra(blocked, start, goal)
    if math.isinf(expected):
        assert result.status is PlannerStatus.NO_PATH
        assert not result.goal_reached
    else:
        assert result.status is PlannerStatus.FOUND
        assert result.cost == pytest.approx(expected, abs=1e-9)
        # The path is made of king moves through free cells and its length is the cost.
        steps = np.diff(result.states, axis=0)
        assert np.allclose(np.abs(steps).max(axis=1), 1.0)
        assert np.sum(np.hypot(steps[:, 0], steps[:, 1])) == pytest.approx(result.cost)
        cells = np.floor(result.states).astype(int)
        assert not blocked[cells[:, 0], cells[:, 1]].any()


def test_wall_with_gap_forces_detour(lattice, dijkstra):
    blocked = np.zeros((7, 7), dtype=bool)
    blocked[3, :6] = True  # a wall with a gap at the top
    problem, config = lattice(blocked, (0, 0), (6, 0))
    result = plan(problem, config)
    assert result.status is PlannerStatus.FOUND
    assert result.cost == pytest.approx(dijkstra(blocked, (0, 0), (6, 0)))
    assert result.cost > 6.0 + 1e-9  # longer than the straight line through the wall


def test_weighted_astar_is_bounded_suboptimal(lattice, dijkstra):
    rng = np.random.default_rng(11)
    blocked = rng.random((15, 15)) < 0.25
    blocked[0, 0] = blocked[14, 14] = False
    problem, config = lattice(blocked, (0, 0), (14, 14))
    exact = plan(problem, config)
    weighted = plan(problem, dataclasses.replace(config, heuristic_weight=2.0))
    optimum = dijkstra(blocked, (0, 0), (14, 14))
    assert exact.cost == pytest.approx(optimum)
    assert optimum - 1e-9 <= weighted.cost <= 2.0 * optimum
    assert weighted.expansions <= exact.expansions


def test_goal_distance_hook_matches_heuristic():
    from locopower.planning import GoalRegion
    from locopower.planning.core.objectives import DistanceObjective, TimeObjective

    goal = GoalRegion(center=(1.0, 2.0, 0.0), radius=0.4)
    states = np.random.default_rng(0).uniform(-5, 5, (50, 3))
    gap = np.maximum(np.hypot(states[:, 0] - 1.0, states[:, 1] - 2.0) - 0.4, 0.0)
    for obj in (DistanceObjective(), TimeObjective(max_speed_mps=2.0)):
        scale = obj.goal_distance_scale(goal, (0, 1))
        assert np.allclose(obj.heuristics(states, goal), scale * gap)
    car = TimeObjective(max_speed_mps=5.0, speed_dim=3, max_accel_mps2=2.5)
    assert car.goal_distance_scale(goal, (0, 1)) is None
