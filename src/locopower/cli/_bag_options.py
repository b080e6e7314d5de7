"""ROS bag options shared by ``fit`` and ``measure`` (``locopower.rosbag`` is imported lazily)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import click

from locopower.cli._common import echo_table, emit_json

BAG_KEYS = ("bags", "topics_file", "topic", "leg", "time_source", "list_topics")


def bag_options(*, multiple: bool, keys: str) -> Callable[[Callable], Callable]:
    """Add --bag, --topics, --topic, --leg (fit only), --time and --list-topics."""

    def decorate(f: Callable) -> Callable:
        opts = [
            click.option(
                "--bag",
                "bags",
                multiple=True,
                type=click.Path(),
                help="ROS bag: ROS 1 .bag, ROS 2 bag folder (SQLite or MCAP), .db3 or .mcap"
                + (
                    "; repeat for one bag per trial (trial id = bag name)."
                    if multiple
                    else " (instead of LOG)."
                ),
            ),
            click.option(
                "--topics",
                "topics_file",
                type=click.Path(dir_okay=False),
                help="YAML file naming the bag's topics (keys: topics, legs, time, "
                "discharge_current; see README).",
            ),
            click.option(
                "--topic",
                multiple=True,
                metavar="KEY=TOPIC[:FIELD]",
                help=f"Topic of one quantity, overrides --topics; KEY: {keys}.",
            ),
        ]
        if multiple:
            opts.append(
                click.option(
                    "--leg",
                    multiple=True,
                    metavar="JOINT=LEG",
                    help="Leg 1-6 (or 'ignore') of a JointState joint (default: the digit "
                    "1-6 in its name).",
                )
            )
        opts += [
            click.option(
                "--time",
                "time_source",
                type=click.Choice(["header", "log"]),
                default=None,
                help="Bag time stamps: message header.stamp [default] or the record time.",
            ),
            click.option(
                "--list-topics",
                is_flag=True,
                help="Print each bag's topics (type, count, duration [s]) and exit.",
            ),
        ]
        for opt in reversed(opts):
            f = opt(f)
        return f

    return decorate


def split_bag_kwargs(kwargs: dict[str, Any]) -> dict[str, Any]:
    """Pop the bag options from a command's keyword arguments."""
    return {k: kwargs.pop(k, None) for k in BAG_KEYS}


def refuse_bag_options_without_bag(bag: dict[str, Any]) -> None:
    from locopower.errors import ConfigError

    if bag["bags"]:
        return
    for key, opt in (
        ("topics_file", "--topics"),
        ("topic", "--topic"),
        ("leg", "--leg"),
        ("time_source", "--time"),
        ("list_topics", "--list-topics"),
    ):
        if bag.get(key):
            raise ConfigError(f"{opt} applies to ROS bags only; add --bag PATH or drop {opt}.")


def mapping(bag: dict[str, Any]):
    """The :class:`~locopower.rosbag.mapping.BagMapping` the options describe."""
    from dataclasses import replace

    from locopower.rosbag.mapping import load_mapping

    m = load_mapping(bag["topics_file"], bag["topic"] or (), bag.get("leg") or ())
    return replace(m, time=bag["time_source"]) if bag["time_source"] else m


def list_topics(bags: Sequence[str], as_json: bool) -> None:
    """Print the topics of every bag (``--list-topics``)."""
    from locopower.rosbag import topic_table

    tables = {str(b): topic_table(b) for b in bags}
    if as_json:
        emit_json({b: t.to_dict("records") for b, t in tables.items()})
        return
    for b, t in tables.items():
        click.echo(f"{b}:")
        rows = t.drop(columns=["start_s"]).to_dict("records")
        for r in rows:
            r["duration_s"] = f"{r['duration_s']:.3f}"
            r["rate_hz"] = "-" if r["rate_hz"] != r["rate_hz"] else f"{r['rate_hz']:.4g}"
        echo_table(rows)
