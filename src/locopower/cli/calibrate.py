"""``locopower calibrate``: fit the simulation's uncertain parameters to measured runs."""

from __future__ import annotations

import click

from locopower.cli._common import FLOAT, INT, echo_table, emit_json, ensure_out_dir, json_option
from locopower.cli._sim_options import duration_option, negative_power_option, sim_params_options


@click.command(
    "calibrate",
    help=(
        "Fit the Roller-Walker simulation's uncertain parameters (default: the slip-angle "
        "law's cornering stiffness [1/rad] and the motor rotor inertia [kg m^2]) to measured "
        "runs. MEASURED.csv has one row per steady run: gait (skating|crawl), d0_m, theta0_rad, "
        "omega_radps, phi_rad (skating) or crawl_speed_mps (crawl), mass_kg, speed_mps, "
        "power_total_w and power_basal_w; the simulated electrical joint power is compared with "
        "power_total_w - power_basal_w. Prints the fitted values with their relative "
        "uncertainty (or says a parameter is not identifiable), the residuals of every run, and "
        "writes a parameter file (--out, JSON) that simulate, sweep and optimize read with "
        "--params FILE. The package ships the Roller-Walker hardware run: `locopower "
        "calibrate --shipped` fits to it (the built-in defaults are that fit)."
    ),
)
@click.argument("measured", required=False, type=click.Path(dir_okay=False))
@click.option(
    "--shipped",
    is_flag=True,
    help="Use the shipped Roller-Walker hardware measurement instead of MEASURED.csv.",
)
@click.option(
    "--fit",
    "fit_names",
    default="cornering_stiffness_per_rad,rotor_inertia_kgm2",
    show_default=True,
    help="Comma-separated parameters to fit: cornering_stiffness_per_rad, fds_k_mps_per_n, "
    "rotor_inertia_kgm2, eta_forward.",
)
@click.option(
    "--speed-sigma-rel",
    type=FLOAT,
    default=0.02,
    show_default=True,
    help="Assumed relative uncertainty of a measured speed [-].",
)
@click.option(
    "--power-sigma-rel",
    type=FLOAT,
    default=0.05,
    show_default=True,
    help="Assumed relative uncertainty of a measured net power [-].",
)
@click.option(
    "--max-evals",
    type=INT,
    default=40,
    show_default=True,
    help="Most evaluations of the data set (each simulates every measured run once), a hard "
    "cap; at least 1 + 2 x the number of --fit parameters (the start point and its slopes).",
)
@duration_option
@negative_power_option
@click.option(
    "--extrapolate",
    is_flag=True,
    help="Simulate measured runs whose gait parameters lie outside the validated ranges.",
)
@sim_params_options
@click.option(
    "--out",
    "out_file",
    type=click.Path(dir_okay=False),
    default="calibrated_params.json",
    show_default=True,
    help="Parameter file to write (JSON; read back with --params FILE); runs CSV beside it.",
)
@json_option
def command(
    measured: str | None,
    shipped: bool,
    fit_names: str,
    speed_sigma_rel: float,
    power_sigma_rel: float,
    max_evals: int,
    duration_s: float | None,
    negative_power: str,
    extrapolate: bool,
    out_file: str,
    as_json: bool,
    sim_params,
    robot,
) -> None:
    from pathlib import Path

    from locopower.errors import ConfigError
    from locopower.studies.calibration import (
        SimCalibrator,
        load_measurements,
        shipped_measurement,
    )

    if shipped == (measured is not None):
        raise ConfigError("give exactly one of MEASURED.csv or --shipped.")
    from locopower.cli._applies import inapplicable

    modes = {"lateral_law": sim_params.lateral_law, "gear_model": sim_params.gear_model}
    for name in (f.strip() for f in fit_names.split(",")):
        if why := inapplicable(name, modes):
            raise ConfigError(f"--fit {name}: {why} (it would not move the fit); leave it out.")
    path = shipped_measurement() if shipped else Path(measured)
    df = load_measurements(path)
    est = SimCalibrator(
        parameters=[f.strip() for f in fit_names.split(",") if f.strip()],
        start=sim_params,
        speed_sigma_rel=speed_sigma_rel,
        power_sigma_rel=power_sigma_rel,
        duration_s=duration_s,
        negative_power=negative_power,
        max_evals=max_evals,
        robot=robot,
        extrapolate=extrapolate,
    )
    res = est.fit(
        df, source="locopower/data/roller_walker_hardware.csv" if shipped else str(path)
    ).result_
    out = Path(out_file)
    ensure_out_dir(out.parent if str(out.parent) else ".")
    res.write_params_file(out)
    runs_csv = out.with_suffix(".runs.csv")
    res.to_dataframe().to_csv(runs_csv, index=False)
    doc = res.to_dict()
    doc["files"] = [str(out), str(runs_csv)]
    if as_json:
        emit_json(doc)
        return
    click.echo(
        f"calibration of robot {robot.name} ({robot.hash}) to {len(df)} measured run(s) of {path}"
    )
    for n, v in res.fitted.items():
        sd = res.rel_std.get(n)
        if res.identifiable.get(n) and sd == sd:
            click.echo(f"  {n} = {v:.4g} (+- {100 * sd:.2g} %)")
        else:
            click.echo(f"  {n} = {v:.4g} (not identifiable from these data)")
    echo_table(
        res.runs.to_dict(orient="records"),
        [
            "gait",
            "speed_meas_mps",
            "speed_sim_mps",
            "power_meas_w",
            "power_sim_w",
            "speed_residual_sigma",
            "power_residual_sigma",
        ],
    )
    for note in res.notes:
        click.echo(f"note: {note}")
    state = "converged" if res.converged else "not converged"
    click.echo(f"{res.n_evals} simulations of the data set, {state}: {res.message}")
    click.echo(f"wrote {out}, {runs_csv}")
