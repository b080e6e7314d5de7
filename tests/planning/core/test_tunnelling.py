"""Edges are checked along their length: a fast edge cannot jump a thin wall."""

from __future__ import annotations

import itertools
import math

import numpy as np

from locopower.planning import GoalRegion, PlannerConfig, Problem, plan
from locopower.planning.core.objectives import DistanceObjective
from locopower.planning.core.samplers import GridSampler
from locopower.planning.core.world import PlanarWorld, Polygon
from locopower.planning.models import Unicycle

WALL = Polygon(((0.0, -2.0), (0.02, -2.0), (0.02, 2.0), (0.0, 2.0)))  # 2 cm thick, 4 m long


def _problem(check_spacing_m):
    model = Unicycle(check_spacing_m=check_spacing_m)
    return Problem(
        model=model,
        start=np.array([-3.0, 0.0, 0.0]),
        goal=GoalRegion(center=(3.0, 0.0, 0.0), radius=0.3),
        world=PlanarWorld(bounds_m=(-6, 6, -6, 6), polygons=(WALL,), body_radius_m=0.05),
        objective=DistanceObjective(length_fn=model.edge_lengths_m),
        sampler=GridSampler([[2.0], [-1.5, -0.75, 0.0, 0.75, 1.5]], durations_s=1.0),
    )


CONFIG = PlannerConfig(grid_resolution=(0.25, 0.25, math.pi / 16), max_expansions=50_000)


def _crosses_wall(points):
    """Independent check: does the polyline cross the wall's segment x in [0, 0.02], |y| < 2?"""
    for (x0, y0), (x1, y1) in itertools.pairwise(points):
        if (x0 - 0.01) * (x1 - 0.01) < 0:
            y = y0 + (0.01 - x0) * (y1 - y0) / (x1 - x0)
            if abs(y) < 2.0:
                return True
    return False


def test_straight_edge_through_wall_is_invalid_though_both_ends_are_free():
    problem = _problem(0.05)
    edge = problem.model.propagate(np.array([-1.0, 0.0, 0.0]), np.array([2.0, 0.0]), 1.0)
    ok = problem.states_valid(edge)
    assert ok[0] and ok[-1] and not ok.all()


def test_planner_goes_around_the_wall():
    result = plan(_problem(0.05), CONFIG)
    assert result.found
    dense = np.vstack(result.edges)[:, :2]
    assert not _crosses_wall(dense)
    assert result.cost > 2 * math.hypot(3.0, 2.0) - 0.3  # around the wall, not 6 m straight


def test_endpoint_only_checking_would_tunnel():
    """Control experiment: with one sample per edge the same search jumps the wall."""
    result = plan(_problem(100.0), CONFIG)
    assert result.found
    assert _crosses_wall(np.vstack(result.edges)[:, :2])
