"""Helpers shared by the command modules: value lists, JSON output, output folders."""

from __future__ import annotations

import math
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import click
import numpy as np

from locopower.errors import ConfigError
from locopower.jsonio import to_json


def parse_values(text: str | Sequence[str], name: str) -> list[float]:
    """Parse a list of numbers given as ``"a,b,c"``, ``"start:stop:count"`` or repeated options.

    ``inf`` is accepted (e.g. a straight-line turn radius). ``start:stop:count`` is inclusive of
    both ends, like ``numpy.linspace``.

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
            f"--{name}: no value given; pass a number, a list 'a,b,c' or 'start:stop:count'."
        )
    values: list[float] = []
    for p in parts:
        if ":" in p:
            bits = p.split(":")
            try:
                start, stop, count = float(bits[0]), float(bits[1]), int(bits[2])
                if len(bits) != 3 or count < 1:
                    raise ValueError
            except (ValueError, IndexError):
                raise ConfigError(
                    f"--{name}: cannot read range {p!r}; expected 'start:stop:count' with an "
                    "integer count >= 1, e.g. '0.03:0.08:6'."
                ) from None
            values.extend(np.linspace(start, stop, count).tolist())
        else:
            try:
                v = float(p)
            except ValueError:
                raise ConfigError(
                    f"--{name}: cannot read {p!r} as a number; expected e.g. '0.12', 'inf', "
                    "'0.1,0.12' or '0.05:0.15:3'."
                ) from None
            if math.isnan(v):
                raise ConfigError(f"--{name}: NaN is not a valid value.")
            values.append(v)
    return values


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


def ensure_out_dir(path: str | Path) -> Path:
    """Create and return an output folder.

    Raises
    ------
    ConfigError
        When the folder cannot be created (a file of that name exists, no permission, ...).
    """
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(
            f"cannot create output folder {str(p)!r} ({exc.strerror or exc}); "
            "pass a writable folder path (--out / --plots)."
        ) from None
    return p


json_option = click.option(
    "--json", "as_json", is_flag=True, help="Print one JSON document on stdout and nothing else."
)
