"""Options shared by the simulation study commands (``sweep``, ``optimize``)."""

from __future__ import annotations

import click

duration_option = click.option(
    "--duration-s",
    type=float,
    default=None,
    help="Simulated time per run [s] (default: the simulation's, 10 gait periods, >= 20 s).",
)
negative_power_option = click.option(
    "--negative-power",
    type=click.Choice(["count", "clip"]),
    default="count",
    show_default=True,
    help="Regenerated electrical power in power_e_w and eps_e: count it (recovered) or clip it "
    "to zero (burnt).",
)
workers_option = click.option(
    "--workers",
    type=int,
    default=None,
    help="Local worker processes (default: the number of CPUs; 1 runs in this process).",
)
scheduler_option = click.option(
    "--scheduler",
    default=None,
    metavar="ADDRESS",
    help="Run on a Dask distributed cluster (e.g. tcp://host:8786) instead of local processes.",
)
mixed_settings_option = click.option(
    "--mixed-settings",
    is_flag=True,
    help="Let the output folder's table hold rows run with other settings (seed, duration, "
    "options, version), told apart by settings_hash; by default such a folder is refused.",
)
