"""The joint refit (run edges + training logs) against robots with known coefficients.

The run is logged at scenario E's conditions (one gait frequency; straight, 14.9 m and 5.1 m
turns), which determine only 3 of the fitted model's 6 linear coefficients: the run alone
cannot refit the model. The logs are synthetic trials at the logged speeds and radii of
`synth-logs`, drawn from a known robot of the model's family.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from locopower.errors import ConfigError, DataError
from locopower.planning.execution.joint_refit import (
    RUN_MISFIT_LIMIT,
    _slots,
    _values,
    fit_joint,
    power_with,
    total_features,
)
from locopower.planning.execution.refit import corrected_model, fit_correction
from locopower.xrl.logs import load_summary
from locopower.xrl.model import XrlModel, published_model

V0 = 0.0805  # m/s, scenario E's plan (f = 0.5 Hz)
RHO = np.r_[np.full(20, np.inf), np.full(4, 14.93), np.full(6, 5.117)]
V = np.full(RHO.size, V0)
D = np.full(RHO.size, 12.4)  # s per edge


@pytest.fixture(scope="module")
def setup(fitted_model):
    model = XrlModel.load(fitted_model)
    trials = load_summary(fitted_model.parent / "xrl_synthetic_summary.csv")
    slots = _slots(model.power)
    return model, trials, slots, _values(model.power, slots)


def logs_of(model, slots, theta, trials, noise_w, seed):
    """Summary table of ``trials``' speeds and radii with side powers of ``theta`` + noise."""
    rng = np.random.default_rng(seed)
    p_i, p_o = power_with(model.power, slots, theta).side_powers_w(
        trials["speed_mps"], trials["turn_radius_m"], extrapolate=True
    )
    out = trials.copy()
    out["power_inner_w"] = p_i + rng.normal(0.0, noise_w, p_i.size)
    out["power_outer_w"] = p_o + rng.normal(0.0, noise_w, p_o.size)
    return out


def run_energy(model, slots, theta, noise_rel=0.0, seed=0):
    rng = np.random.default_rng(seed)
    e = total_features(model.power, slots, V, RHO) @ theta * D
    return e * (1.0 + rng.normal(0.0, noise_rel, e.size))


def names(slots):
    return [s.name for s in slots]


def test_consistent_run_and_logs_recover_the_robot_exactly(setup):
    """Noise-free run and logs of a robot that differs from the plan's model in every
    coefficient: the joint least squares is exact (only rounding), although the run alone
    determines 3 of the 6 coefficients and the two-factor correction cannot get there."""
    model, trials, slots, theta0 = setup
    theta1 = theta0 * np.array([1.15, 0.9, 1.1, 1.05, 0.8, 1.1])
    logs = logs_of(model, slots, theta1, trials, 0.0, 0)
    e = run_energy(model, slots, theta1)
    j = fit_joint(model, V, RHO, D, e, np.zeros(V.size), logs)
    assert j.run_rank == 3 and len(j.coefficients) == 6
    np.testing.assert_allclose(j.coefficients["after"], theta1, rtol=1e-6)
    np.testing.assert_allclose(_values(j.model.power, slots), theta1, rtol=1e-6)
    c = fit_correction(model, V, RHO, D, e)
    two = _values(corrected_model(model, c.s_base, c.s_turn).power, slots)
    assert np.max(np.abs(two / theta1 - 1.0)) > 0.05


def test_straight_only_run_gets_its_turning_terms_from_the_logs(setup):
    """A robot 1.5 x hungrier in turns only (every A term), logged on its trials, runs a
    straight-only plan at one speed: the run determines one number (the straight power at
    that speed), which the plan's model already gets right, so the two-factor correction
    stays at 1 and misses the robot's turning power (+18 % in a 1.3 m turn); with the robot's
    logs the joint fit recovers every coefficient (noise-free: exact up to rounding), turning
    terms included."""
    model, trials, slots, theta0 = setup
    theta1 = theta0 * np.array([1.5, 1.0, 1.0, 1.0, 1.5, 1.0])  # hungrier in turns only
    rho = np.full(8, np.inf)
    v, d = np.full(8, V0), np.full(8, 12.4)
    e = total_features(model.power, slots, v, rho) @ theta1 * d
    j = fit_joint(model, v, rho, d, e, np.zeros(8), logs_of(model, slots, theta1, trials, 0, 0))
    assert j.run_rank == 1
    np.testing.assert_allclose(j.coefficients["after"], theta1, rtol=1e-6)
    c = fit_correction(model, v, rho, d, e)
    assert not c.turn_identified
    two = corrected_model(model, c.s_base, c.s_turn).power
    truth = power_with(model.power, slots, theta1)
    tight = (0.12, 1.3)  # m/s, m
    p_true = float(truth.total_power_w(*tight))
    assert abs(float(j.model.power.total_power_w(*tight)) / p_true - 1) < 1e-6
    assert abs(float(two.total_power_w(*tight)) / p_true - 1) > 0.05


def test_standard_errors_cover_the_truth(setup):
    """Noisy run (0.3 % per edge) and logs (0.3 W per side and trial) of one robot: the
    coefficients land within 4 of their own standard errors of the truth, and the spread of
    the z-scores over 20 seeds is about 1 (0.5-1.3: 20 draws; the run's noise is floored at
    1 %, which makes the errors a little conservative)."""
    model, trials, slots, theta0 = setup
    theta1 = theta0 * np.array([1.15, 0.9, 1.1, 1.05, 0.8, 1.1])
    z = []
    for seed in range(20):
        logs = logs_of(model, slots, theta1, trials, 0.3, seed)
        e = run_energy(model, slots, theta1, 0.003, 100 + seed)
        j = fit_joint(model, V, RHO, D, e, np.full(V.size, 0.3), logs)
        z.append((j.coefficients["after"] - theta1) / j.coefficients["stderr"])
        assert j.note is None  # run and logs agree
    z = np.array(z)
    assert np.abs(z).max() < 4.0
    assert 0.5 < z.std() < 1.3


def test_changed_robot_recovered_with_discounted_logs(setup):
    """The robot that ran draws 1.5 x the outer side's turning intercept (b_outer.A) of the
    logged robot, everything else equal. With the logs discounted (weight 0.1) the joint fit
    recovers every coefficient within 4 standard errors; the two-factor correction of the run
    alone must scale every turning term, so it also makes the inner side's turning slope
    (a_inner.A, unchanged) 1.5 x, off by more than 4 standard errors; in a 1.3 m turn the
    joint model's total power is within 2 % of the robot's, the two-factor's is not. With the
    logs at full weight the fit is pulled off the run (rms misfit > 3 x the discounted fit's;
    1.5-1.9 noise sigmas here), and the note says so where it exceeds RUN_MISFIT_LIMIT."""
    model, trials, slots, theta0 = setup
    theta1 = theta0.copy()
    theta1[names(slots).index("b_outer.A")] *= 1.5
    truth = power_with(model.power, slots, theta1)
    for seed in range(5):
        logs = logs_of(model, slots, theta0, trials, 0.4, seed)
        e = run_energy(model, slots, theta1, 0.003, 200 + seed)
        j = fit_joint(model, V, RHO, D, e, np.full(V.size, 0.3), logs, logs_weight=0.1)
        se = j.coefficients["stderr"].to_numpy()
        assert np.all(np.abs(j.coefficients["after"] - theta1) < 4 * se)
        c = fit_correction(model, V, RHO, D, e)
        two = corrected_model(model, c.s_base, c.s_turn)
        k = names(slots).index("a_inner.A")
        assert abs(_values(two.power, slots)[k] - theta1[k]) > 4 * se[k]
        tight = (V0, 1.3)
        p_true = float(truth.total_power_w(*tight))
        assert abs(float(j.model.power.total_power_w(*tight)) / p_true - 1) < 0.02
        assert abs(float(two.power.total_power_w(*tight)) / p_true - 1) > 0.05
        full = fit_joint(model, V, RHO, D, e, np.full(V.size, 0.3), logs, logs_weight=1.0)
        assert full.run_misfit_sigma > 3 * j.run_misfit_sigma
        assert j.note is None
        assert (full.note is not None) == (full.run_misfit_sigma > RUN_MISFIT_LIMIT)
        if seed == 0:  # misfit 1.82
            assert "--logs-weight" in full.note


def test_model_round_trip_and_held_out_error(setup, tmp_path):
    model, trials, slots, theta0 = setup
    logs = logs_of(model, slots, theta0 * 1.1, trials, 0.3, 1)
    e = run_energy(model, slots, theta0 * 1.1, 0.003, 1)
    j = fit_joint(model, V, RHO, D, e, np.full(V.size, 0.3), logs)
    p = j.model.save(tmp_path / "m.json")
    back = XrlModel.load(p)
    np.testing.assert_allclose(_values(back.power, slots), j.coefficients["after"], rtol=1e-12)
    assert back.validation_error_pct["power"]["total"] == pytest.approx(j.held_out_error_pct)
    assert 0 < j.held_out_error_pct < 2.0  # edges at 0.3 % noise, one model family
    d = j.to_dict()
    assert d["coefficients_fitted"] == 6 and d["log_rows"] == 2 * len(trials)


@pytest.mark.parametrize("w", [0.0, -0.1, 1.5, float("nan"), float("inf"), True, "0.5"])
def test_bad_logs_weight_refused(setup, w):
    model, trials, slots, theta0 = setup
    with pytest.raises(ConfigError, match="logs_weight"):
        fit_joint(model, V, RHO, D, run_energy(model, slots, theta0), np.zeros(V.size), trials,
                  logs_weight=w)  # fmt: skip


def test_bad_inputs_refused(setup):
    model, trials, slots, theta0 = setup
    e = run_energy(model, slots, theta0)
    z = np.zeros(V.size)
    with pytest.raises(DataError, match="power_inner_w"):
        fit_joint(model, V, RHO, D, e, z, trials.drop(columns=["power_inner_w"]))
    with pytest.raises(DataError, match="cannot determine"):
        fit_joint(model, V, RHO, D, e, z, trials.iloc[:3])
    with pytest.raises(DataError, match=">= 2 complete edges"):
        fit_joint(model, V[:1], RHO[:1], D[:1], e[:1], z[:1], trials)
    bad = e.copy()
    bad[3] = np.nan
    with pytest.raises(DataError, match="finite"):
        fit_joint(model, V, RHO, D, bad, z, trials)
    physics = published_model()
    assert not physics.is_physics  # the published model is empirical: refitted
    fit_joint(physics, V, RHO, D, e, z, trials)


def test_physics_model_refused(fitted_model, tmp_path):
    from locopower.cli.main import main

    summary = fitted_model.parent / "xrl_synthetic_summary.csv"
    out = tmp_path / "phys.json"
    assert main(["fit", "--summary", str(summary), "--power-model", "physics", "--out",
                 str(out), "--json"]) == 0  # fmt: skip
    phys = XrlModel.load(out)
    trials = load_summary(summary)
    e = np.full(V.size, 60.0)
    with pytest.raises(ConfigError, match="physics"):
        fit_joint(phys, V, RHO, D, e, np.zeros(V.size), trials)
    assert isinstance(trials, pd.DataFrame)
