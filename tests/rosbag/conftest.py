"""Shared fixtures: small SYNTHETIC raw XRL logs and measurement logs, and bags written from
them with rosbags' own writers (ROS 1, ROS 2 SQLite, ROS 2 MCAP)."""

from __future__ import annotations

import matplotlib
import pytest

from locopower.measurement import SyntheticLogConfig, synthetic_log
from locopower.rosbag.writer import write_fit_bag, write_measure_bag
from locopower.xrl.synthetic import ExperimentDesign, SyntheticTruth, synthetic_raw

matplotlib.use("Agg")

STORAGES = ("rosbag1", "sqlite3", "mcap")
#: 20 Hz and 2 cycles keep the bags small (f <= 1.1 Hz: >= 18 samples per cycle, fit needs 8)
RATE_HZ, CYCLES = 20.0, 2


def bag_path(root, name, storage):
    return root / (f"{name}.bag" if storage == "rosbag1" else name)


@pytest.fixture(scope="session")
def raw_tables():
    design = ExperimentDesign(
        frequencies_hz=(0.5, 0.7, 0.9, 1.1),
        repeats=2,
        turn_directions=("left", "right"),
        straight_as_inf=True,
    )
    return synthetic_raw(SyntheticTruth(), design, None, 3, sample_rate_hz=RATE_HZ, cycles=CYCLES)


@pytest.fixture(scope="session")
def fit_bags(raw_tables, tmp_path_factory):
    """storage -> one bag with trial markers holding every trial."""
    root = tmp_path_factory.mktemp("fitbags")
    trials, samples = raw_tables
    return {
        s: write_fit_bag(trials, samples, bag_path(root, f"run_{s}", s), s, label="SYNTHETIC test")
        for s in STORAGES
    }


@pytest.fixture(scope="session")
def measure_log():
    # no distance noise: the bag's distance is the odometry path length, which a noisy,
    # back-and-forth position would lengthen (documented in locopower.rosbag.measure_log)
    return synthetic_log(SyntheticLogConfig(distance_noise_m=0.0, seed=4))


@pytest.fixture(scope="session")
def measure_bags(measure_log, tmp_path_factory):
    """(storage, scalar_topics) -> bag of the measurement log."""
    root = tmp_path_factory.mktemp("measbags")
    return {
        (s, scalar): write_measure_bag(
            measure_log,
            bag_path(root, f"m_{s}_{int(scalar)}", s),
            s,
            label="SYNTHETIC test",
            scalar_topics=scalar,
        )
        for s in STORAGES
        for scalar in (False, True)
    }
