"""``locopower plan``: plan a scenario with SBMPO (energy, distance or time), compare, battery."""

from __future__ import annotations

import click

from locopower.cli._common import FLOAT, echo_table, emit_json, ensure_out_dir, json_option
from locopower.cli._plan_modes import COMPARE_MODES_HELP, run_compare_modes
from locopower.cli._plan_schedule import (
    SCHEDULE_HELP,
    check_schedule_options,
    schedule_options,
    write_schedule,
)
from locopower.cli._plan_tradeoff import (
    TRADEOFF_HELP,
    print_bound,
    print_refined,
    refine_into,
    run_tradeoff,
    wants_tradeoff,
)

_HELP = """Plan a path for SCENARIO (a built-in name, see `locopower scenarios`, or a YAML file).

\b
Prints a summary: status, energy_j [J], distance_m [m], duration_s [s], expansions,
vertices, plan_time_s [s]; the battery check (feasible, remaining energy) when the
scenario has a battery; the recharging legs when it has charging stations.
energy_j is null for robots without a power model (unicycle, ackermann, double-integrator).

\b
--compare plans minimum-energy and minimum-distance paths on the same map and reports
both and energy_saving_pct = 100 (E_dist - E_energy) / E_dist and
extra_distance_pct = 100 (D_energy - D_dist) / D_dist. Minimum distance is indifferent
to speed; its ties are broken by --tie-break (default time: the fastest of the shortest).

\b
XRL: --straight chooses how straight motion is costed (the fitted curves never reach
rho = inf); with 'limit' gentle arcs can be cheaper than straight and plans may weave.

\b
--out DIR writes path.csv (one row per vertex: state, control, powers, energy), plan.png
(map, path coloured by total power) and summary.json; with --compare path_energy.csv,
path_distance.csv and compare.png; with stations recharge_legs.csv and recharge.png.
"""


@click.command("plan", help=_HELP + SCHEDULE_HELP + TRADEOFF_HELP + COMPARE_MODES_HELP)
@click.argument("scenario")
@click.option(
    "--cost",
    type=click.Choice(["energy", "distance", "time"]),
    default=None,
    help="Cost to minimise (default: the scenario's 'cost').",
)
@click.option(
    "--tie-break",
    type=click.Choice(["time", "energy", "distance", "none"]),
    default=None,
    help="Secondary cost ordering paths of equal cost (default: time for distance and energy, "
    "energy for time with the XRL).",
)
@click.option(
    "--compare", is_flag=True, help="Plan minimum energy AND minimum distance; report ratios."
)
@click.option(
    "--model",
    "model_file",
    type=click.Path(dir_okay=False),
    default=None,
    help="XRL model file from `locopower fit` (overrides the scenario's robot model).",
)
@click.option(
    "--straight",
    type=click.Choice(["limit", "gentlest-arc"]),
    default=None,
    help="How straight motion is costed: the power model's rho->inf limit, or as the gentlest "
    "tested arc (default: the scenario's).",
)
@click.option(
    "--heuristic",
    type=click.Choice(["straight", "field"]),
    default=None,
    help="The search's heuristic: 'straight' (straight-line distance x the least cost per "
    "metre, obstacles ignored; proven admissible) or 'field' (a grid distance field around the "
    "obstacles: fewer expansions behind walls, an estimate; the trade-off label searches keep "
    "the straight line). Default: the scenario's planner.heuristic.",
)
@click.option(
    "--compare-modes",
    is_flag=True,
    help="Leg-wheel robot: mixed-mode plan vs walking only vs skating wherever possible.",
)
@click.option("--no-recharge", is_flag=True, help="Skip planning through charging stations.")
@click.option(
    "--max-duration-s",
    type=FLOAT,
    default=None,
    help="Minimum-energy plan arriving within this duration [s] (exact on the lattice).",
)
@click.option(
    "--max-energy-j",
    type=FLOAT,
    default=None,
    help="Fastest plan drawing at most this motor energy [J] (exact on the lattice).",
)
@click.option(
    "--within-battery",
    is_flag=True,
    help="Fastest plan within the scenario battery's available energy.",
)
@click.option(
    "--tradeoff-time-s",
    type=FLOAT,
    default=300.0,
    show_default=True,
    help="Wall-time limit of the trade-off search [s]; then status time_limit with the plans "
    "found so far.",
)
@click.option(
    "--refine", is_flag=True, help="Refine the lattice plan continuously (controls, durations)."
)
@click.option(
    "--refine-time-s",
    type=FLOAT,
    default=0.5,
    show_default=True,
    help="Time budget of --refine [s] (anytime: the best valid plan found so far).",
)
@click.option(
    "--pareto",
    is_flag=True,
    help="Energy-time Pareto front (non-dominated plans, fastest to cheapest).",
)
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for path CSV(s), figure(s) and summary.json.")  # fmt: skip
@schedule_options
@json_option
def command(
    scenario, cost, tie_break, compare, model_file, straight, heuristic, compare_modes, no_recharge,
    max_duration_s, max_energy_j, within_battery, tradeoff_time_s, refine, refine_time_s, pareto,
    out_dir, schedule_format, command_topics, as_json
) -> None:  # fmt: skip
    from locopower.cli._applies import refuse_inapplicable
    from locopower.planning.scenarios.bounds import bound_work, lower_bound
    from locopower.planning.scenarios.loading import load_scenario
    from locopower.planning.scenarios.running import (
        compare_scenario,
        plan_scenario,
        recharge_scenario,
    )

    mode = _plan_mode(compare, compare_modes, max_duration_s, max_energy_j, within_battery,
                      pareto)  # fmt: skip
    refuse_inapplicable(
        {"plan_mode": mode, "refine": "--refine" if refine else "a plan without --refine"}
    )
    scen = _load(scenario, model_file, straight, load_scenario)
    if heuristic is not None:
        import dataclasses

        scen = dataclasses.replace(
            scen, planner=dataclasses.replace(scen.planner, heuristic=heuristic)
        )
    if refine and scen.model_name == "legwheel":
        from locopower.planning.scenarios.tradeoff import refine_outcome

        refine_outcome(scen, None)  # refuses legwheel before any planning (ConfigError)
    tradeoff = wants_tradeoff(max_duration_s, max_energy_j, within_battery, pareto)
    single = not (compare or compare_modes or tradeoff)
    check_schedule_options(schedule_format, command_topics, out_dir, single)
    out = ensure_out_dir(out_dir) if out_dir else None
    if compare_modes:  # its options and exclusivity: checked above (_plan_mode, _applies)
        run_compare_modes(scen, out, as_json, _write_csv, _save_fig)
        return
    if wants_tradeoff(max_duration_s, max_energy_j, within_battery, pareto):
        run_tradeoff(scen, cost, max_duration_s, max_energy_j, within_battery, pareto, out,
                     as_json, _write_csv, _save_fig, tradeoff_time_s)  # fmt: skip
        return
    doc: dict = {"scenario": scen.name, "model": scen.model_name}
    if scen.is_xrl:
        from locopower.planning.energy.minimum import min_energy_per_metre

        doc["straight"] = scen.robot.power.straight
        doc["excluded_controls"] = scen.excluded_controls
        doc["energy_per_metre"] = min_energy_per_metre(scen.robot).to_dict()
    files: list[str] = []
    if compare:
        cmp = compare_scenario(scen, tie_break)  # --cost with --compare: refused above
        _refuse_invalid(scen.name, cmp.energy.summary(), cmp.distance.summary())
        doc.update(cmp.to_dict())
        work = bound_work(cmp.energy.result.expansions)
        doc["energy"]["bound"] = lower_bound(scen, "energy", cmp.energy, work_budget=work)
        doc["distance"]["bound"] = lower_bound(scen, "distance", cmp.distance, work_budget=work)
        if out is not None:
            files += _write_csv(cmp.energy.to_dataframe(), out / "path_energy.csv")
            files += _write_csv(cmp.distance.to_dataframe(), out / "path_distance.csv")
            files += _save_fig(cmp.plot(), out / "compare.png")
    else:
        outcome = plan_scenario(scen, cost, tie_break)
        _refuse_invalid(scen.name, outcome.summary())
        doc.update(outcome.summary())
        doc["bound"] = lower_bound(
            scen, cost or scen.cost, outcome, work_budget=bound_work(outcome.result.expansions)
        )
        if refine:
            outcome = refine_into(doc, scen, outcome, cost, refine_time_s)
        if out is not None:
            files += _write_csv(outcome.to_dataframe(), out / "path.csv")
            files += _save_fig(outcome.plot(), out / "plan.png")
            files += write_schedule(outcome, scenario, out, schedule_format, command_topics)
    if scen.stations and not no_recharge:
        rc = recharge_scenario(scen)
        doc["recharge"] = rc.to_dict()
        if out is not None and rc.legs:
            from locopower.planning.scenarios.running import plot_recharge

            files += _write_csv(rc.to_dataframe(), out / "recharge_legs.csv")
            files += _save_fig(plot_recharge(rc), out / "recharge.png")
    if out is not None:
        from locopower.jsonio import to_json

        (out / "summary.json").write_text(to_json(doc) + "\n")
        files.append(str(out / "summary.json"))
        doc["files"] = files
    if as_json:
        emit_json(doc)
    else:
        _print_human(doc, compare)


def _plan_mode(compare, compare_modes, max_duration_s, max_energy_j, within_battery,
               pareto) -> str:  # fmt: skip
    """The planning mode the options choose (as :mod:`locopower.cli._applies` names it); more
    than one is refused."""
    chosen = [
        flag
        for flag, on in (
            ("--compare", compare),
            ("--compare-modes", compare_modes),
            ("--pareto", pareto),
            ("--max-duration-s", max_duration_s is not None),
            ("--max-energy-j", max_energy_j is not None),
            ("--within-battery", within_battery),
        )
        if on
    ]
    if len(chosen) > 1:
        from locopower.errors import ConfigError

        raise ConfigError(
            f"{', '.join(chosen)} are exclusive planning modes; give one (or none for a single "
            "plan)."
        )
    return chosen[0] if chosen else "a single plan"


def _refuse_invalid(name: str, *summaries: dict) -> None:
    """An ``invalid_*`` planner status is a bad input, not a result: exit 2 with its message.

    (``no_path`` and the limits are results and keep exit status 0.)
    """
    from locopower.errors import ConfigError

    for summ in summaries:
        if str(summ["status"]).startswith("invalid"):
            objective = f" ({summ['objective']})" if summ.get("objective") else ""
            raise ConfigError(
                f"scenario {name!r}: planner status {summ['status']}{objective}: {summ['message']}"
            )


def _load(name, model_file, straight, load_scenario):
    from locopower.xrl.model import XrlModel

    scen = load_scenario(name)
    if model_file is not None:
        scen = scen.with_robot(XrlModel.load(model_file))
    if straight is not None:
        from locopower.errors import ConfigError

        if not scen.is_xrl:
            raise ConfigError(
                f"--straight applies to robot model xrl; scenario {scen.name!r} uses "
                f"{scen.model_name!r}. Drop the option."
            )
        if scen.robot is not None and scen.robot.is_physics:
            raise ConfigError(
                f"--straight {straight}: the physics (skid-steer) power model has straight "
                "motion exactly; drop --straight (it applies to the empirical model)."
            )
        scen = scen.with_robot(straight=straight)
    return scen


def _write_csv(df, path) -> list[str]:
    df.to_csv(path, index=False)
    return [str(path)]


def _save_fig(ax, path) -> list[str]:
    import matplotlib.pyplot as plt

    ax.figure.tight_layout()
    ax.figure.savefig(path, dpi=120)
    plt.close(ax.figure)
    return [str(path)]


def _fmt(v):
    return "null" if v is None else v


def _print_human(doc: dict, compare: bool) -> None:
    keys = ("status", "energy_j", "distance_m", "duration_s", "expansions", "vertices",
            "plan_time_s")  # fmt: skip
    click.echo(f"scenario {doc['scenario']} ({doc['model']})")
    jpm = doc.get("energy_per_metre")
    if jpm is not None:
        click.echo(
            f"straight motion: {doc['straight']}; cheapest gait {jpm['energy_per_metre_j']:.4g} "
            f"J/m (f {jpm['f_hz']:.3g} Hz, {'straight' if jpm['straight'] else 'arc'})"
        )
        if jpm["weaving_cheaper"]:
            hint = (
                "; --straight gentlest-arc costs straight like the gentlest tested arc"
                if doc["straight"] == "limit"
                else ""
            )
            click.echo(
                f"note: gentle arcs ({jpm['arc_min_j_per_m']:.4g} J/m) are cheaper than straight "
                f"motion ({jpm['straight_min_j_per_m']:.4g} J/m) in this model, so minimum-energy "
                f"paths may weave{hint}."
            )
        if doc.get("excluded_controls"):
            click.echo(f"power limits exclude {doc['excluded_controls']} sampled controls")
    if compare:
        rows = []
        for which in ("energy", "distance"):
            s = doc[which]
            rows.append({"plan": f"min {which}", **{k: _fmt(s[k]) for k in keys}})
        echo_table(rows)
        e, d = doc["energy_saving_pct"], doc["extra_distance_pct"]
        click.echo(
            f"energy saved: {e:.1f} %   extra distance: {d:.1f} %   "
            f"(distance ties broken by {doc['distance']['tie_break']})"
            if e is not None and d is not None
            else "ratios unavailable (a plan failed)"
        )
        for which in ("energy", "distance"):
            print_bound(doc[which].get("bound"))
        for which in ("energy", "distance"):
            if "battery" in doc[which]:
                _print_battery(f"min {which}", doc[which]["battery"])
    else:
        echo_table([{k: _fmt(doc[k]) for k in ("objective", *keys)}])
        click.echo(doc["message"])
        print_bound(doc.get("bound"))
        print_refined(doc.get("refined"))
        if "battery" in doc:
            _print_battery("plan", doc["battery"])
    if "recharge" in doc:
        rc = doc["recharge"]
        if rc["status"] == "infeasible":
            click.echo(
                f"recharging ({rc['minimise']}): infeasible: no chain of charging stations keeps "
                "every leg within the battery's available energy; add stations or a larger battery."
            )
        else:
            click.echo(
                f"recharging ({rc['minimise']}): {rc['status']}, stations "
                f"{rc['stations_visited']}, total {_num(rc['total_energy_j'])} J, "
                f"{_num(rc['total_distance_m'])} m, driving {_num(rc['driving_time_s'])} s + "
                f"charging {_num(rc['charging_time_s'])} s"
            )
        if rc["legs"]:
            echo_table(rc["legs"])
    for f in doc.get("files", []):
        click.echo(f"wrote {f}")


def _num(v) -> str:
    return "-" if v is None else f"{v:.4g}"


def _print_battery(label: str, b: dict) -> None:
    if b["feasible"] is None:
        click.echo(f"battery ({label}): not checked (no path to the goal)")
        return
    if b["feasible"]:
        state = (
            f"{b['remaining_wh']:.4g} Wh left ({100 * b['remaining_charge_fraction']:.1f} % charge)"
        )
    else:  # a battery cannot go below empty: say how much is missing instead
        short_j = -b["margin_j"]
        state = f"short by {short_j:.4g} J ({short_j / 3600.0:.4g} Wh)"
    click.echo(
        f"battery ({label}): {'feasible' if b['feasible'] else 'NOT feasible'}: draws "
        f"{b['drawn_j']:.4g} J of {b['available_j']:.4g} J available; {state}"
    )
    if b.get("max_range_m") is not None:
        click.echo(f"battery range: at most {b['max_range_m']:.4g} m at the cheapest gait")
