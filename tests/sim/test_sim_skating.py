"""Whole-robot skating checks under the ``rigid`` lateral law (MuJoCo's Coulomb cone, no sideways
slip below it): direction, no propulsion without steering, symmetry, scaling, energy balance,
substep invariance, and the no-slip speed oracle v ~ d0 omega / theta0, which holds for that law
only (the slipping laws are tested in test_sim_lateral.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from locopower.sim.contact import MU_T_VINYL
from locopower.sim.params import SimParams
from locopower.sim.skating import simulate_skating as _simulate
from locopower.sim.validity import STALL_SPEED_MPS, NonPhysicalRunError

PI = math.pi
RIGID = SimParams(lateral_law="rigid")


def simulate_skating(*args, **kwargs):
    return _simulate(*args, params=RIGID, **kwargs)


@pytest.fixture(scope="module")
def base():
    return simulate_skating(0.05, 0.15, PI, PI / 2, duration_s=14.0)


def test_skates_forward_near_the_quasi_static_speed(base):
    mt = base.metrics
    v_qs = 0.05 * PI / 0.15
    assert mt["speed_mps"] > 0.5
    assert mt["speed_mps"] == pytest.approx(v_qs, rel=0.05)
    assert mt["steady_state"] is True


def test_straight_run_does_not_drift_sideways(base):
    mt = base.metrics
    distance = base.series["x_m"][-1] - base.series["x_m"][0]
    assert abs(mt["lateral_drift_m"]) < 1e-6 * distance
    assert abs(mt["yaw_drift_rad"]) < 1e-6
    assert np.abs(base.series["vy_mps"]).max() < 1e-6


def test_wheel_specific_resistance_close_to_mu_t(base):
    # almost pure rolling: epsilon_wh is the rolling resistance plus a little sideways slip
    assert base.metrics["eps_wh"] == pytest.approx(MU_T_VINYL, rel=0.08)
    assert base.metrics["eps_wh"] >= base.metrics["power_roll_w"] / (
        base.metrics["mass_kg"] * 9.80665 * base.metrics["speed_mps"]
    )


def test_energy_balance_joint_work_equals_contact_dissipation(base):
    """Conservation: in a periodic steady state the net actuator power is dissipated at the
    contacts (rolling resistance, MuJoCo's friction work, the soft normal contact)."""
    mt = base.metrics
    dissipated = mt["power_roll_w"] + mt["power_contact_friction_w"] + mt["power_contact_normal_w"]
    assert mt["power_j_net_w"] == pytest.approx(dissipated, rel=0.02)
    # P_j counts only positive joint power, P_e adds copper and loss-resistor heat
    assert mt["power_j_w"] >= mt["power_j_net_w"]
    assert mt["power_e_w"] > mt["power_j_w"]
    assert mt["power_e_clip_w"] >= mt["power_e_count_w"]


def test_no_propulsion_without_steering():
    # the body creeps by a fraction of a mm/s either way (numerical drift): a stalled run is a
    # failed run (issue 27), its specific resistance undefined (NaN, speed <= 0) or absurd
    with pytest.raises(NonPhysicalRunError, match="stalled: mean speed") as exc:
        simulate_skating(0.05, 0.0, PI, PI / 2, duration_s=8.0, warm_start=False)
    mt = exc.value.result.metrics
    assert abs(mt["speed_mps"]) < STALL_SPEED_MPS
    assert mt["steady_state"] is False
    assert math.isnan(mt["eps_wh"]) or mt["eps_wh"] > 100 * MU_T_VINYL


def test_speed_scales_with_omega(base):
    fast = simulate_skating(0.05, 0.15, 2 * PI, PI / 2, duration_s=7.0).metrics
    assert fast["speed_mps"] / base.metrics["speed_mps"] == pytest.approx(2.0, rel=0.03)
    # Coulomb contact forces do not depend on speed: the wheel-level epsilon does not either
    assert fast["eps_wh"] == pytest.approx(base.metrics["eps_wh"], rel=0.05)


def test_substeps_do_not_change_the_metrics(base):
    """Updating servo targets and rolling torque every 5 steps (the default) gives the same
    metrics as updating them every 1 ms step."""
    ref = simulate_skating(0.05, 0.15, PI, PI / 2, duration_s=14.0, substeps=1).metrics
    for key in ("speed_mps", "power_wh_w", "power_j_w", "power_e_w"):
        assert base.metrics[key] == pytest.approx(ref[key], rel=0.005), key


def test_warm_start_and_start_from_rest_agree():
    warm = simulate_skating(0.05, 0.3, PI, PI / 2, duration_s=16.0).metrics
    rest = simulate_skating(0.05, 0.3, PI, PI / 2, duration_s=16.0, warm_start=False).metrics
    assert rest["speed_mps"] == pytest.approx(warm["speed_mps"], rel=0.01)
    assert rest["eps_e"] == pytest.approx(warm["eps_e"], rel=0.02)


def test_result_dataframe_and_plot(base):
    import matplotlib

    matplotlib.use("Agg")
    df = base.to_dataframe()
    assert len(df) == base.t_s.size
    for col in (
        "t_s",
        "vx_mps",
        "joint_torque_nm_hip_FL",
        "wheel_load_n_HR",
        "slip_speed_mps_FL",
        "rolling_speed_mps_FR",
        "power_e_w",
    ):
        assert col in df.columns
    # the four wheels carry the robot's weight on average
    loads = base.series["wheel_load_n"].mean(axis=0).sum()
    assert loads == pytest.approx(37.6 * 9.80665, rel=0.01)
    ax = base.plot()
    assert ax.get_xlabel() == "time [s]"


def test_warm_start_search_keeps_the_no_slip_speed_when_sustainable(base):
    assert base.metrics["warm_start_probes"] == 1
    assert base.metrics["start_speed_mps"] == pytest.approx(base.metrics["speed_mps"], rel=0.01)


def test_warm_start_search_finds_no_propulsion_without_steering():
    with pytest.raises(NonPhysicalRunError, match="stalled") as exc:
        simulate_skating(0.05, 0.0, PI, PI / 2, duration_s=6.0)
    mt = exc.value.result.metrics
    # no propulsion: the search stops at speed 0 (never negative); 2e-3 m/s is its tolerance
    assert 0.0 <= mt["start_speed_mps"] <= 2e-3
    assert mt["warm_start_probes"] == 2
    assert abs(mt["speed_mps"]) < 0.01


@pytest.mark.slow
def test_from_rest_reaches_the_warm_start_speed_slow():
    """Study 1: from rest the robot accelerates to the same steady speed the warm start finds."""
    rest = simulate_skating(0.05, 0.15, PI, PI / 2, duration_s=60.0, warm_start=False)
    warm = simulate_skating(0.05, 0.15, PI, PI / 2, duration_s=20.0)
    assert rest.window.cycle_speeds_mps[0] < 0.9 * warm.metrics["speed_mps"]
    assert rest.metrics["steady_state"] is True
    assert rest.metrics["speed_mps"] == pytest.approx(warm.metrics["speed_mps"], rel=0.005)


@pytest.mark.slow
@pytest.mark.parametrize("omega", [PI / 2, 1.5 * PI, 3 * PI])
def test_mechanical_epsilons_do_not_depend_on_omega_slow(omega, base):
    """Study 3 expectation for Coulomb contact: eps_wh independent of omega, speed ~ omega."""
    mt = simulate_skating(0.05, 0.15, omega, PI / 2, duration_s=max(20.0, 20 * PI / omega)).metrics
    assert mt["steady_state"] is True
    assert mt["speed_mps"] / base.metrics["speed_mps"] == pytest.approx(omega / PI, rel=0.03)
    assert mt["eps_wh"] == pytest.approx(base.metrics["eps_wh"], rel=0.05)


def test_run_stops_once_steady_with_the_metrics_of_a_full_run():
    """A warm-started run goes on from its accepted probe and stops at the first whole period
    whose averaging window has settled (drift 0.02 %); a run of the whole duration gives the
    same metrics (speed 0.1 %, epsilons 1 %: the steady state converges geometrically)."""
    early = _simulate(0.05, 0.15, PI, PI / 2, duration_s=20.0)
    full = _simulate(0.05, 0.15, PI, PI / 2, duration_s=20.0, stop_when_steady=False)
    me, mf = early.metrics, full.metrics
    assert mf["duration_s"] == 20.0 and me["duration_s"] < 0.8 * mf["duration_s"]
    assert me["max_duration_s"] == 20.0 and me["sim_time_s"] == pytest.approx(me["duration_s"])
    assert early.t_s[0] == pytest.approx(early.t_s[1] - early.t_s[0])  # the probe starts the run
    assert np.all(np.diff(early.t_s) > 0)
    assert me["steady_state"] and abs(me["speed_drift_mps"]) <= 2e-4 * me["speed_mps"]
    assert me["speed_mps"] == pytest.approx(mf["speed_mps"], rel=1e-3)
    for key in ("eps_wh", "eps_j", "eps_e"):
        assert me[key] == pytest.approx(mf[key], rel=0.01), key


def test_run_from_rest_keeps_its_whole_duration():
    res = _simulate(0.05, 0.15, PI, PI / 2, duration_s=6.0, warm_start=False)
    assert res.metrics["duration_s"] == 6.0
    assert res.t_s[-1] == pytest.approx(6.0)
