"""Which command-line options apply to which mode: one table (:func:`rules`), checked in one place
(:func:`refuse_inapplicable`).

An option that does not apply to the chosen mode (a lateral law, a gear model, a gait, a
planning mode) would change nothing and say nothing; it is refused instead, naming the option,
its value, the mode in force, the modes it applies to and why. A command passes the modes in
force (``{"gait": "crawl", ...}``; from its own options or derived, e.g. the lateral law of a
``--params`` file); every rule whose mode is among them is checked against the options given on
the command line (click's parameter source: a default is never "given").
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import click

__all__ = ["MODE_KINDS", "Rule", "given_options", "inapplicable", "refuse_inapplicable", "rules"]


@dataclass(frozen=True)
class Rule:
    """Option ``param`` (click's parameter name) applies only where mode ``mode`` is one of
    ``values``; ``reasons`` may say, per other mode value, why it does not apply there."""

    param: str
    mode: str
    values: tuple[str, ...]
    reasons: Mapping[str, str] = field(default_factory=dict)


#: Mode kind -> how a value of it reads in a message ("{v}" is the value).
MODE_KINDS: dict[str, str] = {
    "gait": "the {v} gait",
    "lateral_law": "the {v} lateral law",
    "gear_model": "the {v} gear model",
    "plan_mode": "{v}",
    "refine": "{v}",
}

_TRADEOFF = ("--pareto", "--max-duration-s", "--max-energy-j", "--within-battery")
_PLAN_ALL = ("a single plan", "--compare", "--compare-modes", *_TRADEOFF)


def _plan_rules() -> tuple[Rule, ...]:
    pareto_cost = "the front is over energy and duration, whatever the cost"
    return (
        Rule(
            "cost",
            "plan_mode",
            ("a single plan", "--max-duration-s"),
            {
                "--compare": "it plans both a minimum-energy and a minimum-distance path",
                "--compare-modes": "--compare-modes plans its own three costs",
                "--pareto": pareto_cost,
                "--max-energy-j": "it is the fastest plan within the energy",
                "--within-battery": "it is the fastest plan within the battery",
            },
        ),
        Rule("tie_break", "plan_mode", ("a single plan", "--compare")),
        Rule(
            "refine",
            "plan_mode",
            ("a single plan",),
            {
                **{m: "refinement improves one lattice plan" for m in _PLAN_ALL[1:]},
                "--compare-modes": "the legwheel robot's mode plans carry discrete mode "
                "controls, which a continuous refinement would blur",
            },
        ),
        Rule(
            "refine_time_s",
            "refine",
            ("--refine",),
            {"a plan without --refine": "nothing is refined"},
        ),
        Rule("tradeoff_time_s", "plan_mode", _TRADEOFF, {"a single plan": "no label search runs"}),
        Rule("no_recharge", "plan_mode", ("a single plan", "--compare")),
    )


def _sim_rules() -> tuple[Rule, ...]:
    from locopower.sim import gait_table

    return (
        Rule("cornering_stiffness_per_rad", "lateral_law", ("slip-angle",)),
        Rule("slip_v_min_mps", "lateral_law", ("slip-angle",)),
        Rule("fds_k_mps_per_n", "lateral_law", ("fds",)),
        Rule("eta_back", "gear_model", ("coulomb",), {"constant": "eta_forward serves both ways"}),
        Rule("lateral_reach_m", "gait", ("crawl",)),
        Rule("ride_height_m", "gait", ("crawl",)),
        Rule("from_rest", "gait", ("skating",), {"crawl": "the crawl always starts standing"}),
        *(Rule(p.name, "gait", (p.gait,)) for p in gait_table.parameters()),
    )


_rules: tuple[Rule, ...] | None = None


def rules() -> tuple[Rule, ...]:
    """The table: every rule (built on first use, when the gait table is imported)."""
    global _rules
    if _rules is None:
        _rules = (*_plan_rules(), *_sim_rules())
    return _rules


def inapplicable(param: str, modes: Mapping[str, str]) -> str:
    """Why ``param`` does not apply to ``modes`` (empty if it does, or if no rule covers it):
    e.g. a ``calibrate --fit`` name of another lateral law than the one in force."""
    for rule in rules():
        if rule.param == param and rule.mode in modes and modes[rule.mode] not in rule.values:
            allowed = " or ".join(_phrase(rule.mode, v) for v in rule.values)
            return (
                f"it does not apply to {_phrase(rule.mode, modes[rule.mode])}: it applies to "
                f"{allowed} only"
            )
    return ""


def given_options(ctx: click.Context) -> set[str]:
    """Names of ``ctx``'s parameters given on the command line (or the environment)."""
    src = click.core.ParameterSource
    return {
        name
        for name in ctx.params
        if ctx.get_parameter_source(name) in (src.COMMANDLINE, src.ENVIRONMENT)
    }


def _flag(ctx: click.Context, name: str) -> tuple[str, bool]:
    for p in ctx.command.params:
        if p.name == name and isinstance(p, click.Option):
            return max(p.opts, key=len), bool(p.is_flag)
    return "--" + name.replace("_", "-"), False


def _phrase(kind: str, value: str) -> str:
    return MODE_KINDS.get(kind, "{v}").format(v=value)


def refuse_inapplicable(
    modes: Mapping[str, str],
    ctx: click.Context | None = None,
    given: Iterable[str] | None = None,
) -> None:
    """Raise :class:`~locopower.errors.ConfigError` if an option given on the command line does
    not apply to the modes in force.

    Parameters
    ----------
    modes
        Mode kind (a key of :data:`MODE_KINDS`) -> its value in force, e.g. ``{"gait":
        "skating"}``; only rules of these kinds are checked.
    ctx
        The command's click context (default: the current one).
    given
        Parameter names given (default: :func:`given_options` of ``ctx``).
    """
    from locopower.errors import ConfigError

    ctx = ctx or click.get_current_context()
    given = set(given_options(ctx) if given is None else given)
    wrong = []
    for rule in rules():
        if rule.param not in given or rule.mode not in modes:
            continue
        now = modes[rule.mode]
        if now in rule.values:
            continue
        flag, is_flag = _flag(ctx, rule.param)
        value = ctx.params.get(rule.param)
        text = flag if is_flag or value is None else f"{flag} {value}"
        allowed = " or ".join(_phrase(rule.mode, v) for v in rule.values)
        reason = rule.reasons.get(now)
        wrong.append(
            f"{text} does not apply to {_phrase(rule.mode, now)}"
            + (f" ({reason})" if reason else "")
            + f": it applies to {allowed} only"
        )
    if wrong:
        raise ConfigError("; ".join(wrong) + "; leave it out.")
