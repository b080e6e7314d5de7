"""``locopower check-plan``: a logged run of a plan against the plan's predictions."""

from __future__ import annotations

import click

from locopower.cli._bag_options import bag_options, refuse_bag_options_without_bag, split_bag_kwargs
from locopower.cli._check_plan_output import print_check, public, write
from locopower.cli._common import FLOAT, emit_json, json_option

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
--refit --logs SUMMARY [--logs SUMMARY ...] refits instead the model's coefficients on the run
and the training logs it came from (per-trial side powers, the tables `fit --summary` reads):
one weighted least squares, the run's edges on the total power, the logs on each side's;
--logs-weight W in (0, 1] discounts the logs for a robot that changed since (1: the same
robot). Prints each coefficient before and after, and the re-plan's energy by both models.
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
    "--logs",
    "logs_files",
    multiple=True,
    type=click.Path(dir_okay=False),
    help="--refit: training logs of the model (summary table, CSV/Parquet; repeatable).",
)
@click.option(
    "--logs-weight",
    type=FLOAT,
    default=None,
    help="--refit --logs: weight of the logs in (0, 1] [default: 1, the same robot].",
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
    logs_files,
    logs_weight,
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
    if (logs_files or logs_weight is not None) and not refit:
        opt = "--logs" if logs_files else "--logs-weight"
        raise ConfigError(f"{opt} applies to --refit only; add --refit or drop {opt}.")
    if logs_weight is not None and not logs_files:
        raise ConfigError("--logs-weight weighs the --logs; give --logs FILE or drop it.")
    logs = _read_logs(logs_files) if logs_files else None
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
        replan = _refit(check, schedule, executed, logs, logs_weight)
        doc["refit"] = replan
    files: list[str] = []
    if out_dir:
        files = write(check, out_dir, doc)
        doc["files"] = files
    if as_json:
        emit_json(public(doc))
        return
    print_check(check, doc)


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


def _read_logs(files):
    """The training logs: summary tables (as `fit --summary` reads them), stacked."""
    import pandas as pd

    from locopower.xrl.logs import load_summary

    tables = [load_summary(f) for f in files]
    if len(tables) == 1:
        return tables[0]
    return load_summary(pd.concat(tables, ignore_index=True).drop(columns="trial"))


def _refit(check, schedule, executed, logs=None, logs_weight=None) -> dict:
    from locopower.errors import ConfigError
    from locopower.planning.execution.refit import fit_correction, replan_rest

    model = schedule.model
    if model is None:
        raise ConfigError(
            f"--refit corrects an XRL power model; the plan's robot is "
            f"{schedule.meta.get('robot')!r}. Drop --refit."
        )
    c = check.complete
    args = (
        model,
        c["speed_mps"].to_numpy(),
        c["turn_radius_m"].to_numpy(),
        c["measured_duration_s"].to_numpy(),
        c["measured_energy_j"].to_numpy(),
    )
    if logs is not None:
        from locopower.planning.execution.joint_refit import fit_joint

        corr = fit_joint(
            *args,
            c["noise_pct"].to_numpy(),
            logs,
            logs_weight=1.0 if logs_weight is None else logs_weight,
            source=executed.source,
        )
    else:
        corr = fit_correction(*args, source=executed.source)
    s = check.summary
    reached = bool(s["reached_goal"])
    if not executed.has_pose and not reached:
        raise ConfigError(
            "--refit re-plans from the last logged pose, but the run logs no pose and did not "
            "finish the plan; log x_m, y_m (and yaw_rad) or drop --refit."
        )
    first_missing = (s["truncated"] or {}).get("first_edge_not_covered", schedule.n_edges)
    rp = replan_rest(schedule, corr, s["last_pose"], reached, first_missing)
    out = {"method": "joint" if logs is not None else "two-factor"}
    out |= {"correction": corr.to_dict(), **rp.to_dict()}
    out["_model"] = corr.model
    out["_outcome"] = rp.outcome
    return out
