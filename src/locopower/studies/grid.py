"""Parameter grids: parse value specs, form the cartesian product, and name each point stably.

A *value spec* is a number (``"0.05"``), a comma list (``"0.03,0.05,0.08"``) or an inclusive
range ``"start:stop:count"`` (``"0.03:0.08:6"``, like :func:`numpy.linspace`); parts may be mixed
(``"0.01,0.05:0.08:4"``). A *bounds spec* is ``"low:high"``.

Every point gets a **point id**, a short hash of its parameter names and values rounded to 12
significant digits, so ``0.06`` typed by hand and ``0.060000000000000005`` from a range are the
same point, and re-running a sweep recognises the points it has already run.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from locopower.errors import ConfigError

#: Cap on the values one option may expand to (a range's count included): more is a typo, and
#: numpy.linspace(0, 1, 1e8) alone takes 800 MB before anything runs.
MAX_VALUES = 10_000
#: Cap on the points of one grid (a sweep of this many MuJoCo runs already takes days).
MAX_GRID_POINTS = 100_000

#: Significant digits kept when hashing a parameter value (absorbs float noise from ranges).
ID_DIGITS = 12

_EXAMPLES = "e.g. '0.05', '0.03,0.05,0.08' or '0.03:0.08:6' (start:stop:count, inclusive)"


def parse_values(text: str | Sequence[str], name: str) -> list[float]:
    """Parse a list of numbers given as ``"a,b,c"``, ``"start:stop:count"`` or repeated options.

    Parameters
    ----------
    text
        One spec, or several (repeated options), each a comma list whose parts are numbers or
        ``start:stop:count`` ranges (inclusive of both ends, ``count >= 1`` an integer).
    name
        The option name without dashes (``"d0-m"``), used in error messages.

    Returns
    -------
    list of float
        The values in the order given (duplicates kept). ``inf`` is accepted, NaN is not.

    Raises
    ------
    ConfigError
        Naming the option and the text that could not be read.
    """
    parts: list[str] = []
    for chunk in [text] if isinstance(text, str) else list(text):
        parts.extend(p.strip() for p in str(chunk).split(",") if p.strip())
    if not parts:
        raise ConfigError(
            f"--{name}: no value given; pass a number, a list or a range, {_EXAMPLES}."
        )
    values: list[float] = []
    for p in parts:
        if ":" in p:
            values.extend(_parse_range(p, name, MAX_VALUES - len(values)))
        else:
            values.append(_parse_number(p, name, p))
        if len(values) > MAX_VALUES:
            raise ConfigError(
                f"--{name}: {len(values)} values given, more than the cap of {MAX_VALUES}; "
                "give fewer values or a smaller range count."
            )
    return values


def _parse_number(token: str, name: str, context: str) -> float:
    try:
        v = float(token)
    except ValueError:
        raise ConfigError(
            f"--{name}: cannot read {token.strip()!r} (in {context!r}) as a number; {_EXAMPLES}."
        ) from None
    if math.isnan(v):
        raise ConfigError(f"--{name}: NaN is not a valid value (in {context!r}); {_EXAMPLES}.")
    return v


def _parse_range(p: str, name: str, room: int = MAX_VALUES) -> list[float]:
    bits = p.split(":")
    if len(bits) != 3:
        raise ConfigError(
            f"--{name}: cannot read range {p!r}: it has {len(bits)} ':'-separated fields, expected "
            "3, 'start:stop:count' (inclusive), e.g. '0.03:0.08:6'."
        )
    start, stop = _parse_number(bits[0], name, p), _parse_number(bits[1], name, p)
    try:
        count = int(bits[2])
    except ValueError:
        count = 0
    if count < 1:
        raise ConfigError(
            f"--{name}: range {p!r} has count {bits[2].strip()!r}; the third field must be an "
            "integer >= 1 (number of values, both ends included), e.g. '0.03:0.08:6'."
        )
    if count > room:
        raise ConfigError(
            f"--{name}: range {p!r} asks for {count} values; at most {MAX_VALUES} values per "
            "option (the cap stops a typo from filling the memory); use a smaller count."
        )
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise ConfigError(f"--{name}: range {p!r} must have finite start and stop.")
    if count == 1 and start != stop:
        raise ConfigError(
            f"--{name}: range {p!r} asks for 1 value between two different ends; use a count "
            f">= 2 or a single number (e.g. '{bits[0].strip()}')."
        )
    return np.linspace(start, stop, count).tolist()


def parse_bounds(text: str, name: str) -> tuple[float, float]:
    """Parse ``"low:high"`` into finite bounds with ``low < high``.

    Raises
    ------
    ConfigError
        If the text is not two finite numbers separated by ``:`` in increasing order.
    """
    bits = str(text).split(":")
    if len(bits) != 2:
        raise ConfigError(
            f"--{name}: cannot read bounds {text!r}; expected 'low:high', e.g. '0.03:0.08', or a "
            "single number to hold the parameter fixed."
        )
    low, high = (_parse_number(b, name, text) for b in bits)
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        raise ConfigError(
            f"--{name}: bounds {text!r} must be finite with low < high, e.g. '0.03:0.08'."
        )
    return low, high


def canonical_value(value: float) -> str:
    """The text a value is hashed as: ``repr`` of the value rounded to :data:`ID_DIGITS` digits."""
    v = float(value)
    if v == 0.0:
        v = 0.0  # fold -0.0 into 0.0
    return repr(float(f"{v:.{ID_DIGITS}g}"))


def stable_hash(obj: Any, length: int = 12) -> str:
    """Hex digest (``length`` characters) of the canonical JSON of ``obj`` (keys sorted)."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:length]


def point_id(point: Mapping[str, float]) -> str:
    """Stable 12-character id of a parameter point (independent of key order and float noise).

    Examples
    --------
    >>> point_id({"a": 0.06, "b": 1.0}) == point_id({"b": 1, "a": 0.060000000000000005})
    True
    """
    return stable_hash({str(k): canonical_value(v) for k, v in point.items()})


def _check_name(name: str) -> str:
    if not isinstance(name, str) or not name.isidentifier():
        raise ConfigError(
            f"parameter name {name!r} must be a Python identifier such as 'd0_m' (it becomes a "
            "column of the results table)."
        )
    return name


@dataclass(frozen=True)
class ParameterGrid:
    """Cartesian product of parameter axes, in row-major order (the last axis varies fastest).

    Parameters
    ----------
    axes
        Parameter name -> values, e.g. ``{"d0_m": (0.03, 0.04), "theta0_rad": (0.1, 0.2, 0.3)}``;
        one value holds a parameter fixed. Values must be finite and, within an axis, distinct.

    Examples
    --------
    >>> g = ParameterGrid({"d0_m": (0.03, 0.05), "theta0_rad": (0.1, 0.2, 0.3)})
    >>> g.shape, len(g)
    ((2, 3), 6)
    >>> g.points()[1]
    {'d0_m': 0.03, 'theta0_rad': 0.2}
    """

    axes: Mapping[str, tuple[float, ...]]
    _ids: tuple[str, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self.axes:
            raise ConfigError("a parameter grid needs at least one parameter axis.")
        sizes = {n: len(np.atleast_1d(np.asarray(v, dtype=float))) for n, v in self.axes.items()}
        if math.prod(sizes.values()) > MAX_GRID_POINTS:
            shape = " x ".join(f"{n} {k}" for n, k in sizes.items())
            raise ConfigError(
                f"the grid has {math.prod(sizes.values())} points ({shape}), more than the cap of "
                f"{MAX_GRID_POINTS}; use fewer values per parameter."
            )
        clean: dict[str, tuple[float, ...]] = {}
        for name, values in self.axes.items():
            vals = tuple(float(v) for v in np.atleast_1d(np.asarray(values, dtype=float)))
            if not vals:
                raise ConfigError(f"parameter {name!r} has no values; give at least one.")
            if not all(math.isfinite(v) for v in vals):
                raise ConfigError(f"parameter {name!r} has a non-finite value in {vals}.")
            canon = [canonical_value(v) for v in vals]
            if len(set(canon)) != len(canon):
                dup = next(v for v, c in zip(vals, canon, strict=True) if canon.count(c) > 1)
                raise ConfigError(
                    f"parameter {name!r} lists the value {dup:g} more than once; give each value "
                    "once."
                )
            clean[_check_name(name)] = vals
        object.__setattr__(self, "axes", clean)
        object.__setattr__(self, "_ids", tuple(point_id(p) for p in self.points()))

    @property
    def names(self) -> tuple[str, ...]:
        """Parameter names, in axis order."""
        return tuple(self.axes)

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values on each axis."""
        return tuple(len(v) for v in self.axes.values())

    @property
    def varying(self) -> tuple[str, ...]:
        """Names of the axes with more than one value (the dimensions of a map)."""
        return tuple(n for n, v in self.axes.items() if len(v) > 1)

    def __len__(self) -> int:
        return math.prod(self.shape)

    def __iter__(self) -> Iterator[dict[str, float]]:
        names = self.names
        for combo in itertools.product(*self.axes.values()):
            yield dict(zip(names, combo, strict=True))

    def points(self) -> list[dict[str, float]]:
        """All points as dicts (name -> value), last axis fastest."""
        return list(self)

    def point_ids(self) -> tuple[str, ...]:
        """:func:`point_id` of every point, in :meth:`points` order."""
        return self._ids

    @classmethod
    def from_specs(cls, specs: Mapping[str, str | Sequence[float] | float]) -> ParameterGrid:
        """Build a grid from value specs (strings as for :func:`parse_values`) or numbers.

        The option name in error messages is the parameter name with ``_`` as ``-``.
        """
        axes: dict[str, tuple[float, ...]] = {}
        for name, spec in specs.items():
            if isinstance(spec, str):
                axes[name] = tuple(parse_values(spec, name.replace("_", "-")))
            else:
                axes[name] = tuple(np.atleast_1d(np.asarray(spec, dtype=float)).tolist())
        return cls(axes)


def check_bounds(
    grid: ParameterGrid, bounds: Mapping[str, tuple[float, float]], *, units: Mapping[str, str]
) -> None:
    """Raise :class:`ConfigError` if any grid value lies outside ``bounds`` (names not in bounds
    are not checked).

    Checking before a sweep starts turns a typo into one clear error instead of a table of failed
    runs.
    """
    for name, values in grid.axes.items():
        if name not in bounds:
            continue
        low, high = bounds[name]
        bad = [v for v in values if not (low <= v <= high)]
        if bad:
            u = units.get(name, "")
            raise ConfigError(
                f"--{name.replace('_', '-')}: value {bad[0]:g} {u} is outside the simulation's "
                f"range [{low:g}, {high:g}] {u}; choose values inside it, or pass --extrapolate."
            )
