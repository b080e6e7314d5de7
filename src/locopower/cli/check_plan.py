"""``locopower check-plan``: a logged run of a plan against the plan's predictions."""

from __future__ import annotations

import click

from locopower.cli._bag_options import bag_options, refuse_bag_options_without_bag, split_bag_kwargs
from locopower.cli._common import FLOAT, echo_table, emit_json, json_option

_HELP = """Compare a logged RUN of a plan with the plan in PLAN_DIR (from `plan ... --out DIR`).

\b
RUN: a CSV or Parquet table, one row per sample: time_s, power_w (the power the model
predicts, XRL: total motor power) or voltage_v and current_a (battery power), and where
logged the pose x_m, y_m [, yaw_rad] in the plan's map frame and speed_mps; or a ROS bag with
--bag (battery + odometry topics, mapped as for `measure`).

\b
The run is aligned with the plan by time, and by position where a pose is logged (time offset,
progress along the path). Prints per edge and in total the predicted and measured energy [J],
duration [s], distance [m], the cross-track error [m] of the executed path, whether the total
energy is within the power model's held-out error (from the model file; --tolerance-pct
otherwise) and which edges carry the difference (by turn radius and speed, and the two-factor
correction: straight-line part x s_base, turning part x s_turn). A run in another frame or off
the path is refused; a truncated run is reported with the edges it does not cover.

\b
--refit corrects the model on the run (the two factors) and re-plans the rest of the mission
from the last logged pose (the whole mission when the run reached the goal) with it.
--out DIR writes check.png (map, cumulative energy, residual per edge), check_edges.csv,
check_groups.csv, check.json (and with --refit model_corrected.json, replan.csv).
"""


@click.command("check-plan", help=_HELP)
@click.argument("plan_dir", type=click.Path())
@click.argument("run", required=False, type=click.Path())
@bag_options(multiple=False, keys="battery, voltage, current, odometry")
@click.option(
    "--plan-source",
    type=click.Choice(["auto", "csv", "bag"]),
    default="auto",
    show_default=True,
    help="Read the plan from schedule.csv or from the command bag schedule_bag/ "
    "(auto: the CSV when present).",
)
@click.option(
    "--align",
    type=click.Choice(["auto", "time", "pose"]),
    default="auto",
    show_default=True,
    help="Align by pose where logged (auto), by time only, or by pose (refused without one).",
)
@click.option(
    "--time-offset-s",
    type=FLOAT,
    default=None,
    help="Plan start in run time after the first sample [s] (default: estimated from "
    "the pose, else 0).",
)
@click.option(
    "--align-start",
    is_flag=True,
    help="Move and rotate the logged pose so it starts at the plan's start pose.",
)
@click.option(
    "--start-tolerance-m",
    type=FLOAT,
    default=1.0,
    show_default=True,
    help="Largest distance of the run's first position from the plan's start [m].",
)
@click.option(
    "--max-cross-track-m",
    type=FLOAT,
    default=1.5,
    show_default=True,
    help="Largest median cross-track error of a run that follows the plan [m].",
)
@click.option(
    "--tolerance-pct",
    type=FLOAT,
    default=None,
    help="Allowed total energy error [%] (default: the model's held-out error).",
)
@click.option(
    "--refit",
    is_flag=True,
    help="Correct the model on the run and re-plan the rest of the mission with it.",
)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="Folder for the figure, CSVs and JSON.",
)
@json_option
def command(
    plan_dir,
    run,
    plan_source,
    align,
    time_offset_s,
    align_start,
    start_tolerance_m,
    max_cross_track_m,
    tolerance_pct,
    refit,
    out_dir,
    as_json,
    **kwargs,
) -> None:
    from locopower.errors import ConfigError
    from locopower.planning.execution import CheckConfig, check_plan, read_run

    bag = split_bag_kwargs(kwargs)
    refuse_bag_options_without_bag(bag)
    if bag["bags"] and len(bag["bags"]) > 1:
        raise ConfigError("check-plan reads one run: give --bag once.")
    if bag["bags"] and run is not None:
        raise ConfigError(f"give the run as RUN ({run!r}) or as --bag, not both.")
    if bag["bags"] and bag["list_topics"]:
        from locopower.cli._bag_options import list_topics

        list_topics(bag["bags"], as_json)
        return
    if run is None and not bag["bags"]:
        raise ConfigError("missing RUN: give a run log (CSV/Parquet) or --bag PATH.")
    cfg = CheckConfig(
        align=align,
        time_offset_s=time_offset_s,
        align_start=align_start,
        start_tolerance_m=start_tolerance_m,
        max_cross_track_m=max_cross_track_m,
        tolerance_pct=tolerance_pct,
    )
    schedule = load_schedule(plan_dir, plan_source)
    if bag["bags"]:
        from locopower.cli._bag_options import mapping
        from locopower.rosbag.command_bag import read_run_bag

        table = read_run_bag(bag["bags"][0], mapping(bag))
        executed = read_run(table)
    else:
        executed = read_run(run)
    check = check_plan(schedule, executed, cfg)
    doc = check.to_dict()
    replan = None
    if refit:
        replan = _refit(check, schedule, executed)
        doc["refit"] = replan
    files: list[str] = []
    if out_dir:
        files = _write(check, out_dir, doc)
        doc["files"] = files
    if as_json:
        emit_json(_public(doc))
        return
    _print(check, doc)


def load_schedule(plan_dir, plan_source):
    from pathlib import Path

    from locopower.errors import DataError
    from locopower.planning.execution.schedule import SCHEDULE_CSV, CommandSchedule, read_schedule

    d = Path(plan_dir)
    bag = d / "schedule_bag"
    if plan_source == "bag" or (
        plan_source == "auto" and not (d / SCHEDULE_CSV).is_file() and bag.exists()
    ):
        if not bag.exists():
            raise DataError(
                f"plan folder {str(d)!r} has no command bag schedule_bag/; write it with "
                "`locopower plan ... --out DIR --format rosbag2` or use --plan-source csv."
            )
        from locopower.rosbag.command_bag import read_command_bag

        edges, path, meta = read_command_bag(bag)
        return CommandSchedule(edges, path, meta)
    return read_schedule(d)


def _refit(check, schedule, executed) -> dict:
    from locopower.errors import ConfigError
    from locopower.planning.execution.refit import fit_correction, replan_rest

    model = schedule.model
    if model is None:
        raise ConfigError(
            f"--refit corrects an XRL power model; the plan's robot is "
            f"{schedule.meta.get('robot')!r}. Drop --refit."
        )
    c = check.complete
    corr = fit_correction(
        model,
        c["speed_mps"].to_numpy(),
        c["turn_radius_m"].to_numpy(),
        c["measured_duration_s"].to_numpy(),
        c["measured_energy_j"].to_numpy(),
        source=executed.source,
    )
    s = check.summary
    reached = bool(s["reached_goal"])
    if not executed.has_pose and not reached:
        raise ConfigError(
            "--refit re-plans from the last logged pose, but the run logs no pose and did not "
            "finish the plan; log x_m, y_m (and yaw_rad) or drop --refit."
        )
    first_missing = (s["truncated"] or {}).get("first_edge_not_covered", schedule.n_edges)
    rp = replan_rest(schedule, corr, s["last_pose"], reached, first_missing)
    out = {"correction": corr.to_dict(), **rp.to_dict()}
    out["_model"] = corr.model
    out["_outcome"] = rp.outcome
    return out


def _write(check, out_dir, doc) -> list[str]:
    import matplotlib.pyplot as plt

    from locopower.jsonio import to_json
    from locopower.outdir import ensure_out_dir

    out = ensure_out_dir(out_dir, option="--out")
    files = []
    p = out / "check_edges.csv"
    check.edges.to_csv(p, index=False)
    files.append(str(p))
    p = out / "check_groups.csv"
    check.groups.to_csv(p, index=False)
    files.append(str(p))
    axes = check.plot(world_plot=_world_plot(check.schedule))
    fig = axes[0].figure
    fig.tight_layout()
    p = out / "check.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    files.append(str(p))
    rf = doc.get("refit")
    if rf is not None:
        p = out / "model_corrected.json"
        rf["_model"].save(p)
        files.append(str(p))
        p = out / "replan.csv"
        rf["_outcome"].to_dataframe().to_csv(p, index=False)
        files.append(str(p))
    p = out / "check.json"
    files.append(str(p))
    p.write_text(to_json(_public(doc) | {"files": files}) + "\n")
    return files


def _world_plot(schedule):
    """The scenario's obstacles, when the scenario still loads (else no map background)."""
    try:
        from locopower.planning.scenarios.loading import load_scenario

        src = schedule.meta.get("scenario_source") or schedule.meta.get("scenario")
        return load_scenario(src).world.plot
    except Exception:
        return None


def _public(doc: dict) -> dict:
    out = dict(doc)
    if "refit" in out:
        out["refit"] = {k: v for k, v in out["refit"].items() if not k.startswith("_")}
    return out


def _num(v, fmt=".4g"):
    return "-" if v is None else format(v, fmt)


def _print(check, doc) -> None:
    s = check.summary
    label = " (SYNTHETIC run)" if s["run_synthetic"] else ""
    click.echo(f"plan {s['scenario']} vs run {s['run']}{label}")
    a = s["alignment"]
    click.echo(
        f"aligned by {a['mode']}: time offset {a['time_offset_s']:.3g} s; {s['edges_complete']} of "
        f"{s['edges']} edges complete; power from {s['power_source']}"
    )
    rows = [
        {
            "quantity": "energy_j",
            "predicted": _num(s["predicted_energy_j"]),
            "measured": _num(s["measured_energy_j"]),
            "diff_pct": _num(s["residual_energy_pct"], "+.2f"),
        },
        {
            "quantity": "duration_s",
            "predicted": _num(s["predicted_duration_s"]),
            "measured": _num(s["measured_duration_s"]),
            "diff_pct": _num(_pct(s["measured_duration_s"], s["predicted_duration_s"]), "+.2f"),
        },
        {
            "quantity": "distance_m",
            "predicted": _num(s["predicted_distance_m"]),
            "measured": _num(s["measured_distance_m"]),
            "diff_pct": _num(_pct(s["measured_distance_m"], s["predicted_distance_m"]), "+.2f"),
        },
    ]
    echo_table(rows)
    if s["cross_track_rms_m"] is not None:
        click.echo(
            f"cross-track error: rms {s['cross_track_rms_m']:.3g} m, max "
            f"{s['cross_track_max_m']:.3g} m"
        )
    click.echo(
        f"per-edge noise level (median): {_num(s['noise_pct_median'], '.2f')} %; edges off by "
        f"more than 4x their noise (and 1 %): {s['significant_edges']}"
    )
    if s["within_tolerance"] is not None:
        click.echo(
            f"verdict: measured energy {'WITHIN' if s['within_tolerance'] else 'OUTSIDE'} the "
            f"{s['tolerance_pct']:.3g} % tolerance ({s['tolerance_source']})"
        )
    if len(check.groups):
        g = check.groups[
            [
                "by",
                "group",
                "edges",
                "predicted_energy_j",
                "measured_energy_j",
                "residual_pct",
                "excess_share_pct",
            ]
        ]
        echo_table(g.to_dict("records"))
    if "correction" in s:
        c = s["correction"]
        click.echo(
            f"correction fitted on the run: straight-line part x{c['s_base']:.4g}, turning part "
            f"x{c['s_turn']:.4g} (edge energies: {c['fit_error_pct']:.2f} % fit, "
            f"{c['held_out_error_pct']:.2f} % leave-one-out)"
        )
    for n in check.notes:
        click.echo(f"note: {n}")
    rf = doc.get("refit")
    if rf is not None:
        new, old = rf["new"], rf["old_rest"]
        where = (
            "the plan's start (the run reached the goal)"
            if rf["from_start"]
            else ("the last logged pose ({:.3g}, {:.3g}, {:.3g})".format(*rf["start"]))
        )
        click.echo(f"re-plan with the corrected model from {where}:")
        echo_table(
            [
                {
                    "plan": "old rest",
                    "status": "-",
                    "energy_j (old model)": _num(old["energy_j"]),
                    "energy_j (corrected)": _num(old["energy_corrected_j"]),
                    "distance_m": _num(old["distance_m"]),
                    "duration_s": _num(old["duration_s"]),
                    "edges": old["edges"],
                    "turning_edges": _num(old["turning_edges"], "d"),
                },
                {
                    "plan": "re-plan",
                    "status": new["status"],
                    "energy_j (old model)": "-",
                    "energy_j (corrected)": _num(new["energy_j"]),
                    "distance_m": _num(new["distance_m"]),
                    "duration_s": _num(new["duration_s"]),
                    "edges": new["edges"],
                    "turning_edges": new["turning_edges"],
                },
            ]
        )
        ch = rf["energy_change_vs_old_rest_pct"]
        click.echo(
            f"re-plan vs old rest (both with the corrected model): {_num(ch, '+.2f')} % energy"
        )
    for f in doc.get("files", []):
        click.echo(f"wrote {f}")


def _pct(m, p):
    return None if m is None or not p else 100.0 * (m - p) / p
