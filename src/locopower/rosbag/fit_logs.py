"""Raw XRL logs (trials and samples tables) from ROS bags, for ``locopower fit``.

The tables are those :func:`~locopower.xrl.logs.summarise_raw` reads from CSV/Parquet, so the
fit itself and all its checks are shared. Per sample: torque ``effort`` [N m] and angular
velocity ``velocity`` [rad/s] from ``sensor_msgs/JointState`` (joints mapped to legs 1-6),
motor current [A] from a second topic, held from its latest message (sample-and-hold, as in the
whole-cycle means). Per trial: gait frequency and turn gain from two scalar topics or a trials
table; forward speed and turn radius from ``nav_msgs/Odometry`` (mean ``twist.linear.x`` and
``twist.angular.z``) or a pose topic (path length and heading change over the trial); turn
direction from the sign of the yaw rate (left = counter-clockwise, REP 103).

Trial layouts:

- **one bag per trial**: several bags (or one), no marker topic; the trial id is the bag name;
- **one bag with trial markers**: a ``std_msgs/String`` topic (``trial_marker``, default
  ``/trial``); a message with a trial id starts that trial and ends the previous one, an empty
  message (or ``end``) ends it; the last trial ends with the bag;
- **one bag and a trials table with** ``start_s, end_s`` (seconds after the bag's first
  message) per trial.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower.errors import ConfigError
from locopower.rosbag.bagfile import (
    BagError,
    Request,
    TopicData,
    bag_name,
    get_field,
    open_bag,
    read_topics,
    resolve_topic,
)
from locopower.rosbag.fit_joints import joint_samples
from locopower.rosbag.mapping import BagMapping
from locopower.xrl.logs import ALIASES, read_table

ODOMETRY = "nav_msgs/msg/Odometry"
POSE_TYPES = ("geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/PoseWithCovarianceStamped")
STRING = "std_msgs/msg/String"
SCALAR_TYPES = ("std_msgs/msg/Float64", "std_msgs/msg/Float32")
LABEL_TOPIC = "/locopower/label"
END_WORDS = ("", "end", "stop")


@dataclass(frozen=True)
class Trial:
    """A trial's id and window ``[start_ns, end_ns)`` on the bag's time axis."""

    trial: str
    start_ns: int
    end_ns: int


def read_fit_bags(
    bags: Sequence[str | Path],
    mapping: BagMapping,
    trials: str | Path | pd.DataFrame | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Trials and samples tables from ROS bags (layouts: module docstring).

    Parameters
    ----------
    bags
        One or more bags (ROS 1 ``.bag``, ROS 2 folder, ``.db3`` or ``.mcap``).
    mapping
        Topics, joint-to-leg map and time source.
    trials
        Optional trials table (CSV/Parquet/DataFrame) with ``trial`` and, unless the bags have
        gait topics, ``f_hz, turn_gain``; optional ``turn_direction``, ``speed_mps,
        turn_radius_m`` (used when the bag has no odometry) and ``start_s, end_s``.

    Returns
    -------
    trials, samples
        DataFrames with the columns :func:`~locopower.xrl.logs.summarise_raw` expects.
    """
    if not bags:
        raise ConfigError("give at least one ROS bag.")
    table = _trials_table(trials) if trials is not None else None
    trial_rows: list[dict[str, Any]] = []
    sample_frames: list[pd.DataFrame] = []
    labels: list[str] = []
    for bag in bags:
        rows, frame, label = _read_one(Path(bag), mapping, table, n_bags=len(bags))
        trial_rows += rows
        sample_frames.append(frame)
        labels.append(label)
    ids = [r["trial"] for r in trial_rows]
    if dup := sorted({i for i in ids if ids.count(i) > 1}):
        raise BagError(
            f"trial id {dup[0]!r} occurs more than once across the bags; every trial needs "
            "its own id (bag name or marker)."
        )
    if table is not None:
        if unused := sorted(set(table["trial"]) - set(ids)):
            raise BagError(
                f"the trials table lists trial {unused[0]!r}, which no bag holds (bag trials: "
                f"{', '.join(ids[:10])}{' ...' if len(ids) > 10 else ''})."
            )
    tr = pd.DataFrame(trial_rows)
    sm = pd.concat(sample_frames, ignore_index=True)
    synthetic = any(lb.upper().startswith("SYNTHETIC") for lb in labels)
    attrs = {
        "synthetic": synthetic,
        "label": next((lb for lb in labels if lb), ""),
        "source": ", ".join(str(b) for b in bags),
    }
    tr.attrs, sm.attrs = dict(attrs), dict(attrs)
    return tr, sm


def _trials_table(source: str | Path | pd.DataFrame) -> pd.DataFrame:
    df = read_table(source, "trials table")
    keys = {str(c).strip().lower(): c for c in df.columns}
    rename = {}
    for canon in ("trial", "f_hz", "turn_gain", "turn_direction", "speed_mps", "turn_radius_m"):
        hit = next((keys[a] for a in ALIASES[canon] if a in keys), None)
        if hit is not None:
            rename[hit] = canon
    for canon in ("start_s", "end_s"):
        if canon in keys:
            rename[keys[canon]] = canon
    if "trial" not in rename.values():
        raise ConfigError(
            f"trials table {df.attrs.get('source', '')!r} has no 'trial' column (the bag name "
            "or marker id of each trial); found: " + ", ".join(map(str, df.columns)) + "."
        )
    out = df[list(rename)].rename(columns=rename)
    out["trial"] = out["trial"].astype(str).str.strip()
    if out["trial"].duplicated().any():
        dup = out["trial"][out["trial"].duplicated()].iloc[0]
        raise ConfigError(f"trials table: trial {dup!r} appears more than once.")
    return out.set_index("trial", drop=False)


class _Plan:
    """Topics to read in one pass (:func:`read_topics`); each helper adds its requests and
    returns a function of the data read."""

    def __init__(self) -> None:
        self.requests: dict[str, Request] = {}

    def add(self, topic: str, request: Request) -> str:
        if topic in self.requests and self.requests[topic] != request:
            raise ConfigError(
                f"topic {topic} is mapped to two different quantities; map each to its own topic."
            )
        self.requests[topic] = request
        return topic


def _label(reader: Any, plan: _Plan):
    if LABEL_TOPIC not in reader.topics or reader.topics[LABEL_TOPIC].msgtype != STRING:
        return lambda data: ""
    plan.add(LABEL_TOPIC, Request(_get_data, "log", check_order=False))
    return lambda data: str(data[LABEL_TOPIC].items[0])


def _get_data(msg: Any) -> Any:
    return msg.data


def _get_text(msg: Any) -> str:
    return str(msg.data).strip()


def _read_one(
    path: Path, mapping: BagMapping, table: pd.DataFrame | None, n_bags: int
) -> tuple[list[dict[str, Any]], pd.DataFrame, str]:
    plan = _Plan()
    with open_bag(path) as reader:
        t0 = int(reader.start_time)
        steps = (
            _label(reader, plan),
            _trial_windows(reader, path, mapping, table, n_bags, plan),
            _gait_source(reader, path, mapping, table, plan),
            _odometry(reader, path, mapping, table, plan),
            joint_samples(reader, path, mapping, plan),
        )
        data = read_topics(reader, path, plan.requests)
    label, trials, gait, odom, samples = (step(data) for step in steps)
    rows = []
    frames = []
    for tr in trials:
        row: dict[str, Any] = {"trial": tr.trial}
        row.update(gait(tr))
        row.update(odom(tr))
        if table is not None and "turn_direction" in table and tr.trial in table.index:
            given = str(table.loc[tr.trial, "turn_direction"]).strip().lower()
            if "turn_direction" in row and np.isfinite(row["turn_radius_m"]):
                if given != row["turn_direction"]:
                    raise BagError(
                        f"{path}: trial {tr.trial!r} turns {row['turn_direction']} by its "
                        f"odometry yaw rate but the trials table says {given}; check the "
                        "table or the odometry frame."
                    )
            row["turn_direction"] = given
        rows.append(row)
        keep = (samples["t_ns"] >= tr.start_ns) & (samples["t_ns"] < tr.end_ns)
        part = samples.loc[keep].copy()
        if part.empty:
            raise BagError(
                f"{path}: trial {tr.trial!r} ({(tr.start_ns - t0) / 1e9:.3f}-"
                f"{(tr.end_ns - t0) / 1e9:.3f} s) holds no joint samples with motor current."
            )
        part.insert(0, "trial", tr.trial)
        part["time_s"] = (part.pop("t_ns") - t0) / 1e9
        frames.append(part)
    cols = ["trial", "time_s", "leg", "torque_nm", "angular_velocity_radps", "current_a"]
    return rows, pd.concat(frames, ignore_index=True)[cols], label


def _trial_windows(
    reader: Any, path: Path, mapping: BagMapping, table: pd.DataFrame | None, n_bags: int,
    plan: _Plan,
):  # fmt: skip
    start, end = int(reader.start_time), int(reader.end_time)
    ref = resolve_topic(reader, mapping, "trial_marker", (STRING,), required=False)
    has_windows = table is not None and {"start_s", "end_s"} <= set(table.columns)
    if ref is not None:
        if has_windows:
            raise ConfigError(
                f"{path}: trials come from the marker topic {ref.topic}; drop the start_s/end_s "
                "columns of the trials table, or map trial_marker to none."
            )
        plan.add(ref.topic, Request(_get_text, "log"))
        return lambda data: _marker_trials(data[ref.topic], path, end)
    if has_windows:
        if n_bags > 1:
            raise ConfigError(
                "trials table start_s/end_s windows need a single bag; with one bag per trial "
                "drop those columns."
            )
        out = []
        for trial, row in table.iterrows():
            s, e = float(row["start_s"]), float(row["end_s"])
            if not (np.isfinite(s) and np.isfinite(e) and 0 <= s < e):
                raise ConfigError(
                    f"trials table: trial {trial!r} window {s:g}-{e:g} s must satisfy "
                    "0 <= start_s < end_s (seconds after the bag's first message)."
                )
            out.append(Trial(str(trial), start + round(s * 1e9), start + round(e * 1e9)))
        return lambda data: out
    return lambda data: [Trial(bag_name(path), start, end + 1)]


def _marker_trials(data: TopicData, path: Path, end: int) -> list[Trial]:
    trials: list[Trial] = []
    current: tuple[str, int] | None = None
    for t, text in zip(data.time_ns.tolist(), data.items, strict=True):
        if current is not None:
            trials.append(Trial(current[0], current[1], t))
        current = None if text.lower() in END_WORDS else (text, t)
    if current is not None:
        trials.append(Trial(current[0], current[1], end))
    if not trials:
        raise BagError(f"{path}: the marker topic {data.topic} starts no trial.")
    return trials


def _gait_source(
    reader: Any, path: Path, mapping: BagMapping, table: pd.DataFrame | None, plan: _Plan
):
    refs = {
        col: resolve_topic(reader, mapping, key, SCALAR_TYPES, required=False)
        for col, key in (("f_hz", "gait_frequency"), ("turn_gain", "turn_gain"))
    }
    use_table = table is not None and {"f_hz", "turn_gain"} <= set(table.columns)
    if use_table:
        if given := [k for k in ("gait_frequency", "turn_gain") if mapping.topics.get(k)]:
            raise ConfigError(
                f"{given[0]} is given both as a topic and by the trials table; use one."
            )
        return lambda data: (
            lambda tr: {c: _table_value(table, tr.trial, c, path) for c in ("f_hz", "turn_gain")}
        )
    if missing := [c for c, r in refs.items() if r is None]:
        raise BagError(
            f"{path}: no {missing[0]} per trial: the bag has no "
            f"{'gait_frequency' if missing[0] == 'f_hz' else 'turn_gain'} topic; map one "
            "(--topic gait_frequency=TOPIC, --topic turn_gain=TOPIC) or give a trials table "
            "with columns trial, f_hz, turn_gain (--trials)."
        )
    topics = {
        col: plan.add(ref.topic, Request(_scalar(ref.field or "data", ref.topic), "log", False))
        for col, ref in refs.items()
    }

    def values(data: dict[str, TopicData]):
        return lambda tr: {
            col: _value_in_trial(data[topic], tr, col, path) for col, topic in topics.items()
        }

    return values


def _scalar(field: str, topic: str):
    def extract(msg: Any) -> float:
        value = get_field(msg, field, topic)
        try:
            return float(value)
        except (TypeError, ValueError):
            raise BagError(
                f"topic {topic!r}: field {field!r} holds {type(value).__name__}, not a number."
            ) from None

    return extract


def _value_in_trial(data: TopicData, tr: Trial, col: str, path: Path) -> float:
    t = data.time_ns
    before = np.flatnonzero(t <= tr.start_ns)
    inside = np.flatnonzero((t > tr.start_ns) & (t < tr.end_ns))
    idx = ([before[-1]] if before.size else []) + inside.tolist()
    if not idx:
        raise BagError(f"{path}: topic {data.topic} gives no {col} before or during trial "
                       f"{tr.trial!r}.")  # fmt: skip
    vals = np.asarray([data.items[i] for i in idx])
    if np.ptp(vals) > 1e-9 * max(1.0, float(np.abs(vals).max())):
        raise BagError(
            f"{path}: {col} on {data.topic} changes during trial {tr.trial!r} ({vals[0]:g} "
            f"then {vals[np.argmax(vals != vals[0])]:g}); one value per trial is needed: "
            "publish it at the trial start or split the trial with a marker."
        )
    return float(vals[0])


def _table_value(table: pd.DataFrame, trial: str, col: str, path: Path) -> Any:
    if trial not in table.index:
        raise BagError(
            f"{path}: trial {trial!r} is not in the trials table (its trials: "
            f"{', '.join(table.index[:10])}{' ...' if len(table) > 10 else ''}); the trial id "
            "is the bag name or the marker text."
        )
    return table.loc[trial, col]


def _odometry(
    reader: Any, path: Path, mapping: BagMapping, table: pd.DataFrame | None, plan: _Plan
):
    ref = resolve_topic(reader, mapping, "odometry", (ODOMETRY, *POSE_TYPES), required=False)
    table_motion = table is not None and {"speed_mps", "turn_radius_m"} <= set(table.columns)
    if ref is None:
        if not table_motion:
            raise BagError(
                f"{path}: no speed and turn radius per trial: the bag has no odometry topic "
                "(nav_msgs/Odometry or geometry_msgs/PoseStamped); map one with --topic "
                "odometry=TOPIC, or give speed_mps and turn_radius_m in the trials table."
            )
        return lambda data: (
            lambda tr: {
                c: _table_value(table, tr.trial, c, path) for c in ("speed_mps", "turn_radius_m")
            }
        )
    if table_motion:
        raise ConfigError(
            f"speed and turn radius come both from the odometry topic {ref.topic} and from the "
            "trials table; drop the table's speed_mps/turn_radius_m columns or map odometry "
            "to none (--topic odometry=none)."
        )
    msgtype = reader.topics[ref.topic].msgtype
    use_twist = msgtype == ODOMETRY
    plan.add(ref.topic, Request(_motion_extractor(use_twist), mapping.time))
    return lambda data: _motion(data[ref.topic], use_twist, path)


def _motion(data: TopicData, use_twist: bool, path: Path):
    arr = np.asarray(data.items, dtype=float).reshape(-1, 3)

    def motion(tr: Trial) -> dict[str, Any]:
        keep = (data.time_ns >= tr.start_ns) & (data.time_ns < tr.end_ns)
        if keep.sum() < 2:
            raise BagError(
                f"{path}: odometry topic {data.topic} has {int(keep.sum())} message(s) in trial "
                f"{tr.trial!r}; at least 2 are needed for its speed and turn radius."
            )
        a, t = arr[keep], data.time_ns[keep]
        if use_twist:
            speed, yaw_rate = float(np.mean(a[:, 0])), float(np.mean(a[:, 1]))
        else:
            dur = (t[-1] - t[0]) / 1e9
            speed = float(np.sum(np.hypot(np.diff(a[:, 0]), np.diff(a[:, 1])))) / dur
            yaw = np.unwrap(a[:, 2])
            yaw_rate = float(yaw[-1] - yaw[0]) / dur
        radius = abs(speed / yaw_rate) if yaw_rate != 0 else np.inf
        return {
            "speed_mps": speed,
            "turn_radius_m": radius,
            "turn_direction": "left" if yaw_rate >= 0 else "right",
        }

    return motion


def _motion_extractor(use_twist: bool):
    if use_twist:
        return lambda m: (m.twist.twist.linear.x, m.twist.twist.angular.z, 0.0)

    def pose(m: Any) -> tuple[float, float, float]:
        p = m.pose.pose if hasattr(m.pose, "pose") else m.pose
        q = p.orientation
        yaw = np.arctan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
        return (p.position.x, p.position.y, float(yaw))

    return pose
