"""``locopower synth-logs``: write SYNTHETIC XRL logs (clearly labelled, seeded)."""

from __future__ import annotations

import click

from locopower.cli._common import FLOAT, INT, SEED, emit_json, json_option
from locopower.cli._synth_executed import (
    EXECUTED_HELP,
    executed_options,
    refuse_executed_options,
    run_executed,
)


@click.command(
    "synth-logs",
    help="""Write SYNTHETIC XRL logs drawn from a known model plus noise (not measured data).

    The experiment follows the XRL design: every f in 0.5-1.1 Hz (step 0.1) with every turn
    gain in {0, 0.04, 0.1, 0.2, 0.4, 0.5, 0.6}, --repeats times. The truth is the published
    kinematic and power model with made-up torque and motor constants (written to
    xrl_synthetic_truth.json). --kind summary writes xrl_synthetic_summary.<fmt>; --kind raw
    writes xrl_synthetic_trials.<fmt> and xrl_synthetic_samples.<fmt> (per-leg torque [N m],
    angular velocity [rad/s] from the Buehler clock, current [A]); fit them with
    `locopower fit --trials ... --samples ... --resistance-ohm 0.3`.
    Every file is labelled SYNTHETIC (CSV first line, Parquet metadata).

    --format rosbag2 (ROS 2 MCAP bag folder) or rosbag1 (.bag) with --kind raw writes the raw
    logs as one ROS bag with trial markers (/joint_states, /motor_current, /odom, /trial,
    /gait/frequency_hz, /gait/turn_gain) and its topic file xrl_synthetic_topics.yaml: fit it
    with `locopower fit --bag ... --topics ... --resistance-ohm 0.3`. --kind measurement writes
    the synthetic measurement demo log (/battery, /odom) for `locopower measure --bag`.
    """
    + EXECUTED_HELP,
)
@click.option(
    "--out", "out_dir", type=click.Path(file_okay=False), required=True, help="Output folder."
)
@click.option(
    "--kind",
    type=click.Choice(["summary", "raw", "measurement", "executed"]),
    default="summary",
    show_default=True,
    help="summary: one row per trial (fit --summary); raw: per-leg time series (fit --trials/"
    "--samples, or a bag for fit --bag); measurement: a battery/odometry bag (measure --bag); "
    "executed: a run of a plan (check-plan, needs --plan).",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["csv", "parquet", "rosbag2", "rosbag1"]),
    default="csv",
    show_default=True,
    help="File format of the log tables (the truth is always JSON); rosbag2: a ROS 2 bag "
    "(MCAP), rosbag1: a ROS 1 .bag.",
)
@click.option("--seed", type=SEED, default=0, show_default=True, help="Noise seed.")
@click.option(
    "--truth",
    "truth_kind",
    type=click.Choice(["empirical", "physics"]),
    default="empirical",
    show_default=True,
    help="Model the logs are drawn from: the published empirical models, or the skid-steer "
    "physics model (made-up parameters, written to the truth file; --kind summary only).",
)
@click.option("--noise-free", is_flag=True, help="No noise: the truth exactly.")
@click.option(
    "--noise-scale",
    type=FLOAT,
    default=1.0,
    show_default=True,
    help="Multiply every default noise level by this factor.",
)
@click.option(
    "--repeats", type=INT, default=1, show_default=True, help="Trials per (frequency, turn gain)."
)
@click.option("--both-directions", is_flag=True, help="Alternate left and right turns.")
@click.option(
    "--straight-as-inf", is_flag=True, help="Log t_g = 0 trials as straight (turn_radius_m = inf)."
)
@click.option(
    "--sample-rate-hz",
    type=FLOAT,
    default=100.0,
    show_default=True,
    help="Raw logs: sampling rate [Hz] (fit needs >= 8 samples per gait cycle: >= 8.8 Hz).",
)
@click.option(
    "--cycles",
    type=INT,
    default=3,
    show_default=True,
    help="Raw logs: whole gait cycles per trial.",
)
@executed_options
@json_option
def command(
    out_dir,
    kind,
    fmt,
    seed,
    truth_kind,
    noise_free,
    noise_scale,
    repeats,
    both_directions,
    straight_as_inf,
    sample_rate_hz,
    cycles,
    as_json,
    **executed,
):
    from dataclasses import fields, replace

    from locopower.errors import ConfigError
    from locopower.xrl.synthetic import ExperimentDesign, NoiseSpec, write_synthetic_logs

    ctx = click.get_current_context()

    def given(name: str) -> bool:
        return ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT

    refuse_executed_options(kind, given)
    if kind == "executed":
        return run_executed(out_dir, fmt, seed, given, as_json,
                            {**executed, "sample_rate_hz": sample_rate_hz})  # fmt: skip
    if kind == "summary":
        for name in ("sample_rate_hz", "cycles"):
            if given(name):
                raise ConfigError(
                    f"--{name.replace('_', '-')} applies to --kind raw only (summary logs have one "
                    "row per trial); add --kind raw or drop the option."
                )
    truth = _truth(truth_kind, kind, fmt)
    if noise_free and given("noise_scale"):
        raise ConfigError("--noise-scale has no effect with --noise-free; drop one of the two.")
    if noise_scale < 0:
        raise ConfigError(f"--noise-scale={noise_scale:g} must be >= 0.")
    noise = NoiseSpec.none() if noise_free else NoiseSpec()
    if not noise_free and noise_scale != 1.0:
        keep = ("unstable_inner_radius_m", "unstable_inner_factor")
        noise = replace(
            noise,
            **{
                f.name: getattr(noise, f.name) * noise_scale
                for f in fields(noise)
                if f.name not in keep
            },
        )
    if kind == "measurement" or fmt.startswith("rosbag"):
        return _write_bag(kind, fmt, out_dir, seed, given, as_json, noise=noise,
                          design_kwargs={"repeats": repeats, "straight_as_inf": straight_as_inf,
                                         "both_directions": both_directions},
                          sample_rate_hz=sample_rate_hz, cycles=cycles)  # fmt: skip
    design = ExperimentDesign(
        repeats=repeats,
        straight_as_inf=straight_as_inf,
        turn_directions=("left", "right") if both_directions else ("left",),
    )
    paths = write_synthetic_logs(
        out_dir,
        kind,
        fmt,
        seed=seed,
        noise=noise,
        design=design,
        sample_rate_hz=sample_rate_hz,
        cycles=cycles,
        truth=truth,
    )
    result = _result_doc(kind, seed, paths)
    if as_json:
        emit_json(result)
        return
    click.echo("SYNTHETIC XRL logs (not measured data):")
    for k, v in result["files"].items():
        click.echo(f"  {k}: {v}")
    if "resistance_ohm" in result:
        click.echo(f"  motor resistance for `locopower fit`: {result['resistance_ohm']} ohm")


def _truth(truth_kind: str, kind: str, fmt: str):
    """--truth: ``None`` (the default truth) or the physics truth (summary logs only)."""
    if truth_kind == "empirical":
        return None
    from locopower.errors import ConfigError

    if kind != "summary" or fmt.startswith("rosbag"):
        raise ConfigError(
            f"--truth physics writes summary logs only (got --kind {kind} --format {fmt}): the "
            "synthetic raw signals are built on the Buehler clock's leg speeds, which the "
            "physics model's stride speeds do not match; use --kind summary."
        )
    from locopower.xrl.synthetic import physics_truth

    return physics_truth()


def _write_bag(kind, fmt, out_dir, seed, given, as_json, *, noise, design_kwargs, **raw):
    """--format rosbag1/rosbag2 (and --kind measurement): one SYNTHETIC bag."""
    from locopower.errors import ConfigError

    if kind == "measurement":
        xrl_only = ("noise_free", "noise_scale", "repeats", "both_directions", "straight_as_inf",
                    "sample_rate_hz", "cycles")  # fmt: skip
        if used := [n for n in xrl_only if given(n)]:
            raise ConfigError(
                f"--{used[0].replace('_', '-')} applies to the XRL logs (--kind summary/raw), "
                "not to --kind measurement; drop it."
            )
        if not fmt.startswith("rosbag"):
            raise ConfigError(
                "--kind measurement writes a ROS bag: add --format rosbag2 (or rosbag1); the "
                "CSV demo log ships with `locopower measure --demo`."
            )
    from locopower.rosbag.writer import write_synthetic_bag
    from locopower.xrl.synthetic import ExperimentDesign

    both = design_kwargs.pop("both_directions")
    design = ExperimentDesign(
        **design_kwargs, turn_directions=("left", "right") if both else ("left",)
    )
    paths = write_synthetic_bag(
        out_dir, kind, fmt, seed=seed, xrl_kwargs={"noise": noise, "design": design, **raw}
    )
    result = _result_doc(kind, seed, paths)
    if as_json:
        emit_json(result)
        return
    click.echo(f"SYNTHETIC {'XRL' if kind == 'raw' else 'measurement'} bag (not measured data):")
    for k, v in result["files"].items():
        click.echo(f"  {k}: {v}")
    if "resistance_ohm" in result:
        click.echo(f"  motor resistance for `locopower fit`: {result['resistance_ohm']} ohm")


def _result_doc(kind: str, seed: int, paths: dict) -> dict:
    """What a synth-logs run wrote (the --json document): files by role, the motor resistance."""
    result = {
        "synthetic": True,
        "kind": kind,
        "seed": seed,
        "files": {k: str(v) for k, v in paths.items() if k != "resistance_ohm"},
    }
    if "resistance_ohm" in paths:
        result["resistance_ohm"] = paths["resistance_ohm"]
    return result
