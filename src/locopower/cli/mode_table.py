"""``locopower mode-table``: cost of transport of skating and walking per surface, from MuJoCo."""

from __future__ import annotations

import sys

import click

from locopower.cli._common import FLOAT, INT, emit_json, json_option, parse_values
from locopower.cli._sim_options import negative_power_option, sim_params_options, workers_option


@click.command(
    "mode-table",
    help=(
        "Build the energy model of each locomotion mode on each surface from the Roller-Walker "
        "simulation: for skating, the gait (d0 [m], theta0 [rad], omega [rad/s], phi [rad]) "
        "with the least energy per metre including the basal power (a coarse grid, then a "
        "compass search over all four parameters), with its speed [m/s] and electrical power "
        "[W]; for walking, the crawl's electrical power at several speeds. A surface where no "
        "skating gait reaches a steady speed is reported infeasible with the reason. Writes "
        "OUT/mode_table.csv (one row per surface, mode and speed; power_w excludes the basal "
        "power; cost_of_transport = power_w / (m g v)) and the sidecar OUT/mode_table.json "
        "(surfaces, simulation parameters, settings, version), with --parquet also "
        "OUT/mode_table.parquet. The default budget is at most 30 skating runs per surface "
        "plus 4 crawl runs per surface (about 80 runs for the three built-in surfaces: 5-10 "
        "minutes on a shared 2-core machine); --quick about a third of that."
    ),
)
@click.option(
    "--surfaces",
    default="vinyl,low_carpet,rough",
    show_default=True,
    help="Comma-separated built-in surfaces (vinyl, low_carpet, rough; see "
    "locopower.sim.surfaces for their rolling resistance and friction).",
)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default="mode-table",
    show_default=True,
    help="Folder for mode_table.csv, mode_table.json (and .parquet, mode_table.png, runs.csv).",
)
@click.option(
    "--quick",
    is_flag=True,
    help="Small budget (2 x 2 coarse grid, no step halving, <= 12 skating runs per surface, "
    "walking at 0.06 and 0.12 m/s) for a first look; the shipped table uses the default.",
)
@click.option(
    "--max-skate-evals",
    type=INT,
    default=None,
    help="Budget of skating runs per surface, coarse grid included (default 30; --quick 12).",
)
@click.option(
    "--walk-speeds-mps",
    default=None,
    help="Crawl speeds [m/s], a list '0.03,0.06' or 'low:high:n', within 0.01-0.12 m/s "
    "(default 0.03,0.06,0.09,0.12; --quick 0.06,0.12).",
)
@click.option(
    "--basal-power-w",
    type=FLOAT,
    default=None,
    help="Basal power [W] added to the locomotion power when choosing the skating gait "
    "(default: the robot file's supply.basal_power_w, 82 W for the built-in robot: the "
    "hardware's, legs off the ground); recorded in the sidecar, excluded from power_w.",
)
@negative_power_option
@click.option("--parquet", is_flag=True, help="Also write OUT/mode_table.parquet.")
@click.option("--no-plot", is_flag=True, help="Do not write OUT/mode_table.png.")
@workers_option
@sim_params_options
@json_option
def command(
    surfaces: str,
    out_dir: str,
    quick: bool,
    max_skate_evals: int | None,
    walk_speeds_mps: str | None,
    basal_power_w: float | None,
    negative_power: str,
    parquet: bool,
    no_plot: bool,
    workers: int | None,
    as_json: bool,
    sim_params,
    robot,
) -> None:
    from locopower.cli._common import ensure_out_dir
    from locopower.errors import ConfigError
    from locopower.studies.executors import check_executor_options
    from locopower.studies.mode_table import ModeTableConfig, build_mode_table

    names = tuple(s.strip() for s in surfaces.split(",") if s.strip())
    if not names:
        raise ConfigError(f"--surfaces {surfaces!r} names no surface; e.g. vinyl,low_carpet,rough.")
    if basal_power_w is None:
        basal_power_w = robot.basal_power_w
    changes: dict = {"surfaces": names, "basal_power_w": basal_power_w}
    changes["negative_power"] = negative_power
    if max_skate_evals is not None:
        changes["max_skate_evals"] = max_skate_evals
    if walk_speeds_mps is not None:
        changes["walk_speeds_mps"] = tuple(parse_values(walk_speeds_mps, "walk-speeds-mps"))
    try:
        cfg = ModeTableConfig.quick(**changes) if quick else ModeTableConfig(**changes)
    except ConfigError as exc:  # name the options, not the fields
        text = str(exc)
        for field, opt in (
            ("max_skate_evals", "--max-skate-evals"),
            ("basal_power_w", "--basal-power-w"),
            ("surfaces", "--surfaces"),
        ):
            text = text.replace(field, opt)
        raise ConfigError(text) from None
    check_executor_options(workers=workers, scheduler=None)  # before any folder or run
    out = ensure_out_dir(out_dir, option="--out")
    table = build_mode_table(
        cfg,
        params=sim_params,
        robot=robot,
        workers=workers,
        progress=not as_json and sys.stderr.isatty(),
    )
    paths = table.write(out, parquet=parquet)
    runs = out / "runs.csv"
    table.history_dataframe().to_csv(runs, index=False)
    paths.append(runs)
    if not no_plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        ax = table.plot()
        ax.figure.savefig(out / "mode_table.png", dpi=120)
        plt.close(ax.figure)
        paths.append(out / "mode_table.png")
    df = table.to_dataframe()
    if as_json:
        emit_json(
            {
                "rows": df.to_dict(orient="records"),
                "basal_power_w": table.basal_power_w,
                "skate_search": table.meta["settings"]["skate_search"],
                "files": [str(p) for p in paths],
            }
        )
        return
    click.echo(f"mode table ({len(df)} rows; power_w excludes the basal {basal_power_w:g} W):")
    for r in df.to_dict(orient="records"):
        head = f"  {r['surface']:<11s} {r['mode']:<5s}"
        if not r["feasible"]:
            click.echo(f"{head} infeasible: {r['reason']}")
            continue
        line = (
            f"{head} v {r['speed_mps']:.3g} m/s  P {r['power_w']:.4g} W  "
            f"CoT {r['cost_of_transport']:.3g}"
        )
        if r["mode"] == "skate":
            line += (
                f"  gait d0 {r['d0_m']:.3g} m, theta0 {r['theta0_rad']:.3g} rad, "
                f"omega {r['omega_radps']:.3g} rad/s, phi {r['phi_rad']:.3g} rad"
            )
        else:
            line += f"  period {r['crawl_period_s']:.3g} s"
        click.echo(line)
    for name, info in table.meta["settings"]["skate_search"].items():
        click.echo(f"skate search on {name}: {info['runs']} runs, {info['message']}")
    for p in paths:
        click.echo(f"wrote {p}")
