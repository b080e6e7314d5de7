"""The specific-resistance table: loading, validating and classifying robot rows.

A *robot table* has one row per (robot, power basis, speed) with the columns of
:data:`COLUMNS`; the literature table shipped with locopower is one, a user's CSV of their own
robots is another. Rows may lack a speed (``speed_m_s`` empty) or a specific resistance
(``specific_resistance`` empty); the chart decides what to do with them.

Derived columns added on loading:

``basis_category``
    one of :data:`BASIS_CATEGORIES`, from the free-text ``power_basis`` (see
    :func:`classify_power_basis`).
``status_category``
    one of :data:`STATUS_CATEGORIES`, from ``status`` (see :data:`STATUS_VALUES`).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower.errors import DataError

#: Columns of a robot table, in file order.
COLUMNS: tuple[str, ...] = (
    "name",
    "year",
    "mass_kg",
    "speed_m_s",
    "specific_resistance",
    "power_basis",
    "status",
    "source",
)
#: Columns a user CSV must have; the others are optional.
REQUIRED_COLUMNS: tuple[str, ...] = ("name", "speed_m_s", "specific_resistance", "power_basis")
#: Accepted alternative spellings (lower-case) of column names.
COLUMN_ALIASES: dict[str, str] = {
    "speed_mps": "speed_m_s",
    "speed": "speed_m_s",
    "velocity_mps": "speed_m_s",
    "velocity_m_s": "speed_m_s",
    "epsilon": "specific_resistance",
    "cost_of_transport": "specific_resistance",
    "cot": "specific_resistance",
    "mass": "mass_kg",
    "robot": "name",
}
#: Marker categories of the power basis.
BASIS_CATEGORIES: tuple[str, ...] = (
    "mechanical",
    "electrical total",
    "electrical actuators",
    "other",
)
#: Allowed ``status`` values and the marker category each belongs to.
STATUS_VALUES: dict[str, str] = {
    "stated": "stated",  # the number is the source's own
    "measured": "stated",  # measured by the user (e.g. ``locopower measure``)
    "simulated": "stated",  # computed by a simulation (this project's own points)
    "estimated": "estimated",  # derived here from other stated numbers
    "unverified": "estimated",  # quoted second-hand, primary source not checked
    "incomplete": "estimated",  # some numbers missing
    "bound": "bound",  # a bound ("never below 2.0"), not a data point
}
#: Marker categories of the status: filled, open, open with a dotted edge.
STATUS_CATEGORIES: tuple[str, ...] = ("stated", "estimated", "bound")

_NUMERIC = ("year", "mass_kg", "speed_m_s", "specific_resistance")
_POSITIVE = ("mass_kg", "speed_m_s", "specific_resistance")
#: Plausible envelope of a chart row (column -> (low, high, unit)): speed up to
#: :data:`locopower.plausibility.MAX_SPEED_MPS`; specific resistance from a train's ~1e-3 (with
#: two decades of margin) to 1e3; mass up to a 1000 t train. Outside it the point is a unit
#: mistake and would crush the chart's log axes into a corner.
_PLAUSIBLE = {
    "speed_m_s": (0.0, 30.0, " m/s"),
    "specific_resistance": (1e-5, 1e3, ""),
    "mass_kg": (0.0, 1e6, " kg"),
}


def literature_csv_path() -> Path:
    """Path of the literature table shipped with locopower (see ``data/SOURCES.md``)."""
    return Path(
        str(resources.files("locopower.literature") / "data" / "specific_resistance_literature.csv")
    )


def classify_power_basis(power_basis: str) -> str:
    """Marker category of a free-text power basis.

    Rules, first match wins (case-insensitive):

    1. a category name itself (``"electrical actuators"``) is returned unchanged;
    2. ``"mechanical"`` or ``"c_mt"`` anywhere -> ``"mechanical"``;
    3. ``"electrical"`` together with ``"actuator"``, ``"joint"``, ``"motor"`` or ``"net"``
       -> ``"electrical actuators"`` (power of the drives only, or battery power net of a basal
       power, which approximates it);
    4. ``"electrical"`` (or ``"battery"``) not preceded by ``"not stated"`` -> ``"electrical
       total"``;
    5. anything else, including "not stated in abstract (electrical)", metabolic power and
       engine/fuel power -> ``"other"``: the chart does not guess a basis the source did not
       state.

    Parameters
    ----------
    power_basis
        Text of the ``power_basis`` column.

    Returns
    -------
    str
        One of :data:`BASIS_CATEGORIES`.
    """
    text = str(power_basis).strip().lower()
    if text in BASIS_CATEGORIES:
        return text
    if "mechanical" in text or "c_mt" in text:
        return "mechanical"
    if "not stated" in text or "unknown" in text:
        return "other"
    if "electrical" in text and re.search(r"actuator|joint|motor|\bnet\b", text):
        return "electrical actuators"
    if "electrical" in text or "battery" in text:
        return "electrical total"
    return "other"


def load_literature() -> pd.DataFrame:
    """The literature table shipped with locopower, typed and validated.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`COLUMNS` plus ``basis_category`` and ``status_category``; ``year`` is
        ``Int64``, the numeric columns ``float64`` (NaN where the source gave no number).
    """
    return load_robot_csv(literature_csv_path(), what="literature table")


def load_robot_csv(
    path: str | Path,
    *,
    default_status: str = "stated",
    what: str | None = None,
) -> pd.DataFrame:
    """Read and validate a robot table from a CSV file.

    Parameters
    ----------
    path
        CSV with at least :data:`REQUIRED_COLUMNS` (aliases in :data:`COLUMN_ALIASES` accepted);
        ``year``, ``mass_kg``, ``status`` and ``source`` are optional. Lines starting with ``#``
        are comments.
    default_status
        ``status`` of rows that give none.
    what
        How error messages name the file (default: its path).

    Raises
    ------
    DataError
        If the file cannot be read, misses a required column, or has a bad value (the message
        names the column, the data row and the value).
    """
    p = Path(path)
    label = what or str(p)
    from locopower.fileio import read_table

    raw = read_table(
        p, what or "robot table", fix="pass the path of a CSV file", dtype=str,
        keep_default_na=False, suffixes=(".csv", ".txt"), other_as_csv=True,
    )  # fmt: skip
    return validate_robot_table(
        raw, default_status=default_status, default_source=p.name, what=label
    )


def validate_robot_table(
    rows: pd.DataFrame | Iterable[Mapping[str, Any]],
    *,
    default_status: str = "stated",
    default_source: str = "",
    what: str = "robot table",
) -> pd.DataFrame:
    """Type and validate rows of a robot table (a DataFrame or an iterable of dicts).

    Columns beyond :data:`COLUMNS` (e.g. ``group``) are kept unchanged. Empty cells of numeric
    columns mean "not given" (NaN). See :func:`load_robot_csv` for the rules.

    Returns
    -------
    pandas.DataFrame
        A new frame with typed :data:`COLUMNS`, ``basis_category`` and ``status_category``.

    Raises
    ------
    DataError
        Naming the missing column or the bad value, its column and data row (1-based).
    """
    df = rows.copy() if isinstance(rows, pd.DataFrame) else pd.DataFrame(list(rows))
    df.columns = [str(c).strip() for c in df.columns]
    renames = {}
    for c in df.columns:
        key = c.lower()
        target = COLUMN_ALIASES.get(key, key if key in COLUMNS else None)
        if target is not None and target not in df.columns:
            renames[c] = target
    df = df.rename(columns=renames)
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise DataError(
            f"{what}: missing column(s) {', '.join(missing)}; "
            f"found {', '.join(df.columns) or 'none'}."
            f" A robot table needs {', '.join(REQUIRED_COLUMNS)} (optional: year, mass_kg, status,"
            " source); speed in m/s, specific resistance dimensionless."
        )
    if df.empty:
        raise DataError(f"{what}: no data rows; add at least one robot row.")
    df = df.reset_index(drop=True)
    for c in ("year", "mass_kg", "status", "source"):
        if c not in df.columns:
            df[c] = np.nan if c in ("year", "mass_kg") else ""

    out = pd.DataFrame(index=df.index)
    out["name"] = _text(df["name"])
    blank = out["name"] == ""
    if blank.any():
        raise DataError(f"{what}: empty name in data row(s) {_rows(blank)}; give every row a name.")
    for c in _NUMERIC:
        out[c] = _numeric(df[c], c, what)
    for c in _POSITIVE:
        bad = out[c].notna() & ~(out[c] > 0)
        if bad.any():
            raise DataError(
                f"{what}: {c} must be > 0 (or empty when not known); got "
                f"{_values(out[c], bad)} in data row(s) {_rows(bad)}."
            )
    for c, (lo, hi, unit) in _PLAUSIBLE.items():  # see locopower.plausibility
        bad = out[c].notna() & ~((out[c] >= lo) & (out[c] <= hi))
        if bad.any():
            raise DataError(
                f"{what}: {c}={_values(out[c], bad)} in data row(s) {_rows(bad)} is not "
                f"physically plausible (expected {lo:g} to {hi:g}{unit}); check the units "
                "(speed in m/s, specific resistance dimensionless, mass in kg)."
            )
    out["year"] = out["year"].round().astype("Int64")
    out["power_basis"] = _text(df["power_basis"])
    status = _text(df["status"]).str.lower()
    out["status"] = status.where(status != "", default_status)
    bad = ~out["status"].isin(list(STATUS_VALUES))
    if bad.any():
        raise DataError(
            f"{what}: unknown status {_values(out['status'], bad)} in data row(s) {_rows(bad)}; "
            f"expected one of {', '.join(STATUS_VALUES)}."
        )
    source = _text(df["source"])
    out["source"] = source.where(source != "", default_source)
    out["basis_category"] = out["power_basis"].map(classify_power_basis)
    out["status_category"] = out["status"].map(STATUS_VALUES)
    for c in df.columns:
        if c not in out.columns:
            out[c] = df[c].to_numpy()
    return out


def _text(col: pd.Series) -> pd.Series:
    return col.astype(object).where(col.notna(), "").astype(str).str.strip()


def _numeric(col: pd.Series, name: str, what: str) -> pd.Series:
    text = _text(col)
    values = pd.to_numeric(text.where(text != ""), errors="coerce").astype(float)
    bad = values.isna() & (text != "") & (text.str.lower() != "nan")
    if bad.any():
        raise DataError(
            f"{what}: column {name} has non-numeric value(s) {_values(text, bad)} in data row(s) "
            f"{_rows(bad)}; write a number (SI units) or leave the cell empty."
        )
    if not np.all(np.isfinite(values.dropna())):
        inf = values.notna() & ~np.isfinite(values)
        raise DataError(f"{what}: column {name} is infinite in data row(s) {_rows(inf)}.")
    return values


def _rows(mask: pd.Series, limit: int = 8) -> str:
    idx = [str(i + 1) for i in np.flatnonzero(mask.to_numpy())]
    return ", ".join(idx[:limit]) + (f" (and {len(idx) - limit} more)" if len(idx) > limit else "")


def _values(col: pd.Series, mask: pd.Series, limit: int = 4) -> str:
    vals = [repr(v) for v in col[mask].tolist()]
    return ", ".join(vals[:limit]) + (" ..." if len(vals) > limit else "")
