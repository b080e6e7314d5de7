"""The energy-time chord bound of constrained plans: below every control of the box (brute
force), below the constrained plans found, infinite exactly when no mix can meet the limit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from locopower.planning.scenarios.bounds import constrained_bound
from locopower.planning.scenarios.loading import load_scenario
from locopower.planning.tradeoff.bound import path_length_bound
from locopower.planning.tradeoff.tradeoff_bound import chord, energy_within, time_within


@pytest.fixture(scope="module")
def scen():
    return load_scenario("E")


def test_the_chord_lies_below_every_control_of_the_box(scen):
    model = scen.model
    kin = model.robot.kinematics
    f = np.linspace(*kin.frequency_range_hz, 61)
    g = np.linspace(*kin.turn_gain_range, 61)
    F, G, S = np.meshgrid(f, g, [-1.0, 1.0], indexing="ij")
    u = np.column_stack([F.ravel(), G.ravel(), S.ravel()])
    u = np.vstack([u, np.column_stack([f, np.zeros_like(f), np.zeros_like(f)])])  # straight
    v = np.asarray(model.speed_mps(u), float)
    e = np.asarray(model.total_power_w(u), float) / v  # J/m
    tau = 1.0 / v
    ends = chord(model.robot)
    psi = np.array([energy_within(t, ends) for t in tau])
    assert np.all(e >= psi * (1 - 1e-9))
    # The chord's ends are attained at the two speeds: a second method (SciPy's bounded scalar
    # minimisation over the turn gain, and straight motion) finds the same least energy per
    # metre to the certificate's tolerance (1e-9 relative; 1e-7 allows SciPy's xatol).
    from scipy.optimize import minimize_scalar

    t0, m0, t1, m1 = ends
    for freq, want, tau_end in ((kin.frequency_range_hz[1], m0, t0),
                                (kin.frequency_range_hz[0], m1, t1)):  # fmt: skip
        assert 1.0 / float(model.speed_mps(np.array([[freq, 0.0, 0.0]]))[0]) == pytest.approx(
            tau_end
        )

        def per_metre(gain, freq=freq):
            c = np.array([[freq, gain, 1.0]])
            return float(model.total_power_w(c)[0] / model.speed_mps(c)[0])

        best = minimize_scalar(per_metre, bounds=kin.turn_gain_range, method="bounded",
                               options={"xatol": 1e-10}).fun  # fmt: skip
        c = np.array([[freq, 0.0, 0.0]])
        best = min(best, float(model.total_power_w(c)[0] / model.speed_mps(c)[0]))
        assert best == pytest.approx(want, rel=1e-7) and best >= want


def test_energy_and_time_per_metre_are_inverse_on_the_chord(scen):
    ends = chord(scen.model.robot)
    t0, m0, t1, m1 = ends
    for t in np.linspace(t0, t1, 7):
        assert time_within(energy_within(t, ends), ends) == pytest.approx(t, rel=1e-12)
    assert energy_within(0.99 * t0, ends) == math.inf
    assert time_within(0.99 * min(m0, m1), ends) == math.inf
    assert energy_within(10 * t1, ends) == pytest.approx(min(m0, m1))


@pytest.mark.parametrize("deadline", [200.0, 300.0, 400.0])
def test_constrained_plans_of_e_respect_the_bound(scen, deadline):
    from locopower.planning.scenarios.tradeoff import plan_within_duration, plan_within_energy

    r = plan_within_duration(scen, deadline)
    b = r.summary()["bound"]
    assert r.status == "found" and b["constraint"] == "max_duration_s"
    assert b["value"] >= b["bound"] and 0 <= b["gap_pct"] < 15
    assert "chord" in b["method"]
    budget = r.plan.energy_j * 1.001
    q = plan_within_energy(scen, budget)
    bt = q.summary()["bound"]
    assert bt["value"] >= bt["bound"] and 0 <= bt["gap_pct"] < 15


def test_an_impossible_deadline_is_certified(scen):
    from locopower.planning.scenarios.tradeoff import plan_within_duration

    length, _ = path_length_bound(scen)
    t0 = chord(scen.model.robot)[0]
    b = constrained_bound(scen, "energy", "max_duration_s", 0.999 * length * t0)
    assert b["bound"] == math.inf and "certified" in b["method"]
    assert constrained_bound(scen, "energy", "max_duration_s", 1.001 * length * t0)["bound"] < 1e9
    r = plan_within_duration(scen, 0.999 * length * t0)
    assert r.status == "infeasible"


def test_constrained_and_front_bounds_take_the_plans_budget():
    """With a zero budget the path-length bound of a constrained plan and of a front stops after
    its first round (the straight line), says so, and stays below the exact one."""
    import dataclasses

    from locopower.planning.core.world import PlanarWorld
    from locopower.planning.scenarios.bounds import front_bounds

    scen = load_scenario("E")
    rng = np.random.default_rng(3)
    circles = tuple((float(x), float(y), 0.5) for x, y in
                    zip(rng.uniform(3, 27, 60), rng.uniform(3, 27, 60), strict=True))  # fmt: skip
    w = PlanarWorld(bounds_m=scen.world.bounds_m, circles=circles, body_radius_m=0.3)
    scen = dataclasses.replace(scen, world=w)
    exact = constrained_bound(scen, "energy", "max_duration_s", 1e4)
    cut = constrained_bound(scen, "energy", "max_duration_s", 1e4, time_budget_s=0.0)
    assert "time budget" in cut["method"] and "time budget" not in exact["method"]
    assert 0 < cut["bound"] <= exact["bound"] * (1 + 1e-12)
    e_ex, t_ex = front_bounds(scen, [300.0], [5000.0])
    e_cut, t_cut = front_bounds(scen, [300.0], [5000.0], time_budget_s=0.0)
    assert e_cut[0] <= e_ex[0] * (1 + 1e-12) and t_cut[0] <= t_ex[0] * (1 + 1e-12)
