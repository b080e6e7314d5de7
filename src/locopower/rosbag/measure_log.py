"""A measurement log (battery voltage and current, speed and distance) from a ROS bag.

The result is the table :func:`~locopower.measurement.log.read_log` checks for CSV logs, so
``locopower measure`` applies the same checks, steady-state detection and uncertainty.

- Battery: ``sensor_msgs/BatteryState`` (``battery``, default ``/battery``; ``voltage`` [V],
  ``current`` [A], negative while discharging per the message definition, flipped to the
  log's positive-while-discharging convention; set ``discharge_current: positive`` for
  drivers that publish it positive), or two scalar topics ``voltage`` and ``current``
  (``std_msgs/Float64`` ``data``, or any ``TOPIC:FIELD``; current positive while
  discharging).
- Motion: ``nav_msgs/Odometry`` (``odometry``, default ``/odom``): ``speed_mps`` is
  ``twist.twist.linear.x``, ``distance_m`` the path length of ``pose.pose.position`` (x, y);
  a ``geometry_msgs/PoseStamped`` topic gives the distance only. Noise in the pose lengthens
  the path: with a noisy pose use ``--speed-source velocity``.

The time axis is the battery topic's (the voltage topic's for two scalar topics); the other
signals are linearly interpolated onto it, and battery samples outside the span of the other
topics are dropped (no extrapolation).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower.rosbag.bagfile import (
    BagError,
    Request,
    get_field,
    open_bag,
    read_topics,
    resolve_topic,
)
from locopower.rosbag.fit_logs import LABEL_TOPIC, ODOMETRY, POSE_TYPES, SCALAR_TYPES, STRING
from locopower.rosbag.mapping import BagMapping

BATTERY = "sensor_msgs/msg/BatteryState"


def _scalar(ref_field: str, topic: str):
    def extract(msg: Any) -> float:
        value = get_field(msg, ref_field, topic)
        try:
            return float(value)
        except (TypeError, ValueError):
            raise BagError(
                f"topic {topic!r}: field {ref_field!r} holds {type(value).__name__}, not a number."
            ) from None

    return extract


def _battery(msg: Any) -> tuple[float, float]:
    return (float(msg.voltage), float(msg.current))


def _odom(msg: Any) -> tuple[float, float, float]:
    p = msg.pose.pose.position
    return (float(msg.twist.twist.linear.x), float(p.x), float(p.y))


def _pose(msg: Any) -> tuple[float, float, float]:
    p = msg.pose.pose.position if hasattr(msg.pose, "pose") else msg.pose.position
    return (float("nan"), float(p.x), float(p.y))


def battery_requests(
    reader: Any, mapping: BagMapping, p: Path
) -> tuple[Any, Any, Any, dict[str, Request]]:
    """The battery source of an open bag and the requests that read it: ``(battery, voltage,
    current, requests)``, either a ``sensor_msgs/BatteryState`` topic (``voltage``, ``current``
    None) or a pair of scalar topics (``battery`` None), as the module docstring says; a
    missing, ambiguous or doubly mapped source is refused naming the bag's topics."""
    requests: dict[str, Request] = {}
    battery = resolve_topic(reader, mapping, "battery", (BATTERY,), required=False)
    explicit_pair = [k for k in ("voltage", "current") if mapping.topics.get(k)]
    if battery is not None and explicit_pair and not mapping.explicit("battery"):
        battery = None  # the user chose the two scalar topics
    if battery is not None:
        if explicit_pair:
            raise BagError(
                f"battery topic {battery.topic} and a {explicit_pair[0]} topic are both "
                "mapped; use BatteryState or the two scalar topics, not both."
            )
        requests[battery.topic] = Request(_battery, mapping.time)
        vref = cref = None
    else:
        vref = resolve_topic(reader, mapping, "voltage", SCALAR_TYPES, required=False)
        cref = resolve_topic(reader, mapping, "current", SCALAR_TYPES, required=False)
        if vref is None or cref is None:
            have = ", ".join(f"{t} ({i.msgtype})" for t, i in sorted(reader.topics.items()))
            raise BagError(
                f"{p}: no battery data: no sensor_msgs/BatteryState topic (default "
                "/battery) and no voltage + current topic pair is mapped; the bag holds: "
                f"{have}. Map them with --topic battery=TOPIC, or --topic voltage=TOPIC "
                "--topic current=TOPIC (each TOPIC[:FIELD])."
            )
        if vref.topic == cref.topic:
            raise BagError(
                f"voltage and current are both mapped to {vref.topic}; give two topics, or "
                "map battery to a sensor_msgs/BatteryState topic."
            )
        for ref in (vref, cref):
            requests[ref.topic] = Request(_scalar(ref.field or "data", ref.topic), mapping.time)
    return battery, vref, cref, requests


def read_measure_bag(path: str | Path, mapping: BagMapping) -> pd.DataFrame:
    """Columns ``time_s, voltage_v, current_a, speed_mps`` (Odometry only) ``, distance_m``.

    ``time_s`` counts from the bag's first message. ``attrs``: ``source`` (the bag),
    ``synthetic``/``label`` (from ``/locopower/label``), ``topics`` and, when battery samples
    outside the motion topic's span are dropped, ``dropped_samples``.
    """
    p = Path(path)
    with open_bag(p) as reader:
        t0 = int(reader.start_time)
        battery, vref, cref, requests = battery_requests(reader, mapping, p)
        oref = resolve_topic(reader, mapping, "odometry", (ODOMETRY, *POSE_TYPES))
        otype = reader.topics[oref.topic].msgtype
        requests[oref.topic] = Request(_odom if otype == ODOMETRY else _pose, mapping.time)
        label_ok = LABEL_TOPIC in reader.topics and reader.topics[LABEL_TOPIC].msgtype == STRING
        if label_ok:
            requests[LABEL_TOPIC] = Request(lambda m: str(m.data), "log", check_order=False)
        data = read_topics(reader, p, requests)

    sign = -1.0 if mapping.discharge_current == "negative" else 1.0
    if battery is not None:
        bat = data[battery.topic]
        t = bat.time_ns
        arr = np.asarray(bat.items, dtype=float).reshape(-1, 2)
        voltage, current = arr[:, 0], sign * arr[:, 1]
        topics = {"battery": battery.topic}
    else:
        vd, cd = data[vref.topic], data[cref.topic]
        t = vd.time_ns
        voltage = np.asarray(vd.items, dtype=float)
        current = _interp(t, cd.time_ns, np.asarray(cd.items, dtype=float))
        topics = {"voltage": str(vref), "current": str(cref)}
    od = data[oref.topic]
    motion = np.asarray(od.items, dtype=float).reshape(-1, 3)
    path_m = np.concatenate(
        ([0.0], np.cumsum(np.hypot(np.diff(motion[:, 1]), np.diff(motion[:, 2]))))
    )
    cols: dict[str, np.ndarray] = {"voltage_v": voltage, "current_a": current}
    if otype == ODOMETRY:
        cols["speed_mps"] = _interp(t, od.time_ns, motion[:, 0])
    cols["distance_m"] = _interp(t, od.time_ns, path_m)
    topics["odometry"] = oref.topic
    keep = np.ones(t.size, dtype=bool)
    for v in cols.values():
        keep &= ~np.isnan(v)
    out = pd.DataFrame({"time_s": (t[keep] - t0) / 1e9, **{k: v[keep] for k, v in cols.items()}})
    label = str(data[LABEL_TOPIC].items[0]) if label_ok else ""
    out.attrs = {
        "source": str(p),
        "label": label,
        "synthetic": "true" if label.upper().startswith("SYNTHETIC") else "false",
        "topics": topics,
    }
    if dropped := int((~keep).sum()):
        out.attrs["dropped_samples"] = dropped
    return out


def _interp(t: np.ndarray, ts: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Linear interpolation of ``(ts, ys)`` at ``t`` [ns]; NaN outside ``ts``'s span."""
    x = (t - t[0]).astype(float)
    xs = (ts - t[0]).astype(float)
    return np.interp(x, xs, ys, left=np.nan, right=np.nan)
