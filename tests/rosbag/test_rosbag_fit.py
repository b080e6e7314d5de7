"""Raw XRL logs read from ROS bags equal the CSV/DataFrame path (all three storages, all
three trial layouts). Oracle: summarise_raw on the tables the bags were written from."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from locopower.rosbag import load_mapping, read_fit_bags
from locopower.rosbag.writer import write_fit_bag, write_fit_bags_per_trial
from locopower.xrl.fitting import fit_xrl_models
from locopower.xrl.logs import summarise_raw

from .conftest import STORAGES

R_OHM = 0.3
COLS = (
    "f_hz",
    "turn_gain",
    "speed_mps",
    "turn_radius_m",
    "power_inner_w",
    "power_outer_w",
    "torque_inner_nm",
    "torque_outer_nm",
    "window_s",
)
CURRENT = ["motor_current=/motor_current:effort"]


def _straight_left(trials: pd.DataFrame) -> pd.DataFrame:
    """Odometry has no turn direction for a straight trial (yaw rate 0): the reader calls it
    left, so the oracle does too (the synthetic design alternates left/right labels)."""
    straight = ~np.isfinite(trials["turn_radius_m"])
    return trials.assign(turn_direction=trials["turn_direction"].where(~straight, "left"))


def _assert_same_summary(expected: pd.DataFrame, got: pd.DataFrame) -> None:
    # Times pass through integer nanoseconds and a per-trial offset, so whole-cycle means
    # agree to rounding (1e-12 relative), not bit for bit.
    exp = expected.assign(trial=expected["trial"].astype(str)).set_index("trial")
    got = got.set_index("trial").loc[exp.index]
    assert (got["n_cycles"].to_numpy() == exp["n_cycles"].to_numpy()).all()
    assert (got["turn_direction"].to_numpy() == exp["turn_direction"].to_numpy()).all()
    for col in COLS:
        np.testing.assert_allclose(got[col], exp[col], rtol=1e-12, atol=1e-12, err_msg=col)


@pytest.mark.parametrize("storage", STORAGES)
def test_one_bag_with_markers_matches_tables(storage, fit_bags, raw_tables):
    trials, samples = raw_tables
    tr, sm = read_fit_bags([fit_bags[storage]], load_mapping(topic_options=CURRENT))
    assert len(sm) == len(samples) and tr.attrs["synthetic"]
    assert np.isinf(tr["turn_radius_m"]).any() and set(tr["turn_direction"]) == {"left", "right"}
    trials = _straight_left(trials)
    _assert_same_summary(summarise_raw(trials, samples, R_OHM), summarise_raw(tr, sm, R_OHM))


def test_fit_from_bag_equals_fit_from_tables(fit_bags, raw_tables):
    trials, samples = raw_tables
    tr, sm = read_fit_bags([fit_bags["mcap"]], load_mapping(topic_options=CURRENT))
    trials = _straight_left(trials)
    trials = trials.assign(trial=trials["trial"].astype(str))  # bag trial ids are marker text
    samples = samples.assign(trial=samples["trial"].astype(str))
    a = fit_xrl_models(trials=trials, samples=samples, resistance_ohm=R_OHM).to_dict()
    b = fit_xrl_models(trials=tr, samples=sm, resistance_ohm=R_OHM).to_dict()
    assert a["split"] == b["split"]
    for key in ("coefficients", "validation_error_pct"):
        _close(a[key], b[key])


def _close(a, b, path=""):
    if isinstance(a, dict):
        assert set(a) == set(b), path
        for k in a:
            _close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list | tuple):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _close(x, y, f"{path}[{i}]")
    elif isinstance(a, float):
        # the fits run on inputs equal to 1e-12 relative; least squares keeps that well below 1e-7
        assert b == pytest.approx(a, rel=1e-7, abs=1e-9), path
    else:
        assert a == b, path


@pytest.mark.parametrize("storage", ["rosbag1", "sqlite3"])
def test_one_bag_per_trial_with_trials_table(storage, raw_tables, tmp_path):
    trials, samples = raw_tables
    keep = trials["trial"].isin([0, 3, 9, 20, 33, 55])
    trials = trials[keep]
    samples = samples[samples["trial"].isin(trials["trial"])]
    bags = write_fit_bags_per_trial(trials, samples, tmp_path / "bags", storage)
    # gait topics are in the bags; here the table gives them instead (and must win alone)
    table = trials[["trial", "f_hz", "turn_gain"]].assign(
        trial="trial_" + trials["trial"].astype(str)
    )
    mapping = load_mapping(topic_options=[*CURRENT, "gait_frequency=none", "turn_gain=none"])
    tr, sm = read_fit_bags(bags, mapping, table)
    exp = summarise_raw(
        trials.assign(trial="trial_" + trials["trial"].astype(str)),
        samples.assign(trial="trial_" + samples["trial"].astype(str)),
        R_OHM,
    )
    _assert_same_summary(exp, summarise_raw(tr, sm, R_OHM))


def test_one_bag_with_table_windows(raw_tables, tmp_path):
    trials, samples = raw_tables
    trials = trials.iloc[:5]
    samples = samples[samples["trial"].isin(trials["trial"])]
    bag = write_fit_bag(trials, samples, tmp_path / "w", "mcap", gap_s=1.0)
    # windows as write_fit_bag lays the trials out: end to end, 1 s apart
    rows, start = [], 0
    for tid, g in samples.groupby("trial", sort=False):
        end = start + round(g["time_s"].max() * 1e9)
        rows.append({"trial": str(tid), "start_s": start / 1e9, "end_s": (end + 1e9) / 1e9})
        start = end + round(1e9)
    table = pd.DataFrame(rows)
    tr, sm = read_fit_bags([bag], load_mapping(topic_options=[*CURRENT, "trial_marker=none"]),
                           table)  # fmt: skip
    _assert_same_summary(
        summarise_raw(_straight_left(trials), samples, R_OHM), summarise_raw(tr, sm, R_OHM)
    )


def test_pose_topic_gives_speed_and_radius(tmp_path):
    """An arc at 0.1 m/s of radius 2 m logged as PoseStamped: path length / time and heading
    change / time give both back (closed form of the arc)."""
    from locopower.rosbag.writer import START_NS, BagWriter

    p = tmp_path / "pose"
    v, rho = 0.1, 2.0
    t = np.arange(0, 20.0, 0.05)
    w = v / rho
    with BagWriter(p, "mcap") as bag:
        for ti in t:
            yaw = w * ti
            ns = START_NS + round(ti * 1e9)
            ts = bag.ts
            pose = ts.types["geometry_msgs/msg/Pose"](
                position=ts.types["geometry_msgs/msg/Point"](
                    x=rho * np.sin(yaw), y=rho * (1 - np.cos(yaw)), z=0.0
                ),
                orientation=ts.types["geometry_msgs/msg/Quaternion"](
                    x=0.0, y=0.0, z=np.sin(yaw / 2), w=np.cos(yaw / 2)
                ),
            )
            msg = ts.types["geometry_msgs/msg/PoseStamped"](header=bag.header(ns), pose=pose)
            bag.write("/pose", "geometry_msgs/msg/PoseStamped", ns, msg)
            bag.joint_state("/joint_states", ns, np.ones(6), velocity=np.ones(6))
            bag.joint_state("/motor_current", ns, np.ones(6))
    tr, _ = read_fit_bags(
        [p],
        load_mapping(topic_options=["odometry=/pose", *CURRENT]),
        pd.DataFrame({"trial": ["pose"], "f_hz": [0.5], "turn_gain": [0.2]}),
    )
    # chords of a 2 m circle, 5 mm apart: path length short of the arc by (d^2/24 rho^2) ~ 3e-7
    assert tr["speed_mps"].iloc[0] == pytest.approx(v, rel=1e-6)
    assert tr["turn_radius_m"].iloc[0] == pytest.approx(rho, rel=1e-6)
    assert tr["turn_direction"].iloc[0] == "left"
