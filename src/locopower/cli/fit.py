"""``locopower fit``: fit kinematic, torque and power models from a robot's logs."""

from __future__ import annotations

import click

from locopower.cli._bag_options import bag_options, split_bag_kwargs
from locopower.cli._common import (
    FLOAT,
    SEED,
    echo_columns,
    echo_table,
    emit_json,
    ensure_out_dir,
    json_option,
    parse_values,
)
from locopower.errors import ConfigError
from locopower.xrl.curvefit import CURVE_FORMS
from locopower.xrl.fitting import POWER_MODELS, SPEC_HOLDOUT_FREQUENCIES_HZ, SPLIT_METHODS


@click.command(
    "fit",
    help="""Fit a skid-steered hexapod's kinematic, torque and power models from its logs.

    Input, either a per-trial summary table (--summary FILE, CSV or Parquet; columns f_hz,
    turn_gain, speed_mps, turn_radius_m (empty or inf = straight), power_inner_w, power_outer_w
    and optionally torque_inner_nm, torque_outer_nm, turn_direction) or raw time series
    (--trials FILE with trial, f_hz, turn_gain, speed_mps, turn_radius_m; --samples FILE with
    trial, time_s, leg (1-6), torque_nm, angular_velocity_radps, current_a; and the motor
    resistance --resistance-ohm), from which side power and torque are computed over whole
    gait cycles.

    ROS bags (--bag, ROS 1 or ROS 2 SQLite/MCAP; no ROS install needed) replace --samples:
    per-leg effort [N m] and velocity [rad/s] from sensor_msgs/JointState, motor current [A]
    from a second topic, speed and turn radius from nav_msgs/Odometry, f_hz and turn gain per
    trial from two std_msgs/Float64 topics or the --trials table. Trials: one bag per trial
    (repeat --bag; trial id = bag name), or one bag with a std_msgs/String trial-marker topic,
    or one bag and a --trials table with start_s, end_s. Name topics with --topics FILE.yaml
    or --topic KEY=TOPIC; --list-topics shows what a bag holds.

    Fits v = k f, rho = A exp(-B t_g) + C, tau(rho) = A exp(-B rho) + C per side and the
    two-stage power model P = a(rho) v + b(rho) per side. Trials are split with --seed into
    fitting and held-out parts (80/20 stratified by turn gain by default); the average relative
    error on the held-out part is reported per model and side (validation_error_pct).

    --power-model picks the power-model family: empirical (the two-stage fit above), physics
    (a skid-steered vehicle's mechanics on the tripod's feet: stride resistance mu_r, foot
    friction mu, shear modulus K [m], copper loss c, with the mass --mass-kg and the leg
    geometry; straight motion and every radius down to a pivot turn are physical) or both
    (default: fitted on the same split, held-out errors side by side). Every coefficient is
    given with its standard error; strongly correlated pairs (|r| > 0.95) are flagged as not
    separately identifiable. --holdout-radius-below R and --holdout-speed-above V replace the
    split by an extrapolation test: fit on the rest, report each model's error on those
    trials. --truth FILE (synthetic logs) compares each fit with the truth by its predictions
    over the data's range.

    Outputs: --out model.json (loadable by `locopower power --model` and the planner; with
    --power-model both the physics model goes beside it as model-physics.json), --plots DIR
    (figures + CSV), --json (coefficients with standard errors, validation_error_pct, the
    held-out table, split, notes).
    """,
)
@click.option(
    "--summary",
    "summary_file",
    type=click.Path(dir_okay=False),
    help="Per-trial summary table (.csv or .parquet).",
)
@click.option(
    "--trials",
    "trials_file",
    type=click.Path(dir_okay=False),
    help="Raw logs: trials table (.csv or .parquet).",
)
@click.option(
    "--samples",
    "samples_file",
    type=click.Path(dir_okay=False),
    help="Raw logs: samples table (.csv or .parquet).",
)
@click.option("--resistance-ohm", type=FLOAT, help="Raw logs: motor resistance R [ohm].")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Seed of the split.")
@click.option(
    "--test-fraction",
    type=FLOAT,
    default=0.2,
    show_default=True,
    help="Share of trials held out for validation, in [0, 1) (0: no validation).",
)
@click.option(
    "--split",
    type=click.Choice(SPLIT_METHODS),
    default="stratified",
    show_default=True,
    help="How trials are held out.",
)
@click.option(
    "--holdout-frequencies-hz",
    default=",".join(map(str, SPEC_HOLDOUT_FREQUENCIES_HZ)),
    show_default=True,
    help="Frequencies held out by --split held-out-speeds [Hz].",
)
@click.option(
    "--curve-form",
    type=click.Choice(CURVE_FORMS),
    default="auto",
    show_default=True,
    help="Form of a(rho), b(rho), tau(rho): auto picks exp or constant by F-test.",
)
@click.option(
    "--torque-inner-min-radius-m",
    type=FLOAT,
    default=None,
    help="Leave inner torque below this radius out of the torque fit (XRL: 2.14).",
)
@click.option(
    "--power-model",
    type=click.Choice(POWER_MODELS),
    default="both",
    show_default=True,
    help="Power-model family: empirical P = a(rho) v + b(rho), physics (skid-steer), or both.",
)
@click.option(
    "--holdout-radius-below",
    "holdout_radius_below_m",
    type=FLOAT,
    default=None,
    help="Extrapolation test: hold out every trial with turn radius below this [m].",
)
@click.option(
    "--holdout-speed-above",
    "holdout_speed_above_mps",
    type=FLOAT,
    default=None,
    help="Extrapolation test: hold out every trial with speed above this [m/s].",
)
@click.option(
    "--mass-kg",
    type=FLOAT,
    default=None,
    help="Robot mass [kg], for the physics model and the plausibility checks (power per kg, "
    "cost of transport; default: nominal XRL, 8 kg).",
)
@click.option(
    "--leg-length-m",
    type=FLOAT,
    default=None,
    help="Leg length [m] for the plausibility check of the stride per gait cycle v/f "
    "(default: the XRL's leg radius, 0.133 m).",
)
@click.option(
    "--truth",
    "truth_file",
    type=click.Path(dir_okay=False),
    help="Known model (synthetic logs' truth JSON): compare the fits' predictions with it.",
)
@click.option("--name", default="fitted", show_default=True, help="Name of the fitted model.")
@click.option("--out", "out_file", type=click.Path(dir_okay=False), help="Write the model JSON.")
@click.option(
    "--plots",
    "plots_dir",
    type=click.Path(file_okay=False),
    help="Write the fit figures (PNG + CSV) into this folder.",
)
@bag_options(
    multiple=True,
    keys="joints, motor_current, odometry, trial_marker, gait_frequency, turn_gain",
)
@json_option
def command(
    summary_file,
    trials_file,
    samples_file,
    resistance_ohm,
    seed,
    test_fraction,
    split,
    holdout_frequencies_hz,
    curve_form,
    torque_inner_min_radius_m,
    power_model,
    holdout_radius_below_m,
    holdout_speed_above_mps,
    mass_kg,
    leg_length_m,
    truth_file,
    name,
    out_file,
    plots_dir,
    as_json,
    **bag_kw,
):
    from locopower.xrl.fitting import fit_xrl_models

    bag = split_bag_kwargs(bag_kw)
    if bag["bags"]:
        trials_file, samples_file = _tables_from_bags(
            bag, summary_file, trials_file, samples_file, as_json
        )
        if trials_file is None:  # --list-topics printed them
            return
    else:
        from locopower.cli._bag_options import refuse_bag_options_without_bag

        refuse_bag_options_without_bag(bag)

    raw = any(x is not None for x in (trials_file, samples_file, resistance_ohm))
    if summary_file is None and not raw:
        raise ConfigError(
            "give --summary FILE, or --trials FILE --samples FILE --resistance-ohm R."
        )
    if summary_file is not None and raw:
        raise ConfigError("give either --summary or --trials/--samples/--resistance-ohm, not both.")
    if raw:
        for opt, val in (
            ("--trials", trials_file),
            ("--samples", samples_file),
            ("--resistance-ohm", resistance_ohm),
        ):
            if val is None:
                raise ConfigError(
                    f"raw logs need --trials, --samples and --resistance-ohm; {opt} is missing."
                )
    _refuse_unused_split_options(split)
    extrapolating = holdout_radius_below_m is not None or holdout_speed_above_mps is not None
    if extrapolating:
        _refuse_split_with_holdouts()
    if mass_kg is not None:
        if not (mass_kg > 0 and mass_kg < 1e4):
            raise ConfigError(f"--mass-kg={mass_kg:g} must be a robot's mass in (0, 1e4) kg.")
    truth = None
    if truth_file is not None:
        from locopower.xrl.model import XrlModel

        truth = XrlModel.load(truth_file)
    report = fit_xrl_models(
        summary_file,
        trials=trials_file,
        samples=samples_file,
        resistance_ohm=resistance_ohm,
        seed=seed,
        test_fraction=test_fraction,
        split=split,
        holdout_frequencies_hz=tuple(
            parse_values(holdout_frequencies_hz, "holdout-frequencies-hz")
        ),
        curve_form=curve_form,
        inner_torque_min_radius_m=torque_inner_min_radius_m,
        name=name,
        power_model=power_model,
        holdout_radius_below_m=holdout_radius_below_m,
        holdout_speed_above_mps=holdout_speed_above_mps,
        mass_kg=mass_kg,
        leg_length_m=leg_length_m,
        truth=truth,
    )
    written = {}
    if out_file:
        from pathlib import Path

        primary = report.model if report.empirical else report.physics_model
        written["model"] = str(primary.save(out_file))
        if power_model == "both":
            p = Path(out_file)
            written["physics_model"] = str(
                report.physics_model.save(p.with_name(f"{p.stem}-physics{p.suffix or '.json'}"))
            )
    if plots_dir:
        import matplotlib

        matplotlib.use("Agg")
        written["plots"] = [str(p) for p in report.plot_all(ensure_out_dir(plots_dir))]
    columns = report.model.meta.get("columns", {})
    if as_json:
        emit_json({**report.to_dict(), "columns": columns, "written": written})
        return
    echo_columns(columns, "columns read")
    _print_report(report, seed, written)


def _print_report(report, seed, written) -> None:
    m = report.model
    sp = report.split
    how = (
        "extrapolation test: held out "
        + " or ".join(
            t
            for t in (
                f"radius < {sp['holdout_radius_below_m']:g} m"
                if sp["holdout_radius_below_m"] is not None
                else "",
                f"speed > {sp['holdout_speed_above_mps']:g} m/s"
                if sp["holdout_speed_above_mps"] is not None
                else "",
            )
            if t
        )
        if sp["method"] == "extrapolation"
        else f"split={sp['method']}, seed={seed}"
    )
    click.echo(
        f"fitted {len(report.data)} trials ({sp['n_train']} fit, {sp['n_test']} held out, "
        f"{how}){' from SYNTHETIC logs' if m.synthetic else ''}"
    )
    se_k = report.kinematics_stderr.get("speed_per_hz")
    k_txt = f"{m.kinematics.speed_per_hz:.4g}" + (f" (+-{se_k:.2g})" if se_k is not None else "")
    click.echo(
        f"kinematics: v = {k_txt} * f  [m/s], "
        f"rho = {report.curve_fits['turn_radius'].format_with_errors('t_g')}  [m]"
    )
    if report.empirical:
        for side in ("inner", "outer"):
            a = report.curve_fits[f"a_{side}"].format_with_errors("rho")
            b = report.curve_fits[f"b_{side}"].format_with_errors("rho")
            click.echo(f"power inner: a(rho) = {a} [W/(m/s)], b(rho) = {b} [W]".replace(
                "inner", side, 1))  # fmt: skip
    if report.physics is not None:
        click.echo(
            "power physics (skid-steer; "
            f"m = {report.physics.model.geometry.mass_kg:g} kg, "
            f"l = {report.physics.model.geometry.half_length_m:g} m, "
            f"w = {report.physics.model.geometry.half_track_m:g} m, "
            f"L = {report.physics.model.geometry.stance_length_m:.4g} m):"
        )
        for line in report.physics.format_parameters():
            click.echo(f"  {line}")
    if report.torque is not None:
        for side in ("inner", "outer"):
            r0, r1 = getattr(report.torque, f"{side}_radius_range_m")
            click.echo(
                f"torque {side}: {report.curve_fits[f'torque_{side}'].format_with_errors('rho')} "
                f"[N m], valid {r0:.6g}-{r1:.6g} m"
            )
    click.echo("held-out average relative error [%]:")
    for k, v in report.validation_error_pct.items():
        if k == "power" and report.physics_errors is not None:
            continue
        vals = ", ".join(f"{s}={'-' if e is None else f'{e:.2f}'}" for s, e in v.items())
        click.echo(f"  model={k}, {vals}")
    if report.physics_errors is not None:
        click.echo("held-out power error by family [%] (same trials):")
        echo_table(
            [
                {
                    "power_model": r["power_model"],
                    **{s: round(r[s], 2) for s in ("inner", "outer", "total")},
                }
                for r in report.held_out_table()
            ]
        )
    if report.truth_comparison:
        click.echo("predictions against the truth over the data's range [% of truth power]:")
        echo_table(
            [
                {"power_model": k, **{c: round(x, 2) for c, x in v.items()}}
                for k, v in report.truth_comparison.items()
            ]
        )
    if report.empirical:
        click.echo("stage-1 lines per turn gain:")
        echo_table(report.lines.to_dict("records"))
    for note in report.notes:
        click.echo(f"note: {note}")
    for k, v in written.items():
        click.echo(f"wrote {k}: {v}")


def _tables_from_bags(bag, summary_file, trials_file, samples_file, as_json):
    """Trials and samples DataFrames from --bag (``(None, None)`` after --list-topics)."""
    from locopower.cli import _bag_options

    for opt, val in (("--summary", summary_file), ("--samples", samples_file)):
        if val is not None:
            raise ConfigError(
                f"--bag replaces {opt}: the bag holds the samples (use --trials for a "
                "trials table)."
            )
    if bag["list_topics"]:
        _bag_options.list_topics(bag["bags"], as_json)
        return None, None
    from locopower.rosbag import read_fit_bags

    return read_fit_bags(bag["bags"], _bag_options.mapping(bag), trials_file)


def _refuse_split_with_holdouts() -> None:
    """An extrapolation hold-out replaces the split: --split/--test-fraction/--seed conflict."""
    ctx = click.get_current_context()
    for name in ("split", "test_fraction", "holdout_frequencies_hz", "seed"):
        if ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT:
            raise ConfigError(
                f"--{name.replace('_', '-')} does not apply with --holdout-radius-below/"
                "--holdout-speed-above (they hold out the trials beyond the limit instead of a "
                "split); drop one of the two."
            )


def _refuse_unused_split_options(split: str) -> None:
    """--test-fraction and --holdout-frequencies-hz each apply to some --split methods only."""
    ctx = click.get_current_context()
    given = {
        name
        for name in ("test_fraction", "holdout_frequencies_hz")
        if ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT
    }
    if split == "held-out-speeds" and "test_fraction" in given:
        raise ConfigError(
            "--test-fraction does not apply to --split held-out-speeds (it holds out whole "
            "frequencies); choose them with --holdout-frequencies-hz, or use --split stratified."
        )
    if split != "held-out-speeds" and "holdout_frequencies_hz" in given:
        raise ConfigError(
            f"--holdout-frequencies-hz applies to --split held-out-speeds only (got --split "
            f"{split}); add --split held-out-speeds or drop the option."
        )
