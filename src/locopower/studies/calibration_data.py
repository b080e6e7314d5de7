"""The measurement files of the calibration (:mod:`.calibration`): reading one, checking its
rows (columns, gait, ranges, net power), and a row's gait parameters and validity check."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from locopower.errors import DataError, OutOfValidityRangeError
from locopower.plausibility import MAX_POWER_W, MAX_SPEED_MPS
from locopower.sim.robot import Robot

__all__ = [
    "MEASUREMENT_RANGES",
    "REQUIRED_COLUMNS",
    "SKATING_COLUMNS",
    "check_rows",
    "load_measurements",
    "row_point",
    "shipped_measurement",
]

SKATING_COLUMNS: tuple[str, ...] = ("d0_m", "theta0_rad", "omega_radps", "phi_rad")
#: Range of each number of a measurement row (low, high, unit): SI values of any robot that
#: skates or walks; 1000 m/s, 1e-300 m/s, inf W or a negative basal power are refused with the
#: row named (ceilings: :data:`locopower.plausibility.MAX_SPEED_MPS` and ``MAX_POWER_W``).
MEASUREMENT_RANGES: dict[str, tuple[float, float, str]] = {
    "d0_m": (0.0, 0.5, "m"),
    "theta0_rad": (-math.pi, math.pi, "rad"),
    "omega_radps": (1e-3, 200.0, "rad/s"),
    "phi_rad": (-2 * math.pi, 2 * math.pi, "rad"),
    "crawl_speed_mps": (1e-4, 1.0, "m/s"),
    "mass_kg": (0.01, 1e4, "kg"),
    "speed_mps": (1e-4, MAX_SPEED_MPS, "m/s"),
    "power_total_w": (0.0, MAX_POWER_W, "W"),
    "power_basal_w": (0.0, MAX_POWER_W, "W"),
}
REQUIRED_COLUMNS: tuple[str, ...] = (
    "gait",
    "mass_kg",
    "speed_mps",
    "power_total_w",
    "power_basal_w",
)


def shipped_measurement() -> Path:
    """Path of the shipped Roller-Walker hardware measurement (``locopower/data/
    roller_walker_hardware.csv``; source in its header: the seed paper's experiments)."""
    from importlib import resources

    return Path(str(resources.files("locopower").joinpath("data/roller_walker_hardware.csv")))


def load_measurements(path: str | Path) -> pd.DataFrame:
    """Read and check a measurement file (see the module docstring).

    Raises
    ------
    DataError
        For a missing file or column, an unknown gait, or a non-positive speed or power.
    """
    from locopower.fileio import read_table
    from locopower.numbers import check_column

    p = Path(path)
    df = read_table(
        p, "measurement file", fix="give a CSV of measured runs (see --help)", other_as_csv=True
    )
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise DataError(
            f"{p}: missing column(s) {missing}; a measured run needs {list(REQUIRED_COLUMNS)} "
            f"plus {list(SKATING_COLUMNS)} (skating) or crawl_speed_mps (crawl)."
        )
    if df.empty:
        raise DataError(f"{p}: no measured runs (the file has a header only).")
    for i, gait in enumerate(df["gait"]):
        if gait not in ("skating", "crawl"):
            raise DataError(f"{p} row {i + 1}: gait={gait!r} must be 'skating' or 'crawl'.")
        need = SKATING_COLUMNS if gait == "skating" else ("crawl_speed_mps",)
        for c in need:
            if c not in df.columns or pd.isna(df[c].iloc[i]):
                raise DataError(f"{p} row {i + 1}: {gait} needs a number in column {c!r}.")
    df = df.copy()
    for c, (low, high, unit) in MEASUREMENT_RANGES.items():
        if c in df.columns:
            df[c] = check_column(
                df[c], c, low=low, high=high, unit=unit, allow_missing=c not in REQUIRED_COLUMNS,
                where=f"{p} ", fix="Check the units (SI: m, rad, rad/s, kg, m/s, W).",
                error=DataError,
            )  # fmt: skip
    net = df["power_total_w"] - df["power_basal_w"]
    bad = np.flatnonzero(~(net > 0))
    if bad.size:
        i = int(bad[0])
        raise DataError(
            f"{p} row {i + 1}: power_total_w - power_basal_w = {net.iloc[i]:g} W must be > 0 "
            "(the simulation is compared with the net power)."
        )
    return df


def row_point(row: pd.Series) -> dict[str, float]:
    """The gait parameters of a measured run (names of :mod:`locopower.sim.gait_table`)."""
    if row["gait"] == "crawl":
        return {"speed_mps": float(row["crawl_speed_mps"])}
    return {k: float(row[k]) for k in SKATING_COLUMNS}


def check_rows(rows: Sequence[pd.Series], extrapolate: bool, robot: Robot | None) -> None:
    """Refuse, before any simulation, a measured run outside the gait's validity range for
    ``robot``'s workspace (unless ``extrapolate``), naming the run and the fix."""
    from locopower.sim import gait_table

    for i, r in enumerate(rows):
        for name, v in row_point(r).items():
            p = gait_table.for_robot(gait_table.parameter(name), robot)
            if not extrapolate and not (p.low <= v <= p.high):
                raise OutOfValidityRangeError(
                    f"measured run {i}: {name}={v:g} {p.unit} is outside the {p.gait} gait's "
                    f"validity range {p.range_text()}; calibrate against runs inside it, or "
                    "pass extrapolate=True (calibrate --extrapolate) to simulate them anyway."
                )
            p.check(v, extrapolate=True, what=f"measured run {i}: {name}")  # finite, > 0
