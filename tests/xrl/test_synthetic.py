"""Synthetic logs: labelled, seeded, consistent with their truth, shipped files reproducible."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from locopower.errors import ConfigError
from locopower.xrl.clock import BuehlerGait
from locopower.xrl.logs import load_summary, read_table, summarise_raw
from locopower.xrl.synthetic import (
    ExperimentDesign,
    NoiseSpec,
    SyntheticTruth,
    shipped_logs,
    stance_share_nm,
    synthetic_raw,
    synthetic_summary,
    write_shipped_logs,
)

SMALL = ExperimentDesign(
    (0.5, 0.8, 1.1),
    (0.0, 0.2, 0.6),
    turn_directions=("left", "right"),
    repeats=2,
    straight_as_inf=True,
)


def test_summary_design_label_and_seed():
    s = synthetic_summary(seed=5)
    assert len(s) == 49 and s.attrs["synthetic"] and "SYNTHETIC" in s.attrs["label"]
    assert sorted(s["turn_gain"].unique()) == [0.0, 0.04, 0.1, 0.2, 0.4, 0.5, 0.6]
    pd.testing.assert_frame_equal(s, synthetic_summary(seed=5))
    assert not s.equals(synthetic_summary(seed=6))
    clean = synthetic_summary(noise=NoiseSpec.none())
    truth = SyntheticTruth()
    np.testing.assert_allclose(clean["speed_mps"], 0.16 * clean["f_hz"], rtol=1e-12)
    p_i, _ = truth.power.side_powers_w(clean["speed_mps"], clean["turn_radius_m"])
    np.testing.assert_allclose(clean["power_inner_w"], p_i, rtol=1e-12)


def test_noise_free_raw_logs_reproduce_the_truth():
    """Raw signals -> side power/torque equals the truth up to sampling error (1 kHz)."""
    trials, samples = synthetic_raw(
        design=SMALL, noise=NoiseSpec.none(), sample_rate_hz=1000, cycles=2
    )
    got = summarise_raw(trials, samples, SyntheticTruth().motor.resistance_ohm)
    want = synthetic_summary(design=SMALL, noise=NoiseSpec.none())
    for col in ("power_inner_w", "power_outer_w", "torque_inner_nm", "torque_outer_nm"):
        np.testing.assert_allclose(got[col], want[col], rtol=3e-3)
    assert np.isinf(got["turn_radius_m"][got["turn_gain"] == 0]).all()


def test_raw_velocity_comes_from_the_clock_and_current_from_torque():
    trials, samples = synthetic_raw(
        design=SMALL, noise=NoiseSpec.none(), sample_rate_hz=50, cycles=1
    )
    tr = trials.iloc[-1]  # f = 1.1 Hz, t_g = 0.6, right turn
    assert tr["turn_direction"] == "right"
    s = samples[samples["trial"] == tr["trial"]]
    gait = BuehlerGait(1.1, 0.6, turn_direction="right")
    for leg in (1, 4):
        d = s[s["leg"] == leg]
        np.testing.assert_allclose(
            d["angular_velocity_radps"], gait.leg_clock(leg).angular_velocity_radps(d["time_s"])
        )
        np.testing.assert_allclose(d["current_a"], d["torque_nm"] / (0.05 * 18))
        assert (d["torque_nm"] >= 0).all()


def test_stance_share_solves_both_equations():
    clock = BuehlerGait(0.7, 0.4).leg_clock(1)
    k_a, r = 1 / 0.9, 0.3
    x = stance_share_nm(0.8, 2.0, clock, k_a, r)
    d, ws, wf = clock.duty_factor, clock.stance_velocity_radps, clock.recirculation_velocity_radps
    ts, tf = x / d, (0.8 - x) / (1 - d)
    assert d * ts + (1 - d) * tf == pytest.approx(0.8)
    p = d * ws * ts + (1 - d) * wf * tf + r * k_a**2 * (d * np.pi**2 / 8 * ts**2 + (1 - d) * tf**2)
    assert p == pytest.approx(2.0, rel=1e-10)
    with pytest.raises(ConfigError, match="infeasible"):
        stance_share_nm(0.8, 50.0, clock, k_a, r)


def test_shipped_files_are_labelled_and_reproducible(tmp_path):
    paths = shipped_logs()
    assert sum(p.stat().st_size for p in paths.values()) < 2_000_000
    s = load_summary(paths["summary"])
    assert s.attrs["synthetic"] and len(s) == 49
    assert read_table(paths["samples"]).attrs["synthetic"]
    fresh = write_shipped_logs(tmp_path)
    assert paths["truth"].read_text() == fresh["truth"].read_text()
    for key in ("summary", "trials", "samples"):
        pd.testing.assert_frame_equal(read_table(paths[key]), read_table(fresh[key]))


def test_bad_design_and_noise():
    with pytest.raises(ConfigError, match="repeats"):
        ExperimentDesign(repeats=0)
    with pytest.raises(ConfigError, match="turn direction"):
        ExperimentDesign(turn_directions=("up",))
    with pytest.raises(ConfigError, match="speed_pct"):
        NoiseSpec(speed_pct=-1)
