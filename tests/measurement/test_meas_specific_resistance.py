"""Gross/net specific resistance recovered from synthetic logs with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from locopower.energetics import STANDARD_GRAVITY_MPS2
from locopower.errors import ConfigError, DataError
from locopower.measurement import (
    MeasurementConfig,
    SteadyWindow,
    SyntheticLogConfig,
    measure_specific_resistance,
    read_log,
    select_steady_window,
    synthetic_log,
)

QUIET = {
    "power_noise_w": 0.0, "voltage_noise_v": 0.0, "current_noise_a": 0.0,
    "speed_noise_mps": 0.0, "distance_noise_m": 0.0, "power_ripple": 0.0, "speed_ripple": 0.0,
}  # fmt: skip


def test_noise_free_log_gives_the_closed_form():
    c = SyntheticLogConfig(rise_time_s=0.0, **QUIET, mass_kg=20.0, speed_mps=0.8,
                           net_specific_resistance=0.25, basal_power_w=30.0)  # fmt: skip
    r = measure_specific_resistance(read_log(synthetic_log(c)),
                                    MeasurementConfig(mass_kg=20.0, basal_power_w=30.0),
                                    window=(10.0, 200.0))  # fmt: skip
    mgv = 20.0 * STANDARD_GRAVITY_MPS2 * 0.8
    assert r.gross == pytest.approx((30.0 + 0.25 * mgv) / mgv, rel=1e-9)
    assert r.net == pytest.approx(0.25, rel=1e-9)
    assert r.gross - r.net == pytest.approx(30.0 / mgv, rel=1e-12)
    assert r.gross_std < 1e-9 and r.window.method == "user"


@pytest.mark.parametrize("speed_source", ["distance", "velocity"])
@pytest.mark.parametrize("uncertainty", ["batch-means", "block-bootstrap"])
def test_recovers_known_values_within_uncertainty(speed_source, uncertainty):
    c = SyntheticLogConfig(seed=11)
    cfg = MeasurementConfig(mass_kg=c.mass_kg, speed_source=speed_source, uncertainty=uncertainty)
    r = measure_specific_resistance(read_log(synthetic_log(c)), cfg)
    assert r.window.method == "auto" and r.window.start_s > 3 * c.rise_time_s
    assert abs(r.gross - c.gross_specific_resistance) < 3 * r.gross_std
    assert abs(r.net - c.net_specific_resistance) < 3 * r.net_std
    assert r.net_ci95[0] < c.net_specific_resistance < r.net_ci95[1] or (
        abs(r.net - c.net_specific_resistance) < 3 * r.net_std
    )
    assert 0 < r.gross_std < 0.02 * r.gross  # informative, not inflated
    assert r.speed_basis == ("distance slope" if speed_source == "distance" else "mean velocity")


def test_stated_uncertainty_is_calibrated():
    """Over many seeds about 95 % of truths fall within 2 sigma (t with 9 dof: ~92 %)."""
    z = []
    for seed in range(40):
        c = SyntheticLogConfig(seed=seed, duration_s=150.0)
        r = measure_specific_resistance(read_log(synthetic_log(c)),
                                        MeasurementConfig(mass_kg=c.mass_kg))  # fmt: skip
        z.append((r.net - c.net_specific_resistance) / r.net_std)
    z = np.asarray(z)
    assert 0.8 <= np.mean(np.abs(z) < 2) <= 1.0
    assert abs(z.mean()) < 0.5 and 0.6 < z.std() < 1.6


def test_bootstrap_is_seeded():
    c = SyntheticLogConfig(seed=2)
    log = read_log(synthetic_log(c))
    cfg = MeasurementConfig(mass_kg=c.mass_kg, uncertainty="block-bootstrap", seed=5)
    a, b = (measure_specific_resistance(log, cfg) for _ in range(2))
    assert a.net_std == b.net_std
    other = measure_specific_resistance(
        log, MeasurementConfig(mass_kg=c.mass_kg, uncertainty="block-bootstrap", seed=6)
    )
    assert other.net_std != a.net_std and other.net == a.net


def test_basal_uncertainty_adds_in_quadrature():
    c = SyntheticLogConfig(seed=4)
    log = read_log(synthetic_log(c))
    r0 = measure_specific_resistance(log, MeasurementConfig(mass_kg=c.mass_kg))
    r1 = measure_specific_resistance(log, MeasurementConfig(mass_kg=c.mass_kg,
                                                            basal_power_std_w=2.0))  # fmt: skip
    extra = 2.0 / (c.mass_kg * STANDARD_GRAVITY_MPS2 * r0.mean_speed_mps)
    assert r1.net_std == pytest.approx(np.hypot(r0.net_std, extra), rel=1e-9)
    assert r1.gross_std == r0.gross_std


def test_steady_window_detection_and_failures():
    c = SyntheticLogConfig(rise_time_s=15.0, seed=1)
    log = read_log(synthetic_log(c))
    w = select_steady_window(log.time_s, log.power_w, log.speed_mps)
    # speed within 5 % of steady after 15 s * ln(20) = 45 s; the window starts after that
    assert 45.0 < w.start_s < 100.0 and w.end_s == log.time_s[-1]
    # still accelerating at the end: speed ramps linearly over the whole log
    t = log.time_s
    ramp_v = 0.3 * t / t[-1]
    with pytest.raises(DataError, match="shorter than"):
        select_steady_window(t, 82.0 + 100 * ramp_v, ramp_v)
    # steady, but only for a short final stretch
    short_v = np.minimum(0.3, 0.3 * t / (0.9 * t[-1]))
    with pytest.raises(DataError, match="shorter than"):
        select_steady_window(t, 82.0 + 100 * short_v, short_v)


def test_bad_windows_and_motion():
    c = SyntheticLogConfig(seed=0)
    df = synthetic_log(c)
    log = read_log(df)
    cfg = MeasurementConfig(mass_kg=c.mass_kg)
    with pytest.raises(DataError, match="outside the log's time range"):
        measure_specific_resistance(log, cfg, window=(100.0, 500.0))
    with pytest.raises(DataError, match="holds 11 samples"):
        measure_specific_resistance(log, cfg, window=(100.0, 101.0))
    with pytest.raises(ConfigError, match="END must exceed START"):
        SteadyWindow(5.0, 5.0)
    stopped = df.drop(columns="distance_m").copy()
    stopped.loc[stopped["time_s"] > 120, "speed_mps"] = 0.0
    with pytest.raises(DataError, match=r"mean speed over the window .* is 0 m/s"):
        measure_specific_resistance(read_log(stopped), cfg, window=(150.0, 240.0))
    with pytest.raises(DataError, match="does not exceed the basal power"):
        measure_specific_resistance(log, MeasurementConfig(mass_kg=c.mass_kg,
                                                           basal_power_w=500.0))  # fmt: skip
    with pytest.raises(DataError, match="no distance_m column"):
        measure_specific_resistance(
            read_log(df.drop(columns="distance_m")),
            MeasurementConfig(mass_kg=1.0, speed_source="distance"),
        )
    with pytest.raises(ConfigError, match="mass_kg=0"):
        MeasurementConfig(mass_kg=0.0)


def test_result_outputs():
    c = SyntheticLogConfig(seed=0)
    r = measure_specific_resistance(read_log(synthetic_log(c)), MeasurementConfig(mass_kg=37.6))
    d = r.to_dict()
    assert d["synthetic"] is True and d["window"]["method"] == "auto"
    df = r.to_dataframe()
    assert list(df.columns) == ["time_s", "power_w", "speed_mps", "in_window"]
    assert int(df["in_window"].sum()) == r.n_samples
    rows = r.chart_rows("run")
    assert [row["status"] for row in rows] == ["estimated", "estimated"]  # synthetic
    assert rows[1]["specific_resistance"] == r.net
    ax = r.plot()
    assert ax.get_xlabel() == "time [s]" and "SYNTHETIC" in ax.get_title()
    import matplotlib.pyplot as plt

    plt.close(ax.figure)
