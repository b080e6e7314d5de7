"""``synth-logs --kind executed --plan PLAN_DIR``: a SYNTHETIC run of a plan by another robot."""

from __future__ import annotations

import math

import click

from locopower.cli._common import FLOAT, NumberType

EXECUTED_HELP = """
\b
--kind executed --plan PLAN_DIR writes a SYNTHETIC run of the plan (from `locopower plan
... --out DIR`) as a robot different from the plan's model executes it:
executed_run.<csv|parquet> (or, --format rosbag2/rosbag1, a bag with /battery and /odom) and
executed_truth.json. The robot: --power-factor (all power), --turn-power-factor on turns of
radius <= --tight-turn-radius-m, --heading-drift-rps, --power-noise-pct, --pose-noise-m,
--sample-rate-hz, --stop-after-s (a truncated run), --seed. Check it with
`locopower check-plan PLAN_DIR executed_run.csv`.
"""

OPTION_NAMES = (
    "plan_dir",
    "power_factor",
    "turn_power_factor",
    "tight_turn_radius_m",
    "heading_drift_rps",
    "power_noise_pct",
    "pose_noise_m",
    "stop_after_s",
)


def executed_options(f):
    opts = [
        click.option(
            "--plan",
            "plan_dir",
            type=click.Path(),
            default=None,
            help="--kind executed: the plan folder to execute.",
        ),
        click.option(
            "--power-factor",
            type=FLOAT,
            default=1.0,
            show_default=True,
            help="--kind executed: factor on every edge's power.",
        ),
        click.option(
            "--turn-power-factor",
            type=FLOAT,
            default=1.0,
            show_default=True,
            help="--kind executed: extra factor on turning edges' power.",
        ),
        click.option(
            "--tight-turn-radius-m",
            type=NumberType(low=0, low_open=True, allow_inf=True),
            default=math.inf,
            help="--kind executed: --turn-power-factor only for turns this tight [m] "
            "(default: every turn).",
        ),
        click.option(
            "--heading-drift-rps",
            type=FLOAT,
            default=0.0,
            show_default=True,
            help="--kind executed: yaw-rate error [rad/s].",
        ),
        click.option(
            "--power-noise-pct",
            type=FLOAT,
            default=3.0,
            show_default=True,
            help="--kind executed: relative power noise per sample [%].",
        ),
        click.option(
            "--pose-noise-m",
            type=FLOAT,
            default=0.01,
            show_default=True,
            help="--kind executed: logged position noise [m].",
        ),
        click.option(
            "--stop-after-s",
            type=FLOAT,
            default=None,
            help="--kind executed: stop logging after this time [s] (truncated run).",
        ),
    ]
    for o in reversed(opts):
        f = o(f)
    return f


def refuse_executed_options(kind, given) -> None:
    from locopower.errors import ConfigError

    if kind == "executed":
        return
    for name in OPTION_NAMES:
        if given(name):
            raise ConfigError(
                f"--{name.replace('_', '-').replace('-dir', '')} applies to --kind executed "
                "only; add --kind executed --plan PLAN_DIR or drop it."
            )


def run_executed(out_dir, fmt, seed, given, as_json, opts: dict) -> None:
    from locopower.cli._common import emit_json
    from locopower.errors import ConfigError
    from locopower.jsonio import to_json
    from locopower.outdir import ensure_out_dir
    from locopower.planning.execution.synthetic import (
        ExecutingRobot,
        synthetic_execution,
        write_run_csv,
    )

    if opts["plan_dir"] is None:
        raise ConfigError(
            "--kind executed needs --plan PLAN_DIR (from `locopower plan ... --out`)."
        )
    xrl_only = (
        "noise_free",
        "noise_scale",
        "repeats",
        "both_directions",
        "straight_as_inf",
        "cycles",
    )
    if used := [n for n in xrl_only if given(n)]:
        raise ConfigError(
            f"--{used[0].replace('_', '-')} applies to the XRL trial logs (--kind summary/raw), "
            "not to --kind executed; drop it."
        )
    from locopower.cli.check_plan import load_schedule

    schedule = load_schedule(opts["plan_dir"], "auto")
    robot = ExecutingRobot(
        power_factor=opts["power_factor"],
        turn_power_factor=opts["turn_power_factor"],
        tight_turn_radius_m=opts["tight_turn_radius_m"],
        heading_drift_rps=opts["heading_drift_rps"],
        power_noise_pct=opts["power_noise_pct"],
        pose_noise_m=opts["pose_noise_m"],
        sample_rate_hz=opts["sample_rate_hz"] if given("sample_rate_hz") else 10.0,
        seed=seed,
    )
    df, truth = synthetic_execution(schedule, robot, stop_after_s=opts["stop_after_s"])
    out = ensure_out_dir(out_dir, option="--out")
    files: dict[str, str] = {}
    if fmt == "csv":
        files["run"] = write_run_csv(df, out / "executed_run.csv")
    elif fmt == "parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(df, preserve_index=False)
        table = table.replace_schema_metadata(
            {
                **(table.schema.metadata or {}),
                b"locopower.synthetic": b"true",
                b"locopower.label": df.attrs["label"].encode(),
            }
        )
        p = out / "executed_run.parquet"
        pq.write_table(table, p)
        files["run"] = str(p)
    else:
        from locopower.rosbag.command_bag import write_run_bag

        storage = "rosbag1" if fmt == "rosbag1" else "mcap"
        target = out / ("executed_run.bag" if storage == "rosbag1" else "executed_run")
        if target.exists():
            raise ConfigError(
                f"{str(target)!r} exists already (bags are not overwritten); remove it or choose "
                "another --out folder."
            )
        files["bag"] = str(write_run_bag(df, target, storage=storage, label=df.attrs["label"]))
    p = out / "executed_truth.json"
    p.write_text(
        to_json({**truth, "plan": str(opts["plan_dir"]), "label": df.attrs["label"]}) + "\n"
    )
    files["truth"] = str(p)
    doc = {
        "synthetic": True,
        "kind": "executed",
        "seed": seed,
        "files": files,
        "true_energy_j": float(sum(truth["true_energy_j"])),
        "samples": len(df),
    }
    if as_json:
        emit_json(doc)
        return
    click.echo("SYNTHETIC executed run (not measured data):")
    for k, v in files.items():
        click.echo(f"  {k}: {v}")
