"""Calibration to measured runs: recovery of known parameters from simulator-made measurements,
the shipped defaults against the shipped hardware run, the parameter file and the CLI."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest

from locopower.cli.main import main
from locopower.errors import ConfigError, DataError
from locopower.sim.api import run_skating_point
from locopower.sim.params import SimParams, calibrated_provenance, load_params_file
from locopower.studies.calibration import calibrate, load_measurements, shipped_measurement

POINT = {"d0_m": 0.08, "theta0_rad": 0.15, "omega_radps": 6.28, "phi_rad": 1.5708}


def _measured(params: SimParams, duration_s: float, basal_w: float = 82.0) -> pd.DataFrame:
    """A "measurement" made by the simulator itself with ``params``."""
    mt = run_skating_point(POINT, params=params, duration_s=duration_s)
    return pd.DataFrame(
        [
            {
                "gait": "skating",
                **POINT,
                "mass_kg": 37.6,
                "speed_mps": mt["speed_mps"],
                "power_total_w": mt["power_e_w"] + basal_w,
                "power_basal_w": basal_w,
            }
        ]
    )


def test_recovers_cornering_stiffness_through_speed_and_rotor_inertia_through_power():
    """Measurements simulated with c_a = 3.5 /rad and J = 1.6e-6 kg m^2; the fit starts 43 %
    and 38 % away (5.0, 1.0e-6) and must land within 1 % (c_a, seen by the speed) and 6 % (J,
    seen only by the electrical power: the power path). Cheap enough for the fast set: 4 s
    runs (two averaging periods at 2 pi rad/s: not yet steady, but measurement and fit use the
    same duration and the simulation is deterministic, so the known values are the exact
    answer) and a budget of 11 simulations, two Gauss-Newton steps with central-difference
    Jacobians. Measured: c_a within 0.01 %, J within 2.5 %, residuals 0.002 and 0.18 sigma;
    a third step (16 simulations) takes J to 0.1 %. The power residual is checked too, and
    the measured net power against the test's own total - basal: a fit that forgot to
    subtract the basal power (82 W) would chase a power the robot does not draw."""
    truth = SimParams(cornering_stiffness_per_rad=3.5, rotor_inertia_kgm2=1.6e-6)
    df = _measured(truth, duration_s=4.0)
    res = calibrate(
        df,
        start=SimParams(cornering_stiffness_per_rad=5.0, rotor_inertia_kgm2=1.0e-6),
        duration_s=4.0,
        max_evals=11,
    )
    assert res.n_evals <= 11
    assert res.fitted["cornering_stiffness_per_rad"] == pytest.approx(3.5, rel=0.01)
    assert res.fitted["rotor_inertia_kgm2"] == pytest.approx(1.6e-6, rel=0.06)
    assert res.dof == 0
    assert res.identifiable == {"cornering_stiffness_per_rad": True, "rotor_inertia_kgm2": True}
    assert any("exactly determined" in n for n in res.notes)
    run = res.runs.iloc[0]
    assert abs(run["speed_residual_sigma"]) < 0.5
    assert abs(run["power_residual_sigma"]) < 0.5
    # the residuals are those of the measured net power and speed (independent of calibrate)
    p_net = float(df["power_total_w"].iloc[0] - df["power_basal_w"].iloc[0])
    assert run["power_meas_w"] == pytest.approx(p_net, rel=1e-12)
    assert run["power_residual_w"] == pytest.approx(run["power_sim_w"] - p_net, rel=1e-9)
    assert run["power_residual_sigma"] == pytest.approx(
        (run["power_sim_w"] - p_net) / (0.05 * p_net), rel=1e-9
    )
    assert run["speed_residual_mps"] == pytest.approx(
        run["speed_sim_mps"] - float(df["speed_mps"].iloc[0]), rel=1e-9, abs=1e-12
    )


def test_calibrated_defaults_reproduce_the_shipped_measurement():
    """The built-in defaults were fitted to the shipped run: a run at them reproduces it within
    the residual that calibrate reported (plus 1 % for other CPUs' last bits)."""
    prov = calibrated_provenance()
    run = prov["fit"]["runs"][0]
    meas = load_measurements(shipped_measurement()).iloc[0]
    mt = run_skating_point(POINT, duration_s=prov["provenance"]["duration_s"])
    v_meas = float(meas["speed_mps"])
    p_meas = float(meas["power_total_w"] - meas["power_basal_w"])
    assert abs(mt["speed_mps"] - v_meas) <= abs(run["speed_residual_mps"]) + 0.01 * v_meas
    assert abs(mt["power_e_w"] - p_meas) <= abs(run["power_residual_w"]) + 0.01 * p_meas


def test_the_defaults_are_the_shipped_fit():
    prov = calibrated_provenance()
    assert prov["provenance"]["measurements"].endswith("roller_walker_hardware.csv")
    from locopower.sim.robot import builtin_robot

    # the fitted values are the defaults: c_a in SimParams, the rotor inertia in the robot file
    defaults = SimParams().for_robot(builtin_robot())
    for name, value in prov["fit"]["fitted"].items():
        assert getattr(defaults, name) == pytest.approx(value, rel=1e-12)


def test_fit_with_a_stand_in_simulator_reports_uncertainty_and_identifiability():
    """Logic of the fit on a closed-form stand-in: speed depends on c_a only, power on J only;
    with both measured the fit is exact (dof 0) and the relative standard deviations follow
    from the assumed sigmas: d ln v / d ln c_a = 0.5 gives sd(ln c_a) = 0.02 / 0.5 = 0.04."""

    def sim(row, p, duration_s, negative_power):
        return {
            "speed_mps": 2.0 * math.sqrt(p.cornering_stiffness_per_rad / 4.0),
            "power_e_w": 300.0 * (p.rotor_inertia_kgm2 / 1e-6),
        }

    df = pd.DataFrame(
        [
            {
                "gait": "skating",
                **POINT,
                "mass_kg": 37.6,
                "speed_mps": 2.2,
                "power_total_w": 82.0 + 360.0,
                "power_basal_w": 82.0,
            }
        ]
    )
    res = calibrate(df, simulate=sim, start=SimParams(cornering_stiffness_per_rad=4.0))
    assert res.fitted["cornering_stiffness_per_rad"] == pytest.approx(4.0 * 1.1**2, rel=1e-4)
    assert res.fitted["rotor_inertia_kgm2"] == pytest.approx(1.2e-6, rel=1e-4)
    assert res.rel_std["cornering_stiffness_per_rad"] == pytest.approx(0.04, rel=0.02)
    assert res.rel_std["rotor_inertia_kgm2"] == pytest.approx(0.05, rel=0.02)
    # a parameter the data do not see is reported as not identifiable
    res2 = calibrate(df, simulate=sim, fit=["cornering_stiffness_per_rad", "eta_forward"])
    assert not res2.identifiable["eta_forward"]
    assert math.isnan(res2.rel_std["eta_forward"])


def test_parameter_file_round_trip(tmp_path):
    p = SimParams(cornering_stiffness_per_rad=3.3, lateral_law="fds", fds_k_mps_per_n=5e-4)
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"params": p.to_dict(), "provenance": {}}))
    assert load_params_file(f) == p
    f.write_text(json.dumps({"cornering_stiffness": 3.0}))
    with pytest.raises(ConfigError, match="cornering_stiffness"):
        load_params_file(f)
    with pytest.raises(ConfigError, match="does not exist"):
        load_params_file(tmp_path / "missing.json")


def test_bad_measurement_files(tmp_path):
    f = tmp_path / "m.csv"
    f.write_text("gait,speed_mps\nskating,2.0\n")
    with pytest.raises(DataError, match="missing column"):
        load_measurements(f)
    f.write_text(
        "gait,d0_m,theta0_rad,omega_radps,phi_rad,mass_kg,speed_mps,power_total_w,power_basal_w\n"
        "skating,0.08,0.15,6.28,1.57,37.6,2.27,80,82\n"
    )
    with pytest.raises(DataError, match="power_basal_w"):
        load_measurements(f)


def test_calibrate_cli_errors(tmp_path, capsys):
    assert main(["calibrate"]) == 2
    assert main(["calibrate", str(tmp_path / "none.csv")]) == 2
    assert main(["calibrate", "--shipped", "--fit", "mu_n"]) == 2
    assert "Error:" in capsys.readouterr().err
