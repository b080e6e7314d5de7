"""measure from a bag equals measure from the equivalent CSV log (same window, uncertainty)."""

from __future__ import annotations

import json

import pytest

from locopower.cli.main import main
from locopower.measurement import MeasurementConfig, measure_specific_resistance, read_log
from locopower.rosbag import BagMapping, load_mapping, read_measure_bag

from .conftest import STORAGES

KEYS = (
    "gross_specific_resistance",
    "gross_std",
    "net_specific_resistance",
    "net_std",
    "mean_power_w",
    "mean_speed_mps",
)
SCALARS = ["voltage=/power/voltage", "current=/power/current"]


def _measure(source, **kw):
    return measure_specific_resistance(
        read_log(source), MeasurementConfig(mass_kg=37.6, **kw)
    ).to_dict()


@pytest.mark.parametrize("storage", STORAGES)
@pytest.mark.parametrize("scalar", [False, True])
def test_bag_equals_dataframe(storage, scalar, measure_bags, measure_log):
    frame = read_measure_bag(
        measure_bags[storage, scalar], load_mapping(topic_options=SCALARS if scalar else ())
    )
    assert len(frame) == len(measure_log) and frame.attrs["synthetic"] == "true"
    a = _measure(measure_log, speed_source="distance")
    b = _measure(frame, speed_source="distance")
    assert b["window"] == a["window"]
    # BatteryState stores voltage and current as float32 (7 digits); Float64 topics are exact
    rel = 1e-6 if not scalar else 1e-11
    for key in KEYS:
        assert b[key] == pytest.approx(a[key], rel=rel), key
    c = _measure(frame, speed_source="velocity", uncertainty="block-bootstrap", seed=3)
    d = _measure(measure_log, speed_source="velocity", uncertainty="block-bootstrap", seed=3)
    for key in KEYS:
        assert c[key] == pytest.approx(d[key], rel=rel), key


def test_cli_bag_equals_cli_csv(measure_bags, measure_log, tmp_path, capsys):
    csv = tmp_path / "run.csv"
    measure_log.to_csv(csv, index=False, float_format="%.17g")

    def run(argv):
        assert main([*argv, "--mass-kg", "37.6", "--json"]) == 0
        return json.loads(capsys.readouterr().out)

    a = run(["measure", str(csv)])
    topics = [x for t in SCALARS for x in ("--topic", t)]
    b = run(["measure", "--bag", str(measure_bags["mcap", True]), *topics])
    assert a["window"] == b["window"] and b["synthetic"] is True
    for key in KEYS:
        assert b[key] == pytest.approx(a[key], rel=1e-11), key


def test_current_sign_and_interpolation(tmp_path, measure_log):
    """A driver that publishes discharge current positive is read with
    discharge_current: positive; odometry at half the battery rate is interpolated, and
    battery samples past its last message are dropped, not extrapolated."""
    from locopower.rosbag.writer import START_NS, BagWriter

    p = tmp_path / "b"
    log = measure_log
    t_ns = START_NS + (log["time_s"].to_numpy() * 1e9).round().astype("int64")
    with BagWriter(p, "mcap") as bag:
        for k, t in enumerate(t_ns.tolist()):
            bag.battery("/battery", t, log["voltage_v"].iloc[k], -log["current_a"].iloc[k])
            if k % 2 == 0 and k < len(log) - 3:
                bag.odometry("/odom", t, (log["distance_m"].iloc[k], 0, 0), 0.3, 0.0)
    frame = read_measure_bag(p, BagMapping(discharge_current="positive"))
    last_odom = max(range(0, len(log) - 3, 2))
    assert frame.attrs["dropped_samples"] == len(log) - 1 - last_odom
    n = len(frame)
    assert frame["current_a"].to_numpy() == pytest.approx(log["current_a"].to_numpy()[:n], rel=1e-6)
    # the log's distance increases monotonically (no distance noise), so the path length is
    # d - d[0] at even samples and the mean of the neighbours at odd ones
    d = log["distance_m"].to_numpy()
    expect = d[:n] - d[0]
    expect[1::2] = (d[0 : n - 1 : 2] + d[2 : n + 1 : 2])[: expect[1::2].size] / 2 - d[0]
    assert frame["distance_m"].to_numpy() == pytest.approx(expect, abs=1e-9)
