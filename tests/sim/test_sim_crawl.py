"""Crawl gait: support polygon margins against hand-worked geometry, the planned gait, and the
simulated walk at the commanded speed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from locopower.cli.main import main
from locopower.errors import ConfigError, OutOfValidityRangeError
from locopower.sim import METRIC_KEYS, run_crawl_point
from locopower.sim.crawl import CrawlGait, support_margin_m
from locopower.sim.crawl_sim import simulate_crawl
from locopower.sim.robot import builtin_robot

CFG = builtin_robot()


def test_margin_of_a_square_and_a_triangle_by_hand():
    square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    assert support_margin_m(square, [1.0, 1.0]) == pytest.approx(1.0)
    assert support_margin_m(square, [0.5, 1.2]) == pytest.approx(0.5)
    assert support_margin_m(square, [3.0, 1.0]) == pytest.approx(-1.0)  # outside: -distance
    assert support_margin_m(square, [3.0, 3.0]) == pytest.approx(-math.sqrt(2))
    # right triangle (0,0), (4,0), (0,3): the incircle radius (a + b - c) / 2 = 1 at (1, 1)
    tri = np.array([[4, 0], [0, 3], [0, 0]], dtype=float)
    assert support_margin_m(tri, [1.0, 1.0]) == pytest.approx(1.0)
    # a point on the hypotenuse 3x + 4y = 12 has zero margin
    assert support_margin_m(tri, [2.0, 1.5]) == pytest.approx(0.0, abs=1e-12)
    # interior points of the support set do not change the hull
    assert support_margin_m(np.vstack([tri, [[1, 1]]]), [1.0, 1.0]) == pytest.approx(1.0)
    # two feet: no interior, minus the distance to the segment
    assert support_margin_m(square[:2], [1.0, 0.5]) == pytest.approx(-0.5)


def test_planned_gait_follows_the_spec():
    gait = CrawlGait(0.06)
    assert gait.period_s == pytest.approx(0.18 / (0.75 * 0.06))
    t = np.linspace(0, 2 * gait.period_s, 2401)
    feet, stance, body = gait.plan(t, CFG)
    # duty factor 0.75: each foot is on the floor 75 % of the time, one foot swings at a time
    assert stance.mean(axis=0) == pytest.approx([0.75] * 4, abs=2e-3)
    assert stance.sum(axis=1).min() == 3
    # stance feet stay still; swing lifts 0.05 m; each cycle a foot advances the stride S/beta
    assert np.ptp(feet[:, :, 2]) == pytest.approx(0.05, abs=1e-6)
    x0 = gait.plan(np.array([0.1]), CFG)[0][0, 1, 0]
    x1 = gait.plan(np.array([0.1 + gait.period_s]), CFG)[0][0, 1, 0]
    assert x1 - x0 == pytest.approx(0.18 / 0.75)
    # the body advances at the commanded speed on average
    assert (body[-1, 0] - body[0, 0]) / t[-1] == pytest.approx(0.06, rel=1e-3)
    # with the sway the planned margin never goes below zero (3/4 duty: zero at the diagonal
    # swing transfers) and is larger on average than without it
    m = gait.planned_margins(t, CFG)
    m0 = CrawlGait(0.06, sway_m=(0.0, 0.0, 0.0, 0.0)).planned_margins(t, CFG)
    assert m.min() >= -1e-9
    assert m.mean() > 1.5 * m0.mean()
    with pytest.raises(ConfigError, match="duty_factor"):
        CrawlGait(0.06, duty_factor=0.7)


@pytest.fixture(scope="module")
def walk():
    return simulate_crawl(0.06)


def test_crawl_walks_the_commanded_speed_without_falling(walk):
    mt = walk.metrics
    assert mt["fell"] is False and mt["margin_lost"] is False
    assert mt["speed_mps"] == pytest.approx(0.06, rel=0.03)
    assert mt["steady_state"] is True
    assert mt["stability_margin_min_m"] > -0.01
    assert mt["stability_margin_mean_m"] > 0.03
    assert abs(mt["lateral_drift_m"]) < 0.01
    # wheels are soles: they do not turn
    w = np.abs(walk.series["wheel_speed_radps"])
    assert w.mean() < 0.02 and np.percentile(w, 99) < 0.3
    # holding the body costs electrical power far above the joints' mechanical power
    assert mt["eps_e"] > 5 * mt["eps_j"] > 0


def test_a_gait_that_loses_its_margin_is_reported_not_averaged():
    # an absurd sideways sway throws the centre of mass out of the support triangle
    bad = CrawlGait(0.08, sway_m=(0.15, 0.0, 0.0, 0.0))
    mt = simulate_crawl(0.08, gait=bad, duration_s=3 * bad.period_s).metrics
    assert mt["margin_lost"] or mt["fell"]
    assert math.isnan(mt["speed_mps"]) and math.isnan(mt["eps_e"])
    assert mt["steady_state"] is False


def test_run_crawl_point_contract_and_cli(capsys):
    r = run_crawl_point({"speed_mps": 0.1})
    for k in (*METRIC_KEYS, "stability_margin_min_m", "fell"):
        assert k in r
    assert r["speed_mps"] == pytest.approx(0.1, rel=0.03)
    with pytest.raises(OutOfValidityRangeError, match=r"speed_mps=0\.5"):
        run_crawl_point({"speed_mps": 0.5})
    with pytest.raises(ConfigError):
        run_crawl_point({"d0_m": 0.05})
    assert main(["simulate", "--gait", "crawl", "--speed-mps", "0.12", "--json"]) == 0
    assert '"stability_margin_min_m"' in capsys.readouterr().out
    assert main(["simulate", "--gait", "crawl", "--speed-mps", "0.3"]) == 2


def test_electrical_power_breakdown_per_joint_type(walk):
    mt = walk.metrics
    parts = sum(mt[f"power_e_{j}_w"] for j in ("yaw", "hip", "knee"))
    assert parts == pytest.approx(mt["power_e_count_w"], rel=1e-9)
    for j in ("yaw", "hip", "knee"):
        assert 0.0 <= mt[f"power_i2r_{j}_w"]
    assert 0.0 < mt["i2r_share"] <= 1.0
    assert mt["gear_model"] == "coulomb"


def test_self_locking_gear_draws_less_holding_current_than_constant(walk):
    """The hips mostly hold the body: a self-locking drive holds it without current, the
    constant-efficiency model charges the full lifting current."""
    from locopower.sim.params import SimParams

    const = simulate_crawl(0.06, params=SimParams(gear_model="constant")).metrics
    assert walk.metrics["power_e_hip_w"] < 0.8 * const["power_e_hip_w"]
    assert const["i2r_share_hip"] > 0.7
