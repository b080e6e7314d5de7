"""Runs that did not skate are failed runs with a reason, never numbers (issue 11)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from locopower.errors import ConfigError
from locopower.sim.robot import builtin_robot
from locopower.sim.skating import simulate_skating
from locopower.sim.validity import (
    NonPhysicalRunError,
    _tilt_rad,
    check_gait_workspace,
)


def test_extreme_omega_is_a_failed_run_in_simulate(user_error):
    # before: -3.3 m/s and 1.8e8 W electrical with exit 0
    line = user_error(
        ["simulate", "--omega-radps", "1000", "--extrapolate", "--duration-s", "1"],
        "did not skate",
    )
    assert "moving backwards" in line or "tipped over" in line or "beyond the actuators" in line


def test_power_beyond_the_actuators_is_a_failed_run():
    # before: 64.5 kW electrical, exit 0; the knee drive needs ~390 V here
    with pytest.raises(NonPhysicalRunError, match="beyond the actuators: joint knee_"):
        simulate_skating(0.08, 0.15, 40.0, math.pi / 2, duration_s=2.0)


def test_sweep_stores_a_non_physical_point_as_failed(run_cli, tmp_path):
    import pandas as pd

    code, _, err = run_cli(
        "sweep", "--omega-radps", "1000", "--extrapolate", "--duration-s", "1",
        "--workers", "1", "--no-plots", "--out", tmp_path,
    )  # fmt: skip
    assert code == 0, err
    row = pd.read_csv(tmp_path / "results.csv").iloc[0]
    assert row["status"] == "failed"
    assert "NonPhysicalRunError" in row["error"] and "did not skate" in row["error"]


@pytest.mark.parametrize("theta0", ["3", "1.58"])
def test_theta0_beyond_the_yaw_range_is_refused_even_extrapolated(user_error, theta0):
    user_error(
        ["simulate", "--theta0-rad", theta0, "--extrapolate"], "leg-yaw range", "theta0_rad="
    )


def test_d0_beyond_the_workspace_is_refused_even_extrapolated(user_error):
    user_error(["simulate", "--d0-m", "0.09", "--extrapolate"], "workspace", "d0_m=0.09")


@pytest.mark.parametrize("duration", ["0.001", "3"])
def test_duration_that_cannot_hold_the_window_is_refused(user_error, duration):
    # default omega = pi: period 2 s, settling 0.4 T, so T >= 3.33 s is needed (before: NaN row)
    user_error(["simulate", "--duration-s", duration], "cannot hold one gait period", "3.333")


def test_workspace_edges_pass():
    cfg = builtin_robot()
    YAW_LIMIT_RAD = cfg.yaw_limit_rad
    check_gait_workspace(0.08, YAW_LIMIT_RAD, math.pi, math.pi / 2, 3.34, cfg)
    check_gait_workspace(0.0, -YAW_LIMIT_RAD, 4 * math.pi, 0.0, 0.84, cfg)
    with pytest.raises(ConfigError, match="settling"):
        check_gait_workspace(0.05, 0.15, math.pi, 0.0, 10.0, cfg, settle_s=9.0)


def test_tilt_matches_the_rotation_angle():
    # oracle: a rotation by a about a horizontal axis tilts the body by a
    a = np.array([0.0, 0.3, 1.0, math.pi / 2, math.pi])
    axis = np.array([math.cos(0.7), math.sin(0.7), 0.0])
    q = np.column_stack([np.cos(a / 2), *(np.sin(a / 2)[None, :] * axis[:, None])])
    assert _tilt_rad(q) == pytest.approx(a, abs=1e-7)
    # a yaw turn does not tilt
    qz = np.array([[math.cos(1.0), 0.0, 0.0, math.sin(1.0)]])
    assert _tilt_rad(qz) == pytest.approx([0.0], abs=1e-7)


def test_validated_corner_is_physical():
    # the most demanding validated gait (73 V peak at the knee) is not refused
    res = simulate_skating(0.08, 0.4, 4 * math.pi, 0.0, duration_s=3.0)
    assert math.isfinite(res.metrics["power_e_w"])


def test_crawl_too_short_to_average_is_refused(user_error):
    # before: an all-NaN row with exit 0 (crawl period 4.8 s at 0.05 m/s)
    user_error(
        ["simulate", "--gait", "crawl", "--speed-mps", "0.05", "--duration-s", "0.001"],
        "cannot hold one gait period (4.8 s)",
    )


def test_extrapolated_crawl_beyond_the_actuators_is_a_failed_run(user_error):
    # before: 10.8 kW electrical (eps_e = 77) with exit 0
    user_error(
        ["simulate", "--gait", "crawl", "--speed-mps", "0.5", "--extrapolate", "--duration-s", "3"],
        "did not crawl",
        "beyond the actuators",
    )


def test_phase_beyond_two_pi_is_refused(user_error):
    user_error(["simulate", "--phi-rad", "1e30", "--extrapolate"], "phi_rad=1e+30", "periodic")
