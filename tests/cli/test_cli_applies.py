"""One table says which option applies to which mode (cli/_applies.py, issue 27).

Oracles: every rule names an option that exists on a command and a mode kind the message
knows; a rule's option given in a mode outside its list is refused naming the option, its
value, the mode in force and the modes it applies to, and accepted inside the list (click's
parameter source: a default is never "given").
"""

from __future__ import annotations

import importlib

import click
import pytest

from locopower.cli import _applies
from locopower.cli.main import COMMANDS
from locopower.errors import ConfigError


def _all_params() -> set[str]:
    names: set[str] = set()
    for module, _ in COMMANDS.values():
        cmd = importlib.import_module(module).command
        names |= {p.name for p in cmd.params}
    return names


def test_every_rule_names_a_real_option_and_a_known_mode():
    params = _all_params()
    for rule in _applies.rules():
        assert rule.param in params, rule
        assert rule.mode in _applies.MODE_KINDS, rule
        assert rule.values, rule
        assert set(rule.reasons) - set(rule.values) == set(rule.reasons), rule  # reasons: others


@click.command()
@click.option("--lateral-law", default=None)
@click.option("--cornering-stiffness-per-rad", type=float, default=None)
@click.option("--refine-time-s", type=float, default=0.5)
def _probe(lateral_law, cornering_stiffness_per_rad, refine_time_s):
    law = lateral_law or "slip-angle"
    _applies.refuse_inapplicable({"lateral_law": law, "refine": "a plan without --refine"})


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (
            ["--lateral-law", "rigid", "--cornering-stiffness-per-rad", "99"],
            ["--cornering-stiffness-per-rad 99.0", "rigid lateral law", "slip-angle lateral law"],
        ),
        (
            ["--refine-time-s", "0.5"],
            ["--refine-time-s 0.5", "without --refine"],
        ),  # given = default
    ],
)
def test_an_option_outside_its_modes_is_refused(args, needles):
    with pytest.raises(ConfigError) as exc:
        _probe.main(args, standalone_mode=False)
    for n in needles:
        assert n in str(exc.value), str(exc.value)


@pytest.mark.parametrize(
    "args", [[], ["--cornering-stiffness-per-rad", "9"], ["--lateral-law", "rigid"]]
)
def test_an_option_inside_its_modes_or_left_out_is_accepted(args):
    _probe.main(args, standalone_mode=False)  # no error; --refine-time-s defaulted is not "given"
