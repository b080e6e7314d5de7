"""Calibration of a robot other than the built-in one (issue 26).

Before, ``calibrate`` checked a run's mass against a fresh default robot and simulated the
default robot whatever the measurements were of. Now the measured robot is given (``robot=`` /
``--robot FILE``); measurements the simulator makes of a non-default robot, with a rotor inertia
it does not know, give that rotor inertia back.
"""

from __future__ import annotations

import math

import pandas as pd
import pytest

from locopower.errors import DataError
from locopower.sim.api import run_skating_point
from locopower.sim.params import SimParams
from locopower.sim.robot import builtin_robot
from locopower.sim.robot_file import robot_yaml
from locopower.studies.calibration import calibrate

ROBOT = builtin_robot().with_(
    name="heavier-wheels", total_mass_kg=45.0, wheel_radius_m=0.05, thigh_length_m=0.24
)
GAIT = {"d0_m": 0.06, "theta0_rad": 0.2, "omega_radps": 2 * math.pi, "phi_rad": math.pi / 2}
DURATION_S = 5.0
TRUE_ROTOR_INERTIA_KGM2 = 3.0e-6  # the robot file says 2.11e-6: the calibration must find 3e-6
BASAL_W = 50.0


def _measured() -> pd.DataFrame:
    truth = run_skating_point(
        GAIT,
        duration_s=DURATION_S,
        robot=ROBOT,
        params=SimParams(rotor_inertia_kgm2=TRUE_ROTOR_INERTIA_KGM2),
    )
    return pd.DataFrame(
        [
            {
                "gait": "skating",
                **GAIT,
                "mass_kg": ROBOT.total_mass_kg,
                "speed_mps": truth["speed_mps"],
                "power_total_w": truth["power_e_w"] + BASAL_W,
                "power_basal_w": BASAL_W,
            }
        ]
    )


def test_calibrate_recovers_the_parameters_of_a_non_default_robot():
    df = _measured()
    # the built-in robot is not the measured one: its mass is refused, naming both
    with pytest.raises(DataError, match=r"mass_kg=45.0 .*roller-walker"):
        calibrate(df, fit=["rotor_inertia_kgm2"], duration_s=DURATION_S)
    res = calibrate(
        df, fit=["rotor_inertia_kgm2"], duration_s=DURATION_S, robot=ROBOT, max_evals=16
    )
    assert res.settings["robot_hash"] == ROBOT.hash
    assert res.settings["start"]["rotor_inertia_kgm2"] == ROBOT.rotor_inertia_kgm2
    # the simulator is deterministic: at the truth both residuals are exactly zero, so the fit
    # lands within its step tolerance (1e-3 in the log-parameter) of it
    assert res.fitted["rotor_inertia_kgm2"] == pytest.approx(TRUE_ROTOR_INERTIA_KGM2, rel=0.01)
    assert res.runs["power_residual_w"].abs().max() < 0.01 * df["power_total_w"].iloc[0]


def test_the_command_takes_the_robot_file(user_error, tmp_path):
    f = tmp_path / "robot.yaml"
    f.write_text(robot_yaml(ROBOT))
    m = tmp_path / "measured.csv"
    row = {"gait": "skating", **GAIT, "mass_kg": 37.6, "speed_mps": 1.0, "power_total_w": 200.0,
           "power_basal_w": 82.0}  # fmt: skip
    pd.DataFrame([row]).to_csv(m, index=False)
    user_error(["calibrate", str(m), "--robot", str(f)], "mass_kg=37.6", "heavier-wheels", "45")
