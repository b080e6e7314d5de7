"""Render the report's ``index.html`` from section results (no template engine needed)."""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

import pandas as pd

from locopower.report.model import SectionResult

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;
max-width:1100px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
h1{margin-bottom:.2em} h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
figure{margin:1.2em 0} figure img{max-width:100%;border:1px solid #eee}
figcaption{font-size:.92em;color:#444} table{border-collapse:collapse;font-size:.88em;margin:.6em 0}
td,th{border:1px solid #ccc;padding:.2em .5em;text-align:right} th{background:#f4f4f4}
.meta{font-size:.9em;color:#555} code,pre{background:#f6f6f6;padding:.1em .3em}
pre{padding:.6em;overflow-x:auto}
.note{background:#fff8e0;border-left:4px solid #e0b000;padding:.4em .8em}
"""


def _e(text: Any) -> str:
    return html.escape(str(text))


def _table_html(df: pd.DataFrame, max_rows: int = 40) -> str:
    shown = df.head(max_rows)
    head = "".join(f"<th>{_e(c)}</th>" for c in shown.columns)
    rows = []
    for _, r in shown.iterrows():
        cells = []
        for v in r:
            cells.append(f"<td>{_e(f'{v:.4g}' if isinstance(v, float) else v)}</td>")
        rows.append("<tr>" + "".join(cells) + "</tr>")
    more = (
        f"<p class='meta'>{len(df) - max_rows} more rows in the CSV.</p>"
        if len(df) > max_rows
        else ""
    )
    return f"<table><tr>{head}</tr>{''.join(rows)}</table>{more}"


def render_index(
    root: Path,
    sections: list[SectionResult],
    *,
    command: str,
    provenance: dict[str, str],
    mode: str,
) -> str:
    """HTML text of the report; every referenced file is relative to ``root``."""
    toc = "".join(f"<li><a href='#{_e(s.key)}'>{_e(s.title)}</a></li>" for s in sections)
    prov = "".join(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in provenance.items())
    body = []
    for s in sections:
        parts = [f"<h2 id='{_e(s.key)}'>{_e(s.title)}</h2>"]
        parts += [f"<p>{_e(p)}</p>" for p in s.summary]
        for t in s.tables:
            df = pd.read_csv(root / t.csv)
            parts.append(
                f"<p><b>{_e(t.caption)}</b> (<a href='{_e(t.csv)}'>CSV</a>)</p>{_table_html(df)}"
            )
        for f in s.figures:
            links = ", ".join(f"<a href='{_e(d)}'>{_e(Path(d).name)}</a>" for d in f.data)
            parts.append(
                f"<figure><img src='{_e(f.image)}' alt='{_e(f.caption)}'>"
                f"<figcaption>{_e(f.caption)} Data: {links}.</figcaption></figure>"
            )
        settings = ", ".join(f"{k}={v}" for k, v in s.settings.items())
        cached = " (reused from cache)" if s.cached else ""
        parts.append(
            f"<p class='meta'>Settings: {_e(settings)}. "
            f"Computed in {s.elapsed_s:.1f} s{cached}.</p>"
        )
        body.append("\n".join(parts))
    mode_note = {
        "default": "Default mode: the studies at the resolution of the original work (the 6 x 15 "
        "(d0, theta0) map, 10-point sweeps, 12 crawl speeds); builds in a few minutes on 2 "
        "cores. Run with --full for grids twice as fine.",
        "full": "Full mode: grids twice as fine as the original studies in every direction.",
        "fast": "Fast test mode: tiny grids and very short runs; numbers are indicative only.",
    }[mode]
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>locopower reproduction report</title>
<style>{_CSS}</style></head><body>
<h1>locopower reproduction report</h1>
<p class="note">{_e(mode_note)} XRL fits use the shipped <b>synthetic</b> logs, labelled so
throughout.</p>
<p>Regenerate with: <code>{_e(command)}</code></p>
<table>{prov}</table>
<h2>Contents</h2><ol>{toc}</ol>
{"".join(body)}
</body></html>
"""
