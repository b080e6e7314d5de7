"""``SimCalibrator``: the calibration as a scikit-learn-style estimator (like ``XrlFitter``).

Oracle: a closed-form stand-in for the simulation, v = 2 sqrt(c_a / 4) m/s and
P_e = 300 J / 1e-6 W, measured at v = 2.2 m/s and P_e = 360 W, so the exact answer is
c_a = 4 * 1.1^2 = 4.84 /rad and J = 1.2e-6 kg m^2.
"""

from __future__ import annotations

import inspect
import math

import pandas as pd
import pytest

from locopower.errors import ConfigError
from locopower.sim.params import SimParams
from locopower.studies.calibration import SimCalibrator, calibrate


def _sim(row, p, duration_s, negative_power, **_):
    return {
        "speed_mps": 2.0 * math.sqrt(p.cornering_stiffness_per_rad / 4.0),
        "power_e_w": 300.0 * (p.rotor_inertia_kgm2 / 1e-6),
    }


ROW = {
    "gait": "skating",
    "d0_m": 0.08,
    "theta0_rad": 0.15,
    "omega_radps": 6.28,
    "phi_rad": 1.5708,
    "mass_kg": 37.6,
    "speed_mps": 2.2,
    "power_total_w": 82.0 + 360.0,
    "power_basal_w": 82.0,
}


def test_fit_returns_self_with_fitted_attributes(tmp_path):
    start = SimParams(cornering_stiffness_per_rad=4.0, timestep_s=0.0005)
    est = SimCalibrator(start=start, simulate=_sim)
    assert not hasattr(est, "result_")  # nothing fitted before fit
    assert est.fit(pd.DataFrame([ROW])) is est
    assert est.fitted_["cornering_stiffness_per_rad"] == pytest.approx(4.84, rel=1e-4)
    assert est.fitted_["rotor_inertia_kgm2"] == pytest.approx(1.2e-6, rel=1e-4)
    # the other parameters keep their start values
    assert est.params_.timestep_s == 0.0005
    assert est.params_.cornering_stiffness_per_rad == est.fitted_["cornering_stiffness_per_rad"]
    assert est.start is start  # hyper-parameters are not changed by fit
    # a file fits the same, and names itself in the provenance
    f = tmp_path / "measured.csv"
    pd.DataFrame([ROW]).to_csv(f, index=False)
    again = SimCalibrator(start=start, simulate=_sim).fit(f)
    assert again.fitted_ == pytest.approx(est.fitted_, rel=1e-9)
    assert again.result_.settings["measurements"] == str(f)
    # the same answer as the function
    res = calibrate(pd.DataFrame([ROW]), start=start, simulate=_sim)
    assert res.fitted == pytest.approx(est.fitted_, rel=1e-12)


def test_hyper_parameters_are_the_init_arguments():
    names = [n for n in inspect.signature(SimCalibrator.__init__).parameters if n != "self"]
    est = SimCalibrator()
    for n in names:
        assert hasattr(est, n), n
    assert callable(est.fit)  # no hyper-parameter shadows the method


def test_bad_hyper_parameters_are_refused_at_fit():
    est = SimCalibrator(parameters=["mass_kg"], simulate=_sim)
    with pytest.raises(ConfigError, match="mass_kg"):
        est.fit(pd.DataFrame([ROW]))
    with pytest.raises(ConfigError, match="power_sigma_rel"):
        SimCalibrator(power_sigma_rel=2.0, simulate=_sim).fit(pd.DataFrame([ROW]))


def test_the_command_fits_through_the_estimator(run_cli, tmp_path, monkeypatch):
    import json

    from locopower.sim.params import load_params_file
    from locopower.studies import calibration

    monkeypatch.setattr(calibration, "_simulate_row", _sim)  # the closed form, not MuJoCo
    f = tmp_path / "measured.csv"
    pd.DataFrame([ROW]).to_csv(f, index=False)
    out = tmp_path / "p.json"
    code, text, err = run_cli(
        "calibrate", f, "--cornering-stiffness-per-rad", "4", "--out", out, "--json"
    )
    assert code == 0, err
    doc = json.loads(text)
    assert doc["fit"]["fitted"]["cornering_stiffness_per_rad"] == pytest.approx(4.84, rel=1e-4)
    assert load_params_file(out).rotor_inertia_kgm2 == pytest.approx(1.2e-6, rel=1e-4)
