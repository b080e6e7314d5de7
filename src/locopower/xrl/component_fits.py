"""The individual fits of :mod:`locopower.xrl.fitting` (xrl-hexapod.md sections 3-7).

- :func:`fit_kinematics`: ``v = k f`` (least squares through the origin) and
  ``rho = A exp(-B t_g) + C`` on the curved trials.
- :func:`fit_torque`: per side ``tau(rho) = A exp(-B rho) + C`` with its valid radius range.
- :func:`radius_lines` and :func:`fit_power`: the two-stage power fit (a line ``P = a v + b``
  per turn-gain group and side, then ``a(rho)``, ``b(rho)`` across the groups' mean radii).
- :func:`identifiability_notes`: coefficients the data cannot separate.

Each takes the training rows of a summary table (see :func:`~locopower.xrl.logs.load_summary`)
and raises :class:`~locopower.errors.DataError` saying why when the data cannot support it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from locopower.errors import ConfigError, DataError
from locopower.xrl.curvefit import CurveFit, CurveForm, fit_exp_curve
from locopower.xrl.kinematics import KinematicModel
from locopower.xrl.power_model import PowerModel, SidePowerModel
from locopower.xrl.torque import TorqueModel
from locopower.xrl.validation import SIDES, turn_gain_key

__all__ = [
    "check_inner_min_radius",
    "fit_kinematics",
    "fit_power",
    "fit_torque",
    "identifiability_notes",
    "radius_lines",
]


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


def check_inner_min_radius(radius_m: float | None) -> None:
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
    check_inner_min_radius(inner_min_radius_m)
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
