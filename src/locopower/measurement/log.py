"""Reading and checking a logged run: battery voltage and current, and speed or distance.

A log is a CSV or Parquet table, one row per sample, with columns (aliases in
:data:`COLUMN_ALIASES`; headers like ``"Time [s]"`` or ``"Voltage (V)"`` are normalised to
``time_s`` and ``voltage_v``):

``time_s``
    sample time [s], strictly increasing, without gaps (no step above ``gap_factor`` times the
    median step);
``voltage_v``
    battery voltage [V], > 0;
``current_a``
    battery current [A] (negative while regenerating);
``speed_mps`` and/or ``distance_m``
    forward speed [m/s] (e.g. from motion capture) or travelled distance [m] (e.g. a measuring
    wheel or tape marks interpolated in time); at least one.

CSV lines starting with ``#`` are comments; ``# key: value`` lines before the header are kept
as metadata (``# synthetic: true`` marks a synthetic log).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from locopower.errors import DataError
from locopower.plausibility import MAX_SPEED_MPS

FloatArray = NDArray[np.float64]

#: Range of each logged quantity (low, high, unit): a sample beyond it is junk or a unit slip
#: whatever the robot (speeds: :data:`locopower.plausibility.MAX_SPEED_MPS`).
SAMPLE_RANGES: dict[str, tuple[float, float, str]] = {
    "time_s": (-1e9, 1e9, "s"),
    "voltage_v": (-math.inf, 1e4, "V"),  # <= 0 V has its own message below
    "current_a": (-1e4, 1e4, "A"),
    "speed_mps": (-MAX_SPEED_MPS, MAX_SPEED_MPS, "m/s"),
    "distance_m": (-1e7, 1e7, "m"),
}
#: Canonical column -> accepted aliases (after normalisation to lower_snake_case).
COLUMN_ALIASES: dict[str, tuple[str, ...]] = {
    "time_s": ("time_s", "t_s", "t", "time", "timestamp_s", "time_sec", "seconds"),
    "voltage_v": (
        "voltage_v",
        "battery_voltage_v",
        "battery_voltage",
        "bus_voltage_v",
        "v_batt",
        "vbat",
        "v_bat",
        "voltage",
        "u_v",
    ),
    "current_a": (
        "current_a",
        "battery_current_a",
        "battery_current",
        "bus_current_a",
        "i_batt",
        "ibat",
        "i_bat",
        "current",
        "i_a",
    ),
    "speed_mps": (
        "speed_mps",
        "speed_m_s",
        "velocity_mps",
        "velocity_m_s",
        "forward_speed_mps",
        "speed",
        "velocity",
        "v_mps",
    ),
    "distance_m": (
        "distance_m",
        "distance",
        "travelled_m",
        "traveled_m",
        "distance_travelled_m",
        "odometry_m",
        "position_m",
        "x_m",
    ),
}
REQUIRED: tuple[str, ...] = ("time_s", "voltage_v", "current_a")
DEFAULT_GAP_FACTOR = 5.0
MIN_SAMPLES = 20


class LogColumnError(DataError):
    """A log lacks a required column, or two columns mean the same quantity."""


class LogTimeError(DataError):
    """The time axis is unsorted, repeats a time, or has a gap."""


class LogValueError(DataError):
    """A log value is NaN/infinite or out of its physical range (voltage <= 0, no motion)."""


@dataclass(frozen=True, eq=False)
class MeasurementLog:
    """A checked log; arrays have shape ``(n,)``.

    Attributes
    ----------
    time_s, voltage_v, current_a
        Time [s], battery voltage [V] and current [A].
    speed_mps, distance_m
        Forward speed [m/s] and travelled distance [m]; either may be ``None``.
    source
        Where the log came from (file path or ``"DataFrame"``).
    meta
        ``# key: value`` header comments (CSV) or ``DataFrame.attrs``.
    """

    time_s: FloatArray
    voltage_v: FloatArray
    current_a: FloatArray
    speed_mps: FloatArray | None = None
    distance_m: FloatArray | None = None
    source: str = ""
    meta: dict[str, Any] = field(default_factory=dict)
    #: which input column became which quantity: canonical name -> the log's column
    columns: dict[str, str] = field(default_factory=dict)

    @property
    def power_w(self) -> FloatArray:
        """Battery power ``voltage_v * current_a`` [W], shape ``(n,)``."""
        return self.voltage_v * self.current_a

    @property
    def synthetic(self) -> bool:
        """True when the log says it is synthetic (``# synthetic: true``)."""
        return str(self.meta.get("synthetic", "")).strip().lower() in ("true", "1", "yes")

    @property
    def duration_s(self) -> float:
        return float(self.time_s[-1] - self.time_s[0])

    def to_dataframe(self) -> pd.DataFrame:
        cols: dict[str, Any] = {
            "time_s": self.time_s,
            "voltage_v": self.voltage_v,
            "current_a": self.current_a,
            "power_w": self.power_w,
        }
        if self.speed_mps is not None:
            cols["speed_mps"] = self.speed_mps
        if self.distance_m is not None:
            cols["distance_m"] = self.distance_m
        return pd.DataFrame(cols)


def read_log(
    source: str | Path | pd.DataFrame, *, gap_factor: float = DEFAULT_GAP_FACTOR
) -> MeasurementLog:
    """Read a CSV/Parquet log (or a DataFrame) and check it.

    Parameters
    ----------
    source
        Path of a ``.csv`` or ``.parquet``/``.pq`` file, or a DataFrame with the log's columns.
    gap_factor
        A time step larger than ``gap_factor`` x the median step is a gap (error).

    Raises
    ------
    LogColumnError
        A required column is missing (the message lists the accepted names) or ambiguous.
    LogValueError
        NaN/inf in a used column (rows listed), voltage <= 0, or a robot that never moves.
    LogTimeError
        Unsorted or repeated times, or gaps (each reported with where it is).
    """
    if not gap_factor > 1:
        raise DataError(f"gap_factor={gap_factor!r} must be > 1 (e.g. the default 5).")
    if isinstance(source, pd.DataFrame):
        df, meta = source, dict(source.attrs)
        label = str(meta.get("source") or "DataFrame")
    else:
        df, meta = _read_file(Path(source))
        label = str(source)
    cols = _map_columns(df, label)
    arrays: dict[str, FloatArray] = {}
    from locopower.numbers import check_column

    for canon, col in cols.items():
        low, high, unit = SAMPLE_RANGES[canon]
        arrays[canon] = check_column(
            df[col], str(col), low=low, high=high, unit=unit, where=f"{label}: data ",
            fix="Fill or drop that row, or check the column's units.", error=LogValueError,
        )  # fmt: skip
    n = arrays["time_s"].size
    if n < MIN_SAMPLES:
        raise LogValueError(f"{label}: only {n} samples; need at least {MIN_SAMPLES}.")
    check_time_axis(arrays["time_s"], gap_factor=gap_factor, label=label)
    if np.any(arrays["voltage_v"] <= 0):
        bad = arrays["voltage_v"] <= 0
        raise LogValueError(
            f"{label}: battery voltage must be > 0 V; got {arrays['voltage_v'][bad][0]:g} V at "
            f"data row(s) {_rows(bad)}. Check the column and its units."
        )
    if "speed_mps" in arrays and not np.any(arrays["speed_mps"] > 0):
        raise LogValueError(
            f"{label}: speed is never > 0 m/s (max {arrays['speed_mps'].max():g}); the robot must "
            "move forward. Check the sign convention of the speed column."
        )
    if "distance_m" in arrays and not arrays["distance_m"][-1] > arrays["distance_m"][0]:
        raise LogValueError(
            f"{label}: distance does not increase ({arrays['distance_m'][0]:g} m to "
            f"{arrays['distance_m'][-1]:g} m); the robot must move forward. Check the sign."
        )
    return MeasurementLog(
        time_s=arrays["time_s"],
        voltage_v=arrays["voltage_v"],
        current_a=arrays["current_a"],
        speed_mps=arrays.get("speed_mps"),
        distance_m=arrays.get("distance_m"),
        source=label,
        meta=meta,
        columns={canon: str(col) for canon, col in cols.items()},
    )


def check_time_axis(time_s: FloatArray, *, gap_factor: float, label: str = "log") -> None:
    """Raise :class:`LogTimeError` for unsorted or repeated times or gaps (see module doc)."""
    dt = np.diff(time_s)
    if np.any(dt < 0):
        i = int(np.flatnonzero(dt < 0)[0])
        raise LogTimeError(
            f"{label}: time is not sorted: t={time_s[i]:g} s at data row {i + 1} is followed by "
            f"t={time_s[i + 1]:g} s at row {i + 2} ({int((dt < 0).sum())} decrease(s)). Sort the "
            "log by time."
        )
    if np.any(dt == 0):
        idx = np.flatnonzero(dt == 0)
        times = ", ".join(f"{time_s[i]:g}" for i in idx[:5])
        raise LogTimeError(
            f"{label}: {idx.size} duplicate time(s), t = {times} s (first at data rows "
            f"{idx[0] + 1}-{idx[0] + 2}); drop or average repeated samples."
        )
    med = float(np.median(dt))
    gaps = np.flatnonzero(dt > gap_factor * med)
    if gaps.size:
        where = "; ".join(
            f"t={time_s[i]:g}-{time_s[i + 1]:g} s ({dt[i]:g} s = {dt[i] / med:.1f}x)"
            for i in gaps[:5]
        )
        more = f" and {gaps.size - 5} more" if gaps.size > 5 else ""
        raise LogTimeError(
            f"{label}: {gaps.size} gap(s) longer than {gap_factor:g} x the median step "
            f"{med:g} s: {where}{more}. Analyse a gap-free part (--window START:END) or "
            "raise the gap factor."
        )


def normalise_name(name: str) -> str:
    """``"Time [s]"`` -> ``"time_s"``, ``"Battery Voltage (V)"`` -> ``"battery_voltage_v"``."""
    s = str(name).strip().lower()
    s = re.sub(r"[\[\(]\s*([^\]\)]*?)\s*[\]\)]", r"_\1", s)
    s = s.replace("m/s", "mps")
    s = re.sub(r"[^0-9a-z]+", "_", s)
    return s.strip("_")


def match_columns(
    columns: Iterable[object], aliases: Mapping[str, tuple[str, ...]], label: str
) -> dict[str, str]:
    """Canonical name -> the column of ``columns`` whose :func:`normalise_name` is one of its
    ``aliases`` (canonical names without a column are left out).

    Raises
    ------
    LogColumnError
        Two columns mean the same quantity (the message names both).
    """
    norm = {c: normalise_name(c) for c in columns}
    found: dict[str, str] = {}
    for canon, names in aliases.items():
        hits = [c for c, n in norm.items() if n in names]
        if len(hits) > 1:
            raise LogColumnError(
                f"{label}: columns {', '.join(map(repr, hits))} all mean {canon}; keep one."
            )
        if hits:
            found[canon] = hits[0]
    return found


def _map_columns(df: pd.DataFrame, label: str) -> dict[str, str]:
    found = match_columns(df.columns, COLUMN_ALIASES, label)
    missing = [c for c in REQUIRED if c not in found]
    if "speed_mps" not in found and "distance_m" not in found:
        missing.append("speed_mps or distance_m")
    if missing:
        accepted = "; ".join(
            f"{c}: {', '.join(COLUMN_ALIASES[c])}" for c in (*REQUIRED, "speed_mps", "distance_m")
        )
        raise LogColumnError(
            f"{label}: missing column(s) {', '.join(missing)}; found "
            f"{', '.join(map(str, df.columns)) or 'none'}. Accepted names -- {accepted}."
        )
    return found


def _read_file(path: Path) -> tuple[pd.DataFrame, dict[str, Any]]:
    from locopower.fileio import read_table

    df = read_table(path, "log file", fix="pass a CSV or Parquet log", other_as_csv=True)
    attrs = {k: v for k, v in df.attrs.items() if k not in ("meta", "source", "label")}
    return df, {**attrs, **df.attrs["meta"]}


def _rows(mask: NDArray[np.bool_], limit: int = 5) -> str:
    idx = np.flatnonzero(mask) + 1
    return ", ".join(str(i) for i in idx[:limit]) + (" ..." if idx.size > limit else "")
