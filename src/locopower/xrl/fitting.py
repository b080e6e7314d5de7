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
from locopower.xrl.component_fits import (
    check_inner_min_radius,
    fit_kinematics,
    fit_power,
    fit_torque,
    identifiability_notes,
    radius_lines,
)
from locopower.xrl.curvefit import CURVE_FORMS, CurveForm
from locopower.xrl.fit_report import FitReport
from locopower.xrl.kinematics import KinematicModel
from locopower.xrl.logs import load_summary, summarise_raw
from locopower.xrl.model import XrlModel
from locopower.xrl.physics_fit import PhysicsFit, fit_physics
from locopower.xrl.skid_steer import XRL_LEG_LENGTH_M, SkidSteerGeometry
from locopower.xrl.torque import TorqueModel
from locopower.xrl.validation import (
    POOR_FIT_PCT,
    POWER_MODELS,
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
        self._check_params()
        table = load_summary(summary)
        implausible = self._check_relative(table)
        test, extrapolating = self._split(table)
        train = table[~test].reset_index(drop=True)
        kin, radius_fit = fit_kinematics(train)
        empirical = self.power_model in ("empirical", "both")
        if empirical:
            power, lines, power_fits, notes = fit_power(train, kin, curve_form=self.curve_form)
        else:
            power, lines, power_fits, notes = None, pd.DataFrame(), {}, []
        physics = self._fit_physics(train, kin)
        if physics is not None:
            notes.extend(physics.notes)
            power = power if power is not None else physics.model
        if not extrapolating and self.split == "stratified":
            note = held_out_note(len(table), int(test.sum()), self.test_fraction)
            if note:
                notes.append(note)
        curve_fits = {"turn_radius": radius_fit, **power_fits}
        notes.extend(identifiability_notes(curve_fits))
        notes.extend(implausible)
        torque = self._fit_torque(table, train, curve_fits, notes)
        notes.extend(_table_notes(table))
        split_info = self._split_info(table, test, extrapolating)

        pred = predict_trials(table, XrlModel(kinematics=kin, power=power), torque)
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
        notes.extend(_poor_fit_notes(val))

        model = self._model(table, kin, power, torque, val, split_info, curve_fits, empirical)
        physics_model = None
        if physics is not None:
            physics_model = replace(
                model,
                power=physics.model,
                name=f"{self.name} (physics)" if empirical else self.name,
                validation_error_pct={**val, "power": phys_errors["validation_error_pct"]["power"]},
                meta={**model.meta, "power_model": "physics"},
            )
        data = pd.concat([table, pred], axis=1)
        data.insert(1, "split", np.where(test, "test", "train"))
        comparison = None
        if self.truth is not None:
            fits = {"empirical": model.power} if empirical else {}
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

    # --- the steps of fit --------------------------------------------------------------------
    def _check_params(self) -> None:
        if self.curve_form not in CURVE_FORMS:
            raise ConfigError(f"curve_form={self.curve_form!r} must be one of {CURVE_FORMS}.")
        check_inner_min_radius(self.inner_torque_min_radius_m)
        if self.power_model not in POWER_MODELS:
            raise ConfigError(
                f"power_model={self.power_model!r} must be one of {', '.join(POWER_MODELS)} "
                "(CLI: --power-model)."
            )

    def _split(self, table: pd.DataFrame) -> tuple[np.ndarray, bool]:
        """The held-out mask (True: validation trial) and whether it is an extrapolation test."""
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
        n_train = int((~test).sum())
        if n_train < 3:
            raise DataError(f"only {n_train} trial(s) left for fitting; log more trials.")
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
        return test, extrapolation is not None

    def _fit_physics(self, train: pd.DataFrame, kin: KinematicModel) -> PhysicsFit | None:
        if self.power_model not in ("physics", "both"):
            return None
        geometry = self.geometry or SkidSteerGeometry(
            stance_length_m=kin.speed_per_hz * XRL_DUTY_FACTOR,
            **({} if self.mass_kg is None else {"mass_kg": self.mass_kg}),
        )
        return fit_physics(
            train,
            geometry=geometry,
            speed_range_mps=kin.speed_range_mps,
            radius_range_m=kin.radius_range_m,
        )

    def _fit_torque(
        self, table: pd.DataFrame, train: pd.DataFrame, curve_fits: dict, notes: list[str]
    ) -> TorqueModel | None:
        """The torque model when the logs have torque columns (its curves added to
        ``curve_fits``, its notes to ``notes``)."""
        if "torque_inner_nm" not in table:
            notes.append("no torque columns: torque model not fitted.")
            return None
        torque, tfits = fit_torque(
            train, curve_form=self.curve_form, inner_min_radius_m=self.inner_torque_min_radius_m
        )
        named = {f"torque_{k}": v for k, v in tfits.items()}
        curve_fits.update(named)
        if self.inner_torque_min_radius_m is None:
            notes.append(
                "inner torque valid range is the logged radius range; pass "
                "inner_torque_min_radius_m (CLI: --torque-inner-min-radius-m) if the inner "
                "side misbehaves in tight turns (XRL: below 2.14 m)."
            )
        notes.extend(identifiability_notes(named))
        return torque

    def _split_info(self, table: pd.DataFrame, test: np.ndarray, extrapolating: bool) -> dict:
        by_speeds = self.split == "held-out-speeds"
        return {
            "method": "extrapolation" if extrapolating else self.split,
            "holdout_radius_below_m": self.holdout_radius_below_m,
            "holdout_speed_above_mps": self.holdout_speed_above_mps,
            "seed": self.seed,
            "test_fraction": None if by_speeds else self.test_fraction,
            "holdout_frequencies_hz": list(self.holdout_frequencies_hz) if by_speeds else None,
            "n_train": int((~test).sum()),
            "n_test": int(test.sum()),
            "test_trials": table["trial"][test].tolist(),
        }

    def _model(
        self,
        table: pd.DataFrame,
        kin: KinematicModel,
        power: Any,
        torque: TorqueModel | None,
        val: dict,
        split_info: dict,
        curve_fits: dict,
        empirical: bool,
    ) -> XrlModel:
        """The fitted model with its provenance (``meta``)."""
        return XrlModel(
            kinematics=kin,
            power=power,
            name=self.name,
            synthetic=bool(table.attrs.get("synthetic", False)),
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
                "power_model": "empirical" if empirical else "physics",
            },
        )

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


def _table_notes(table: pd.DataFrame) -> list[str]:
    """Notes on what the logs are: synthetic, with straight trials."""
    notes = []
    if table.attrs.get("synthetic", False):
        notes.append("input logs are labelled SYNTHETIC: the fitted model is not of a real robot.")
    if np.isinf(table["turn_radius_m"]).any():
        notes.append("straight trials (inf radius) fitted as points at rho = inf (curve limit C).")
    return notes


def _poor_fit_notes(validation_error_pct: dict) -> list[str]:
    """A note per model part and side missing its held-out trials by > POOR_FIT_PCT."""
    return [
        f"poor fit: {part} {side} misses held-out trials by {err:.1f} % on "
        "average; check the logs before relying on this model."
        for part, sides in validation_error_pct.items()
        for side, err in sides.items()
        if err is not None and err > POOR_FIT_PCT
    ]
