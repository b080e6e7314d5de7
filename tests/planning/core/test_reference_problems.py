"""Reference problems A-D: bounds no result may beat, executability and validity of the paths."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from locopower.planning import PlannerStatus, plan
from locopower.planning.scenarios.reference import (
    PROBLEM_A_LOWER_BOUND_M,
    PROBLEM_D_OPTIMUM_S,
    problem_a,
    problem_c,
    problem_d,
)


def _check_executable(problem, result, atol=1e-9):
    """Each vertex is the model's propagation of its parent under the recorded control."""
    for i in range(result.n_edges):
        edge = problem.model.propagate(result.states[i], result.controls[i], result.durations_s[i])
        assert np.allclose(edge[-1], result.states[i + 1], atol=atol)
        assert np.array_equal(result.edges[i][-1], result.states[i + 1])


def _clearance(points, circles, body):
    """Independent oracle: smallest distance from body surface to any circle."""
    c = np.asarray(circles)
    d = np.hypot(points[:, None, 0] - c[:, 0], points[:, None, 1] - c[:, 1]) - c[:, 2] - body
    return d.min()


@pytest.mark.parametrize("resolution", [0.30])
def test_problem_a_respects_lower_bound(resolution):
    problem, config = problem_a(resolution)
    result = plan(problem, config)
    assert result.status is PlannerStatus.FOUND
    assert result.cost >= PROBLEM_A_LOWER_BOUND_M
    assert result.cost < 15.5  # close to the reference (C++: 15.32 at r=0.30)
    # Distance cost is sum |v| T.
    assert result.cost == pytest.approx(np.sum(np.abs(result.controls[:, 0]) * 0.5))
    _check_executable(problem, result)
    dense = np.vstack(result.edges)
    assert _clearance(dense[:, :2], problem.world.circles, 0.125) >= 0.0
    # Ends within the goal disc.
    assert np.hypot(*(result.states[-1, :2] - 5.0)) <= 0.5


def test_problem_d_respects_continuous_optimum():
    problem, config = problem_d()
    result = plan(problem, config)
    assert result.status is PlannerStatus.FOUND
    assert result.cost >= PROBLEM_D_OPTIMUM_S
    assert result.cost == pytest.approx(0.25 * result.n_edges)
    assert result.cost <= 6.75  # the sampled lattice costs a few periods at most (C++: 6.5)
    x, v = result.states[-1]
    assert abs(x) <= 0.05 and abs(v) <= 0.05
    _check_executable(problem, result)


def test_problem_c_car_respects_limits():
    problem, config = problem_c()
    result = plan(problem, config)
    assert result.status is PlannerStatus.FOUND
    # Lower bound: straight line minus goal radius at top speed, accelerating from rest.
    assert result.cost >= (np.hypot(20, 20) - 0.5) / 5.0
    dense = np.vstack(result.edges)
    v, steer = dense[:, 3], dense[:, 4]
    assert v.min() >= -1e-9 and v.max() <= 5 + 1e-9
    assert np.abs(steer).max() <= np.pi / 6 + 1e-9
    assert (v**2 * np.abs(np.tan(steer))).max() <= 10 + 1e-6
    assert _clearance(dense[:, :2], problem.world.circles, 0.5) >= 0.0
    _check_executable(problem, result, atol=1e-6)


@pytest.mark.parametrize("weight", [1.2, 1.5, 3.0])
def test_weighted_searches_respect_the_bounds_too(weight):
    for build, bound in ((lambda: problem_a(0.25), PROBLEM_A_LOWER_BOUND_M),
                         (problem_d, PROBLEM_D_OPTIMUM_S)):  # fmt: skip
        problem, config = build()
        result = plan(problem, dataclasses.replace(config, heuristic_weight=weight))
        assert result.status is PlannerStatus.FOUND
        assert result.cost >= bound


@pytest.mark.slow
@pytest.mark.parametrize("resolution", [0.10, 0.15, 0.20, 0.25])
def test_problem_a_all_resolutions_respect_lower_bound(resolution):
    problem, config = problem_a(resolution)
    result = plan(problem, config)
    assert result.status is PlannerStatus.FOUND
    assert PROBLEM_A_LOWER_BOUND_M <= result.cost < 15.1
