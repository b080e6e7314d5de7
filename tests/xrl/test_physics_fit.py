"""Fitting the physics model, both families side by side, extrapolation hold-outs, and the
coefficients' uncertainties (issues 23 and 21)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from locopower.cli.main import main
from locopower.xrl.fitting import fit_xrl_models
from locopower.xrl.model import XrlModel
from locopower.xrl.skid_steer import PhysicsPowerModel
from locopower.xrl.synthetic import NoiseSpec, physics_truth, shipped_logs, synthetic_summary

TRUTH = physics_truth()
TRUE = TRUTH.power.params


@pytest.fixture(scope="module")
def noisy_physics_logs():
    return synthetic_summary(TRUTH, seed=0)


def test_recovers_known_parameters_from_noise_free_physics_logs():
    logs = synthetic_summary(TRUTH, noise=NoiseSpec.none(), seed=0)
    r = fit_xrl_models(logs, power_model="physics", test_fraction=0.0)
    got = r.physics.model.params
    # noise-free: the least squares reaches the truth to solver precision (1e-4 relative)
    for name in ("resistance_coefficient", "friction_coefficient", "shear_modulus_m"):
        assert getattr(got, name) == pytest.approx(getattr(TRUE, name), rel=1e-4), name
    assert got.copper_loss_w_per_nm2 == pytest.approx(TRUE.copper_loss_w_per_nm2, rel=1e-3)
    assert r.physics.model.lever_m == pytest.approx(TRUTH.power.lever_m, rel=1e-4)


def test_recovers_parameters_within_their_standard_errors_from_noisy_logs(noisy_physics_logs):
    r = fit_xrl_models(noisy_physics_logs, power_model="both")
    fit = r.physics
    for name in ("resistance_coefficient", "friction_coefficient", "shear_modulus_m"):
        est, se, true = fit.estimates[name], fit.stderr[name], getattr(TRUE, name)
        assert 0 < se < 0.2 * abs(est), name  # an uncertainty is reported and is informative
        # within 4 standard errors (3 % noise on 49 trials; a wrong model would miss by far more)
        assert abs(est - true) < 4 * se, (name, est, se, true)
    # mu_r within 5 %, mu within 15 % (the turning term is ~5-10 % of the power)
    assert fit.estimates["resistance_coefficient"] == pytest.approx(1.0, rel=0.05)
    assert fit.estimates["friction_coefficient"] == pytest.approx(0.7, rel=0.15)
    # compared with the truth by predictions: physics within 1.5 % mean over the data's range
    comp = fit_xrl_models(
        noisy_physics_logs, power_model="both", truth=TRUTH.model()
    ).truth_comparison
    assert comp["physics"]["total_mean_pct"] < 1.5
    assert comp["physics"]["total_mean_pct"] < comp["empirical"]["total_mean_pct"]


def test_both_families_side_by_side_on_the_shipped_logs():
    logs = shipped_logs()
    r = fit_xrl_models(logs["summary"], power_model="both", truth=XrlModel.load(logs["truth"]))
    table = {row["power_model"]: row for row in r.held_out_table()}
    assert set(table) == {"empirical", "physics"}
    # the shipped logs are drawn from the empirical model: it wins there, by a wide margin
    assert table["empirical"]["total"] < 8 < 15 < table["physics"]["total"]
    # every empirical coefficient has a standard error; a_inner's A and B are flagged
    for key in ("a_inner", "b_inner", "a_outer", "b_outer", "turn_radius"):
        assert r.curve_fits[key].stderr, key
    assert r.curve_fits["a_inner"].correlation["A,B"] > 0.95
    assert any("a_inner: coefficients A and B are not separately" in n for n in r.notes)
    # the fitted A is far from the truth's 240.6 in coefficients, close in predictions
    assert abs(r.curve_fits["a_inner"].curve.A - 240.6) > 50
    assert r.truth_comparison["empirical"]["total_mean_pct"] < 6


def test_extrapolation_holdouts(noisy_physics_logs):
    rho = noisy_physics_logs["turn_radius_m"].to_numpy()
    r = fit_xrl_models(noisy_physics_logs, power_model="both", holdout_radius_below_m=2.0)
    assert r.split["method"] == "extrapolation" and r.split["n_test"] == int((rho < 2.0).sum())
    held = {row["power_model"]: row["total"] for row in r.held_out_table()}
    # on physics-truth logs the physics model extrapolates to tight turns; it must do so well
    assert held["physics"] < 4.0 and held["physics"] < held["empirical"]
    v = noisy_physics_logs["speed_mps"].to_numpy()
    s = fit_xrl_models(noisy_physics_logs, power_model="both", holdout_speed_above_mps=0.14)
    assert s.split["n_test"] == int((v > 0.14).sum())
    assert {row["power_model"] for row in s.held_out_table()} == {"empirical", "physics"}
    with pytest.raises(ValueError, match="holds out no trial"):
        fit_xrl_models(noisy_physics_logs, holdout_radius_below_m=0.5)
    with pytest.raises(ValueError, match="must be a finite value"):
        fit_xrl_models(noisy_physics_logs, holdout_speed_above_mps=math.nan)


def _run(capsys, argv):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_fit_both_json_and_physics_model_file(capsys, tmp_path):
    out = tmp_path / "m.json"
    code, text, _ = _run(
        capsys, ["fit", "--summary", str(shipped_logs()["summary"]), "--out", str(out), "--json"]
    )
    assert code == 0
    d = json.loads(text)
    assert {r["power_model"] for r in d["held_out_power_error_pct"]} == {"empirical", "physics"}
    par = d["coefficients"]["physics"]["parameters"]
    assert {"resistance_coefficient", "friction_coefficient", "shear_modulus_m"} <= set(par)
    assert all("stderr" in p and "meaning" in p for p in par.values())
    assert "stderr" in d["coefficients"]["power"]["inner"]["a"]
    phys = XrlModel.load(tmp_path / "m-physics.json")
    assert isinstance(phys.power, PhysicsPowerModel)
    code, text, _ = _run(
        capsys,
        ["power", "--model", str(tmp_path / "m-physics.json"), "--speed-mps", "0.12",
         "--turn-radius-m", "0.5,inf", "--json"],
    )  # fmt: skip
    assert code == 0
    rows = json.loads(text)
    assert rows[0]["power_total_w"] > rows[1]["power_total_w"] > 0


def test_cli_fit_physics_only_with_plots(capsys, tmp_path):
    argv = ["fit", "--summary", str(shipped_logs()["summary"]), "--power-model", "physics"]
    code, text, _ = _run(
        capsys, [*argv, "--plots", str(tmp_path), "--out", str(tmp_path / "p.json")]
    )
    assert code == 0 and "power inner: a(rho)" not in text and "mu_r = " in text
    assert (tmp_path / "fit_power_parity.png").is_file()
    assert not (tmp_path / "fit_power_coefficients.png").exists()  # no stage 2 to show
    assert XrlModel.load(tmp_path / "p.json").is_physics


def test_cli_fit_text_and_bad_options(capsys, tmp_path):
    code, text, _ = _run(
        capsys,
        ["fit", "--summary", str(shipped_logs()["summary"]), "--holdout-radius-below", "2"],
    )
    assert code == 0 and "extrapolation test: held out radius < 2 m" in text
    assert "held-out power error by family" in text and "mu_r = " in text and "(+-" in text
    for argv, msg in (
        (["--holdout-radius-below", "2", "--split", "random"], "--split does not apply"),
        (["--mass-kg", "-1"], "--mass-kg=-1"),
        (["--holdout-speed-above", "9"], "holds out no trial"),
    ):
        code, _, err = _run(capsys, ["fit", "--summary", str(shipped_logs()["summary"]), *argv])
        assert code == 2 and msg in err, (argv, err)


def test_synth_logs_truth_physics(capsys, tmp_path):
    code, _, _ = _run(capsys, ["synth-logs", "--truth", "physics", "--out", str(tmp_path)])
    assert code == 0
    truth = XrlModel.load(tmp_path / "xrl_synthetic_truth.json")
    assert isinstance(truth.power, PhysicsPowerModel) and truth.power.params == TRUE
    first = (tmp_path / "xrl_synthetic_summary.csv").read_text().splitlines()[0]
    assert "SYNTHETIC" in first and "physics" in first
    code, _, err = _run(capsys, ["synth-logs", "--truth", "physics", "--kind", "raw",
                                 "--out", str(tmp_path / "raw")])  # fmt: skip
    assert code == 2 and "--truth physics writes summary logs only" in err
    assert not (tmp_path / "raw").exists()


def test_physics_model_energy_bound_is_below_every_control():
    from locopower.planning.energy.bound import energy_per_metre_bound

    m = TRUTH.power
    b = energy_per_metre_bound(m, (0.08, 0.176), (1.2, 14.7))
    v = np.linspace(0.08, 0.176, 15)[:, None]
    rho = np.append(np.geomspace(1.2, 14.7, 301), np.inf)[None, :]
    dense = m.energy_per_metre_j(v, rho)
    assert b.lower_j_per_m <= dense.min() <= b.best_j_per_m + 1e-9
    assert b.best_j_per_m - b.lower_j_per_m < 1e-3 * b.best_j_per_m  # and tight


def test_curve_standard_errors_agree_with_scipy_curve_fit():
    from scipy.optimize import curve_fit

    from locopower.xrl.curvefit import fit_exp_curve

    rng = np.random.default_rng(4)
    x = np.linspace(1.2, 15.0, 12)
    y = 240.6 * np.exp(-1.26 * x) + 88.8 + rng.normal(0, 1.5, x.size)
    fit = fit_exp_curve(x, y, form="exp")
    c = fit.curve
    popt, pcov = curve_fit(lambda t, a, b, k: a * np.exp(-b * t) + k, x, y, p0=[c.A, c.B, c.C])
    np.testing.assert_allclose([c.A, c.B, c.C], popt, rtol=1e-5)
    np.testing.assert_allclose([fit.stderr[k] for k in "ABC"], np.sqrt(np.diag(pcov)), rtol=1e-3)
    r_ab = pcov[0, 1] / np.sqrt(pcov[0, 0] * pcov[1, 1])
    assert fit.correlation["A,B"] == pytest.approx(r_ab, abs=1e-3)
