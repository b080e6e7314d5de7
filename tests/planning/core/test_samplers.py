"""Control samplers, per-control durations, and that every control can appear in a plan."""

from __future__ import annotations

import math

import numpy as np
import pytest

from locopower.errors import ConfigError
from locopower.planning import GoalRegion, PlannerConfig, Problem, plan
from locopower.planning.core.objectives import BatchedObjective, position_gap_m
from locopower.planning.core.samplers import (
    ExplicitSampler,
    FilteredSampler,
    GridSampler,
    HaltonSampler,
    StateDependentSampler,
    box_extremes,
    step_length_durations,
)
from locopower.planning.models import Unicycle


def test_grid_sampler_is_cartesian_product():
    s = GridSampler([[0.5, 1.0], [-1, 0, 1]], durations_s=0.5)
    u, d = s.samples(np.zeros(3))
    assert u.tolist() == [[0.5, -1], [0.5, 0], [0.5, 1], [1.0, -1], [1.0, 0], [1.0, 1]]
    assert d.tolist() == [0.5] * 6
    with pytest.raises(ValueError):
        u[0, 0] = 3.0  # read-only: the planner shares these arrays between vertices


def test_halton_sampler_low_dispersion_with_extremes():
    s = HaltonSampler([0.5, -1.0], [1.1, 1.0], count=64, durations_s=1.0, seed=7)
    u, _ = s.samples(np.zeros(3))
    assert ((u >= [0.5, -1.0]) & (u <= [1.1, 1.0])).all()
    for corner in box_extremes([0.5, -1.0], [1.1, 1.0]):
        assert np.isclose(u, corner).all(axis=1).any()
    assert len(u) == 64 + 5
    # Low dispersion: every cell of a 4 x 4 partition of the box holds at least one point.
    cells = np.floor((u - [0.5, -1.0]) / ([0.6, 2.0]) * 4).clip(0, 3).astype(int)
    assert len({tuple(c) for c in cells}) == 16


def test_step_length_durations_and_validation():
    s = ExplicitSampler([[0.1, 0.0], [0.5, 0.2]], durations_s=step_length_durations(0.3, 0))
    _, d = s.samples(np.zeros(3))
    assert d == pytest.approx([3.0, 0.6])
    with pytest.raises(ConfigError):
        ExplicitSampler([[0.0, 0.0]], durations_s=step_length_durations(0.3, 0))
    with pytest.raises(ConfigError, match="durations"):
        ExplicitSampler([[1.0, 0.0], [1.0, 1.0]], durations_s=[0.5])
    with pytest.raises(ConfigError, match="positive"):
        ExplicitSampler([[1.0, 0.0]], durations_s=-1.0)


def test_filtered_and_state_dependent_samplers():
    base = GridSampler([[0.5, 1.0], [0.0]], durations_s=0.5)
    limited = FilteredSampler(base, lambda state, u, d: u[:, 0] <= 0.5)
    u, d = limited.samples(np.zeros(3))
    assert u.tolist() == [[0.5, 0.0]] and d.tolist() == [0.5]
    u2, _ = limited.samples(np.ones(3))
    assert u2 is u  # same mask -> the same (read-only) arrays, so model caches stay warm
    sd = StateDependentSampler(lambda s: (np.array([[s[0], 0.0]]), np.array([1.0])))
    assert sd.samples(np.array([0.7, 0, 0]))[0].tolist() == [[0.7, 0.0]]


class PricedDistance(BatchedObjective):
    """Cost = length x price of the control's speed; heuristic = cheapest price x gap."""

    name = "priced_distance"

    def __init__(self, prices: dict[float, float]) -> None:
        self.prices = prices

    def edge_costs(self, edges, controls, durations_s):
        price = np.array([self.prices[float(v)] for v in controls[:, 0]])
        return price * np.abs(controls[:, 0]) * durations_s

    def heuristics(self, states, goal):
        return min(self.prices.values()) * position_gap_m(states, goal, (0, 1))


SPEEDS = (0.1, 0.5, 1.0)


def _problem(cheapest: float, durations, yaw_rates=(-0.4, 0.0, 0.4)):
    prices = {v: (1.0 if v == cheapest else 2.0) for v in SPEEDS}
    controls = [(v, w) for v in SPEEDS for w in yaw_rates]
    return Problem(
        model=Unicycle(),
        start=np.array([0.0, 0.0, 0.0]),
        goal=GoalRegion(center=(3.0, 0.0, 0.0), radius=0.2),
        world=None,
        objective=PricedDistance(prices),
        sampler=ExplicitSampler(controls, durations_s=durations),
    )


CONFIG = PlannerConfig(grid_resolution=(0.25, 0.25, math.pi / 16), max_expansions=20_000)


@pytest.mark.parametrize("cheapest", SPEEDS)
def test_every_control_can_appear_with_fixed_step_length(cheapest):
    result = plan(_problem(cheapest, step_length_durations(0.3, 0)), CONFIG)
    assert result.found
    assert np.isclose(result.controls[:, 0], cheapest).mean() > 0.5


def test_fixed_period_starves_the_slow_control():
    """With one period T = 0.5 s the 0.1 m/s control moves 5 cm and never leaves its 25 cm cell
    (straight motion only, so the heading cell does not change either): it is dropped although
    it is the cheapest; per-control durations (a fixed step length) fix it."""
    result = plan(_problem(0.1, 0.5, yaw_rates=(0.0,)), CONFIG)
    assert result.found
    assert not np.isclose(result.controls[:, 0], 0.1).any()
    fixed = plan(_problem(0.1, step_length_durations(0.3, 0), yaw_rates=(0.0,)), CONFIG)
    assert np.isclose(fixed.controls[:, 0], 0.1).all()
    assert fixed.cost < result.cost


def test_explicit_sampler_stays_as_checked():
    """Planners trust a fixed sampler's arrays unchecked (they were checked when it was made):
    neither the arrays nor the attributes can be changed afterwards, pickled copies included."""
    import pickle

    s = ExplicitSampler([[0.5, 0.0], [1.0, 0.2]], durations_s=0.5)
    for obj in (s, pickle.loads(pickle.dumps(s))):
        u, d = obj.samples(np.zeros(3))
        with pytest.raises(ValueError, match="read-only"):
            u[0, 0] = np.nan
        with pytest.raises(ValueError, match="read-only"):
            d[0] = -1.0
        with pytest.raises(AttributeError):
            obj.controls = np.full((2, 2), np.nan)
