"""``locopower scenarios``: list the built-in planning scenarios."""

from __future__ import annotations

import click

from locopower.cli._common import echo_table, emit_json, json_option


@click.command(
    "scenarios",
    help="List the built-in planning scenarios (name, robot model, default cost, stations, "
    "one-line description). Plan one with `locopower plan NAME`; copy its file (--json shows "
    "the path) as a template for your own.",
)
@json_option
def command(as_json: bool) -> None:
    from locopower.planning.scenario import builtin_scenario_info

    info = builtin_scenario_info()
    if as_json:
        emit_json(info)
        return
    echo_table(info, ["name", "model", "cost", "stations", "description"])
