"""Fitting recovers known models from synthetic logs and refuses data that cannot support them.

Stated tolerances for noisy logs (default NoiseSpec: speed 2 %, radius 3 %, power and torque
3 %; full design, one trial per gait; measured over seeds 0-29 with margin): speed gain within
1.5 %, radius curve within 7 % over t_g 0-0.6, total power within 8 % on average (35 % worst
case, at the slow gentle-arc corner where power is small) over the validity grid, torque within
6 % on average, held-out total power error below 10 %. With the noise scaled by 0.1 the errors
shrink tenfold (power average below 1 %, worst case below 5 %).
"""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pandas as pd
import pytest

from locopower.errors import ConfigError, DataError, NotFittedError
from locopower.xrl.fitting import XrlFitter, fit_xrl_models, split_trials
from locopower.xrl.model import XrlModel
from locopower.xrl.synthetic import (
    ExperimentDesign,
    NoiseSpec,
    SyntheticTruth,
    synthetic_raw,
    synthetic_summary,
)

TRUTH = SyntheticTruth()
V, R = np.meshgrid(np.linspace(0.08, 0.176, 9), np.geomspace(1.2, 14.68, 12))
RT = np.geomspace(2.2, 14.6, 10)


def _scaled_noise(scale):
    n = NoiseSpec()
    return replace(
        n,
        **{
            f.name: getattr(n, f.name) * scale
            for f in fields(n)
            if not f.name.startswith("unstable")
        },
    )


def _deviations(report):
    m = report.model
    p = np.abs(m.power.total_power_w(V, R, extrapolate=True) / TRUTH.power.total_power_w(V, R) - 1)
    g = np.linspace(0, 0.6, 13)
    r = np.abs(m.kinematics.radius(g) / TRUTH.kinematics.radius(g) - 1)
    ti, to = report.torque.side_torques_nm(RT, extrapolate=True)
    wi, wo = TRUTH.torque.side_torques_nm(RT)
    t = np.r_[np.abs(ti / wi - 1), np.abs(to / wo - 1)]
    return p, r, t


def test_noise_free_summary_recovers_every_parameter():
    rep = fit_xrl_models(synthetic_summary(noise=NoiseSpec.none()), seed=3)
    c = rep.coefficients()
    assert c["kinematics"]["speed_per_hz"] == pytest.approx(0.16, rel=1e-6)
    k = c["kinematics"]["radius"]
    np.testing.assert_allclose([k["A"], k["B"], k["C"]], [13.92, 5.78, 0.764], rtol=1e-6)
    want = {
        ("inner", "a"): (240.6, 1.26, 88.82),
        ("inner", "b"): (-1.40, 0.07, -4.35),
        ("outer", "b"): (9.21, 0.34, -6.12),
    }
    for (side, coef), abc in want.items():
        got = c["power"][side][coef]
        assert got["form"] == "exp"
        np.testing.assert_allclose([got["A"], got["B"], got["C"]], abc, rtol=1e-6)
    assert c["power"]["outer"]["a"]["form"] == "constant"
    assert c["power"]["outer"]["a"]["C"] == pytest.approx(106.9, rel=1e-6)
    for side, abc in (("inner", (4.0, 0.8, 1.3)), ("outer", (2.5, 0.6, 1.45))):
        got = c["torque"][side]
        np.testing.assert_allclose([got["A"], got["B"], got["C"]], abc, rtol=1e-6)
    for model, sides in rep.validation_error_pct.items():
        for side, err in sides.items():
            assert err < 1e-6, (model, side)


def test_noise_free_straight_trials_recover_the_limit():
    design = ExperimentDesign(straight_as_inf=True, turn_directions=("left", "right"))
    rep = fit_xrl_models(synthetic_summary(design=design, noise=NoiseSpec.none()))
    p = rep.model.power
    assert p.total_power_w(0.1, np.inf) == pytest.approx(
        TRUTH.power.total_power_w(0.1, np.inf), rel=1e-6
    )
    assert rep.model.kinematics.turn_gain_range == (0.04, 0.6)
    assert any("inf" in n for n in rep.notes)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_noisy_summary_within_stated_tolerance(seed):
    rep = fit_xrl_models(synthetic_summary(seed=seed), seed=seed, inner_torque_min_radius_m=2.14)
    p, r, t = _deviations(rep)
    assert rep.model.kinematics.speed_per_hz == pytest.approx(0.16, rel=0.015)
    assert r.max() < 0.07 and p.mean() < 0.08 and p.max() < 0.35 and t.mean() < 0.06
    assert rep.validation_error_pct["power"]["total"] < 10
    assert rep.model.synthetic


def test_error_shrinks_with_noise():
    rep = fit_xrl_models(
        synthetic_summary(seed=0, noise=_scaled_noise(0.1)), inner_torque_min_radius_m=2.14
    )
    p, r, t = _deviations(rep)
    assert p.mean() < 0.01 and p.max() < 0.05 and r.max() < 0.007 and t.max() < 0.01


def test_raw_logs_fit_end_to_end():
    trials, samples = synthetic_raw(seed=1, cycles=2)
    rep = fit_xrl_models(
        trials=trials, samples=samples, resistance_ohm=0.3, inner_torque_min_radius_m=2.14
    )
    p, _r, t = _deviations(rep)
    assert p.mean() < 0.1 and t.mean() < 0.08
    assert rep.torque.inner_radius_range_m[0] >= 2.14
    assert set(rep.validation_error_pct) == {"kinematics", "power", "torque"}


def test_split_is_seeded_80_20_and_stratified():
    s = synthetic_summary()
    a = split_trials(s, seed=7)
    assert a.sum() == 10 and np.array_equal(a, split_trials(s, seed=7))
    assert not np.array_equal(a, split_trials(s, seed=8))
    per_gain = s[~a].groupby("turn_gain").size()
    assert (per_gain >= 5).all() and len(per_gain) == 7
    h = split_trials(s, method="held-out-speeds")
    assert sorted(s["f_hz"][h].unique()) == [0.6, 0.8, 1.0]
    rep = fit_xrl_models(s, split="held-out-speeds")
    assert rep.split["n_test"] == 21 and rep.validation_error_pct["power"]["total"] < 10
    assert split_trials(s, method="random", seed=1).sum() == 10


def test_report_api(tmp_path):
    rep = fit_xrl_models(synthetic_summary(seed=4), inner_torque_min_radius_m=2.14)
    d = rep.to_dict()
    assert {"coefficients", "validation_error_pct", "split", "model", "notes"} <= set(d)
    df = rep.to_dataframe()
    assert set(df["split"]) == {"train", "test"} and "pred_power_inner_w" in df
    back = XrlModel.load(rep.model.save(tmp_path / "m.json"))
    assert back.validation_error_pct == rep.model.validation_error_pct
    assert back.torque_model == rep.torque
    figs = rep.plot_all(tmp_path / "figs")
    assert len(figs) == 7
    for f in figs:
        assert f.stat().st_size > 1000 and f.with_suffix(".csv").is_file()
    assert rep.plot() is not None


def test_estimator_conventions():
    est = XrlFitter(seed=2)
    with pytest.raises(NotFittedError):
        est.predict(0.1, 3.0)
    assert est.fit(synthetic_summary()) is est
    p_i, p_o = est.predict(0.1, 3.0)
    assert p_i > 0 and p_o > 0


def _base():
    return synthetic_summary(noise=NoiseSpec.none())


@pytest.mark.parametrize(
    ("data", "match"),
    [
        (lambda s: s[s["turn_gain"] == 0.2], "turn radius curve needs curved trials at >= 3"),
        (lambda s: s[s["turn_gain"].isin([0.2, 0.4])], ">= 3 distinct turn gains"),
        (lambda s: s[s["f_hz"] == 0.7], "all trials have f_hz=0.7"),
        (lambda s: s.assign(speed_mps=0.1), "speed_mps does not vary"),
        (
            lambda s: s.drop(columns=["power_inner_w", "power_outer_w"]),
            "power fit: the summary has no 'power_inner_w' column",
        ),
        (
            lambda s: s.assign(turn_radius_m=s["turn_radius_m"].iloc[::-1].to_numpy()),
            "turn radius does not decrease with turn gain",
        ),
        (lambda s: s.head(2), "only 2 trial"),
    ],
)
def test_unsupported_data_is_refused(data, match):
    with pytest.raises(DataError, match=match):
        fit_xrl_models(data(_base()), test_fraction=0.0)


def test_one_speed_per_radius_is_refused():
    s = _base()
    one = s.groupby("turn_gain").head(1)  # one speed per turn gain ...
    two = pd.concat([one, s[s["turn_gain"] == 0.2]])  # ... except t_g = 0.2: one radius only
    with pytest.raises(DataError, match="power fit: a\\(rho\\) and b\\(rho\\) need >= 3 tested"):
        fit_xrl_models(two, test_fraction=0.0)


def test_bad_arguments():
    s = _base()
    with pytest.raises(ConfigError, match="either a summary"):
        fit_xrl_models(s, trials=s)
    with pytest.raises(ConfigError, match="samples is missing"):
        fit_xrl_models(trials=s, resistance_ohm=0.3)
    with pytest.raises(ConfigError, match="split="):
        fit_xrl_models(s, split="kfold")
    with pytest.raises(ConfigError, match="test_fraction"):
        fit_xrl_models(s, test_fraction=1.5)
    with pytest.raises(DataError, match="too few for a 20% validation"):
        fit_xrl_models(s.head(4))
    with pytest.raises(DataError, match="no trial has f_hz in"):
        fit_xrl_models(s, split="held-out-speeds", holdout_frequencies_hz=(2.0,))


def test_poor_fit_is_flagged():
    s = synthetic_summary(seed=0)
    rng = np.random.default_rng(0)
    s["power_outer_w"] = s["power_outer_w"] * rng.uniform(0.3, 1.7, len(s))
    rep = fit_xrl_models(s)
    assert any(n.startswith("poor fit: power outer") for n in rep.notes)


def test_summary_without_torque_fits_power_only():
    s = synthetic_summary(noise=NoiseSpec.none()).drop(
        columns=["torque_inner_nm", "torque_outer_nm"]
    )
    rep = fit_xrl_models(s)
    assert rep.torque is None and rep.model.torque is None and "torque" not in rep.coefficients()
    assert "no torque columns: torque model not fitted." in rep.notes
