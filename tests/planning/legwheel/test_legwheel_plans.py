"""Leg-wheel plans against closed forms and hand numbers (fixture table, see conftest.py)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from locopower.errors import ConfigError
from locopower.planning.core.result import PlannerStatus
from locopower.planning.planner import plan
from locopower.planning.scenarios.loading import scenario_from_dict
from locopower.planning.scenarios.modes import compare_modes, mode_plan
from locopower.planning.scenarios.running import build_problem, plan_scenario, planner_config

BASAL_W = 50.0  # the fixture table's basal power [W] (conftest.py)

REL = 1e-9  # sums of a few dozen floating-point terms
#: The fixture table's power [W] of the row each plan uses (conftest.py; on smooth floor the
#: 0.10 m/s walk, the cheaper per metre of its two rows), without the basal power.
HAND_POWER_W = {
    ("smooth", "skate"): 20.0,
    ("smooth", "walk"): 40.0,
    ("carpet", "skate"): 30.0,
    ("carpet", "walk"): 45.0,
    ("gravel", "walk"): 50.0,
}


def _plan(data):
    scen = scenario_from_dict(data)
    return scen, plan_scenario(scen)


@pytest.mark.parametrize(
    ("mode", "modes", "speed", "power", "step"),
    [(1, ("skate",), 0.25, 20.0, 0.5), (0, ("walk",), 0.10, 40.0, 0.4)],
)
def test_straight_corridor_energy_is_the_closed_form(make_corridor, mode, modes, speed, power,
                                                     step):  # fmt: skip
    _, out = _plan(make_corridor(start_mode=mode, modes=modes))
    assert out.result.found
    # the goal ball (centre 8 m ahead, radius 0.3) is first entered after ceil(7.7 / step) steps
    n = int(np.ceil((8.0 - 0.3) / step))
    distance = n * step
    assert out.distance_m == pytest.approx(distance, rel=REL)
    assert out.duration_s == pytest.approx(distance / speed, rel=REL)
    # energy = distance x (power + basal) / speed  (cost of transport + basal x time)
    assert out.energy_j == pytest.approx((power + BASAL_W) * distance / speed, rel=REL)
    assert out.energy_j == pytest.approx(
        distance * power / speed + BASAL_W * out.duration_s, rel=REL
    )
    assert out.result.backend == "python"
    assert "no kernel tables" in out.result.backend_note


def test_compiled_backend_refuses_with_a_reason(make_corridor):
    scen = scenario_from_dict(make_corridor())
    cfg = dataclasses.replace(planner_config(scen), backend="compiled")
    res = plan(build_problem(scen), cfg)
    assert res.status is PlannerStatus.INVALID_PARAMETERS
    assert "legwheel" in res.message and "'python'" in res.message


def test_a_plan_never_skates_where_the_table_forbids_it(make_corridor):
    gravel = {"surface": "gravel", "rect": [3.0, 4.0, -1.0, 1.0]}  # across the corridor
    scen = scenario_from_dict(make_corridor(start_mode=1, regions=[gravel]))
    p = mode_plan(scen, "mixed")
    assert p.result.found
    terrain = scen.model.terrain
    on_gravel_walking = False
    for edge in p.result.edges:
        edge = np.asarray(edge)
        surfaces = np.array(terrain.surfaces_at(edge[:, :2]))
        skating = np.rint(edge[:, 3]) == 1
        assert not np.any(skating & (surfaces == "gravel"))
        on_gravel_walking |= bool(np.any(~skating & (surfaces == "gravel")))
    assert on_gravel_walking  # it crossed the strip, on foot
    assert p.switches == 2  # off the wheels before the strip, back on after it


def test_a_switch_is_taken_only_when_it_pays(make_corridor):
    # switch: (30 W + 50 W) x 10 s = 800 J; walking 900 J/m, skating 280 J/m on smooth
    short = mode_plan(scenario_from_dict(make_corridor(start_mode=0, goal_x=1.4)), "mixed")
    # 0.6 m to the goal ball: walking 2 x 0.4 m = 720 J < switch + 2 x 0.5 m skating = 1080 J
    assert short.switches == 0
    assert short.energy_j == pytest.approx(0.8 * 900.0, rel=REL)
    long = mode_plan(scenario_from_dict(make_corridor(start_mode=0, goal_x=6.5)), "mixed")
    # 5.7 m: walking 15 x 0.4 m = 5400 J > 800 J + 12 x 0.5 m skating = 2480 J
    assert long.switches == 1
    assert long.energy_j == pytest.approx(800.0 + 6.0 * 280.0, rel=REL)


def _room_map(make_corridor, regions):
    data = make_corridor(start_mode=0, regions=regions, length_m=4.0)
    data["world"]["bounds"] = [0.0, 5.0, -1.5, 1.5]
    data["samples"]["skate_curvatures_1pm"] = [0.0, 0.5, -0.5]
    data["robot"]["skate_min_turn_radius_m"] = 2.0
    data["goal"] = {"center": [4.4, 0.8], "radius": 0.4}
    data["planner"] = {"resolution": [0.3, 0.3, 0.4, 1], "max_expansions": 60000}
    return data


def test_mixed_energy_is_at_most_each_single_mode_plan(make_corridor):
    regions = [
        {"surface": "carpet", "rect": [0.0, 1.5, -1.5, 1.5]},
        {"surface": "gravel", "rect": [2.5, 3.1, -1.5, 1.5]},
    ]
    cmp = compare_modes(scenario_from_dict(_room_map(make_corridor, regions)))
    mixed = cmp.plan("mixed")
    assert all(p.result.found for p in cmp.plans)
    for other in ("walk-only", "skate-first"):
        assert mixed.energy_j <= cmp.plan(other).energy_j * (1 + REL)
    summary = cmp.summary_dataframe()
    assert list(summary["plan"]) == ["mixed", "walk-only", "skate-first"]
    # each plan's energy, time and switches recomputed from its states and the fixture's hand
    # table (not from the plan metrics the summary is made of): substep by substep (table
    # power + basal) x dt on the surface under the substep's start, 800 J per switch
    terrain = cmp.scenario.model.terrain
    for p, (_, row) in zip(cmp.plans, summary.iterrows(), strict=True):
        r = p.result
        e_hand, switches = 0.0, 0
        for edge, u, d in zip(r.edges, r.controls, r.durations_s, strict=True):
            edge = np.asarray(edge)
            if int(u[0]) == 2:  # switch: (30 W + basal 50 W) x 10 s
                e_hand += (30.0 + BASAL_W) * d
                switches += 1
                continue
            mode = "skate" if round(edge[0, 3]) == 1 else "walk"
            dt = d / (len(edge) - 1)
            for s in terrain.surfaces_at(edge[:-1, :2]):
                e_hand += (HAND_POWER_W[(s, mode)] + BASAL_W) * dt
        assert row["energy_j"] == pytest.approx(e_hand, rel=REL), p.name
        assert row["duration_s"] == pytest.approx(float(np.sum(r.durations_s)), rel=REL)
        assert row["switches"] == switches
        if p.name != "skate-first":  # searched on energy: the search's own sum of edge costs
            assert row["energy_j"] == pytest.approx(r.cost, rel=REL), p.name
    assert (
        cmp.plan("walk-only").switches == 0
        and cmp.plan("walk-only").to_dataframe()["mode"].eq("walk").all()
    )
    # without the gravel strip a skate-only plan exists: mixed is no dearer than it either
    # (both from the same start, on the wheels)
    data = _room_map(make_corridor, regions[:1])
    data["start"][3] = 1
    mixed = mode_plan(scenario_from_dict(data), "mixed")
    data["robot"]["modes"] = ["skate"]
    skate_only = mode_plan(scenario_from_dict(data), "mixed")
    assert skate_only.result.found and skate_only.switches == 0
    assert mixed.energy_j <= skate_only.energy_j * (1 + REL)


@pytest.mark.parametrize(
    ("usable", "feasible", "margin_j"), [(0.6, False, -80.0), (0.65, True, 100.0)]
)
def test_battery_check_against_hand_numbers(make_corridor, usable, feasible, margin_j):
    # skate 8.0 m at (20 + 50) W / 0.25 m/s = 2240 J; 1 Wh = 3600 J, of which `usable` may go
    battery = {"capacity_wh": 1.0, "usable_fraction": usable}
    scen = scenario_from_dict(make_corridor(start_mode=1, modes=("skate",), battery=battery))
    for check in (plan_scenario(scen).battery, mode_plan(scen, "mixed").battery):
        assert check.feasible is feasible
        assert check.drawn_j == pytest.approx(2240.0, rel=REL)
        assert check.margin_j == pytest.approx(margin_j, rel=1e-9, abs=1e-9)


def test_walking_turns_on_the_spot_and_skating_respects_the_radius(make_corridor):
    data = _room_map(make_corridor, [])
    data["goal"] = {"center": [0.6, 1.0], "radius": 0.3}  # at the start's left shoulder
    data["robot"]["modes"] = ["walk"]
    walk = mode_plan(scenario_from_dict(data), "mixed")
    assert walk.result.found
    assert (walk.result.controls[:, 0] == 1).any()  # spun on the spot
    data["robot"]["modes"] = ["walk", "skate"]
    scen = scenario_from_dict(data)
    u_skate, _ = scen.sampler.samples(np.array([2.0, 0.0, 0.0, 1.0]))
    u_walk, _ = scen.sampler.samples(np.array([2.0, 0.0, 0.0, 0.0]))
    assert (u_skate[:, 0] != 1).all() and (u_walk[:, 0] == 1).sum() == 2  # skaters never spin
    assert np.all(np.abs(u_skate[u_skate[:, 0] == 0, 1]) <= 1 / 2.0 + 1e-12)
    data["samples"]["skate_curvatures_1pm"] = [0.0, 0.6]
    with pytest.raises(ConfigError, match="tighter than the minimum turn radius 2 m"):
        scenario_from_dict(data)


def test_mode_plans_on_a_process_pool_are_the_serial_plans(make_corridor):
    """The three searches are independent: run on two worker processes (pickled scenario, the
    plans sent back) they give the same states, controls and energies as one after the other,
    in the same order."""
    from locopower.studies.executors import open_executor

    regions = [{"surface": "carpet", "rect": [0.0, 1.5, -1.5, 1.5]}]
    scen = scenario_from_dict(_room_map(make_corridor, regions))
    serial = compare_modes(scen)
    with open_executor(workers=2) as ex:
        pooled = compare_modes(scen, executor=ex)
    assert [p.name for p in pooled.plans] == ["mixed", "walk-only", "skate-first"]
    for a, b in zip(serial.plans, pooled.plans, strict=True):
        assert a.name == b.name and a.result.found and b.result.found
        np.testing.assert_array_equal(a.result.states, b.result.states)
        np.testing.assert_array_equal(a.result.controls, b.result.controls)
        assert a.energy_j == b.energy_j and a.switches == b.switches
    # walking only costs more than the mixed plan, so a mix-up of the order would show
    assert pooled.plan("walk-only").energy_j > 1.2 * pooled.plan("mixed").energy_j
