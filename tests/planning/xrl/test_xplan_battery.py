"""Battery feasibility, remaining energy and range against hand-computed numbers."""

from __future__ import annotations

import numpy as np
import pytest

from locopower.errors import ConfigError
from locopower.planning.energy.battery import Battery, reachable_goals


def test_feasible_and_remaining_hand_numbers():
    # 10 Wh = 36 000 J; 80 % usable -> 28 800 J available, 7 200 J reserve
    b = Battery(capacity_wh=10.0, usable_fraction=0.8)
    assert b.available_j == pytest.approx(28_800.0)
    c = b.check(20_000.0)
    assert c.feasible
    assert c.remaining_j == pytest.approx(16_000.0)
    assert c.remaining_wh == pytest.approx(16_000.0 / 3600.0)
    assert c.remaining_charge_fraction == pytest.approx(16_000 / 36_000)
    assert c.margin_j == pytest.approx(8_800.0)
    bad = b.check(30_000.0)
    assert bad.feasible is False and bad.margin_j == pytest.approx(-1_200.0)
    assert b.check(28_800.0).feasible  # exactly the budget fits


def test_partial_charge_and_efficiency():
    # half charged, 90 % usable: 18 000 - 3 600 = 14 400 J; efficiency 0.8 draws 1.25x
    b = Battery(capacity_wh=10.0, usable_fraction=0.9, charge_fraction=0.5, efficiency=0.8)
    assert b.available_j == pytest.approx(14_400.0)
    c = b.check(10_000.0)
    assert c.drawn_j == pytest.approx(12_500.0) and c.feasible
    assert c.remaining_j == pytest.approx(18_000.0 - 12_500.0)
    assert not b.check(12_000.0).feasible  # draws 15 000 J
    assert b.check(12_000.0, full=True).feasible  # full: 32 400 J available
    # range at 60 J/m: 14 400 J * 0.8 / 60 = 192 m
    assert b.range_m(60.0) == pytest.approx(192.0)
    assert Battery(1.0, charge_fraction=0.05, usable_fraction=0.9).available_j == 0.0
    assert b.check(None).feasible is None


@pytest.mark.parametrize(
    ("kwargs", "key"),
    [
        ({"capacity_wh": 0}, "capacity_wh"),
        ({"capacity_wh": 1, "usable_fraction": 1.5}, "usable_fraction"),
        ({"capacity_wh": 1, "charge_fraction": -0.1}, "charge_fraction"),
        ({"capacity_wh": 1, "efficiency": 0}, "efficiency"),
    ],
)
def test_bad_battery_names_the_value(kwargs, key):
    with pytest.raises(ConfigError, match=key):
        Battery(**kwargs)


def test_reachable_goals_prunes_by_lower_bound_and_plans_the_rest():
    b = Battery(capacity_wh=1.0)  # 3600 J
    calls = []

    def plan(goal):
        calls.append(goal)
        return 60.0 * 1.1 * (goal[0] - 0.5), "found"

    res = reachable_goals(b, (0, 0), [(10.0, 0), (50.0, 0), (100.0, 0)], 0.5, 60.0, plan)
    # 100 m goal: lower bound 99.5 * 60 = 5970 J > 3600 -> pruned without planning
    assert [r.status for r in res] == ["planned", "planned", "pruned by lower bound"]
    assert calls == [(10.0, 0.0), (50.0, 0.0)]
    assert [r.reachable for r in res] == [True, True, False]
    res = reachable_goals(b, (0, 0), [(55.0, 0)], 0.5, 60.0, plan)  # 3597 J plan fits
    assert res[0].reachable and res[0].energy_j == pytest.approx(60 * 1.1 * 54.5)


def test_goal_outside_the_map_is_said_so_not_pruned():
    """A goal outside the map's bounds is 'outside the map' even when the battery also could
    not reach it; a goal inside is planned as before."""
    b = Battery(capacity_wh=0.8, usable_fraction=1.0)

    def plan(g):
        return 60.0 * float(np.hypot(*g)), "found"

    res = reachable_goals(
        b, (0, 0), [(10.0, 0), (50.0, 0)], 0.5, 60.0, plan, bounds_m=(-5, 40, -5, 40)
    )
    assert [r.status for r in res] == ["planned", "outside the map"]
    assert not res[1].reachable and res[1].energy_j is None
    assert res[1].lower_bound_j == pytest.approx(60.0 * 49.5)
