"""One typed check for every number that enters: from the command line, a JSON/YAML file or a
table column.

A number is accepted when it is of its type and in its range, and refused otherwise with one
error naming the value, the expected range and the fix:

- ``true``/``false`` are not numbers (JSON ``true`` is not 1), nor is text that does not read as
  one (``mass_kg: heavy``);
- integers are integers (``2.5`` is not a count) and an integer far beyond any range (a
  400-digit one) is named by its size, never converted;
- ``nan`` is never a number, ``inf`` only where the quantity allows it (``allow_inf``: a
  straight line's turn radius, an unlimited budget);
- the range is the quantity's: a physical positive has a floor above zero (``low`` with
  ``low_open``), so ``1e-300`` m/s is refused where a speed is meant, and a ceiling
  (:mod:`locopower.plausibility`'s limits, or the quantity's own).

Text that reads as a number (``"inf"`` as :mod:`locopower.jsonio` writes it, ``"0.5"`` in a CSV)
is accepted as that number, then checked like any other.
"""

from __future__ import annotations

import math
import numbers as _abc
from typing import Any

import numpy as np

from locopower.errors import ConfigError, LocopowerError

__all__ = ["check_column", "check_number", "describe_range", "shown"]

#: Integers with more digits than this are reported by their length, not printed.
_SHOWN_DIGITS = 20


def shown(value: Any) -> str:
    """``value`` as the message shows it: short, one line, huge integers by their length."""
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, int | np.integer):
        s = str(int(value))
        digits = len(s.lstrip("-"))
        return f"a {digits}-digit integer" if digits > _SHOWN_DIGITS else s
    if isinstance(value, float | np.floating):
        return f"{float(value):g}"
    s = repr(value) if isinstance(value, str) else str(value)
    return s if len(s) <= 40 else s[:37] + "..."


def describe_range(
    low: float,
    high: float,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
    integer: bool = False,
) -> str:
    """``"a number in (0, 30] m/s"``-style text for messages."""
    u = f" {unit}" if unit else ""
    kind = "an integer" if integer else "a number"
    if integer and high == 2**63 - 1:  # the 64-bit ceiling: not worth printing
        if low == -(2**63):
            return f"a 64-bit integer{u}"
        high = math.inf
    if low == -math.inf and high == math.inf:
        return f"{kind}{u}" if integer else f"a finite number{u}"
    if high == math.inf:
        return f"{kind} {'>' if low_open else '>='} {low:g}{u}"
    if low == -math.inf:
        return f"{kind} {'<' if high_open else '<='} {high:g}{u}"
    lo, hi = ("(" if low_open else "["), (")" if high_open else "]")
    return f"{kind} in {lo}{low:g}, {high:g}{hi}{u}"


def check_number(
    value: Any,
    name: str,
    *,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = False,
    integer: bool = False,
    allow_inf: bool = False,
    parse_text: bool = True,
    unit: str = "",
    fix: str = "",
    where: str = "",
    error: type[LocopowerError] = ConfigError,
) -> float | int:
    """Return ``value`` as a float (an int with ``integer=True``) if it is a number of its type
    in its range; otherwise raise ``error``.

    Parameters
    ----------
    value
        What was read: a number, or text that reads as one.
    name
        The value's name as the user knows it (``"mass_kg"``, ``"--d0-m"``).
    low, high, low_open, high_open
        The range; ``*_open`` excludes the bound itself.
    integer
        The value must be an integer (a count, a seed).
    allow_inf
        ``inf``/``-inf`` are meaningful values of this quantity (still subject to the range).
    parse_text
        Read text as a number (a CSV cell, ``"inf"`` in JSON); ``False`` refuses text (where
        the value is stored as given, e.g. a dataclass field).
    unit
        Unit for the message.
    fix
        One sentence telling the user how to fix it (default: "give <range>").
    where
        Context put before the name (``"mode table m.csv row 3: "``).
    error
        The :class:`~locopower.errors.LocopowerError` subclass raised.
    """
    rng = describe_range(
        low, high, low_open=low_open, high_open=high_open, unit=unit, integer=integer
    )
    numeric = isinstance(value, _abc.Real) and not isinstance(value, bool | np.bool_)
    u_shown = f" {unit}" if unit and numeric and problem_unit_ok(value) else ""

    def fail(problem: str) -> LocopowerError:
        # text that read as an integer is shown as that integer ("a 400-digit integer")
        disp = x if isinstance(value, str) and isinstance(x, int) else value
        unit_after = u_shown or (f" {unit}" if unit and isinstance(disp, int) else "")
        if not problem_unit_ok(disp):
            unit_after = ""
        msg = f"{where}{name}={shown(disp)}{unit_after} {problem}; expected {rng}."
        return error(f"{msg} {fix}" if fix else msg)

    x: Any = value
    if isinstance(x, bool | np.bool_):
        raise fail("is true/false, not a number")
    if isinstance(x, str) and not parse_text:
        raise fail("is text, not a number")
    if isinstance(x, str):
        text = x.strip()
        if len(text) > 400:
            raise fail("is not a number")
        try:
            x = int(text) if integer and text.lstrip("+-").isdigit() else float(text)
        except (ValueError, OverflowError):
            raise fail("is not a number") from None
    elif not isinstance(x, _abc.Real):
        raise fail(f"is a {type(x).__name__}, not a number")
    if isinstance(x, int | np.integer):
        big = int(x)
        if len(str(abs(big))) > 308:  # would overflow a float
            raise fail("is far too large")
        if not (low <= big <= high) or (low_open and big == low) or (high_open and big == high):
            raise fail("is outside the range")
        return big if integer else float(big)
    v = float(x)
    if math.isnan(v):
        raise fail("is not a number (nan)")
    if math.isinf(v) and not allow_inf:
        raise fail("is infinite")
    out = v < low or v > high or (low_open and v == low) or (high_open and v == high)
    if out:
        raise fail("is outside the range")
    if integer:
        if not v.is_integer():
            raise fail("is not an integer")
        return int(v)
    return v


def _as_float(v: Any) -> float:
    try:
        return float(v)
    except (OverflowError, TypeError, ValueError):
        return math.nan


def problem_unit_ok(value: Any) -> bool:
    """Whether a unit may follow ``shown(value)`` (not after "a 400-digit integer")."""
    return not (isinstance(value, int | np.integer) and len(str(abs(int(value)))) > _SHOWN_DIGITS)


def check_column(
    values: Any,
    name: str,
    *,
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = False,
    allow_inf: bool = False,
    allow_missing: bool = False,
    unit: str = "",
    fix: str = "",
    where: str = "",
    first_row: int = 1,
    error: type[LocopowerError] = ConfigError,
) -> np.ndarray:
    """A table column as a float array, every cell checked as :func:`check_number` checks one
    number; the first bad cell is named by its row (``first_row`` is the first cell's number).

    ``allow_missing`` leaves empty cells (NaN) as NaN. Boolean columns are refused.
    """
    import pandas as pd

    series = pd.Series(np.asarray(values, dtype=object).ravel())
    kw = dict(
        low=low, high=high, low_open=low_open, high_open=high_open, allow_inf=allow_inf,
        unit=unit, fix=fix, error=error,
    )  # fmt: skip
    is_bool = series.map(lambda v: isinstance(v, bool | np.bool_))
    text = series.map(lambda v: isinstance(v, str))
    missing = series.isna() | (text & series.map(lambda v: isinstance(v, str) and not v.strip()))
    cells = series.where(~is_bool & ~missing)
    try:
        num = pd.to_numeric(cells, errors="coerce").astype(float)
    except (OverflowError, TypeError, ValueError):  # e.g. a 400-digit integer cell
        num = cells.map(_as_float)
    v = num.to_numpy()
    with np.errstate(invalid="ignore"):
        bad = is_bool.to_numpy() | (np.isnan(v) & ~missing.to_numpy())
        bad |= ~np.isnan(v) & ~(allow_inf | np.isfinite(v))
        bad |= (v < low) | (v > high) | (low_open & (v == low)) | (high_open & (v == high))
        if not allow_missing:
            bad |= missing.to_numpy()
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        cell = series.iloc[i]
        if missing.iloc[i]:
            cell = "" if isinstance(cell, str) else math.nan
        check_number(cell, name, where=f"{where}row {first_row + i}: ", **kw)
        # a cell pandas read differently from check_number (e.g. a huge integer as text)
        rng = describe_range(low, high, low_open=low_open, high_open=high_open, unit=unit)
        raise error(f"{where}row {first_row + i}: {name}={shown(cell)}: expected {rng}.")
    return v
