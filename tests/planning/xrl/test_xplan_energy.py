"""Energy objective, minimum energy per metre, heuristic admissibility and power limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import GoalRegion
from locopower.planning.energy.objectives import (
    PowerLimits,
    XrlDistanceObjective,
    XrlEnergyObjective,
    XrlTimeObjective,
    edge_energies_j,
    goal_distance_m,
    make_objective,
    min_energy_per_metre,
)
from locopower.planning.models.xrl import XrlSystemModel, control_grid
from locopower.xrl.model import published_model


def _published_jpm(f, g, straight=False):
    """xrl-hexapod.md sections 4 and 7 written out directly (independent of the library)."""
    v = 0.16 * f
    if straight:
        a = 88.82 + 106.9
        b = -4.35 + -6.12
    else:
        rho = 13.92 * np.exp(-5.78 * g) + 0.764
        a = 240.6 * np.exp(-1.26 * rho) + 88.82 + 106.9
        b = -1.40 * np.exp(-0.07 * rho) - 4.35 + 9.21 * np.exp(-0.34 * rho) - 6.12
    return a + b / v


def test_min_energy_per_metre_matches_brute_force():
    F, G = np.meshgrid(np.linspace(0.5, 1.1, 601), np.linspace(0, 0.6, 6001), indexing="ij")
    brute = min(
        _published_jpm(F, G).min(), _published_jpm(np.linspace(0.5, 1.1, 61), 0, True).min()
    )
    m = min_energy_per_metre(published_model())
    assert m.energy_per_metre_j <= brute + 1e-9
    assert m.energy_per_metre_j == pytest.approx(brute, abs=1e-4)
    # the spec's facts: slowest gait is cheapest; straight limit 64.9 J/m > gentlest arc 59.4 J/m
    assert m.f_hz == pytest.approx(0.5)
    assert m.straight_min_j_per_m == pytest.approx(64.845, abs=1e-3)
    assert m.gentlest_arc_j_per_m == pytest.approx(59.37, abs=1e-2)
    assert m.weaving_cheaper and not m.straight
    # the minimum is interior in turn gain, below the gentlest arc (non-monotonic in t_g)
    assert 0 < m.turn_gain < 0.1 and m.energy_per_metre_j < m.gentlest_arc_j_per_m
    g = min_energy_per_metre(published_model("gentlest-arc"))
    assert g.straight_min_j_per_m == pytest.approx(g.gentlest_arc_j_per_m)


def test_energy_edge_cost_is_power_times_duration():
    model = XrlSystemModel()
    u = np.array([0.7, 0.2, -1.0])
    obj = XrlEnergyObjective(model)
    p_i, p_o = published_model().power.side_powers_w(
        0.16 * 0.7, 13.92 * math.exp(-5.78 * 0.2) + 0.764
    )
    assert obj.edge_cost(None, u, 3.0) == pytest.approx(float(p_i + p_o) * 3.0)
    assert obj.tie_break_cost(None, u, 3.0) == 3.0
    d = XrlDistanceObjective(model)
    assert d.edge_cost(None, u, 3.0) == pytest.approx(0.16 * 0.7 * 3.0)
    assert XrlTimeObjective(model).edge_cost(None, u, 3.0) == 3.0
    assert XrlTimeObjective(model).tie_break_cost(None, u, 3.0) == pytest.approx(
        obj.edge_cost(None, u, 3.0)
    )
    with pytest.raises(ConfigError, match="cost='power'"):
        make_objective("power", model)


def test_goal_distance_ball_and_box():
    goal = GoalRegion(center=(3.0, 4.0, 0.0), radius=1.0)
    assert goal_distance_m([0, 0, 0], goal) == pytest.approx(4.0)
    assert goal_distance_m([3, 4.5, 0], goal) == 0.0
    box = GoalRegion(center=(3.0, 4.0, 0.0), box_tolerance=(1.0, 1.0, math.inf))
    assert goal_distance_m([0, 0, 0], box) == pytest.approx(math.hypot(2, 3))


@settings(max_examples=60, deadline=None)
@given(
    steps=st.lists(
        st.tuples(
            st.floats(0.5, 1.1),
            st.floats(0.0, 0.6),
            st.sampled_from([-1, 0, 1]),
            st.floats(0.1, 30.0),
        ),
        min_size=1,
        max_size=8,
    ),
    straight=st.sampled_from(["limit", "gentlest-arc"]),
    radius=st.floats(0.0, 2.0),
)
def test_energy_heuristic_never_overestimates(steps, straight, radius):
    """h(start) <= energy of ANY straight/arc edge sequence that ends inside the goal region."""
    model = XrlSystemModel(published_model(straight), sample_spacing_m=1.0)
    obj = XrlEnergyObjective(model)
    state = np.array([0.0, 0.0, 0.3])
    start = state.copy()
    energy = 0.0
    for f, g, d, T in steps:
        u = np.array([f, g, float(d)])
        state = model.propagate(state, u, T)[-1]
        energy += obj.edge_cost(None, u, T)
    # put the goal where the path ended (worst case for the heuristic)
    goal = GoalRegion(center=(state[0], state[1], 0.0), radius=radius)
    assert obj.heuristic(start, goal) <= energy + 1e-9
    # and distance / time heuristics likewise
    length = sum(0.16 * f * T for f, _, _, T in steps)
    assert XrlDistanceObjective(model).heuristic(start, goal) <= length + 1e-9
    assert XrlTimeObjective(model).heuristic(start, goal) <= sum(T for *_, T in steps) + 1e-9


def test_power_limits_exclude_exactly_the_controls_above_them():
    model = XrlSystemModel()
    u = control_grid(model.robot, np.linspace(0.5, 1.1, 7), [0.0, 0.1, 0.2, 0.4, 0.6])
    left, right = model.side_powers_w(u)
    total = left + right
    # for straight controls total is P_i + P_o, not left + right
    total = model.total_power_w(u)
    for lim in PowerLimits(max_total_power_w=20.0), PowerLimits(max_side_power_w=11.0):
        mask = lim.allowed(model, u)
        if lim.max_total_power_w is not None:
            expect = total <= 20.0
        else:
            expect = np.maximum(left, right) <= 11.0
        np.testing.assert_array_equal(mask, expect)
        assert 0 < mask.sum() < len(u)
    # a left-side limit removes right turns and left turns differently
    lim = PowerLimits(max_left_power_w=12.0)
    mask = lim.allowed(model, u)
    np.testing.assert_array_equal(mask, left <= 12.0)
    lt, rt = u[:, 2] == 1, u[:, 2] == -1
    assert mask[lt].sum() != mask[rt].sum()
    # hand check of one control: f = 1.1 Hz, t_g = 0.6 left turn -> inner 19.35 W > 19 W
    one = np.array([[1.1, 0.6, 1.0]])
    assert not PowerLimits(max_left_power_w=19.0).allowed(model, one)[0]
    assert PowerLimits(max_right_power_w=19.0).allowed(model, one)[0]  # outer 18.82 W
    assert PowerLimits().is_unlimited
    with pytest.raises(ConfigError, match="max_total_power_w"):
        PowerLimits(max_total_power_w=-1)


def test_edge_energies_vectorised():
    model = XrlSystemModel()
    u = control_grid(model.robot, [0.5, 1.1], [0.3])
    T = np.arange(1.0, len(u) + 1)
    obj = XrlEnergyObjective(model)
    np.testing.assert_allclose(
        edge_energies_j(model, u, T), [obj.edge_cost(None, u[j], T[j]) for j in range(len(u))]
    )


def test_time_heuristic_speed_bound_under_power_limits():
    from locopower.planning.energy.objectives import XrlTimeObjective, max_speed_under_limits

    model = XrlSystemModel()
    lim = PowerLimits(max_total_power_w=20.0)
    cap = max_speed_under_limits(model, lim)
    # brute force on a finer grid: the fastest allowed gait never beats the bound
    u = control_grid(model.robot, np.linspace(0.5, 1.1, 1201), np.linspace(0, 0.6, 61))
    ok = lim.allowed(model, u)
    fastest = 0.16 * u[ok, 0].max()
    assert fastest <= cap <= fastest + 0.16 * 0.6 / 400 * 2 + 1e-12
    assert cap < 0.176
    assert XrlTimeObjective(model, limits=lim).max_speed_mps == cap
    assert XrlTimeObjective(model).max_speed_mps == pytest.approx(0.176)
