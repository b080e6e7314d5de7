"""Helpers shared by the command modules: value lists, JSON output, output folders."""

from __future__ import annotations

import sys
from collections.abc import Iterable, Sequence
from typing import Any

import click
import numpy as np

from locopower.jsonio import to_json
from locopower.outdir import ensure_out_dir

__all__ = [
    "echo_table",
    "emit_json",
    "ensure_out_dir",
    "json_option",
    "parse_values",
    "to_json",
]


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
