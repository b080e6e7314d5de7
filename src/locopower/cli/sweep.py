"""``locopower sweep``: run the Roller-Walker simulation over a grid of gait parameters."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from locopower.cli._common import INT, echo_table, emit_json, ensure_out_dir, json_option
from locopower.cli._sim_options import (
    VALUES_SPEC,
    check_designs,
    crawl_posture_options,
    duration_option,
    gait_parameter_options,
    mixed_settings_option,
    negative_power_option,
    parse_robot_params,
    robot_param_option,
    scheduler_option,
    sim_params_options,
    workers_option,
)
from locopower.studies.presets import STUDIES

_EPILOG = "\b\nStudies (--study NAME; explicit options override a preset's values):\n" + "\n".join(
    f"  {name:7s} {p.description}" for name, p in STUDIES.items()
)


def _summary(result, gait: str, require_steady: bool) -> dict:
    """Optimum of each specific resistance (steady, ok rows), or the reason there is none."""
    from locopower.errors import LocopowerError
    from locopower.studies.sweep import EPS_METRICS

    out: dict = {}
    for m in EPS_METRICS:
        if m not in result.metrics:
            continue
        try:
            best = result.optimum(m, require_steady=require_steady)
        except LocopowerError as exc:
            out[m] = {"error": str(exc)}
            continue
        out[m] = {"value": best[m], **{n: best[n] for n in result.param_names}}
        if m == "eps_wh" and gait == "skating":
            from locopower.sim.contact import MU_T_VINYL

            out[m]["eps_wh_over_mu_t"] = best[m] / MU_T_VINYL
            if "eps_wh_identity" in best:
                out[m]["eps_wh_identity"] = best["eps_wh_identity"]
    return out


@click.command(
    "sweep",
    help=(
        "Run the Roller-Walker simulation at every combination of the given gait parameters (each "
        f"{VALUES_SPEC}) and write a tidy results table, one row per run: point_id, status, the "
        "parameters d0_m, theta0_rad, omega_radps, phi_rad (crawl: speed_mps), the metrics of "
        "`simulate` (speed_mps [m/s], power_wh_w, power_j_w, power_e_w [W], eps_wh, eps_j, eps_e "
        "[-], steady_state), seed, duration_s, wall_time_s, version and error. Rows are appended "
        "to OUT/results.csv as runs finish; re-running the same command skips finished points (so "
        "an interrupted sweep resumes). A point that fails is recorded as failed. Figures: heat "
        "maps of eps_wh, eps_j, eps_e with the optimum marked for 2-D sweeps, speed, power and "
        "eps versus the parameter for 1-D sweeps (PNG, with CSV data beside), and "
        "OUT/summary.json with the optima. Parameters not given take the simulate defaults or the "
        "--study preset's values."
    ),
    epilog=_EPILOG,
)
@click.option(
    "--study",
    type=click.Choice(list(STUDIES)),
    default=None,
    help="Run a study of the spec with its parameter values (listed below).",
)
@click.option(
    "--gait",
    type=click.Choice(["skating", "crawl"]),
    default=None,
    help="Gait to simulate (default skating; crawl needs --speed-mps or --study crawl).",
)
@gait_parameter_options("values")
@duration_option
@negative_power_option
@click.option("--extrapolate", is_flag=True, help="Allow parameters outside their valid ranges.")
@click.option("--seed", type=INT, default=0, show_default=True, help="Seed passed to every run.")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    required=True,
    help="Folder for results.csv (resumable), figures, their CSV data and summary.json "
    "(required: a sweep writes many files, so it never picks a folder for you).",
)
@workers_option
@scheduler_option
@mixed_settings_option
@click.option("--retry-failed", is_flag=True, help="Re-run points recorded as failed.")
@click.option(
    "--allow-unsteady",
    is_flag=True,
    help="Let runs that did not reach steady state be optima (default: steady runs only).",
)
@click.option("--no-plots", is_flag=True, help="Do not draw figures.")
@crawl_posture_options
@robot_param_option
@sim_params_options
@json_option
def command(
    study: str | None,
    gait: str | None,
    gait_values: dict[str, str | None],
    duration_s: float | None,
    negative_power: str,
    extrapolate: bool,
    seed: int,
    out_dir: str,
    workers: int | None,
    scheduler: str | None,
    mixed_settings: bool,
    retry_failed: bool,
    allow_unsteady: bool,
    no_plots: bool,
    lateral_reach_m: float | None,
    ride_height_m: float | None,
    as_json: bool,
    robot_params: tuple[str, ...],
    sim_params,
    robot,
) -> None:
    from locopower.cli._applies import refuse_inapplicable
    from locopower.errors import ConfigError
    from locopower.sim import gait_table
    from locopower.studies.grid import ParameterGrid, check_bounds
    from locopower.studies.presets import (
        UNITS,
        parameter_bounds,
        parameter_defaults,
        point_function,
        study_preset,
    )
    from locopower.studies.robot_rows import check_robot_rows
    from locopower.studies.run_settings import RunSettings
    from locopower.studies.sweep import run_sweep

    preset = study_preset(study) if study else None
    given = gait_values
    gait = gait or (preset.gait if preset else ("crawl" if given["speed_mps"] else "skating"))
    if preset and preset.gait != gait:
        raise ConfigError(f"--study {study} is a {preset.gait} study; it cannot run --gait {gait}.")
    names = tuple(p.name for p in gait_table.parameters(gait))
    refuse_inapplicable({"gait": gait})  # options of the other gait
    posture = {"lateral_reach_m": lateral_reach_m, "ride_height_m": ride_height_m}
    design = parse_robot_params(robot_params, names)
    fn = point_function(
        gait,
        negative_power=negative_power,
        extrapolate=extrapolate,
        params=sim_params,
        robot=robot,
        design=bool(design),
        **({k: v for k, v in posture.items() if v is not None} if gait == "crawl" else {}),
    )
    defaults = parameter_defaults(gait, robot)
    specs: dict[str, str] = {}
    for n in names:
        if given[n] is not None:
            specs[n] = given[n]
        elif preset and n in preset.specs:
            specs[n] = preset.specs[n]
        elif n in defaults:
            specs[n] = repr(defaults[n])
        else:
            raise ConfigError(f"--{n.replace('_', '-')} is required for the {gait} gait.")
    from locopower.studies.grid import parse_values

    design_axes = {n: parse_values(v, f"robot-param {n}") for n, v in design.items()}
    check_designs(robot, design_axes)
    grid = ParameterGrid.from_specs({**design_axes, **specs})
    if not extrapolate:
        check_bounds(grid, parameter_bounds(gait, robot), units=UNITS)
    _check_grid(grid, gait, duration_s, extrapolate, posture, robot)
    out = ensure_out_dir(out_dir)
    check_robot_rows(out / "results.csv", robot)
    result = run_sweep(
        grid,
        fn,
        RunSettings(
            out_path=out / "results.csv",
            workers=workers,
            scheduler=scheduler,
            duration_s=duration_s,
            seed=seed,
            settings={
                "gait": gait,
                "sim_params": sim_params.to_dict(),
                "robot": robot.label,
                "design": sorted(design),
            },
            mixed_settings=mixed_settings,
            progress=not as_json and sys.stderr.isatty(),
        ),
        retry_failed=retry_failed,
    )
    figures: list[Path] = []
    if not no_plots:
        import matplotlib

        matplotlib.use("Agg")
        figures = result.save_figures(
            out, prefix=study or "sweep", require_steady=not allow_unsteady
        )
    summary = {
        "study": study,
        "gait": gait,
        "grid": {k: list(v) for k, v in grid.axes.items()},
        "n_points": len(result.rows),
        "n_run": result.n_run,
        "n_reused": result.n_reused,
        "n_failed": result.n_failed,
        "settings_hash": result.settings_hash,
        "robot": {"name": robot.name, "hash": robot.hash},
        "design_parameters": sorted(design),
        "results_csv": str(out / "results.csv"),
        "figures": [str(p) for p in figures],
        "optimum": _summary(result, gait, not allow_unsteady),
    }
    from locopower.jsonio import to_json

    (out / "summary.json").write_text(to_json(summary) + "\n", encoding="utf-8")
    if as_json:
        emit_json(result.records())
        return
    cols = [*grid.names, *(c for c in ("speed_mps", "measured_speed_mps") if c in result.metrics)]
    cols += [
        c
        for c in ("speed_over_v_qs", "eps_wh", "eps_wh_identity", "eps_j", "eps_e", "steady_state")
        if c in result.metrics
    ]
    echo_table(result.records(), [*cols, "status"])
    click.echo(
        f"\n{len(result.rows)} points: {result.n_run} run now, {result.n_reused} reused from "
        f"{out / 'results.csv'}, {result.n_failed} failed."
    )
    for m, best in summary["optimum"].items():
        if "error" in best:
            click.echo(f"optimum {m}: none ({best['error']})")
            continue
        at = ", ".join(f"{n}={best[n]:.4g}" for n in result.varying) or "the single point"
        extra = (
            f" (eps_wh/mu_t = {best['eps_wh_over_mu_t']:.3g})" if "eps_wh_over_mu_t" in best else ""
        )
        click.echo(f"optimum {m} = {best['value']:.4g} at {at}{extra}")
    for p in [*figures, out / "summary.json"]:
        click.echo(f"wrote {p}")


def _check_grid(grid, gait: str, duration_s, extrapolate: bool, posture: dict, robot) -> None:
    """Every point of ``grid`` checked as ``simulate`` checks its one run (posture, workspace,
    window), before the first run: a value ``simulate`` refuses is refused, not a failed row.
    A point with design parameters is checked on its designed robot; a design the robot
    checks reject stays a failed row with the reason (as ``--robot-param`` says)."""
    from locopower.errors import ConfigError, LocopowerError
    from locopower.sim.api import check_point
    from locopower.sim.design import split_point
    from locopower.sim.robot import with_design

    kw = {k: v for k, v in posture.items() if v is not None} if gait == "crawl" else {}
    points = grid.points()
    for point in points:
        gait_point, design = split_point(point)
        try:
            designed = with_design(robot, design) if design else robot
        except ConfigError:
            continue
        try:
            check_point(
                gait, gait_point, duration_s=duration_s, extrapolate=extrapolate, robot=designed,
                **kw,
            )  # fmt: skip
        except LocopowerError as exc:
            if len(points) == 1:
                raise
            at = ", ".join(f"{k}={v:g}" for k, v in point.items())
            raise type(exc)(f"grid point {at}: {exc}") from None
