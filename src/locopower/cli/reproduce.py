"""``locopower reproduce``: regenerate every study into one HTML report."""

from __future__ import annotations

import sys

import click

from locopower.cli._common import INT, emit_json, json_option
from locopower.cli._sim_options import sim_params_options
from locopower.report.builder import section_index

_EPILOG = "\b\nSections (--section KEY; the report shows each key beside its title):\n" + "\n".join(
    f"  {key:15s} {title}" for key, title in section_index()
)


@click.command(name="reproduce", epilog=_EPILOG)
@click.option(
    "--out",
    "out_dir",
    default="report",
    show_default=True,
    type=click.Path(file_okay=False),
    help="Folder for index.html, the figures and their CSV data.",
)
@click.option(
    "--full", is_flag=True, help="Grids twice as fine as the original studies (about 4x longer)."
)
@click.option(
    "--fast", is_flag=True, help="Tiny grids and short runs (smoke test, a few minutes on 2 cores)."
)
@click.option(
    "--section",
    "sections",
    multiple=True,
    help="Only this section (repeatable; keys listed below). The other sections already in "
    "OUT are kept in index.html.",
)
@click.option("--no-cache", is_flag=True, help="Recompute every section even if unchanged.")
@click.option("--workers", type=click.IntRange(min=1), default=None, help="Simulation workers.")
@click.option("--seed", type=INT, default=0, show_default=True, help="Seed for synthetic data.")
@sim_params_options
@json_option
def command(
    out_dir: str,
    full: bool,
    fast: bool,
    sections: tuple[str, ...],
    no_cache: bool,
    workers: int | None,
    seed: int,
    as_json: bool,
    sim_params,
    robot,
) -> None:
    """Regenerate every figure and table of the original work and this project's extensions.

    Runs the XRL model fits (on the shipped synthetic logs), the power surface, minimum-energy
    versus minimum-distance planning on the field scenario, power-limit and battery examples, the
    Roller-Walker velocity trace, (d0, theta0) maps and one-parameter sweeps of the three specific
    resistances, the crawl gait, the mode table (skating and walking per surface) and the
    Gabrielli-von Karman chart. Writes OUT/index.html with
    every figure's data as CSV beside it. Sections whose inputs did not change are reused from
    OUT/.cache. The default run uses the original studies' resolution (224 MuJoCo runs; see
    the README's Timings for measured durations); --full doubles the grid resolution;
    --fast is a quick smoke test.
    """
    import os

    from locopower.errors import ConfigError
    from locopower.planning.backends.compiled.backend import ENV_BUILD
    from locopower.report.builder import build_report
    from locopower.report.model import ReportSettings

    if full and fast:
        raise ConfigError("--full and --fast exclude each other; pass at most one.")
    mode = "full" if full else ("fast" if fast else "default")
    # The report plans in one long process, where the JIT kernel's one-time load is paid once;
    # the ahead-of-time kernel (for later, short `plan` processes: ~20 s of CPU) is not built
    # in the background here, where it would compete with the simulations for the cores: the
    # first `locopower plan` starts that build (or `locopower build-kernel`).
    os.environ.setdefault(ENV_BUILD, "0")
    # a terminal gets progress bars (sections done of total, elapsed, estimate); a log file one
    # line per section; --json nothing on stderr
    bars = not as_json and sys.stderr.isatty()
    settings = ReportSettings(
        mode=mode,
        seed=seed,
        workers=workers,
        progress=bars,
        sim_params=sim_params,
        robot=robot,
    )

    def progress(line: str) -> None:
        click.echo(line, err=True)

    index = build_report(
        out_dir,
        settings,
        sections=list(sections) or None,
        use_cache=not no_cache,
        progress=None if (bars or as_json) else progress,
    )
    if as_json:
        emit_json({"index": str(index), "mode": mode})
    else:
        click.echo(f"Report written to {index}")
