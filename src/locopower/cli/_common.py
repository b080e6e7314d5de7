"""Helpers shared by the command modules: value lists, JSON output, output folders."""

from __future__ import annotations

import math
import sys
from collections.abc import Iterable, Sequence
from typing import Any

import click
import numpy as np

from locopower.jsonio import to_json
from locopower.outdir import ensure_out_dir

__all__ = [
    "FLOAT",
    "INT",
    "SEED",
    "NumberType",
    "echo_columns",
    "echo_table",
    "emit_json",
    "ensure_out_dir",
    "json_option",
    "parse_values",
    "to_json",
]


class NumberType(click.ParamType):
    """A click type that reads a number with :func:`locopower.numbers.check_number`: ``nan``,
    ``inf`` (unless ``allow_inf``), ``1e400``, a 400-digit integer or a value outside the range
    stop the command with one ``Error:`` line naming the option, the value and the range.

    The option's own checks (ranges that depend on other options, validity ranges) still run
    after it; this type guarantees they see a finite number of the right type.
    """

    def __init__(
        self,
        *,
        integer: bool = False,
        low: float = -math.inf,
        high: float = math.inf,
        low_open: bool = False,
        allow_inf: bool = False,
    ) -> None:
        self.integer = integer
        self.name = "integer" if integer else "float"
        self.kw = dict(low=low, high=high, low_open=low_open, allow_inf=allow_inf)

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None):
        from locopower.numbers import check_number

        if value is None:
            return None
        name = (param.opts[0] if param is not None and param.opts else None) or "value"
        fix = f"See --help for what {name} takes." if name != "value" else ""
        return check_number(value, name, integer=self.integer, fix=fix, **self.kw)


#: A finite float (the CLI's ``type=float``: nan, inf and overflow refused).
FLOAT = NumberType()
#: An integer that fits 64 bits (``type=int``: 400-digit integers refused).
INT = NumberType(integer=True, low=-(2**63), high=2**63 - 1)
#: A random seed: an integer in [0, 2**63).
SEED = NumberType(integer=True, low=0, high=2**63 - 1)


#: Units of the canonical column names, by suffix.
_UNITS = {
    "_mps": "m/s", "_hz": "Hz", "_m": "m", "_w": "W", "_nm": "N m", "_s": "s", "_a": "A",
    "_v": "V", "_radps": "rad/s", "_rad": "rad", "_kg": "kg", "_ohm": "ohm",
}  # fmt: skip


def column_unit(canon: str) -> str:
    """The unit of a canonical column name (``speed_mps`` -> ``m/s``; ``turn_gain`` -> ``-``)."""
    for suffix in sorted(_UNITS, key=len, reverse=True):
        if canon.endswith(suffix):
            return _UNITS[suffix]
    return "-"


def echo_columns(columns: dict[str, str], what: str = "columns") -> None:
    """Print on stderr which input column became which quantity, with its unit (so a column
    in the wrong unit is seen before its numbers are believed)."""
    if columns:
        parts = [f"{canon} [{column_unit(canon)}] <- {col!r}" for canon, col in columns.items()]
        click.echo(f"{what}: " + ", ".join(parts), err=True)


def emit_json(obj: Any) -> None:
    """Print ``obj`` as the only thing on stdout."""
    sys.stdout.write(to_json(obj) + "\n")


def echo_table(rows: Iterable[dict[str, Any]], columns: Sequence[str] | None = None) -> None:
    """Print rows as an aligned plain-text table (for human output)."""
    rows = list(rows)
    if not rows:
        click.echo("(no rows)")
        return
    cols = list(columns or rows[0].keys())

    def fmt(v: Any) -> str:
        if isinstance(v, float | np.floating):
            return f"{v:.4g}"
        return str(v)

    cells = [[fmt(r.get(c, "")) for c in cols] for r in rows]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
    click.echo("  ".join(c.rjust(w) for c, w in zip(cols, widths, strict=True)))
    for row in cells:
        click.echo("  ".join(v.rjust(w) for v, w in zip(row, widths, strict=True)))


json_option = click.option(
    "--json", "as_json", is_flag=True, help="Print one JSON document on stdout and nothing else."
)


def parse_values(*args, **kwargs):
    """:func:`locopower.studies.grid.parse_values` (imported when called, so that commands
    which never parse value lists do not import the ``studies`` package at start-up)."""
    from locopower.studies.grid import parse_values as parse

    return parse(*args, **kwargs)
