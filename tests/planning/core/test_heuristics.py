"""Admissibility of the heuristics (hypothesis property tests against exact lower bounds)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from locopower.planning import GoalRegion, plan
from locopower.planning.core.double_integrator_time import (
    DoubleIntegratorTimeObjective,
    min_time_double_integrator,
    min_time_to_box,
)
from locopower.planning.core.objectives import DistanceObjective, TimeObjective
from locopower.planning.scenarios.reference import problem_d

coord = st.floats(-20, 20, allow_nan=False)


def _x_extreme(x0, v0, v1, t, sign):
    """Largest (sign +1: accelerate then brake) or smallest (sign -1) position reachable at
    time t with final velocity v1 and |a| <= 1: the two bang-bang profiles."""
    t1 = 0.5 * (t + sign * (v1 - v0))
    t2 = t - t1
    return x0 + v0 * t1 + sign * 0.5 * t1**2 + (v0 + sign * t1) * t2 - sign * 0.5 * t2**2


def _reachable(x0, v0, x1, v1, t, tol=1e-12):
    """Independent oracle: is (x1, v1) reachable at exactly time t with |a| <= 1?

    The reachable set at time t is convex; for a final velocity v1 (|v1 - v0| <= t) its
    position extremes come from +1-then-(-1) (max) and -1-then-(+1) (min) bang-bang profiles.
    """
    if abs(v1 - v0) > t + tol:
        return False
    return _x_extreme(x0, v0, v1, t, -1) - tol <= x1 <= _x_extreme(x0, v0, v1, t, +1) + tol


def _min_time_oracle(x0, v0, x1, v1):
    """First time the target becomes reachable, exactly.

    The set of times at which (x1, v1) is reachable is not one interval (a target just ahead
    with a lower speed is reachable briefly, then overshot, then reachable again), so a scan
    can miss a short first window. Its endpoints are where a position extreme passes x1 (each
    extreme is a quadratic in t, found here from three exact samples) or where t = |v1 - v0|;
    the minimum time is the first such candidate at which the target is reachable.
    """
    dv = abs(v1 - v0)
    cands = [dv]
    ts = np.array([dv, dv + 1.0, dv + 2.0])
    for sign in (+1, -1):
        coeffs = np.polyfit(ts, [_x_extreme(x0, v0, v1, t, sign) - x1 for t in ts], 2)
        for r in np.roots(coeffs):
            if abs(r.imag) < 1e-9 and r.real >= dv:
                cands.append(float(r.real))
    for c in sorted(cands):
        # The reachable positions at time c span about c^2: a fixed 1e-9 m tolerance would
        # call a target reachable at tiny c that is not (x0 = x1 = 1e-5, v0 = 0, v1 = 1e-5:
        # at c = dv the only position is x0 + 5e-11, yet the answer is (1 + sqrt 2) 1e-5 s).
        if _reachable(x0, v0, x1, v1, c, tol=min(1e-9, 1e-6 * c * c + 1e-13)):
            return c
    return math.inf


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-8, 8),
    st.floats(-3, 3),
    st.floats(-0.05, 0.05),
    st.floats(-0.05, 0.05),
)
def test_double_integrator_heuristic_admissible_for_every_box_point(x, v, px, pv):
    """h(s) <= T(s -> p) for any point p of the goal box (so h <= time to reach the box)."""
    goal = GoalRegion(center=(0.0, 0.0), box_tolerance=(0.05, 0.05))
    obj = DoubleIntegratorTimeObjective(max_accel_mps2=1.0)
    h = obj.heuristic(np.array([x, v]), goal)
    t_p = _min_time_oracle(x, v, px, pv)
    assert h <= t_p + 1e-6
    # The closed-form point-to-point time agrees with the reachability oracle.
    assert min_time_double_integrator(x, v, px, pv, 1.0) == pytest.approx(t_p, abs=1e-5)


def test_double_integrator_heuristic_below_planned_cost_from_random_starts():
    rng = np.random.default_rng(3)
    problem, config = problem_d()
    obj = problem.objective
    for _ in range(4):
        start = np.array([rng.uniform(-2.5, 2.5), rng.uniform(-1, 1)])
        result = plan(problem.with_start(start), config)
        assert result.found
        assert obj.heuristic(start, problem.goal) <= result.cost + 1e-12


@settings(max_examples=100, deadline=None)
@given(coord, coord, coord, coord, st.floats(0, 3))
def test_distance_and_time_heuristics_bounded_by_straight_line(x, y, gx, gy, radius):
    goal = GoalRegion(center=(gx, gy, 0.0), radius=radius)
    s = np.array([x, y, 1.0])
    straight = max(math.hypot(x - gx, y - gy) - radius, 0.0)  # exact lower bound on any path
    assert DistanceObjective().heuristic(s, goal) <= straight + 1e-9
    assert DistanceObjective().heuristic(s, goal) >= straight - 1e-9
    assert TimeObjective(max_speed_mps=2.0).heuristic(s, goal) <= straight / 2.0 + 1e-9


@settings(max_examples=60, deadline=None)
@given(coord, coord, st.floats(0.1, 2), st.floats(0.1, 2))
def test_box_goal_gap_is_distance_to_box(x, y, tx, ty):
    goal = GoalRegion(center=(1.0, -1.0, 0.0), box_tolerance=(tx, ty, math.inf))
    h = DistanceObjective().heuristic(np.array([x, y, 0.0]), goal)
    # Brute force: nearest point of the box on a fine grid (an upper bound of the true gap).
    gxs = np.linspace(1 - tx, 1 + tx, 201)
    gys = np.linspace(-1 - ty, -1 + ty, 201)
    brute = np.hypot(x - gxs[:, None], y - gys[None, :]).min()
    assert h <= brute + 1e-9
    assert h >= brute - 2 * max(tx, ty) / 200


@settings(max_examples=150, deadline=None)
@given(
    st.floats(-6, 6),
    st.floats(-3, 3),
    st.floats(-1, 1),
    st.floats(-1, 1),
    st.floats(0.01, 1.0),
    st.floats(0.01, 1.0),
)
def test_min_time_to_box_equals_dense_boundary_minimum(x, v, xg, vg, dx, dv):
    """The 16-candidate closed form equals a brute-force minimum over the box boundary."""
    h = float(
        min_time_to_box(np.array([x]), np.array([v]), (xg - dx, xg + dx), (vg - dv, vg + dv), 1.0)[
            0
        ]
    )
    if abs(x - xg) <= dx and abs(v - vg) <= dv:
        assert h == pytest.approx(0.0, abs=1e-12)
        return
    s = np.linspace(-1, 1, 4001)
    bx = np.concatenate(
        [xg + dx * s, xg + dx * s, np.full_like(s, xg - dx), np.full_like(s, xg + dx)]
    )
    bv = np.concatenate(
        [np.full_like(s, vg - dv), np.full_like(s, vg + dv), vg + dv * s, vg + dv * s]
    )
    dense = min_time_double_integrator(x, v, bx, bv, 1.0).min()
    assert h <= dense + 1e-9  # admissible (never above a box point's time)
    # Tight, up to the boundary sampling (T(s, p) is steep near the box, so only away from it).
    if max(abs(x - xg) - dx, abs(v - vg) - dv) > 0.05:
        assert h >= dense - 0.02


@settings(max_examples=60, deadline=None)
@given(st.floats(0, 30), st.floats(0, 5))
def test_car_time_heuristic_is_below_fastest_speed_profile(gap, v0):
    """Oracle: integrate the fastest possible speed profile min(5, v0 + 2.5 t) numerically."""
    obj = TimeObjective(max_speed_mps=5.0, speed_dim=3, max_accel_mps2=2.5)
    goal = GoalRegion(center=(0.0, 0.0, 0, 0, 0), radius=0.5)
    state = np.array([gap + 0.5, 0.0, 0.0, v0, 0.0])
    h = obj.heuristic(state, goal)
    dt = 1e-4
    t = np.arange(0, 20, dt)
    dist = np.cumsum(np.minimum(5.0, v0 + 2.5 * (t + dt)) * dt)  # distance covered by t + dt
    t_oracle = t[np.searchsorted(dist, gap)] + dt if gap > 0 else 0.0  # within dt of the truth
    assert h <= t_oracle + dt
    assert h >= t_oracle - 2e-3
    assert h >= gap / 5.0 - 1e-12  # never weaker than the plain distance / v_max bound
