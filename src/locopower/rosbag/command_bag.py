"""Plans as ROS 2 bags of command topics, and executed runs (battery + odometry) in bags.

A command bag (``locopower plan ... --out DIR --format rosbag2``) holds, at each edge's start
time (bag time = :data:`~locopower.rosbag.writer.START_NS` + plan time):

==============  ===========================  =============================================
key             default topic                message
==============  ===========================  =============================================
each control    ``/cmd/<control name>``      ``std_msgs/Float64`` (XRL: f_hz, turn_gain,
                                             turn_dir)
``cmd_vel``     ``/cmd_vel``                 ``geometry_msgs/Twist``: linear.x speed [m/s],
                                             angular.z yaw rate [rad/s]
``edge``        ``/plan/edge``               ``std_msgs/Int32``: edge index; one more message
                                             with index N at the end time
``pose``        ``/plan/pose``               ``geometry_msgs/PoseStamped``: predicted pose
                                             at each vertex (N + 1 messages)
``power``       ``/plan/power_w``            ``std_msgs/Float64``: predicted power [W]
``energy``      ``/plan/energy_j``           ``std_msgs/Float64``: predicted cumulative
                                             energy [J] at each vertex (N + 1)
``distance``    ``/plan/distance_m``         ``std_msgs/Float64``: cumulative distance [m]
                                             at each vertex (N + 1)
``path``        ``/plan/path``               ``nav_msgs/Path``: the dense predicted path
``meta``        ``/plan/meta``               ``std_msgs/String``: the schedule's metadata
                                             (JSON, with the topic names)
==============  ===========================  =============================================

An executed-run bag holds ``/battery`` (``sensor_msgs/BatteryState``) and ``/odom``
(``nav_msgs/Odometry``: pose and forward speed); :func:`read_run_bag` reads it (or any bag
with those quantities, topics mapped as for ``measure``) into the table
:func:`locopower.planning.execution.runlog.read_run` checks.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower.errors import ConfigError
from locopower.rosbag.bagfile import BagError, Request, open_bag, read_topics, resolve_topic
from locopower.rosbag.fit_logs import LABEL_TOPIC, ODOMETRY, POSE_TYPES, STRING
from locopower.rosbag.mapping import BagMapping, TopicRef
from locopower.rosbag.measure_log import battery_requests
from locopower.rosbag.writer import START_NS, BagWriter

FIXED_TOPICS: dict[str, str] = {
    "cmd_vel": "/cmd_vel",
    "edge": "/plan/edge",
    "pose": "/plan/pose",
    "power": "/plan/power_w",
    "energy": "/plan/energy_j",
    "distance": "/plan/distance_m",
    "path": "/plan/path",
    "meta": "/plan/meta",
}


def command_topics(control_names, overrides: Mapping[str, str] | None = None) -> dict[str, str]:
    """Topic of every key: :data:`FIXED_TOPICS` plus ``/cmd/<name>`` per control, overridden.

    Raises
    ------
    ConfigError
        For an unknown key, a name that is not a ROS topic, or two keys on one topic.
    """
    topics = {**FIXED_TOPICS, **{str(c): f"/cmd/{c}" for c in control_names}}
    for key, topic in (overrides or {}).items():
        if key not in topics:
            raise ConfigError(
                f"unknown command topic key {key!r}; expected one of {', '.join(topics)}."
            )
        TopicRef(str(topic))  # validates the name
        if not str(topic).startswith("/"):
            raise ConfigError(f"command topic {key}={topic!r} must be absolute (start with '/').")
        topics[key] = str(topic)
    seen: dict[str, str] = {}
    for key, topic in topics.items():
        if topic in seen:
            raise ConfigError(
                f"command topics {seen[topic]!r} and {key!r} are both {topic!r}; give each its "
                "own topic."
            )
        seen[topic] = key
    return topics


def _ns(t_s: float) -> int:
    return START_NS + round(float(t_s) * 1e9)


def _pose_msg(bag: BagWriter, t_ns: int, x: float, y: float, yaw: float) -> Any:
    t = bag.t
    yaw = 0.0 if not math.isfinite(yaw) else yaw
    pose = t("geometry_msgs/msg/Pose")(
        position=t("geometry_msgs/msg/Point")(x=float(x), y=float(y), z=0.0),
        orientation=t("geometry_msgs/msg/Quaternion")(
            x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
        ),
    )
    return t("geometry_msgs/msg/PoseStamped")(header=bag.header(t_ns, "map"), pose=pose)


def write_command_bag(
    edges: pd.DataFrame,
    path: pd.DataFrame,
    meta: dict[str, Any],
    target: str | Path,
    topics: Mapping[str, str],
    *,
    storage: str = "mcap",
    label: str = "",
) -> Path:
    """Write a schedule (its edge table, dense path and metadata) as a command bag."""
    p = Path(target)
    names = list(meta.get("control_names", []))
    n = len(edges)
    start = edges["start_time_s"].to_numpy(float)
    end_t = float(edges["end_time_s"].iloc[-1])
    vt = np.append(start, end_t)
    poses = np.vstack(
        [
            edges[["x_m", "y_m", "yaw_rad"]].to_numpy(float),
            edges[["end_x_m", "end_y_m", "end_yaw_rad"]].to_numpy(float)[-1:],
        ]
    )
    energy_cum = np.concatenate([[0.0], edges["energy_to_end_j"].to_numpy(float)])
    dist_cum = np.concatenate([[0.0], np.cumsum(edges["distance_m"].to_numpy(float))])
    with BagWriter(p, storage) as bag:
        t0 = _ns(0.0)
        if label:
            bag.string(LABEL_TOPIC, t0, label)
        bag.string(topics["meta"], t0, json.dumps({**meta, "topics": dict(topics)}, default=str))
        ps = [_pose_msg(bag, _ns(r.time_s), r.x_m, r.y_m, r.yaw_rad) for r in path.itertuples()]
        msg = bag.t("nav_msgs/msg/Path")(header=bag.header(t0, "map"), poses=ps)
        bag.write(topics["path"], "nav_msgs/msg/Path", t0, msg)
        vec = bag.t("geometry_msgs/msg/Vector3")
        for j in range(n + 1):
            tn = _ns(vt[j])
            bag.write(topics["edge"], "std_msgs/msg/Int32", tn, bag.t("std_msgs/msg/Int32")(data=j))
            bag.write(
                topics["pose"], "geometry_msgs/msg/PoseStamped", tn, _pose_msg(bag, tn, *poses[j])
            )
            bag.float64(topics["energy"], tn, energy_cum[j])
            bag.float64(topics["distance"], tn, dist_cum[j])
            if j == n:
                break
            r = edges.iloc[j]
            for c in names:
                bag.float64(topics[c], tn, float(r[c]))
            yr = float(r["yaw_rate_rps"]) if math.isfinite(float(r["yaw_rate_rps"])) else 0.0
            twist = bag.t("geometry_msgs/msg/Twist")(
                linear=vec(x=float(r["speed_mps"]), y=0.0, z=0.0), angular=vec(x=0.0, y=0.0, z=yr)
            )
            bag.write(topics["cmd_vel"], "geometry_msgs/msg/Twist", tn, twist)
            bag.float64(topics["power"], tn, float(r["power_w"]))
    return p


def _yaw(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def read_command_bag(
    path: str | Path, meta_topic: str = FIXED_TOPICS["meta"]
) -> tuple[pd.DataFrame, pd.DataFrame, dict[str, Any]]:
    """The edge table, dense path and metadata of a command bag (see the module docstring).

    The topic names are read from the bag's metadata message (``meta_topic``).
    """
    p = Path(path)
    with open_bag(p) as reader:
        strings = [t for t, i in reader.topics.items() if i.msgtype == STRING and t != LABEL_TOPIC]
        candidates = [meta_topic] if meta_topic in reader.topics else sorted(strings)
        meta = None
        for topic in candidates:  # a renamed metadata topic is found by its content
            got = read_topics(reader, p, {topic: Request(lambda m: str(m.data), "log", False)})
            try:
                doc = json.loads(got[topic].items[0])
            except json.JSONDecodeError:
                continue
            if isinstance(doc, dict) and "control_names" in doc and "topics" in doc:
                meta = doc
                break
        if meta is None:
            raise BagError(
                f"{p}: no plan metadata (a std_msgs/String topic, default {meta_topic}, holding "
                f"the schedule's JSON); it holds {', '.join(sorted(reader.topics))}. Is it a "
                "command bag from `locopower plan --format rosbag2`?"
            )
        topics = meta.get("topics") or {}
        names = list(meta.get("control_names", []))
        need = ["edge", "pose", "energy", "distance", "cmd_vel", "power", "path", *names]
        lack = [k for k in need if topics.get(k) not in reader.topics]
        if lack:
            raise BagError(
                f"{p}: command topics missing: "
                + ", ".join(f"{k} ({topics.get(k)})" for k in lack)
                + "; the bag is incomplete, write the plan again."
            )
        req = {
            topics["edge"]: Request(lambda m: int(m.data), "log"),
            topics["pose"]: Request(
                lambda m: (m.pose.position.x, m.pose.position.y, _yaw(m.pose.orientation)), "log"
            ),
            topics["energy"]: Request(lambda m: float(m.data), "log"),
            topics["distance"]: Request(lambda m: float(m.data), "log"),
            topics["cmd_vel"]: Request(lambda m: (m.linear.x, m.angular.z), "log"),
            topics["power"]: Request(lambda m: float(m.data), "log"),
            topics["path"]: Request(
                lambda m: [
                    (
                        q.header.stamp.sec * 1_000_000_000 + q.header.stamp.nanosec,
                        q.pose.position.x,
                        q.pose.position.y,
                        _yaw(q.pose.orientation),
                    )
                    for q in m.poses
                ],
                "log",
            ),
            **{topics[c]: Request(lambda m: float(m.data), "log") for c in names},
        }
        data = read_topics(reader, p, req)
    ev = data[topics["edge"]]
    t0 = START_NS
    vt = (ev.time_ns - t0) / 1e9
    n = len(vt) - 1
    if n < 1 or list(ev.items) != list(range(n + 1)):
        raise BagError(f"{p}: topic {topics['edge']!r} does not count edges 0..N; damaged bag.")
    poses = np.asarray(data[topics["pose"]].items, float)
    e_cum = np.asarray(data[topics["energy"]].items, float)
    d_cum = np.asarray(data[topics["distance"]].items, float)
    cv = np.asarray(data[topics["cmd_vel"]].items, float)
    for key, arr, want in (
        ("pose", poses, n + 1),
        ("energy", e_cum, n + 1),
        ("distance", d_cum, n + 1),
        ("cmd_vel", cv, n),
        ("power", data[topics["power"]].items, n),
    ):
        if len(arr) != want:
            raise BagError(
                f"{p}: topic {topics[key]!r} has {len(arr)} messages, expected {want} for "
                f"{n} edges; damaged bag."
            )
    df = pd.DataFrame(
        {
            "edge": np.arange(n),
            "start_time_s": vt[:-1],
            "duration_s": np.diff(vt),
            "end_time_s": vt[1:],
        }
    )
    for c in names:
        df[c] = np.asarray(data[topics[c]].items, float)
    df["x_m"], df["y_m"], df["yaw_rad"] = poses[:-1].T
    df["end_x_m"], df["end_y_m"], df["end_yaw_rad"] = poses[1:].T
    df["speed_mps"] = cv[:, 0]
    df["yaw_rate_rps"] = cv[:, 1]
    with np.errstate(divide="ignore"):
        df["turn_radius_m"] = np.where(cv[:, 1] != 0, np.abs(cv[:, 0] / cv[:, 1]), np.inf)
    df["distance_m"] = np.diff(d_cum)
    df["power_w"] = np.asarray(data[topics["power"]].items, float)
    df["energy_j"] = np.diff(e_cum)
    df["energy_to_end_j"] = e_cum[1:]
    dense = np.asarray(data[topics["path"]].items[0], float)
    pt = (dense[:, 0] - t0) / 1e9
    edge_of = np.clip(np.searchsorted(vt, pt, side="left") - 1, 0, n - 1)
    path_df = pd.DataFrame(
        {
            "time_s": pt,
            "x_m": dense[:, 1],
            "y_m": dense[:, 2],
            "yaw_rad": dense[:, 3],
            "edge": edge_of,
        }
    )
    meta = {k: v for k, v in meta.items() if k != "topics"} | {"bag_topics": topics}
    return df, path_df, meta


def write_run_bag(
    run: pd.DataFrame, target: str | Path, *, storage: str = "mcap", label: str = ""
) -> Path:
    """Write a run table (``time_s, voltage_v, current_a, x_m, y_m, yaw_rad, speed_mps``) as
    ``/battery`` + ``/odom``."""
    p = Path(target)
    t = START_NS + np.round(run["time_s"].to_numpy(float) * 1e9).astype(np.int64)
    with BagWriter(p, storage) as bag:
        if label:
            bag.string(LABEL_TOPIC, int(t[0]), label)
        for k, r in enumerate(run.itertuples(index=False)):
            tn = int(t[k])
            bag.battery("/battery", tn, r.voltage_v, r.current_a)
            bag.odometry("/odom", tn, (r.x_m, r.y_m, r.yaw_rad), r.speed_mps, 0.0)
    return p


def read_run_bag(path: str | Path, mapping: BagMapping) -> pd.DataFrame:
    """``time_s, voltage_v, current_a, x_m, y_m, yaw_rad`` (``speed_mps`` from Odometry)
    from a bag: battery as ``measure`` reads it, pose from the odometry topic, interpolated
    onto the battery's times (samples outside the pose's span dropped)."""
    p = Path(path)
    with open_bag(p) as reader:
        t0 = int(reader.start_time)
        battery, vref, cref, req = battery_requests(reader, mapping, p)
        oref = resolve_topic(reader, mapping, "odometry", (ODOMETRY, *POSE_TYPES))
        otype = reader.topics[oref.topic].msgtype

        def odom(m):
            pose = m.pose.pose if hasattr(m.pose, "pose") else m.pose
            v = float(m.twist.twist.linear.x) if otype == ODOMETRY else math.nan
            return (pose.position.x, pose.position.y, _yaw(pose.orientation), v)

        req[oref.topic] = Request(odom, mapping.time)
        label_ok = LABEL_TOPIC in reader.topics and reader.topics[LABEL_TOPIC].msgtype == STRING
        if label_ok:
            req[LABEL_TOPIC] = Request(lambda m: str(m.data), "log", check_order=False)
        data = read_topics(reader, p, req)
    sign = -1.0 if mapping.discharge_current == "negative" else 1.0
    if battery is not None:
        b = data[battery.topic]
        t = b.time_ns
        arr = np.asarray(b.items, float).reshape(-1, 2)
        volt, cur = arr[:, 0], sign * arr[:, 1]
    else:
        t = data[vref.topic].time_ns
        volt = np.asarray(data[vref.topic].items, float)
        cd = data[cref.topic]
        cur = np.interp(t.astype(float), cd.time_ns.astype(float), np.asarray(cd.items, float))
    od = data[oref.topic]
    mo = np.asarray(od.items, float).reshape(-1, 4)
    x = (t - t[0]).astype(float)
    xs = (od.time_ns - t[0]).astype(float)
    yaw = np.unwrap(mo[:, 2])
    cols = {"voltage_v": volt, "current_a": cur}
    for name, v in (("x_m", mo[:, 0]), ("y_m", mo[:, 1]), ("yaw_rad", yaw)):
        cols[name] = np.interp(x, xs, v, left=np.nan, right=np.nan)
    if otype == ODOMETRY:
        cols["speed_mps"] = np.interp(x, xs, mo[:, 3], left=np.nan, right=np.nan)
    keep = np.ones(t.size, bool)
    for v in cols.values():
        keep &= ~np.isnan(v)
    out = pd.DataFrame({"time_s": (t[keep] - t0) / 1e9, **{k: v[keep] for k, v in cols.items()}})
    out["yaw_rad"] = (out["yaw_rad"] + math.pi) % (2 * math.pi) - math.pi
    label = str(data[LABEL_TOPIC].items[0]) if label_ok else ""
    out.attrs = {
        "source": str(p),
        "label": label,
        "synthetic": "true" if label.upper().startswith("SYNTHETIC") else "false",
    }
    return out
