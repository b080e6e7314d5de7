"""A logged execution of a plan: time, power and (where logged) pose.

A run is a CSV or Parquet table (or the table a ROS bag reader returns), one row per sample:

``time_s``
    sample time [s], strictly increasing, without gaps;
``power_w``
    the power the model predicts (XRL: total motor power ``P_i + P_o``) [W]; or, when absent,
    ``voltage_v`` and ``current_a`` (the battery power ``V I`` is used, as ``measure`` reads it);
``x_m, y_m`` (optional ``yaw_rad``)
    the pose in the plan's map frame [m, rad] (motion capture, localisation); without them the
    run is aligned by time only and no cross-track error is reported;
``speed_mps`` or ``distance_m`` (optional)
    for the distance per edge when no pose is logged (or to prefer over a noisy pose).

Column names are matched as :func:`locopower.measurement.log.normalise_name` writes them
(``"Time [s]"`` -> ``time_s``); the aliases are in :data:`RUN_ALIASES`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower.errors import DataError
from locopower.measurement.log import (
    COLUMN_ALIASES,
    DEFAULT_GAP_FACTOR,
    MIN_SAMPLES,
    check_time_axis,
    match_columns,
)

RUN_ALIASES: dict[str, tuple[str, ...]] = {
    "time_s": COLUMN_ALIASES["time_s"],
    "power_w": ("power_w", "motor_power_w", "total_power_w", "p_w", "power"),
    "voltage_v": COLUMN_ALIASES["voltage_v"],
    "current_a": COLUMN_ALIASES["current_a"],
    "x_m": ("x_m", "pos_x_m", "position_x_m", "pose_x_m", "x"),
    "y_m": ("y_m", "pos_y_m", "position_y_m", "pose_y_m", "y"),
    "yaw_rad": ("yaw_rad", "heading_rad", "theta_rad", "yaw", "heading"),
    "speed_mps": COLUMN_ALIASES["speed_mps"],
    "distance_m": tuple(a for a in COLUMN_ALIASES["distance_m"] if a != "x_m"),
}


@dataclass(frozen=True, eq=False)
class ExecutedRun:
    """A checked run; arrays have shape ``(n,)`` (pose arrays ``None`` when not logged).

    Attributes
    ----------
    time_s, power_w
        Time [s] and power [W].
    x_m, y_m, yaw_rad
        Pose in the map frame [m, rad] (``yaw_rad`` may be ``None`` with a position).
    speed_mps, distance_m
        Forward speed [m/s] and travelled distance [m], where logged.
    power_source
        ``"power_w"`` or ``"voltage_v * current_a"``.
    source, meta
        Where it came from; header comments / bag label (``synthetic``, ``label``).
    """

    time_s: np.ndarray
    power_w: np.ndarray
    x_m: np.ndarray | None = None
    y_m: np.ndarray | None = None
    yaw_rad: np.ndarray | None = None
    speed_mps: np.ndarray | None = None
    distance_m: np.ndarray | None = None
    power_source: str = "power_w"
    source: str = ""
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def has_pose(self) -> bool:
        return self.x_m is not None

    @property
    def synthetic(self) -> bool:
        return str(self.meta.get("synthetic", "")).strip().lower() in ("true", "1", "yes")

    @property
    def duration_s(self) -> float:
        return float(self.time_s[-1] - self.time_s[0])

    def xy(self) -> np.ndarray:
        """(n, 2) logged positions [m]."""
        if self.x_m is None:
            raise DataError(f"{self.source}: the run logs no pose (x_m, y_m).")
        return np.column_stack([self.x_m, self.y_m])


def read_run(
    source: str | Path | pd.DataFrame, *, gap_factor: float = DEFAULT_GAP_FACTOR
) -> ExecutedRun:
    """Read and check a run table (see the module docstring).

    Raises
    ------
    DataError
        Missing time or power columns (the message lists the accepted names), a half pose
        (``x_m`` without ``y_m``), NaN/inf values, fewer than 20 samples, an unsorted or gappy
        time axis, or power that is never > 0.
    """
    if isinstance(source, pd.DataFrame):
        df, meta = source, dict(source.attrs)
        label = str(meta.get("source") or "DataFrame")
    else:
        df, meta, label = *_read_file(Path(source)), str(source)
    cols = match_columns(df.columns, RUN_ALIASES, label)
    has_power = "power_w" in cols or ("voltage_v" in cols and "current_a" in cols)
    if "time_s" not in cols or not has_power:
        lack = [] if "time_s" in cols else ["time_s"]
        lack += [] if has_power else ["power_w (or voltage_v and current_a)"]
        raise DataError(
            f"{label}: missing column(s) {', '.join(lack)}; found "
            f"{', '.join(map(str, df.columns)) or 'none'}. Accepted: time_s ("
            f"{', '.join(RUN_ALIASES['time_s'])}); power_w ({', '.join(RUN_ALIASES['power_w'])})."
        )
    if ("x_m" in cols) != ("y_m" in cols):
        have = "x_m" if "x_m" in cols else "y_m"
        raise DataError(
            f"{label}: the pose has {have} but not the other coordinate; log both x_m and "
            "y_m or neither."
        )
    arrays: dict[str, np.ndarray] = {}
    for canon, col in cols.items():
        v = pd.to_numeric(df[col], errors="coerce").to_numpy(dtype=float)
        bad = ~np.isfinite(v)
        if bad.any():
            rows = ", ".join(str(i + 1) for i in np.flatnonzero(bad)[:5])
            raise DataError(
                f"{label}: column {col!r} ({canon}) has {int(bad.sum())} NaN/inf/non-numeric "
                f"value(s), first at data row(s) {rows}; fill or drop those rows."
            )
        arrays[canon] = v
    t = arrays["time_s"]
    if t.size < MIN_SAMPLES:
        raise DataError(f"{label}: only {t.size} samples; need at least {MIN_SAMPLES}.")
    check_time_axis(t, gap_factor=gap_factor, label=label)
    if "power_w" in arrays:
        power, how = arrays["power_w"], "power_w"
    else:
        power, how = arrays["voltage_v"] * arrays["current_a"], "voltage_v * current_a"
    if not np.any(power > 0):
        raise DataError(
            f"{label}: power ({how}) is never > 0 W (max {power.max():g} W); check the column "
            "and the sign of the current."
        )
    if float(np.max(np.abs(power))) > 1e6:
        raise DataError(
            f"{label}: |power| reaches {float(np.max(np.abs(power))):g} W (> 1 MW); check the "
            "column's units (W expected)."
        )
    return ExecutedRun(
        time_s=t,
        power_w=power,
        x_m=arrays.get("x_m"),
        y_m=arrays.get("y_m"),
        yaw_rad=arrays.get("yaw_rad"),
        speed_mps=arrays.get("speed_mps"),
        distance_m=arrays.get("distance_m"),
        power_source=how,
        source=label,
        meta=meta,
    )


def _read_file(path: Path) -> tuple[pd.DataFrame, dict[str, Any]]:
    from locopower.fileio import read_table

    df = read_table(path, "run log", fix="pass a CSV or Parquet file (or a ROS bag with --bag)")
    return df, dict(df.attrs["meta"])
