"""XRL energy-optimal planning: energy vs distance on the field scenario, limits, battery."""

from __future__ import annotations

from typing import Any

import pandas as pd

from locopower.report.model import ReportSettings
from locopower.report.writer import SectionWriter

KEY = "xrl_planning"
TITLE = "XRL hexapod: minimum-energy versus minimum-distance paths (SBMPO)"
CODE = ("locopower.planning", "locopower.xrl")
BESIDE = True  # no simulation, single-threaded: runs beside the simulation studies
RECREATES = (
    "[1] Fig. 9: minimum-energy versus minimum-distance paths (SBMPO); the power limits, "
    "battery and recharging are this project's extensions"
)

_POWER_LIMITS_W = (None, 20.0, 12.0)


def params(settings: ReportSettings) -> dict[str, Any]:
    return {"scenario": "E", "recharge_scenario": "E-recharge", "power_limits_w": _POWER_LIMITS_W}


def _row(label: str, outcome: Any, **extra: Any) -> dict[str, Any]:
    from locopower.planning.scenarios.running import SUMMARY_KEYS

    s = outcome.summary()
    return {"plan": label, **{k: s[k] for k in SUMMARY_KEYS}, **extra}


def run(w: SectionWriter, settings: ReportSettings) -> None:
    import matplotlib.pyplot as plt

    from locopower.errors import ConfigError
    from locopower.planning.models import get_robot
    from locopower.planning.scenarios.loading import load_scenario, scenario_from_dict
    from locopower.planning.scenarios.running import (
        compare_scenario,
        plan_scenario,
        plot_recharge,
        reachable_goals_for,
        recharge_scenario,
    )

    scen = load_scenario("E")
    robot = get_robot(scen.model_name)  # the registry: one place for every robot's facts
    if not robot.power_model:
        raise ConfigError(
            f"the planning section needs a robot with a power model; scenario E uses "
            f"{robot.name!r} ({robot.description})."
        )
    w.text(f"Scenario E: {scen.description}")
    w.text(
        f"Robot model {robot.name} (registered): {robot.description} ({robot.n_states} states, "
        f"{robot.n_controls} controls, power model)."
    )
    cmp = compare_scenario(scen)
    fig, ax = plt.subplots(figsize=(10, 7), layout="constrained")
    cmp.plot(ax=ax)
    w.figure(fig, "paths_energy_vs_distance",
             "Minimum-energy (solid) and minimum-distance (dashed) paths on scenario E, coloured "
             "by total power.", cmp.to_dataframe())  # fmt: skip

    rows = [
        _row("minimum energy", cmp.energy, straight="limit", tie_break="time"),
        _row("minimum distance (ties: fastest)", cmp.distance, straight="limit", tie_break="time"),
        _row(
            "minimum distance (ties: cheapest)",
            plan_scenario(scen, "distance", tie_break="energy"),
            straight="limit",
            tie_break="energy",
        ),
        _row(
            "minimum energy, straight = gentlest arc",
            plan_scenario(scen.with_robot(straight="gentlest-arc"), "energy"),
            straight="gentlest-arc",
            tie_break="time",
        ),
        _row("minimum time", plan_scenario(scen, "time"), straight="limit", tie_break="energy"),
    ]
    w.table(pd.DataFrame(rows), "tradeoff", "Trade-off on scenario E")
    w.headline(
        f"minimum energy saves {cmp.energy_saving_pct:.1f} % energy for "
        f"{cmp.extra_distance_pct:.1f} % extra distance (scenario E)"
    )
    w.text(
        f"Minimum energy saves {cmp.energy_saving_pct:.1f} % energy for "
        f"{cmp.extra_distance_pct:.1f} % extra distance against the minimum-distance plan whose "
        "equally short speed choices are broken by the fastest gait. A minimum-distance objective "
        "is indifferent to speed: breaking its ties by energy instead shrinks the saving to the "
        "route alone (row 3). The slowest gait is the cheapest per metre for this model."
    )

    limit_rows = []
    for limit in _POWER_LIMITS_W:
        raw = dict(scen.raw)
        if limit is not None:
            raw["power_limits"] = {"max_total_power_w": limit}
        out = plan_scenario(scenario_from_dict(raw, source="E with power limit"), "distance")
        limit_rows.append(
            _row(
                "minimum distance (ties: fastest)",
                out,
                max_total_power_limit_w=limit if limit is not None else float("inf"),
                peak_power_w=float(out.edge_power_w.max()),
            )
        )
    caption = "Total power limit: controls above it are excluded, so the plan slows down"
    w.table(pd.DataFrame(limit_rows), "power_limits", caption)

    if scen.battery is not None:
        bat = [
            {"plan": name, **o.battery.to_dict()}
            for name, o in (("minimum energy", cmp.energy), ("minimum distance", cmp.distance))
        ]
        w.table(pd.DataFrame(bat), "battery", "Can the plan be completed on the scenario battery?")
        goals = [(x, y) for x, y in ((10.0, 10.0), (25.0, 5.0), (30.0, 12.0), (40.0, 30.0))]
        reach = reachable_goals_for(scen, goals)
        w.table(pd.DataFrame([r.to_dict() for r in reach]), "range_query",
                "Range query: which goals the battery reaches (minimum-energy plans)")  # fmt: skip

    rc_scen = load_scenario("E-recharge")
    rc = recharge_scenario(rc_scen)
    fig, ax = plt.subplots(figsize=(10, 7), layout="constrained")
    plot_recharge(rc, ax=ax)
    w.figure(fig, "recharging", f"Scenario E-recharge: {rc_scen.description}",
             rc.to_dataframe())  # fmt: skip
    d = rc.to_dict()
    outcome = {
        "direct": "the battery reaches the goal without charging",
        "via stations": "the battery alone cannot reach the goal, so the plan recharges at "
        "stations on the way",
        "infeasible": "the goal cannot be reached even with the stations",
    }.get(d["status"], f"status {d['status']!r}")
    w.text(
        f"Recharging ({d['minimise']} minimised): {outcome} (status {d['status']!r}); stations "
        "visited "
        f"{', '.join(d['stations_visited']) or 'none'}, total energy {d['total_energy_j']:.0f} J, "
        f"driving {d['driving_time_s']:.0f} s, charging {d['charging_time_s']:.0f} s."
    )
    w.table(rc.to_dataframe(), "recharge_legs", "Legs of the recharging plan")
