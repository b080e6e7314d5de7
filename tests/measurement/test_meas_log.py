"""Reading logs: aliases, formats, and one documented error for each kind of bad log."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from locopower.measurement import (
    LogColumnError,
    LogTimeError,
    LogValueError,
    SyntheticLogConfig,
    read_log,
    synthetic_log,
)


@pytest.fixture(scope="module")
def frame():
    return synthetic_log(SyntheticLogConfig(duration_s=60.0, rise_time_s=5.0, seed=3))


def test_reads_dataframe_csv_and_parquet(frame, tmp_path):
    log = read_log(frame)
    assert log.synthetic and log.time_s.size == len(frame)
    np.testing.assert_allclose(log.power_w, frame["voltage_v"] * frame["current_a"])
    frame.to_csv(tmp_path / "a.csv", index=False)
    frame.to_parquet(tmp_path / "a.parquet")
    for p in ("a.csv", "a.parquet"):
        other = read_log(tmp_path / p)
        np.testing.assert_allclose(other.distance_m, log.distance_m)
        np.testing.assert_allclose(other.speed_mps, log.speed_mps)


def test_aliases_and_unit_headers(frame):
    renamed = frame.rename(
        columns={
            "time_s": "Time [s]",
            "voltage_v": "Battery Voltage (V)",
            "current_a": "I_batt",
            "speed_mps": "Velocity [m/s]",
        }
    ).drop(columns="distance_m")
    log = read_log(renamed)
    assert log.distance_m is None
    np.testing.assert_array_equal(log.speed_mps, frame["speed_mps"])


def test_missing_columns(frame):
    with pytest.raises(LogColumnError, match=r"missing column\(s\) current_a.*Accepted names"):
        read_log(frame.drop(columns="current_a"))
    with pytest.raises(LogColumnError, match="speed_mps or distance_m"):
        read_log(frame.drop(columns=["speed_mps", "distance_m"]))
    with pytest.raises(LogColumnError, match="all mean voltage_v"):
        read_log(frame.assign(vbat=frame["voltage_v"]))


def test_gap_is_reported_with_its_place(frame):
    gappy = frame.drop(index=range(100, 130))  # 3 s missing at 10 Hz
    with pytest.raises(LogTimeError, match=r"1 gap.*t=9\.9-13 s \(3\.1 s = 31\.0x\)"):
        read_log(gappy)
    read_log(gappy, gap_factor=40)  # a looser gap factor accepts it


def test_unsorted_and_duplicate_times(frame):
    swapped = frame.copy()
    swapped.iloc[[50, 51]] = swapped.iloc[[51, 50]].to_numpy()
    with pytest.raises(LogTimeError, match=r"not sorted: t=5\.1 s at data row 51"):
        read_log(swapped)
    dup = frame.copy()
    dup.loc[60, "time_s"] = dup.loc[59, "time_s"]
    with pytest.raises(LogTimeError, match=r"1 duplicate time\(s\), t = 5\.9 s"):
        read_log(dup)


def test_nan_and_bad_values(frame):
    nan = frame.copy()
    nan.loc[[7, 9], "current_a"] = np.nan
    with pytest.raises(LogValueError, match=r"data row 8: current_a=nan A is not a number"):
        read_log(nan)
    with pytest.raises(LogValueError, match="voltage must be > 0"):
        read_log(frame.assign(voltage_v=-frame["voltage_v"]))
    with pytest.raises(LogValueError, match="speed is never > 0"):
        read_log(frame.drop(columns="distance_m").assign(speed_mps=-frame["speed_mps"].abs()))
    with pytest.raises(LogValueError, match="distance does not increase"):
        read_log(frame.drop(columns="speed_mps").assign(distance_m=-frame["distance_m"]))
    with pytest.raises(LogValueError, match="only 5 samples"):
        read_log(frame.iloc[:5])


def test_csv_comment_metadata(tmp_path, frame):
    p = tmp_path / "log.csv"
    p.write_text("# synthetic: false\n# robot: X\n" + frame.to_csv(index=False))
    log = read_log(p)
    assert log.meta == {"synthetic": "false", "robot": "X"} and not log.synthetic
    assert isinstance(log.to_dataframe(), pd.DataFrame)
