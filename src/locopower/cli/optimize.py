"""``locopower optimize``: gait parameters minimising a specific resistance of the simulation."""

from __future__ import annotations

import sys

import click

from locopower.cli._common import FLOAT, INT, emit_json, ensure_out_dir, json_option
from locopower.cli._sim_options import (
    BOUNDS_SPEC,
    check_designs,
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
from locopower.studies.optimize import METHODS
from locopower.studies.presets import SKATING_PARAMS

#: Free parameters (and their bounds) when none is given: the study-2 map's ranges.
DEFAULT_FREE = {"d0_m": "0.03:0.08", "theta0_rad": "0.05:0.4"}


@click.command(
    "optimize",
    help=(
        "Find the skating gait parameters that minimise a specific resistance (eps_wh, eps_j or "
        "eps_e, dimensionless) of the Roller-Walker simulation. Give each parameter as "
        f"{BOUNDS_SPEC}. If no parameter is given as low:high, d0 is free in 0.03:0.08 m and "
        "theta0 in 0.05:0.4 rad (the study-2 map); parameters neither given nor free keep the "
        "simulate defaults (d0 0.05 m, theta0 0.15 rad, omega pi rad/s, phi pi/2 rad). Methods: "
        "grid (coarse grid then zooming grids, parallel; default), nelder-mead (coarse grid then "
        "bounded Nelder-Mead), differential-evolution (seeded). Only runs that reached steady "
        "state count unless --allow-unsteady. Prints the optimum, its metrics and how many runs "
        "it took; with --out DIR writes evaluations.csv (every run; re-running resumes from it), "
        "optimum.json and history.png with history.csv."
    ),
)
@click.option(
    "--metric",
    type=click.Choice(["eps_wh", "eps_j", "eps_e"]),
    default="eps_e",
    show_default=True,
    help="Specific resistance to minimise: wheel contacts, joint mechanical or electrical.",
)
@gait_parameter_options("bounds", "skating")
@click.option(
    "--method", type=click.Choice(METHODS), default="grid", show_default=True, help="Search method."
)
@click.option(
    "--grid-points",
    type=INT,
    default=5,
    show_default=True,
    help="Points per free parameter in the coarse grid (and each zoom).",
)
@click.option(
    "--max-evals", type=INT, default=150, show_default=True, help="Budget of simulation runs."
)
@click.option(
    "--xtol",
    type=FLOAT,
    default=0.01,
    show_default=True,
    help="Stop when the search scale is below this fraction of each parameter's range.",
)
@duration_option
@negative_power_option
@click.option(
    "--allow-unsteady", is_flag=True, help="Let runs that did not reach steady state count."
)
@click.option("--seed", type=INT, default=0, show_default=True, help="Seed (runs and DE).")
@workers_option
@scheduler_option
@mixed_settings_option
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="Folder for evaluations.csv (resumable), optimum.json, history.png and history.csv.",
)
@robot_param_option
@click.option(
    "--per-design",
    is_flag=True,
    help="With --robot-param axes (each a value list or start:stop:count): optimise the gait "
    "once per design and write OUT/designs.csv, designs.png and designs.json (the optimum per "
    "design). Without it a --robot-param low:high is optimised together with the gait.",
)
@sim_params_options
@json_option
def command(
    metric: str,
    gait_values: dict[str, str | None],
    method: str,
    grid_points: int,
    max_evals: int,
    xtol: float,
    duration_s: float | None,
    negative_power: str,
    allow_unsteady: bool,
    seed: int,
    workers: int | None,
    scheduler: str | None,
    mixed_settings: bool,
    out_dir: str | None,
    as_json: bool,
    robot_params: tuple[str, ...],
    per_design: bool,
    sim_params,
    robot,
) -> None:
    from locopower.errors import ConfigError
    from locopower.jsonio import to_json
    from locopower.studies.grid import parse_bounds, parse_values
    from locopower.studies.optimize import OptimizeConfig, optimize
    from locopower.studies.presets import (
        UNITS,
        parameter_bounds,
        parameter_defaults,
        point_function,
    )
    from locopower.studies.run_settings import RunSettings

    given = dict(gait_values)
    if all(v is None for v in given.values()):
        given.update(DEFAULT_FREE)
    elif all(given[n] is None or ":" not in given[n] for n in SKATING_PARAMS):
        # only fixed values given: the default free parameters stay free unless fixed
        given.update({k: v for k, v in DEFAULT_FREE.items() if given[k] is None})
    design = parse_robot_params(robot_params, SKATING_PARAMS)
    if per_design and not design:
        raise ConfigError("--per-design needs at least one --robot-param axis; add one.")
    valid = parameter_bounds("skating", robot)
    defaults = parameter_defaults("skating", robot)
    bounds: dict[str, tuple[float, float]] = {}
    fixed: dict[str, float] = {}
    for n in SKATING_PARAMS:
        opt = n.replace("_", "-")
        text = given[n]
        if text is None:
            fixed[n] = defaults[n]
            continue
        if ":" in text:
            lo, hi = parse_bounds(text, opt)
            vlo, vhi = valid[n]
            if lo < vlo or hi > vhi:
                raise ConfigError(
                    f"--{opt} {text}: bounds must lie within the simulation's range "
                    f"[{vlo:g}, {vhi:g}] {UNITS[n]}."
                )
            bounds[n] = (lo, hi)
        else:
            values = parse_values(text, opt)
            if len(values) != 1:
                raise ConfigError(f"--{opt} {text!r}: give 'low:high' or one number, not a list.")
            fixed[n] = values[0]
    designs: list[dict[str, float]] = []
    if per_design:
        from locopower.studies.grid import ParameterGrid

        axes = {n: parse_values(v, f"robot-param {n}") for n, v in design.items()}
        check_designs(robot, axes)
        designs = [dict(p) for p in ParameterGrid.from_specs(axes)]
    else:
        for n, text in design.items():
            if ":" in text and len(text.split(":")) == 2:
                bounds[n] = parse_bounds(text, f"robot-param {n}")
                check_designs(robot, {n: list(bounds[n])})
            else:
                values = parse_values(text, f"robot-param {n}")
                if len(values) != 1:
                    raise ConfigError(
                        f"--robot-param {n}={text}: give 'low:high' or one number (a list of "
                        "designs needs --per-design)."
                    )
                check_designs(robot, {n: values})
                fixed[n] = values[0]
    if not bounds:
        raise ConfigError(
            "nothing to optimise: give a gait parameter or --robot-param as low:high."
        )
    cfg = OptimizeConfig(
        bounds,
        metric=metric,
        fixed=fixed,
        method=method,
        grid_points=grid_points,
        max_evals=max_evals,
        xtol=xtol,
        require_steady=not allow_unsteady,
    )
    out = ensure_out_dir(out_dir) if out_dir else None
    if out is not None:
        from locopower.studies.robot_rows import check_robot_rows

        check_robot_rows(out / "evaluations.csv", robot)
    fn = point_function(
        "skating",
        negative_power=negative_power,
        params=sim_params,
        robot=robot,
        design=bool(design),
    )
    run = RunSettings(
        out_path=None if out is None else out / "evaluations.csv",
        workers=workers,
        scheduler=scheduler,
        duration_s=duration_s,
        seed=seed,
        settings={
            "gait": "skating",
            "sim_params": sim_params.to_dict(),
            "robot": robot.label,
            "design": sorted(design),
        },
        mixed_settings=mixed_settings,
        progress=not as_json and sys.stderr.isatty(),
    )
    if per_design:
        _per_design(fn, cfg, designs, run, out, as_json, robot)
        return
    res = optimize(fn, cfg, run)
    doc = res.to_dict()
    doc["robot"] = {"name": robot.name, "hash": robot.hash}
    if out is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        (out / "optimum.json").write_text(to_json(doc) + "\n", encoding="utf-8")
        ax = res.plot()
        ax.figure.savefig(out / "history.png", dpi=120)
        plt.close(ax.figure)
        res.to_dataframe().to_csv(out / "history.csv", index=False)
    if as_json:
        emit_json(doc)
        return
    at = ", ".join(f"{n}={v:.4g} {UNITS.get(n, '')}".rstrip() for n, v in res.best_point.items())
    click.echo(f"minimum {metric} = {res.best_value:.4g} at {at}")
    m = doc["best_metrics"]
    click.echo(
        "metrics: "
        + ", ".join(f"{k}={m[k]:.4g}" for k in ("speed_mps", "eps_wh", "eps_j", "eps_e") if k in m)
        + f", steady_state={m.get('steady_state')}"
    )
    state = "converged" if res.converged else "not converged"
    click.echo(f"{res.n_evals} runs, {state}: {res.message}")
    if out is not None:
        for name in ("evaluations.csv", "optimum.json", "history.png", "history.csv"):
            click.echo(f"wrote {out / name}")


def _per_design(fn, cfg, designs, run, out, as_json, robot) -> None:
    """Optimise the gait once per design; print and write the per-design table."""
    from locopower.jsonio import to_json
    from locopower.studies.design import optimize_per_design

    res = optimize_per_design(fn, cfg, designs, run)
    doc = {**res.to_dict(), "robot": {"name": robot.name, "hash": robot.hash}}
    df = res.to_dataframe()
    if out is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        df.to_csv(out / "designs.csv", index=False)
        (out / "designs.json").write_text(to_json(doc) + "\n", encoding="utf-8")
        ax = res.plot()
        ax.figure.savefig(out / "designs.png", dpi=120)
        plt.close(ax.figure)
        doc["files"] = [str(out / n) for n in ("designs.csv", "designs.json", "designs.png")]
    if as_json:
        emit_json(doc)
        return
    from locopower.cli._common import echo_table

    cols = [*res.design_names, *(c for c in df.columns if c.startswith("best_"))]
    cols += ["metric_value", "speed_mps", "eps_wh", "eps_j", "eps_e", "n_evals", "error"]
    click.echo(f"optimum {res.metric} per design of robot {robot.name} ({robot.hash}):")
    echo_table(res.rows, [c for c in cols if c in df.columns])
    for p in doc.get("files", []):
        click.echo(f"wrote {p}")
