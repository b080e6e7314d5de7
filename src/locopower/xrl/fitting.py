"""Fit a robot's kinematic, torque and power models from its logs (xrl-hexapod.md sections 3-7).

- Kinematics: ``v = k f`` (least squares through the origin) and
  ``rho = A exp(-B t_g) + C`` on the curved trials.
- Torque: per side ``tau(rho) = A exp(-B rho) + C`` on the trials, with its valid radius range
  (optionally excluding inner-side trials below a radius, e.g. 2.14 m for the XRL).
- Power, two stages: per tested turn gain a line ``P = a v + b`` per side, then ``a(rho)`` and
  ``b(rho)`` across the groups' mean radii as ``A exp(-B rho) + C`` or a constant (F-test).

Straight trials (``turn_radius_m = inf``) take part as points at ``rho = inf``, where a curve
equals its limit ``C``; they are left out of the radius curve (it has no straight line).

Trials are split with a seed: by default 80/20 at random, stratified by turn gain so each
group keeps a line; or ``split="held-out-speeds"`` holds out whole frequencies (the spec's
``v in {0.096, 0.128, 0.16}`` m/s are ``f in {0.6, 0.8, 1.0}`` Hz). Every model reports its
average relative error on the held-out trials, ``validation_error_pct``. Data that cannot
support a model raises :class:`~locopower.errors.DataError` saying why.

Entry points: :func:`fit_xrl_models` (returns a :class:`FitReport`) and the scikit-learn-style
:class:`XrlFitter`.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower import __version__
from locopower.errors import ConfigError, DataError, NotFittedError
from locopower.xrl.curvefit import CURVE_FORMS, CurveFit, CurveForm, fit_exp_curve
from locopower.xrl.fit_report import FitReport
from locopower.xrl.kinematics import KinematicModel
from locopower.xrl.logs import load_summary, summarise_raw
from locopower.xrl.model import XrlModel
from locopower.xrl.physics_fit import fit_physics
from locopower.xrl.power_model import PowerModel, SidePowerModel
from locopower.xrl.skid_steer import XRL_LEG_LENGTH_M, SkidSteerGeometry
from locopower.xrl.torque import TorqueModel
from locopower.xrl.validation import (
    POOR_FIT_PCT,
    POWER_MODELS,
    SIDES,
    SPEC_HOLDOUT_FREQUENCIES_HZ,
    SPLIT_METHODS,
    compare_with_truth,
    extrapolation_mask,
    held_out_note,
    kinematics_stderr,
    physics_errors_pct,
    predict_physics,
    predict_trials,
    relative_errors_pct,
    split_trials,
    turn_gain_key,
)

#: Duty factor of the XRL walking gait (xrl-hexapod.md s. 2): stance length ``k_v d_f``.
XRL_DUTY_FACTOR = 0.65

__all__ = [
    "POWER_MODELS",
    "SPEC_HOLDOUT_FREQUENCIES_HZ",
    "SPLIT_METHODS",
    "FitReport",
    "XrlFitter",
    "fit_kinematics",
    "fit_power",
    "fit_torque",
    "fit_xrl_models",
    "radius_lines",
    "split_trials",
]


# --- individual fits -----------------------------------------------------------------------------
def fit_kinematics(summary: pd.DataFrame) -> tuple[KinematicModel, CurveFit]:
    """Fit ``v = k f`` and ``rho(t_g) = A exp(-B t_g) + C`` (curved trials only)."""
    f = summary["f_hz"].to_numpy(float)
    v = summary["speed_mps"].to_numpy(float)
    if np.unique(f).size < 2:
        raise DataError(
            f"kinematic fit: all trials have f_hz={f[0]:g}; speed v = k*f needs at least 2 "
            "distinct gait frequencies."
        )
    if np.ptp(v) <= 1e-9 * np.mean(v):
        raise DataError(
            f"kinematic fit: speed_mps does not vary (all {v[0]:g} m/s) although f_hz does; "
            "check the speed column (speed should grow with frequency)."
        )
    k = float(f @ v / (f @ f))
    curved = np.isfinite(summary["turn_radius_m"].to_numpy(float))
    g = summary["turn_gain"].to_numpy(float)[curved]
    rho = summary["turn_radius_m"].to_numpy(float)[curved]
    if np.unique(g).size < 3:
        raise DataError(
            f"kinematic fit: the turn radius curve needs curved trials at >= 3 distinct turn "
            f"gains; got {np.unique(g).size} ({', '.join(f'{x:g}' for x in np.unique(g))})."
        )
    fit = fit_exp_curve(g, rho, form="exp", name="turn_radius_m", x_name="turn_gain")
    if not (fit.curve.A > 0 and fit.curve.B > 0):
        raise DataError(
            f"kinematic fit: turn radius does not decrease with turn gain (fit {fit.curve}); "
            "check that turn_gain and turn_radius_m belong together."
        )
    model = KinematicModel(
        speed_per_hz=k,
        radius=fit.curve,
        frequency_range_hz=(float(f.min()), float(f.max())),
        turn_gain_range=(float(g.min()), float(g.max())),
    )
    return model, fit


def _check_inner_min_radius(radius_m: float | None) -> None:
    """``inner_torque_min_radius_m`` must be ``None`` or a finite radius > 0 m."""
    if radius_m is not None and not (np.isfinite(radius_m) and radius_m > 0):
        raise ConfigError(
            f"inner_torque_min_radius_m={radius_m:g} m must be a finite turn radius > 0 m "
            "(XRL: 2.14); leave it out (CLI: omit --torque-inner-min-radius-m) to use every trial."
        )


def fit_torque(
    summary: pd.DataFrame,
    *,
    curve_form: CurveForm = "auto",
    inner_min_radius_m: float | None = None,
) -> tuple[TorqueModel, dict[str, CurveFit]]:
    """Fit ``tau(rho) = A exp(-B rho) + C`` per side; the valid range is the fitted radii.

    ``inner_min_radius_m`` leaves inner-side trials below that radius out of the fit (and out of
    the valid range), for robots whose inner side misbehaves in tight turns.
    """
    _check_inner_min_radius(inner_min_radius_m)
    for col in ("torque_inner_nm", "torque_outer_nm"):
        if col not in summary:
            raise DataError(f"torque fit: the summary has no {col!r} column.")
    fits: dict[str, CurveFit] = {}
    ranges: dict[str, tuple[float, float]] = {}
    for side in SIDES:
        rho = summary["turn_radius_m"].to_numpy(float)
        keep = np.ones(rho.size, dtype=bool)
        if side == "inner" and inner_min_radius_m is not None:
            keep = rho >= inner_min_radius_m
        gains = np.unique(summary["turn_gain"].to_numpy(float)[keep])
        finite = rho[keep & np.isfinite(rho)]
        if gains.size < 3 or np.unique(finite).size < 2:
            raise DataError(
                f"torque fit ({side} side): needs trials at >= 3 distinct turn gains with >= 2 "
                f"finite radii; got {gains.size} turn gains"
                + (
                    f" at radius >= {inner_min_radius_m:g} m"
                    if side == "inner" and inner_min_radius_m is not None
                    else ""
                )
                + "."
            )
        y = summary[f"torque_{side}_nm"].to_numpy(float)[keep]
        fits[side] = fit_exp_curve(
            rho[keep], y, form=curve_form, name=f"torque_{side}_nm", x_name="turn_radius_m"
        )
        ranges[side] = (float(finite.min()), float(finite.max()))
    model = TorqueModel(
        inner=fits["inner"].curve,
        outer=fits["outer"].curve,
        inner_radius_range_m=ranges["inner"],
        outer_radius_range_m=ranges["outer"],
    )
    return model, fits


def identifiability_notes(fits: dict[str, CurveFit], limit: float = 0.95) -> list[str]:
    """Notes on curve coefficients the data cannot separate (``|correlation| > limit``)."""
    out = []
    for name, fit in fits.items():
        for pair, r in fit.correlation.items():
            if np.isfinite(r) and abs(r) > limit:
                a, b = pair.split(",")
                out.append(
                    f"{name}: coefficients {a} and {b} are not separately identifiable from "
                    f"these logs (correlation {r:+.3f}); compare such fits by their predictions."
                )
    return out


def radius_lines(summary: pd.DataFrame) -> tuple[pd.DataFrame, list[str]]:
    """Stage 1 of the power fit: per turn-gain group a line ``P = a v + b`` per side.

    Returns the table (``turn_gain, turn_radius_m`` (mean; ``inf`` for straight), ``n_trials,
    a_inner, b_inner, a_outer, b_outer``) and notes on groups left out (< 2 distinct speeds).
    """
    for col in ("power_inner_w", "power_outer_w"):
        if col not in summary:
            raise DataError(
                f"power fit: the summary has no {col!r} column; log side power or give raw "
                "samples (--trials/--samples) so it can be computed."
            )
    rows, notes = [], []
    for g, grp in summary.groupby(turn_gain_key(summary["turn_gain"])):
        rho = grp["turn_radius_m"].to_numpy(float)
        straight = np.isinf(rho)
        if straight.any() and not straight.all():
            raise DataError(
                f"power fit: turn_gain={g:g} has both straight (inf) and finite-radius trials; "
                "log a group either as straight or with its measured radius."
            )
        v = grp["speed_mps"].to_numpy(float)
        if np.unique(v).size < 2:
            notes.append(
                f"turn_gain={g:g} left out of the power fit: fewer than 2 distinct speeds."
            )
            continue
        row: dict[str, Any] = {
            "turn_gain": float(g),
            "turn_radius_m": float(np.inf if straight.all() else rho.mean()),
            "n_trials": len(grp),
        }
        for side in SIDES:
            a, b = np.polyfit(v, grp[f"power_{side}_w"].to_numpy(float), 1)
            row[f"a_{side}"], row[f"b_{side}"] = float(a), float(b)
        rows.append(row)
    table = pd.DataFrame(
        rows,
        columns=[
            "turn_gain",
            "turn_radius_m",
            "n_trials",
            "a_inner",
            "b_inner",
            "a_outer",
            "b_outer",
        ],
    )
    return table, notes


def fit_power(
    summary: pd.DataFrame, kinematics: KinematicModel, *, curve_form: CurveForm = "auto"
) -> tuple[PowerModel, pd.DataFrame, dict[str, CurveFit], list[str]]:
    """Two-stage power fit; validity ranges are the kinematic model's speed and radius ranges."""
    lines, notes = radius_lines(summary)
    n_groups = len(lines)
    n_finite = int(np.isfinite(lines["turn_radius_m"]).sum())
    if n_groups < 3 or n_finite < 2:
        raise DataError(
            f"power fit: a(rho) and b(rho) need >= 3 tested turn radii (>= 2 finite) that each "
            f"have >= 2 distinct speeds; got {n_groups} radius group(s) "
            f"({', '.join(f'{r:g} m' for r in lines['turn_radius_m'])}). Log more turn gains."
        )
    fits = {}
    for side in SIDES:
        for coef in ("a", "b"):
            fits[f"{coef}_{side}"] = fit_exp_curve(
                lines["turn_radius_m"],
                lines[f"{coef}_{side}"],
                form=curve_form,
                name=f"{coef}_{side}",
                x_name="turn_radius_m",
            )
    model = PowerModel(
        inner=SidePowerModel(fits["a_inner"].curve, fits["b_inner"].curve),
        outer=SidePowerModel(fits["a_outer"].curve, fits["b_outer"].curve),
        speed_range_mps=kinematics.speed_range_mps,
        radius_range_m=kinematics.radius_range_m,
    )
    return model, lines, fits, notes


def fit_xrl_models(
    summary: str | Path | pd.DataFrame | None = None,
    *,
    trials: str | Path | pd.DataFrame | None = None,
    samples: str | Path | pd.DataFrame | None = None,
    resistance_ohm: float | None = None,
    seed: int = 0,
    test_fraction: float = 0.2,
    split: str = "stratified",
    holdout_frequencies_hz: tuple[float, ...] = SPEC_HOLDOUT_FREQUENCIES_HZ,
    curve_form: CurveForm = "auto",
    inner_torque_min_radius_m: float | None = None,
    name: str = "fitted",
    power_model: str = "empirical",
    holdout_radius_below_m: float | None = None,
    holdout_speed_above_mps: float | None = None,
    geometry: SkidSteerGeometry | None = None,
    truth: XrlModel | None = None,
    mass_kg: float | None = None,
    leg_length_m: float | None = None,
) -> FitReport:
    """Fit kinematic, torque and power models from a summary table or raw logs.

    Give either ``summary`` (file or DataFrame, see :func:`~locopower.xrl.logs.load_summary`) or
    ``trials``, ``samples`` and ``resistance_ohm`` (see
    :func:`~locopower.xrl.logs.summarise_raw`). Other parameters: see :class:`XrlFitter`.
    """
    raw = trials is not None or samples is not None or resistance_ohm is not None
    if (summary is None) == (not raw):
        raise ConfigError(
            "give either a summary table, or trials + samples + resistance_ohm (not both)."
        )
    if raw:
        if trials is None or samples is None or resistance_ohm is None:
            given = {"trials": trials, "samples": samples, "resistance_ohm": resistance_ohm}
            miss = next(n for n, x in given.items() if x is None)
            raise ConfigError(
                f"raw logs need trials, samples and resistance_ohm; {miss} is missing."
            )
        table = load_summary(summarise_raw(trials, samples, resistance_ohm))
    else:
        table = load_summary(summary)
    return (
        XrlFitter(
            seed=seed,
            test_fraction=test_fraction,
            split=split,
            holdout_frequencies_hz=holdout_frequencies_hz,
            curve_form=curve_form,
            inner_torque_min_radius_m=inner_torque_min_radius_m,
            name=name,
            power_model=power_model,
            holdout_radius_below_m=holdout_radius_below_m,
            holdout_speed_above_mps=holdout_speed_above_mps,
            geometry=geometry,
            truth=truth,
            mass_kg=mass_kg,
            leg_length_m=leg_length_m,
        )
        .fit(table)
        .report_
    )


class XrlFitter:
    """Scikit-learn-style estimator of an :class:`XrlModel` from a per-trial summary table.

    Parameters
    ----------
    seed
        Seed of the train/validation split.
    test_fraction
        Share of trials held out (``"stratified"`` and ``"random"`` splits).
    split
        ``"stratified"`` (default), ``"random"`` or ``"held-out-speeds"``.
    holdout_frequencies_hz
        Frequencies [Hz] held out by ``"held-out-speeds"``.
    curve_form
        Form of ``a(rho)``, ``b(rho)`` and ``tau(rho)``: ``"auto"`` (F-test), ``"exp"`` or
        ``"constant"``.
    inner_torque_min_radius_m
        Leave inner-side torque below this radius [m] out of the torque fit (XRL: 2.14).
    name
        Name of the fitted model.
    power_model
        ``"empirical"`` (``P = a(rho) v + b(rho)``), ``"physics"`` (the skid-steer model of
        :mod:`locopower.xrl.skid_steer`) or ``"both"`` (fitted on the same split; the first is
        :attr:`model_`, the physics model :attr:`report_` ``.physics_model``).
    holdout_radius_below_m, holdout_speed_above_mps
        Extrapolation tests: hold out every trial whose measured radius is below this [m]
        and/or whose measured speed is above this [m/s] (replaces ``split``), so the models are
        judged outside the range they were fitted on.
    geometry
        Mass and contact geometry of the physics model (default: nominal XRL, with the stance
        length ``k_v d_f`` from the fitted kinematics and the XRL duty factor 0.65).
    truth
        A known model (synthetic logs): each fit's predictions are compared with it over the
        data's range (``report_.truth_comparison``).
    mass_kg
        Robot mass [kg] of the default physics geometry (ignored when ``geometry`` is given)
        and of the plausibility checks (default: nominal XRL, 8 kg).
    leg_length_m
        The robot's leg length [m] for the stride-per-cycle check (default:
        :data:`XRL_LEG_LENGTH_M`); see :func:`locopower.plausibility.relative_checks`.

    Attributes
    ----------
    model_ : XrlModel
    report_ : FitReport
    """

    def __init__(
        self,
        *,
        seed: int = 0,
        test_fraction: float = 0.2,
        split: str = "stratified",
        holdout_frequencies_hz: tuple[float, ...] = SPEC_HOLDOUT_FREQUENCIES_HZ,
        curve_form: CurveForm = "auto",
        inner_torque_min_radius_m: float | None = None,
        name: str = "fitted",
        power_model: str = "empirical",
        holdout_radius_below_m: float | None = None,
        holdout_speed_above_mps: float | None = None,
        geometry: SkidSteerGeometry | None = None,
        truth: XrlModel | None = None,
        mass_kg: float | None = None,
        leg_length_m: float | None = None,
    ) -> None:
        self.seed = seed
        self.test_fraction = test_fraction
        self.split = split
        self.holdout_frequencies_hz = holdout_frequencies_hz
        self.curve_form = curve_form
        self.inner_torque_min_radius_m = inner_torque_min_radius_m
        self.name = name
        self.power_model = power_model
        self.holdout_radius_below_m = holdout_radius_below_m
        self.holdout_speed_above_mps = holdout_speed_above_mps
        self.geometry = geometry
        self.truth = truth
        self.mass_kg = mass_kg
        self.leg_length_m = leg_length_m

    def fit(self, summary: str | Path | pd.DataFrame) -> XrlFitter:
        """Fit on a summary table (file or DataFrame); returns ``self``."""
        if self.curve_form not in CURVE_FORMS:
            raise ConfigError(f"curve_form={self.curve_form!r} must be one of {CURVE_FORMS}.")
        _check_inner_min_radius(self.inner_torque_min_radius_m)
        if self.power_model not in POWER_MODELS:
            raise ConfigError(
                f"power_model={self.power_model!r} must be one of {', '.join(POWER_MODELS)} "
                "(CLI: --power-model)."
            )
        table = load_summary(summary)
        implausible = self._check_relative(table)
        extrapolation = extrapolation_mask(
            table, self.holdout_radius_below_m, self.holdout_speed_above_mps
        )
        if extrapolation is not None:
            test = extrapolation
        else:
            test = split_trials(
                table,
                test_fraction=self.test_fraction,
                seed=self.seed,
                method=self.split,
                holdout_frequencies_hz=self.holdout_frequencies_hz,
            )
        train = table[~test].reset_index(drop=True)
        if len(train) < 3:
            raise DataError(f"only {len(train)} trial(s) left for fitting; log more trials.")
        if (
            extrapolation is None
            and self.test_fraction > 0
            and self.split != "held-out-speeds"
            and not test.any()
        ):
            raise DataError(
                f"{len(table)} trials are too few for a {self.test_fraction:.0%} validation "
                "split; log more trials or pass test_fraction=0 (no validation)."
            )
        kin, radius_fit = fit_kinematics(train)
        empirical = self.power_model in ("empirical", "both")
        if empirical:
            power, lines, power_fits, notes = fit_power(train, kin, curve_form=self.curve_form)
        else:
            power, lines, power_fits, notes = None, pd.DataFrame(), {}, []
        physics = None
        if self.power_model in ("physics", "both"):
            geometry = self.geometry or SkidSteerGeometry(
                stance_length_m=kin.speed_per_hz * XRL_DUTY_FACTOR,
                **({} if self.mass_kg is None else {"mass_kg": self.mass_kg}),
            )
            physics = fit_physics(
                train,
                geometry=geometry,
                speed_range_mps=kin.speed_range_mps,
                radius_range_m=kin.radius_range_m,
            )
            notes.extend(physics.notes)
            if power is None:
                power = physics.model
        if extrapolation is None and self.split == "stratified":
            note = held_out_note(len(table), int(test.sum()), self.test_fraction)
            if note:
                notes.append(note)
        curve_fits = {"turn_radius": radius_fit, **power_fits}
        notes.extend(identifiability_notes(curve_fits))
        notes.extend(implausible)
        torque = None
        if "torque_inner_nm" in table:
            torque, tfits = fit_torque(
                train, curve_form=self.curve_form, inner_min_radius_m=self.inner_torque_min_radius_m
            )
            curve_fits.update({f"torque_{k}": v for k, v in tfits.items()})
            if self.inner_torque_min_radius_m is None:
                notes.append(
                    "inner torque valid range is the logged radius range; pass "
                    "inner_torque_min_radius_m (CLI: --torque-inner-min-radius-m) if the inner "
                    "side misbehaves in tight turns (XRL: below 2.14 m)."
                )
            notes.extend(identifiability_notes({f"torque_{k}": v for k, v in tfits.items()}))
        else:
            notes.append("no torque columns: torque model not fitted.")
        synthetic = bool(table.attrs.get("synthetic", False))
        if synthetic:
            notes.append(
                "input logs are labelled SYNTHETIC: the fitted model is not of a real robot."
            )
        if np.isinf(table["turn_radius_m"]).any():
            notes.append(
                "straight trials (inf radius) fitted as points at rho = inf (curve limit C)."
            )
        split_info = {
            "method": "extrapolation" if extrapolation is not None else self.split,
            "holdout_radius_below_m": self.holdout_radius_below_m,
            "holdout_speed_above_mps": self.holdout_speed_above_mps,
            "seed": self.seed,
            "test_fraction": None if self.split == "held-out-speeds" else self.test_fraction,
            "holdout_frequencies_hz": list(self.holdout_frequencies_hz)
            if self.split == "held-out-speeds"
            else None,
            "n_train": int((~test).sum()),
            "n_test": int(test.sum()),
            "test_trials": table["trial"][test].tolist(),
        }
        draft = XrlModel(kinematics=kin, power=power)
        pred = predict_trials(table, draft, torque)
        val = relative_errors_pct(table, pred, test, self.inner_torque_min_radius_m)
        trn = relative_errors_pct(table, pred, ~test, self.inner_torque_min_radius_m)
        phys_errors = None
        if physics is not None:
            ppred = predict_physics(table, physics.model)
            phys_errors = {
                "validation_error_pct": physics_errors_pct(table, ppred, test),
                "training_error_pct": physics_errors_pct(table, ppred, ~test),
            }
            pred = pd.concat([pred, ppred], axis=1)
            if not empirical:  # the physics model is the model: its errors are the power errors
                val["power"] = phys_errors["validation_error_pct"]["power"]
                trn["power"] = phys_errors["training_error_pct"]["power"]
            else:
                err = phys_errors["validation_error_pct"]["power"]["total"]
                if err is not None and err > POOR_FIT_PCT:
                    notes.append(
                        f"poor fit: the physics power model misses held-out total power by "
                        f"{err:.1f} % on average (the empirical model: see the table)."
                    )
        for part, sides in val.items():
            for side, err in sides.items():
                if err is not None and err > POOR_FIT_PCT:
                    notes.append(
                        f"poor fit: {part} {side} misses held-out trials by {err:.1f} % on "
                        "average; check the logs before relying on this model."
                    )
        model = XrlModel(
            kinematics=kin,
            power=power,
            name=self.name,
            synthetic=synthetic,
            source=str(table.attrs.get("source", "DataFrame")),
            torque=None if torque is None else torque.to_dict(),
            validation_error_pct=val,
            meta={
                "split": split_info,
                "locopower_version": __version__,
                "curve_forms": {k: v.form for k, v in curve_fits.items()},
                "inner_torque_min_radius_m": self.inner_torque_min_radius_m,
                "label": table.attrs.get("label", ""),
                "columns": dict(table.attrs.get("columns", {})),
                "leg_length_m": XRL_LEG_LENGTH_M
                if self.leg_length_m is None
                else self.leg_length_m,
                "power_model": "physics" if not empirical else "empirical",
            },
        )
        physics_model = None
        if physics is not None:
            physics_model = replace(
                model,
                power=physics.model,
                name=f"{self.name} (physics)" if empirical else self.name,
                validation_error_pct={
                    **val,
                    "power": phys_errors["validation_error_pct"]["power"],
                },
                meta={**model.meta, "power_model": "physics"},
            )
        data = pd.concat([table, pred], axis=1)
        data.insert(1, "split", np.where(test, "test", "train"))
        comparison = None
        if self.truth is not None:
            fits = {}
            if empirical:
                fits["empirical"] = model.power
            if physics is not None:
                fits["physics"] = physics.model
            comparison = compare_with_truth(table, fits, self.truth.power)
        self.report_ = FitReport(
            model,
            torque,
            data,
            lines,
            curve_fits,
            val,
            trn,
            split_info,
            notes,
            power_model=self.power_model,
            physics=physics,
            physics_model=physics_model,
            physics_errors=phys_errors,
            truth_comparison=comparison,
            kinematics_stderr=kinematics_stderr(train, kin),
        )
        self.model_ = model if empirical else physics_model
        return self

    def _check_relative(self, table: pd.DataFrame) -> list[str]:
        """Stride per cycle, power per kg and cost of transport of the logs against the robot
        (:func:`locopower.plausibility.relative_checks`): raises for a unit slip, returns
        warnings for the notes."""
        from locopower.numbers import check_number
        from locopower.plausibility import relative_checks

        leg = XRL_LEG_LENGTH_M if self.leg_length_m is None else self.leg_length_m
        leg = check_number(leg, "leg_length_m", low=0.005, high=10, unit="m")
        mass = self.geometry.mass_kg if self.geometry is not None else self.mass_kg
        mass = SkidSteerGeometry().mass_kg if mass is None else mass
        power = None
        if "power_inner_w" in table:
            power = (table["power_inner_w"] + table["power_outer_w"]).to_numpy()
        columns = table.attrs.get("columns", {})
        found = relative_checks(
            speed_mps=table["speed_mps"].to_numpy(),
            f_hz=table["f_hz"].to_numpy(),
            leg_length_m=leg,
            power_w=power,
            mass_kg=mass,
            where=f"summary table {table.attrs.get('source', 'DataFrame')}",
            speed_column=columns.get("speed_mps", "speed_mps"),
        )
        return [f"implausible for this robot: {w}" for w in found]

    def predict(self, speed_mps, turn_radius_m, *, extrapolate: bool = False):
        """Inner and outer power [W] of the fitted model (see :meth:`PowerModel.side_powers_w`)."""
        if not hasattr(self, "model_"):
            raise NotFittedError("XrlFitter.predict called before fit(); call fit(summary) first.")
        return self.model_.power.side_powers_w(speed_mps, turn_radius_m, extrapolate=extrapolate)
