"""Recharging: stations only when the direct trip exceeds the battery; legs and totals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from locopower.errors import ConfigError
from locopower.planning.energy.battery import Battery
from locopower.planning.energy.recharge import LegPlan, Station, plan_with_recharging

JPM = 60.0  # straight-line oracle: every leg costs 60 J/m at 0.1 m/s


def straight_legs(log):
    def plan_leg(state, target, is_goal):
        d = math.dist(state[:2], target)
        log.append((tuple(np.round(state[:2], 6)), target))
        return LegPlan(JPM * d, d / 0.1, d, (target[0], target[1], 0.0))

    return plan_leg


def test_direct_when_it_fits():
    log = []
    b = Battery(capacity_wh=1.0)  # 3600 J -> 60 m
    plan = plan_with_recharging(
        (0, 0, 0),
        (50, 0),
        [Station("s1", (25, 10))],
        b,
        straight_legs(log),
        energy_per_metre_min_j=JPM,
    )
    assert plan.status == "direct" and plan.stations_visited == []
    assert plan.total_energy_j == pytest.approx(3000.0)
    assert log == [((0.0, 0.0), (50.0, 0.0))]  # no station leg was even planned


def test_goes_through_station_when_direct_exceeds_battery():
    log = []
    b = Battery(capacity_wh=1.0)  # 60 m per charge, direct trip 100 m
    stations = [Station("far", (50, 40)), Station("mid", (50, 5), 100.0), Station("s3", (95, 80))]
    plan = plan_with_recharging(
        (0, 0, 0), (100, 0), stations, b, straight_legs(log), energy_per_metre_min_j=JPM
    )
    assert plan.status == "via stations"
    assert plan.stations_visited == ["mid"]
    leg_d = math.hypot(50, 5)
    assert plan.total_energy_j == pytest.approx(2 * JPM * leg_d)
    assert plan.direct_energy_j is None  # pruned by its lower bound: 6000 J > 3600 J
    assert [leg.origin for leg in plan.legs] == ["start", "mid"]
    # charging back to full at 100 W after the first leg (drew JPM * leg_d from a full battery)
    assert plan.legs[0].charge_time_s == pytest.approx(JPM * leg_d / 100.0)
    # "far" is 64 m from the start: that leg is pruned by the lower bound, never planned
    assert ((0.0, 0.0), (50.0, 40.0)) not in log
    assert ((0.0, 0.0), (50.0, 5.0)) in log
    # the leg from the station starts facing its target
    assert plan.charging_time_s == pytest.approx(JPM * leg_d / 100.0)


def test_two_stations_and_time_criterion():
    b = Battery(capacity_wh=1.0, usable_fraction=0.5)  # 1800 J -> 30 m per charge
    stations = [Station("a", (25, 0), 10.0), Station("b", (50, 0), 10.0), Station("c", (25, 5))]
    e = plan_with_recharging(
        (0, 0, 0), (75, 0), stations, b, straight_legs([]), energy_per_metre_min_j=JPM
    )
    assert e.stations_visited == ["a", "b"]
    assert e.total_energy_j == pytest.approx(75 * JPM)
    # time: slow charger at a and b (1500 J / 10 W = 150 s each); c charges instantly,
    # c -> b is 25.5 m: going via c saves charging time at the cost of a longer drive
    t = plan_with_recharging(
        (0, 0, 0),
        (75, 0),
        stations,
        b,
        straight_legs([]),
        energy_per_metre_min_j=JPM,
        minimise="time",
    )
    assert t.stations_visited == ["c", "b"]
    assert t.total_energy_j > e.total_energy_j
    tot_e = e.driving_time_s + e.charging_time_s
    tot_t = t.driving_time_s + t.charging_time_s
    assert tot_t < tot_e


def test_infeasible_and_bad_input():
    b = Battery(capacity_wh=1.0)
    plan = plan_with_recharging(
        (0, 0, 0),
        (200, 0),
        [Station("s", (100, 0))],
        b,
        straight_legs([]),
        energy_per_metre_min_j=JPM,
    )
    assert plan.status == "infeasible" and plan.legs == ()
    with pytest.raises(ConfigError, match="unique"):
        plan_with_recharging(
            (0, 0, 0),
            (1, 0),
            [Station("s", (0, 1)), Station("s", (1, 1))],
            b,
            straight_legs([]),
            energy_per_metre_min_j=JPM,
        )
    with pytest.raises(ConfigError, match="charge_power_w"):
        Station("s", (0, 0), charge_power_w=0)
