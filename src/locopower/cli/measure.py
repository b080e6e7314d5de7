"""``locopower measure``: specific resistance from a logged battery/velocity run."""

from __future__ import annotations

import math
from pathlib import Path

import click

from locopower.cli._bag_options import bag_options, split_bag_kwargs
from locopower.cli._common import (
    FLOAT,
    INT,
    SEED,
    echo_columns,
    emit_json,
    ensure_out_dir,
    json_option,
)
from locopower.errors import ConfigError


@click.command(
    "measure",
    epilog="Example: locopower measure --demo   |   locopower measure run.csv --mass-kg 37.6 "
    "--window 60:240 --out out/run1",
)
@click.argument("log", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--mass-kg",
    type=FLOAT,
    default=None,
    help="Total robot mass [kg] (required, unless --robot FILE gives it or with --demo: the "
    "demo log's 37.6 kg).",
)
@click.option(
    "--robot",
    "robot_file",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="FILE",
    help="Robot file (YAML, as for simulate): its body.total_mass_kg is the mass and its "
    "supply.basal_power_w the basal power, unless --mass-kg / --basal-power-w are given.",
)
@click.option(
    "--basal-power-w",
    type=FLOAT,
    default=None,
    help="Power with the body on a stand, legs off the ground [W], subtracted for net ε "
    "(default: the robot file's, 82.0 W for the built-in Roller-Walker: the hardware's).",
)
@click.option(
    "--basal-power-std-w",
    type=FLOAT,
    default=0.0,
    show_default=True,
    help="Standard uncertainty of the basal power [W], added to the net uncertainty.",
)
@click.option(
    "--window",
    default=None,
    metavar="START:END",
    help="Average over START..END [s] instead of the automatic steady-state window.",
)
@click.option(
    "--speed-source",
    type=click.Choice(["auto", "distance", "velocity"]),
    default="auto",
    show_default=True,
    help="Mean speed from the distance slope (least squares) or the mean velocity column.",
)
@click.option(
    "--uncertainty",
    type=click.Choice(["batch-means", "block-bootstrap"]),
    default="batch-means",
    show_default=True,
    help="Standard error from batch means (deterministic) or a block bootstrap (seeded).",
)
@click.option("--batches", type=INT, default=10, show_default=True, help="Batches (blocks).")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Bootstrap seed.")
@click.option(
    "--tolerance",
    type=FLOAT,
    default=0.05,
    show_default=True,
    help="Automatic window: relative tolerance on rolling-mean power and speed.",
)
@click.option(
    "--rolling-s",
    type=FLOAT,
    default=None,
    help="Automatic window: rolling-mean length [s] (default 10 % of the log).",
)
@click.option("--demo", is_flag=True, help="Analyse the built-in SYNTHETIC demo log.")
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Write measure.png, measure_timeseries.csv, measure.json and chart_rows.csv here.",
)
@bag_options(multiple=False, keys="battery, voltage, current, odometry")
@json_option
def command(
    log: Path | None,
    mass_kg: float | None,
    robot_file: str | None,
    basal_power_w: float | None,
    basal_power_std_w: float,
    window: str | None,
    speed_source: str,
    uncertainty: str,
    batches: int,
    seed: int,
    tolerance: float,
    rolling_s: float | None,
    demo: bool,
    out: Path | None,
    as_json: bool,
    **bag_kw,
) -> None:
    """Gross and net specific resistance of a logged run, with uncertainty.

    LOG is a CSV or Parquet file with columns time_s [s], voltage_v [V] and current_a [A]
    (battery), and speed_mps [m/s] and/or distance_m [m] (common aliases accepted, e.g.
    "Time [s]", "Voltage (V)"). The mean power P and speed V over a steady window give
    gross ε = P / (m g V) and net ε = (P - P_basal) / (m g V) (dimensionless). Uncertainties
    are 1 sigma; the 95 % interval is printed beside them.

    A ROS bag (--bag; ROS 1, ROS 2 SQLite or MCAP) replaces LOG: voltage and current from
    sensor_msgs/BatteryState (default /battery; its current is negative while discharging)
    or two scalar topics (--topic voltage=... --topic current=...), speed (twist.linear.x)
    and distance (path length) from nav_msgs/Odometry (default /odom).
    """
    from locopower.measurement import (
        MeasurementConfig,
        demo_log_path,
        measure_specific_resistance,
        parse_window,
        read_log,
    )

    _refuse_unused_options(window, uncertainty)
    bag = split_bag_kwargs(bag_kw)
    if bag["bags"]:
        if demo or log is not None:
            raise ConfigError("give one of LOG, --bag or --demo.")
        if len(bag["bags"]) > 1:
            raise ConfigError("measure reads one run: give --bag once.")
        if bag["list_topics"]:
            from locopower.cli._bag_options import list_topics

            list_topics(bag["bags"], as_json)
            return
        from locopower.cli._bag_options import mapping
        from locopower.rosbag import read_measure_bag

        frame = read_measure_bag(bag["bags"][0], mapping(bag))
        if (dropped := frame.attrs.get("dropped_samples")) and not as_json:
            click.echo(
                f"note: {dropped} battery sample(s) outside the odometry's time span dropped.",
                err=True,
            )
        log = frame
    else:
        from locopower.cli._bag_options import refuse_bag_options_without_bag

        refuse_bag_options_without_bag(bag)
    if demo and log is not None:
        raise ConfigError("give either LOG or --demo, not both.")
    if not demo and log is None:
        raise ConfigError(
            "no LOG given; pass a CSV/Parquet log, --bag BAG, or --demo for the built-in one."
        )
    data = read_log(demo_log_path() if demo else log)
    from locopower.sim.robot import builtin_robot
    from locopower.sim.robot_file import load_robot

    robot = load_robot(robot_file) if robot_file else builtin_robot()
    if basal_power_w is None:
        basal_power_w = robot.basal_power_w
    if robot_file and mass_kg is None:
        mass_kg = robot.total_mass_kg
    elif robot_file and not math.isclose(mass_kg, robot.total_mass_kg, rel_tol=0.01):
        raise ConfigError(
            f"--mass-kg {mass_kg:g} differs from the robot file's body.total_mass_kg = "
            f"{robot.total_mass_kg:g} kg by more than 1 %; give one of them."
        )
    if mass_kg is None:
        if not demo:
            raise ConfigError("--mass-kg is required: the robot's total mass in kg.")
        mass_kg = float(data.meta["mass_kg"])
    elif demo and not math.isclose(mass_kg, float(data.meta["mass_kg"]), rel_tol=1e-9):
        raise ConfigError(
            f"--mass-kg {mass_kg:g}: the --demo log is of a {float(data.meta['mass_kg']):g} kg "
            "robot and its synthetic truth holds for that mass only; leave --mass-kg out with "
            "--demo (or analyse your own log with its mass)."
        )
    config = MeasurementConfig(
        mass_kg=mass_kg,
        basal_power_w=basal_power_w,
        basal_power_std_w=basal_power_std_w,
        speed_source=speed_source,
        uncertainty=uncertainty,
        n_batches=batches,
        seed=seed,
        tolerance=tolerance,
        rolling_s=rolling_s,
    )
    win = parse_window(window, data.time_s) if window else None
    result = measure_specific_resistance(data, config, win)
    summary = {**result.to_dict(), "columns": data.columns}
    if not as_json:
        echo_columns(data.columns, "columns read")
    if demo:
        summary["demo"] = True
        for key in ("true_gross_specific_resistance", "true_net_specific_resistance"):
            summary[key] = float(data.meta[key])
    files: dict[str, str] = {}
    if out is not None:
        files = _write(result, summary, ensure_out_dir(out))
        summary["files"] = files
    if as_json:
        emit_json(summary)
        return
    _print(summary)


def _refuse_unused_options(window: str | None, uncertainty: str) -> None:
    """Options that would be silently ignored are errors (as in `fit`, `plan`, `simulate`)."""
    ctx = click.get_current_context()

    def given(name: str) -> bool:
        return ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT

    if window:
        for name in ("tolerance", "rolling_s"):
            if given(name):
                opt = "--" + name.replace("_", "-")
                raise ConfigError(
                    f"{opt} tunes the automatic steady-state window and does not apply with "
                    f"--window {window}; drop one of the two."
                )
    if uncertainty == "batch-means" and given("seed"):
        raise ConfigError(
            "--seed applies to --uncertainty block-bootstrap only (batch means are "
            "deterministic); add --uncertainty block-bootstrap or drop --seed."
        )


def _write(result, summary: dict, out: Path) -> dict[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    from locopower.jsonio import to_json

    files = {
        "plot": out / "measure.png",
        "timeseries": out / "measure_timeseries.csv",
        "summary": out / "measure.json",
        "chart_rows": out / "chart_rows.csv",
    }
    ax = result.plot()
    ax.figure.savefig(files["plot"], dpi=120)
    plt.close(ax.figure)
    result.to_dataframe().to_csv(files["timeseries"], index=False)
    name = "demo run" if summary.get("demo") else Path(result.source).stem
    pd.DataFrame(result.chart_rows(name)).to_csv(files["chart_rows"], index=False)
    paths = {k: str(v) for k, v in files.items()}
    files["summary"].write_text(to_json({**summary, "files": paths}) + "\n")
    return paths


def _print(s: dict) -> None:
    w = s["window"]
    tag = "  [SYNTHETIC log]" if s["synthetic"] else ""
    click.echo(f"log: {s['source']}{tag}")
    click.echo(
        f"window: {w['start_s']:.2f}-{w['end_s']:.2f} s ({w['duration_s']:.1f} s, {w['method']}"
        f"), {s['n_samples']} samples, {s['distance_in_window_m']:.2f} m travelled"
    )
    click.echo(f"mean power: {s['mean_power_w']:.2f} ± {s['mean_power_std_w']:.2f} W")
    click.echo(
        f"mean speed: {s['mean_speed_mps']:.4f} ± {s['mean_speed_std_mps']:.4f} m/s "
        f"({s['speed_basis']})"
    )
    for kind, label in (("gross", "gross"), ("net", f"net (basal {s['basal_power_w']:g} W)")):
        lo, hi = s[f"{kind}_ci95"]
        line = (
            f"{label} specific resistance: {s[f'{kind}_specific_resistance']:.4f} ± "
            f"{s[f'{kind}_std']:.4f} (95 %: {lo:.4f}-{hi:.4f})"
        )
        if f"true_{kind}_specific_resistance" in s:
            line += f"   [synthetic truth {s[f'true_{kind}_specific_resistance']:.4f}]"
        click.echo(line)
    unc = s["uncertainty"]
    click.echo(f"uncertainty: {unc['method']}, {unc['n_batches']} batches, 1 sigma; m = "
               f"{s['mass_kg']:g} kg")  # fmt: skip
    for warning in s.get("warnings", []):
        click.echo(f"warning: {warning}", err=True)
    for key, path in s.get("files", {}).items():
        click.echo(f"wrote {key}: {path}")
