"""Writing logs into ROS bags with rosbags' own writers (ROS 1, ROS 2 SQLite, ROS 2 MCAP).

Used by ``locopower synth-logs --format rosbag2`` and by the tests, which read the bags back
and compare with the CSV path. Message types come from the pinned ROS 1 Noetic / ROS 2 Humble
type stores; every bag embeds their definitions, so readers need no ROS install.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower.errors import ConfigError
from locopower.xrl.clock import LEGS

STORAGES = ("mcap", "sqlite3", "rosbag1")
#: Bag time of the first message [ns since the epoch] (2023-11-14T22:13:20Z).
START_NS = 1_700_000_000 * 1_000_000_000
JOINT_NAMES = {leg: f"leg{leg}_joint" for leg in LEGS}
COV36 = np.zeros(36, dtype=np.float64)

#: The topic mapping matching the bags :func:`write_fit_bag` writes (all defaults but current).
FIT_MAPPING_YAML = """\
# topics of the SYNTHETIC bag written by `locopower synth-logs --format rosbag2`
topics:
  joints: /joint_states              # sensor_msgs/JointState: effort [N m], velocity [rad/s]
  motor_current: /motor_current:effort   # sensor_msgs/JointState, effort = current [A]
  odometry: /odom                    # nav_msgs/Odometry: twist.linear.x, twist.angular.z
  trial_marker: /trial               # std_msgs/String: trial id at its start
  gait_frequency: /gait/frequency_hz # std_msgs/Float64 [Hz]
  turn_gain: /gait/turn_gain         # std_msgs/Float64 [-]
legs:                                # joint -> leg 1-6 (here also found from the digit)
""" + "".join(f"  {JOINT_NAMES[leg]}: {leg}\n" for leg in LEGS)


class BagWriter:
    """One writer API over rosbags' ROS 1 and ROS 2 writers."""

    def __init__(self, path: Path, storage: str) -> None:
        from rosbags.typesys import Stores, get_typestore

        if storage not in STORAGES:
            raise ConfigError(f"storage={storage!r}; expected one of {', '.join(STORAGES)}.")
        if path.exists():
            raise ConfigError(f"{str(path)!r} exists already; remove it or choose another path.")
        self.ros1 = storage == "rosbag1"
        self.ts = get_typestore(Stores.ROS1_NOETIC if self.ros1 else Stores.ROS2_HUMBLE)
        if self.ros1:
            from rosbags.rosbag1 import Writer

            self.writer = Writer(path)
        else:
            from rosbags.rosbag2 import StoragePlugin, Writer

            plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
            self.writer = Writer(path, version=9, storage_plugin=plugin)
        self.conns: dict[str, tuple[Any, str]] = {}

    def __enter__(self) -> BagWriter:
        self.writer.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.writer.close()

    def t(self, name: str) -> Any:
        return self.ts.types[name]

    def header(self, t_ns: int, frame: str = "base_link") -> Any:
        stamp = self.t("builtin_interfaces/msg/Time")(
            sec=int(t_ns // 1_000_000_000), nanosec=int(t_ns % 1_000_000_000)
        )
        if self.ros1:
            return self.t("std_msgs/msg/Header")(seq=0, stamp=stamp, frame_id=frame)
        return self.t("std_msgs/msg/Header")(stamp=stamp, frame_id=frame)

    def write(self, topic: str, msgtype: str, t_ns: int, msg: Any) -> None:
        if topic not in self.conns:
            conn = self.writer.add_connection(topic, msgtype, typestore=self.ts)
            self.conns[topic] = (conn, msgtype)
        conn, _ = self.conns[topic]
        ser = self.ts.serialize_ros1 if self.ros1 else self.ts.serialize_cdr
        self.writer.write(conn, int(t_ns), ser(msg, msgtype))

    def string(self, topic: str, t_ns: int, text: str) -> None:
        self.write(topic, "std_msgs/msg/String", t_ns, self.t("std_msgs/msg/String")(data=text))

    def float64(self, topic: str, t_ns: int, value: float) -> None:
        msg = self.t("std_msgs/msg/Float64")(data=float(value))
        self.write(topic, "std_msgs/msg/Float64", t_ns, msg)

    def joint_state(self, topic: str, t_ns: int, effort: Iterable[float], **arrays: Any) -> None:
        effort = np.asarray(effort, dtype=np.float64)
        empty = np.zeros(0, dtype=np.float64)
        msg = self.t("sensor_msgs/msg/JointState")(
            header=self.header(t_ns),
            name=[JOINT_NAMES[leg] for leg in LEGS],
            position=np.asarray(arrays.get("position", empty), dtype=np.float64),
            velocity=np.asarray(arrays.get("velocity", empty), dtype=np.float64),
            effort=effort,
        )
        self.write(topic, "sensor_msgs/msg/JointState", t_ns, msg)

    def odometry(self, topic: str, t_ns: int, xy_yaw: tuple[float, float, float],
                 speed_mps: float, yaw_rate_radps: float) -> None:  # fmt: skip
        t = self.t
        x, y, yaw = xy_yaw
        pose = t("geometry_msgs/msg/Pose")(
            position=t("geometry_msgs/msg/Point")(x=float(x), y=float(y), z=0.0),
            orientation=t("geometry_msgs/msg/Quaternion")(
                x=0.0, y=0.0, z=float(np.sin(yaw / 2)), w=float(np.cos(yaw / 2))
            ),
        )
        vec = t("geometry_msgs/msg/Vector3")
        twist = t("geometry_msgs/msg/Twist")(
            linear=vec(x=float(speed_mps), y=0.0, z=0.0),
            angular=vec(x=0.0, y=0.0, z=float(yaw_rate_radps)),
        )
        msg = t("nav_msgs/msg/Odometry")(
            header=self.header(t_ns, "odom"),
            child_frame_id="base_link",
            pose=t("geometry_msgs/msg/PoseWithCovariance")(pose=pose, covariance=COV36),
            twist=t("geometry_msgs/msg/TwistWithCovariance")(twist=twist, covariance=COV36),
        )
        self.write(topic, "nav_msgs/msg/Odometry", t_ns, msg)

    def battery(self, topic: str, t_ns: int, voltage_v: float, current_a: float) -> None:
        cls = self.t("sensor_msgs/msg/BatteryState")
        nan = float("nan")
        f32 = np.zeros(0, dtype=np.float32)
        fields: dict[str, Any] = {
            "header": self.header(t_ns, "battery"),
            "voltage": float(voltage_v),
            "current": -float(current_a),  # ROS: negative while discharging
            "charge": nan,
            "capacity": nan,
            "design_capacity": nan,
            "percentage": nan,
            "power_supply_status": cls.POWER_SUPPLY_STATUS_DISCHARGING,
            "power_supply_health": cls.POWER_SUPPLY_HEALTH_GOOD,
            "power_supply_technology": cls.POWER_SUPPLY_TECHNOLOGY_LIPO,
            "present": True,
            "cell_voltage": f32,
            "location": "main",
            "serial_number": "",
            "temperature": nan,
            "cell_temperature": f32,
        }
        self.write(topic, "sensor_msgs/msg/BatteryState", t_ns, cls(**fields))


def _ns(time_s: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(time_s, dtype=float) * 1e9).astype(np.int64)


def write_fit_bag(
    trials: pd.DataFrame,
    samples: pd.DataFrame,
    path: str | Path,
    storage: str = "mcap",
    *,
    label: str = "",
    gap_s: float = 1.0,
) -> Path:
    """Write raw XRL logs into one bag with trial markers (layout 2 of :mod:`.fit_logs`).

    Trials are laid end to end, ``gap_s`` apart; each starts with a ``/trial`` marker and its
    ``/gait/frequency_hz`` and ``/gait/turn_gain``. Per sample time: one ``/joint_states``
    (effort = torque [N m], velocity [rad/s]), one ``/motor_current`` (effort = current [A])
    and one ``/odom`` message (constant speed and yaw rate ``+-speed / radius``, the pose on
    that arc). ``label`` goes to ``/locopower/label``.
    """
    p = Path(path)
    offset_ns = 0
    with BagWriter(p, storage) as bag:
        if label:
            bag.string("/locopower/label", START_NS, label)
        for tid, g in samples.groupby("trial", sort=False):
            offset_ns = _write_trial(bag, trials, tid, g, START_NS + offset_ns) - START_NS
            offset_ns += round(gap_s * 1e9)
        bag.string("/trial", START_NS + offset_ns, "")
    return p


def write_fit_bags_per_trial(
    trials: pd.DataFrame, samples: pd.DataFrame, out_dir: str | Path, storage: str = "mcap"
) -> list[Path]:
    """Write one bag per trial (layout 1), named ``trial_<id>``, without marker topic."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for tid, g in samples.groupby("trial", sort=False):
        # ROS 1: a .bag file; ROS 2: a bag folder holding the .db3 / .mcap and metadata.yaml
        p = out / (f"trial_{tid}.bag" if storage == "rosbag1" else f"trial_{tid}")
        with BagWriter(p, storage) as bag:
            _write_trial(bag, trials, tid, g, START_NS, marker=False)
        paths.append(p)
    return paths


def _write_trial(
    bag: BagWriter,
    trials: pd.DataFrame,
    tid: Any,
    g: pd.DataFrame,
    base_ns: int,
    marker: bool = True,
) -> int:
    tr = trials.loc[trials["trial"] == tid].iloc[0]
    if marker:
        bag.string("/trial", base_ns, str(tid))
    bag.float64("/gait/frequency_hz", base_ns, tr["f_hz"])
    bag.float64("/gait/turn_gain", base_ns, tr["turn_gain"])
    wide = {
        col: g.pivot(index="time_s", columns="leg", values=col).reindex(columns=list(LEGS))
        for col in ("torque_nm", "angular_velocity_radps", "current_a")
    }
    if wide["torque_nm"].isna().any().any():
        raise ConfigError(f"trial {tid!r}: every leg needs a sample at every time to be written.")
    time_s = wide["torque_nm"].index.to_numpy()
    t_ns = base_ns + _ns(time_s)
    speed = float(tr["speed_mps"])
    radius = float(tr["turn_radius_m"])
    sign = 1.0 if str(tr.get("turn_direction", "left")).lower() != "right" else -1.0
    yaw_rate = sign * speed / radius if np.isfinite(radius) else 0.0
    rel = time_s - time_s[0]
    yaw = yaw_rate * rel
    if yaw_rate != 0:
        x, y = speed / yaw_rate * np.sin(yaw), speed / yaw_rate * (1 - np.cos(yaw))
    else:
        x, y = speed * rel, np.zeros_like(rel)
    tau, w, cur = (wide[c].to_numpy() for c in ("torque_nm", "angular_velocity_radps", "current_a"))
    for i, t in enumerate(t_ns.tolist()):
        bag.joint_state("/joint_states", t, tau[i], velocity=w[i])
        bag.joint_state("/motor_current", t, cur[i])
        bag.odometry("/odom", t, (x[i], y[i], yaw[i]), speed, yaw_rate)
    return int(t_ns[-1])


def write_measure_bag(
    log: pd.DataFrame,
    path: str | Path,
    storage: str = "mcap",
    *,
    label: str = "",
    scalar_topics: bool = False,
) -> Path:
    """Write a measurement log (``time_s, voltage_v, current_a, speed_mps, distance_m``).

    Battery as ``/battery`` (``sensor_msgs/BatteryState``, current negative while
    discharging) or, with ``scalar_topics``, ``/power/voltage`` and ``/power/current``
    (``std_msgs/Float64``, current positive while discharging); motion as ``/odom``
    (``twist.linear.x`` = speed, ``pose.position.x`` = distance along a straight line).
    """
    p = Path(path)
    t_ns = START_NS + _ns(log["time_s"].to_numpy())
    speed = log["speed_mps"].to_numpy() if "speed_mps" in log else np.zeros(len(log))
    dist = log["distance_m"].to_numpy() if "distance_m" in log else np.zeros(len(log))
    v, i_a = log["voltage_v"].to_numpy(), log["current_a"].to_numpy()
    with BagWriter(p, storage) as bag:
        if label:
            bag.string("/locopower/label", START_NS, label)
        for k, t in enumerate(t_ns.tolist()):
            if scalar_topics:
                bag.float64("/power/voltage", t, v[k])
                bag.float64("/power/current", t, i_a[k])
            else:
                bag.battery("/battery", t, v[k], i_a[k])
            bag.odometry("/odom", t, (dist[k], 0.0, 0.0), speed[k], 0.0)
    return p


#: Bag names written by :func:`write_synthetic_bag` (a ROS 2 bag is a folder).
SYNTH_NAMES = {"raw": "xrl_synthetic_raw", "measurement": "measurement_synthetic"}


def write_synthetic_bag(
    out_dir: str | Path,
    kind: str,
    fmt: str,
    *,
    seed: int = 0,
    xrl_kwargs: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Write a SYNTHETIC bag for ``synth-logs --format rosbag1/rosbag2`` (ROS 2: MCAP).

    ``kind="raw"``: the XRL raw logs of :func:`~locopower.xrl.synthetic.write_synthetic_logs`
    (``xrl_kwargs``: its ``noise``, ``design``, ``sample_rate_hz``, ``cycles``) in one bag with
    trial markers, plus ``xrl_synthetic_topics.yaml`` and the truth model;
    ``kind="measurement"``: the measurement demo log (``SyntheticLogConfig(seed=seed)``) as
    ``/battery`` + ``/odom``. Returns the written paths (and ``resistance_ohm`` for raw).
    """
    from locopower.outdir import ensure_out_dir

    if fmt not in ("rosbag1", "rosbag2"):
        raise ConfigError(f"fmt={fmt!r} must be 'rosbag1' or 'rosbag2'.")
    out = ensure_out_dir(out_dir, option="CLI: --out")
    storage = "rosbag1" if fmt == "rosbag1" else "mcap"
    name = SYNTH_NAMES.get(kind)
    if name is None:
        raise ConfigError(
            f"kind={kind!r}: a bag holds raw logs ('raw') or a measurement log ('measurement'); "
            "a per-trial summary table is not a log (use --format csv or parquet)."
        )
    target = out / (name + ".bag" if storage == "rosbag1" else name)
    if target.exists():
        raise ConfigError(
            f"{str(target)!r} exists already (bags are not overwritten); remove it or choose "
            "another --out folder."
        )
    paths: dict[str, Any] = {}
    if kind == "raw":
        from locopower.xrl.synthetic import SyntheticTruth, synthetic_raw

        opts = dict(xrl_kwargs or {})
        truth = SyntheticTruth()
        trials, samples = synthetic_raw(
            truth, opts.get("design"), opts.get("noise"), seed,
            sample_rate_hz=opts.get("sample_rate_hz", 100.0), cycles=opts.get("cycles", 3),
        )  # fmt: skip
        paths["bag"] = write_fit_bag(
            trials, samples, target, storage, label=str(trials.attrs.get("label", "SYNTHETIC"))
        )
        topics = out / "xrl_synthetic_topics.yaml"
        topics.write_text(FIT_MAPPING_YAML)
        paths["topics"] = topics
        paths["resistance_ohm"] = truth.motor.resistance_ohm
        paths["truth"] = truth.model().save(out / "xrl_synthetic_truth.json")
    else:
        from locopower.measurement import SyntheticLogConfig, synthetic_log

        c = SyntheticLogConfig(seed=seed)
        label = (
            f"SYNTHETIC measurement log (locopower.measurement.synthetic, seed={seed}, "
            f"mass_kg={c.mass_kg:g}, true net specific resistance "
            f"{c.net_specific_resistance:g}), NOT measured data"
        )
        paths["bag"] = write_measure_bag(synthetic_log(c), target, storage, label=label)
    return paths
