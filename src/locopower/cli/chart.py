"""``locopower chart``: the Gabrielli-von Karman specific-resistance chart."""

from __future__ import annotations

from pathlib import Path

import click

from locopower.cli._common import emit_json, ensure_out_dir, json_option
from locopower.errors import ConfigError

FORMATS = ("png", "svg", "pdf")


@click.command(
    "chart",
    epilog="Example: locopower chart --own sim_points.csv --add my_robot.csv --out out/chart "
    "--format png,svg",
)
@click.option(
    "--add",
    "add_files",
    multiple=True,
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="CSV of your robots (repeatable): name, speed_m_s [m/s], specific_resistance [-], "
    "power_basis; optional year, mass_kg, status (default stated), source, group (default user).",
)
@click.option(
    "--own",
    "own_files",
    multiple=True,
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="CSV of this project's simulated points (repeatable), same columns; group defaults to "
    "'locopower (simulated)', status to 'simulated'.",
)
@click.option(
    "--from-report",
    "report_dir",
    type=click.Path(exists=True, file_okay=False, path_type=Path),
    default=None,
    help="Add this project's simulated skating optima and crawl points from a folder written by "
    "`locopower reproduce` (its skating_map/ and crawl/ sections).",
)
@click.option(
    "--no-speed",
    type=click.Choice(["edge", "omit"]),
    default="edge",
    show_default=True,
    help="Rows without a speed: marks on the right spine, or left out (listed under the chart).",
)
@click.option("--no-literature", is_flag=True, help="Leave out the built-in literature table.")
@click.option(
    "--format",
    "formats",
    default="png",
    show_default=True,
    help="Figure format(s), comma-separated: png, svg, pdf.",
)
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("out/chart"),
    show_default=True,
    help="Folder for chart.<format> and chart_data.csv.",
)
@json_option
def command(
    add_files: tuple[Path, ...],
    own_files: tuple[Path, ...],
    report_dir: Path | None,
    no_speed: str,
    no_literature: bool,
    formats: str,
    out: Path,
    as_json: bool,
) -> None:
    """Draw speed [m/s] against specific resistance ε = P / (m g V) on log-log axes.

    Shows the built-in literature table (points marked by power basis and by whether the
    number was stated or estimated), the limiting line ε = 3.9e-4 s/m x V (Gabrielli and von
    Karman's 1.75e-4 per mph), this project's own simulated points (--own FILE, or --from-report DIR
    for the skating optima and crawl points of a `locopower reproduce` folder) and your robots
    (--add). Writes chart.png (and svg/pdf on request) and chart_data.csv, one row per input row
    with its placement: point, edge (no speed, mark on the right spine) or omitted.
    """
    import pandas as pd

    from locopower.literature import GVK_A_PER_MPH, GVK_A_S_PER_M, chart_data
    from locopower.literature.chart import chart_note
    from locopower.literature.dataset import load_robot_csv

    fmts = [f.strip().lower() for f in formats.split(",") if f.strip()]
    bad = [f for f in fmts if f not in FORMATS]
    if bad or not fmts:
        raise ConfigError(f"--format {formats!r}: expected a comma list of {', '.join(FORMATS)}.")
    own_tables = [load_robot_csv(p, default_status="simulated") for p in own_files]
    if report_dir is not None:
        own_tables.append(_report_points(report_dir))
    own = pd.concat(own_tables, ignore_index=True) if own_tables else None
    data = chart_data(
        own=own,
        user=list(add_files) or None,
        literature=not no_literature,
        no_speed=no_speed,
    )
    if data.empty:
        raise ConfigError("nothing to plot: --no-literature without --own or --add rows.")
    out_dir = ensure_out_dir(out)
    files = _write(data, out_dir, fmts)
    counts = data["placement"].value_counts().to_dict()
    doc = {
        "limiting_line": {
            "a_per_mph": GVK_A_PER_MPH,
            "a_s_per_m": GVK_A_S_PER_M,
            "formula": "specific_resistance = a_s_per_m * speed_m_s",
        },
        "no_speed": no_speed,
        "counts": {k: int(counts.get(k, 0)) for k in ("point", "edge", "omitted")},
        "note": chart_note(data),
        "files": files,
        "rows": _records(data),
    }
    if as_json:
        emit_json(doc)
        return
    c = doc["counts"]
    click.echo(
        f"{len(data)} rows: {c['point']} points, {c['edge']} right-spine marks (no speed), "
        f"{c['omitted']} left out"
    )
    if doc["note"]:
        click.echo(doc["note"])
    for key, path in files.items():
        click.echo(f"wrote {key}: {path}")


def _report_points(report_dir: Path):
    from locopower.report.sections.chart import own_points

    needed = [report_dir / "skating_map" / "optima.csv", report_dir / "crawl" / "crawl.csv"]
    missing = [str(p) for p in needed if not p.is_file()]
    if missing:
        raise ConfigError(
            f"--from-report {str(report_dir)!r} lacks {', '.join(missing)}; run `locopower "
            f"reproduce --out {report_dir}` first (or pass --own FILE.csv)."
        )
    return own_points(report_dir)


def _write(data, out: Path, fmts: list[str]) -> dict[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from locopower.literature import plot_chart

    ax = plot_chart(data)
    files = {}
    for f in fmts:
        path = out / f"chart.{f}"
        ax.figure.savefig(path, dpi=150 if f == "png" else None)
        files[f] = str(path)
    plt.close(ax.figure)
    csv = out / "chart_data.csv"
    data.to_csv(csv, index=False)
    files["data"] = str(csv)
    return files


def _records(data) -> list[dict]:
    rows = []
    for rec in data.astype(object).where(data.notna(), None).to_dict(orient="records"):
        rows.append({k: (int(v) if k == "year" and v is not None else v) for k, v in rec.items()})
    return rows
