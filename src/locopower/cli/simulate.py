"""``locopower simulate``: one MuJoCo run of the Roller-Walker, metrics and time series."""

from __future__ import annotations

import math

import click

from locopower.cli._common import FLOAT, echo_table, emit_json, ensure_out_dir, json_option
from locopower.cli._sim_options import (
    crawl_posture_options,
    gait_parameter_options,
    sim_params_options,
)
from locopower.sim.api import METRIC_KEYS, default_duration_s, resolve_skating_point


@click.command(
    "simulate",
    help=(
        "Simulate the Roller-Walker skating straight on a vinyl floor (MuJoCo, 1 ms steps) "
        "and print its steady speed [m/s], the wheel-contact, joint-mechanical and electrical "
        "powers [W] and the specific resistances eps_wh, eps_j, eps_e (P / (m g V), "
        "dimensionless), plus whether a steady state was reached. The run starts near the "
        "steady state (body moving, wheels spinning) and averages the last half of its whole "
        "gait periods. With --out DIR it writes timeseries.csv and timeseries.parquet (body "
        "velocity, joint torques and speeds, wheel loads, slip and rolling speeds, powers), "
        "velocity.png (velocity versus time) and metrics.json. With --gait crawl it walks "
        "statically stable at --speed-mps (wheels locked as soles, duty factor 0.75, step "
        "0.18 m, height 0.05 m) and also reports the measured stability margin and whether "
        "it fell."
    ),
)
@click.option(
    "--gait",
    type=click.Choice(["skating", "crawl"]),
    default="skating",
    show_default=True,
    help="skating: roller-skating propulsion; crawl: statically stable walk, wheels as soles.",
)
@gait_parameter_options("value")
@click.option(
    "--duration-s",
    type=FLOAT,
    default=None,
    help="Simulated time [s] (default: skating 10 gait periods, at least 20 s; crawl 4 periods).",
)
@click.option(
    "--negative-power",
    type=click.Choice(["count", "clip"]),
    default="count",
    show_default=True,
    help="Regenerated electrical power: count it (recovered) or clip it to zero (burnt).",
)
@click.option(
    "--from-rest",
    is_flag=True,
    help="Start at rest instead of near the steady state (study 1: velocity from rest).",
)
@click.option("--extrapolate", is_flag=True, help="Allow parameters outside their ranges.")
@crawl_posture_options
@sim_params_options
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="Folder for time series (CSV, Parquet), velocity plot (PNG) and metrics (JSON).",
)
@json_option
def command(
    gait: str,
    gait_values: dict[str, float | None],
    duration_s: float | None,
    negative_power: str,
    from_rest: bool,
    extrapolate: bool,
    lateral_reach_m: float | None,
    ride_height_m: float | None,
    out_dir: str | None,
    as_json: bool,
    sim_params,
    robot,
) -> None:
    from locopower.cli._applies import refuse_inapplicable
    from locopower.errors import ConfigError
    from locopower.sim.skating import simulate_skating

    refuse_inapplicable({"gait": gait})  # options of the other gait
    given = {k: v for k, v in gait_values.items() if v is not None}
    if gait == "crawl":
        _crawl(
            given.get("speed_mps"),
            duration_s,
            negative_power,
            extrapolate,
            out_dir,
            as_json,
            sim_params=sim_params,
            posture=(lateral_reach_m, ride_height_m),
            robot=robot,
        )
        return
    p = resolve_skating_point(given, extrapolate=extrapolate, robot=robot)
    if duration_s is None:
        duration_s = default_duration_s(p["omega_radps"])
    if not (math.isfinite(duration_s) and duration_s > 0):
        from locopower.errors import ConfigError

        raise ConfigError(f"--duration-s={duration_s:g} must be a number of seconds > 0.")
    res = simulate_skating(
        p["d0_m"],
        p["theta0_rad"],
        p["omega_radps"],
        p["phi_rad"],
        duration_s=duration_s,
        negative_power=negative_power,  # type: ignore[arg-type]
        warm_start=False if from_rest else "search",
        params=sim_params,
        robot=robot,
    )
    metrics = {k: res.metrics[k] for k in METRIC_KEYS}
    extras = {
        k: res.metrics[k]
        for k in (
            "power_roll_w",
            "power_slip_w",
            "slip_speed_mean_mps",
            "friction_limit_share",
            "speed_over_v_qs",
            "eps_wh_identity",
            "quasi_static_speed_mps",
            *_DRIVE_KEYS,
            "lateral_drift_m",
            "duration_s",
            "sim_time_s",
            "wall_time_s",
            "real_time_factor",
        )
    }
    doc = {
        "gait": "skating",
        "params": p,
        "metrics": metrics,
        "extras": extras,
        "sim_params": sim_params.to_dict(),
        "robot": _robot_doc(robot, res),
        "negative_power": negative_power,
        "start": "rest" if from_rest else "warm",
    }
    _report(
        res,
        doc,
        out_dir,
        as_json,
        f"{_simulated(res.metrics['duration_s'], duration_s)}, "
        f"negative electrical power: {negative_power}",
        list(METRIC_KEYS),
    )


#: Electrical power, its armature Joule heat and that heat's share, per joint type.
_DRIVE_KEYS = tuple(
    key
    for j in ("yaw", "hip", "knee")
    for key in (f"power_e_{j}_w", f"power_i2r_{j}_w", f"i2r_share_{j}")
)


def _crawl(
    speed_mps,
    duration_s,
    negative_power,
    extrapolate,
    out_dir,
    as_json,
    sim_params,
    posture,
    robot,
):
    from locopower.sim import gait_table
    from locopower.sim.api import CRAWL_EXTRA_KEYS
    from locopower.sim.crawl import CrawlGait
    from locopower.sim.crawl_sim import simulate_crawl

    speed = gait_table.parameter("speed_mps")
    v = speed.check(
        speed.default if speed_mps is None else speed_mps,
        extrapolate=extrapolate,
        what=speed.option,
    )
    reach, height = posture
    cfg = robot if height is None else robot.with_(ride_height_m=height)
    gait = CrawlGait(v) if reach is None else CrawlGait(v, lateral_reach_m=reach)
    res = simulate_crawl(
        v,
        duration_s=duration_s,
        negative_power=negative_power,  # type: ignore[arg-type]
        robot=cfg,
        params=sim_params,
        gait=gait,
    )
    keys = list(METRIC_KEYS) + list(CRAWL_EXTRA_KEYS)
    metrics = {k: res.metrics[k] for k in keys}
    extras = {
        k: res.metrics[k]
        for k in (
            "commanded_speed_mps",
            "margin_lost",
            "planned_margin_min_m",
            "stability_margin_mean_m",
            "lateral_reach_m",
            "ride_height_m",
            *_DRIVE_KEYS,
            "power_i2r_w",
            "i2r_share",
            "period_s",
            "duration_s",
            "wall_time_s",
            "real_time_factor",
        )
    }
    doc = {
        "gait": "crawl",
        "params": {"speed_mps": v},
        "metrics": metrics,
        "extras": extras,
        "sim_params": sim_params.to_dict(),
        "robot": _robot_doc(robot, res),
        "negative_power": negative_power,
    }
    _report(
        res,
        doc,
        out_dir,
        as_json,
        f"period {res.metrics['period_s']:.3g} s, {res.metrics['duration_s']:g} s simulated",
        keys,
    )


def _robot_doc(robot, res) -> dict:
    """The robot of a run as results record it: name, hash, simulated mass."""
    return {
        "name": robot.name,
        "hash": robot.hash,
        "mass_kg": res.metrics["mass_kg"],
    }


def _report(res, doc, out_dir, as_json, what, keys) -> None:
    from locopower.jsonio import to_json

    metrics, p = doc["metrics"], doc["params"]
    if out_dir is not None:
        out = ensure_out_dir(out_dir)
        df = res.to_dataframe()
        df.to_csv(out / "timeseries.csv", index=False)
        df.to_parquet(out / "timeseries.parquet", index=False)
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        ax = res.plot()
        ax.figure.savefig(out / "velocity.png", dpi=120, bbox_inches="tight")
        plt.close(ax.figure)
        (out / "metrics.json").write_text(to_json(doc) + "\n")
        doc["files"] = [
            str(out / n)
            for n in ("timeseries.csv", "timeseries.parquet", "velocity.png", "metrics.json")
        ]
    if as_json:
        emit_json(doc)
        return
    rb = doc["robot"]
    who = "Roller-Walker" if rb["name"] == "roller-walker" else f"robot {rb['name']}"
    if rb["hash"] != _builtin_hash():
        who += f" ({rb['hash']}, {rb['mass_kg']:.4g} kg)"
    click.echo(
        f"{who} {doc['gait']}: " + ", ".join(f"{k}={v:.4g}" for k, v in p.items()) + f", {what}"
    )
    echo_table([metrics], keys)
    if metrics.get("fell") or doc.get("extras", {}).get("margin_lost"):
        click.echo(
            "warning: the gait fell or lost its static stability margin; its averages are "
            "not reported (NaN).",
            err=True,
        )
    elif not metrics["steady_state"]:
        click.echo(
            "warning: no steady state (speed still drifting, too few periods, or the robot "
            "does not propel itself); do not use these averages as steady-state values.",
            err=True,
        )
    if out_dir is not None:
        click.echo(f"wrote {', '.join(doc['files'])}")


def _builtin_hash() -> str:
    from locopower.sim.robot import builtin_robot

    return builtin_robot().hash


def _simulated(run_s: float, max_s: float) -> str:
    """``"12 s simulated (steady; at most 20 s)"`` when the run stopped early, else ``"20 s
    simulated"``."""
    if run_s < max_s * (1 - 1e-9):
        return f"{run_s:.4g} s simulated (steady; at most {max_s:g} s)"
    return f"{max_s:g} s simulated"
