"""Calibration of the simulation's uncertain parameters to measured runs (``locopower calibrate``).

A measurement file (CSV, ``#`` comment lines allowed) has one row per measured steady run::

    gait, d0_m, theta0_rad, omega_radps, phi_rad, mass_kg, speed_mps, power_total_w, power_basal_w

(``gait`` ``skating``; a ``crawl`` row gives the commanded speed in ``crawl_speed_mps`` and
leaves the skating columns empty). The simulated counterpart of a row is its steady speed and its
electrical joint power ``P_e``; the measured joint power is ``power_total_w - power_basal_w``
(the basal power, drawn with the legs off the ground, is not simulated).

The fit is weighted least squares (damped Gauss-Newton, :func:`levenberg_marquardt`) in the
logarithm of the parameters, residuals ``(simulated - measured) / sigma`` with ``sigma`` a
relative measurement uncertainty of the speed and of the net power (options: the hardware
data state none; the defaults 2 % and 5 % are this project's assumption, said so in every
result). Uncertainties are
the linearised covariance ``(J^T J)^-1`` of the fitted log-parameters (so relative standard
deviations), scaled by the reduced chi-square (if above 1) when there are more residuals than
parameters. A
parameter whose Jacobian column is (numerically) zero or collinear with the others is reported
as not identifiable, and with as many residuals as parameters the fit is exactly determined:
its residuals are ~0 by construction and say nothing about the model's adequacy.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower.errors import ConfigError, DataError
from locopower.sim.params import SimParams
from locopower.sim.robot import Robot, builtin_robot
from locopower.studies.calibration_data import (
    MEASUREMENT_RANGES,
    REQUIRED_COLUMNS,
    SKATING_COLUMNS,
    check_rows,
    load_measurements,
    row_point,
    shipped_measurement,
)
from locopower.studies.calibration_fit import fit_uncertainty, levenberg_marquardt
from locopower.studies.calibration_result import CalibrationResult

__all__ = [
    "FITTABLE",
    "MEASUREMENT_RANGES",
    "REQUIRED_COLUMNS",
    "SKATING_COLUMNS",
    "CalibrationResult",
    "SimCalibrator",
    "calibrate",
    "levenberg_marquardt",
    "load_measurements",
    "shipped_measurement",
]

#: Parameters ``calibrate`` can fit (all positive; fitted in log space).
FITTABLE: tuple[str, ...] = (
    "cornering_stiffness_per_rad",
    "fds_k_mps_per_n",
    "rotor_inertia_kgm2",
    "eta_forward",
)


def _simulate_row(
    row: pd.Series,
    params: SimParams,
    duration_s: float | None,
    negative_power: str,
    *,
    robot: Robot | None = None,
    extrapolate: bool = False,
) -> dict[str, Any]:
    from locopower.sim.api import run_crawl_point, run_skating_point

    run = run_crawl_point if row["gait"] == "crawl" else run_skating_point
    return run(
        row_point(row),
        duration_s=duration_s,
        negative_power=negative_power,  # type: ignore[arg-type]
        params=params,
        robot=robot,
        extrapolate=extrapolate,
    )


def calibrate(
    measurements: pd.DataFrame,
    *,
    fit: Sequence[str] = ("cornering_stiffness_per_rad", "rotor_inertia_kgm2"),
    start: SimParams | None = None,
    speed_sigma_rel: float = 0.02,
    power_sigma_rel: float = 0.05,
    duration_s: float | None = None,
    negative_power: str = "count",
    max_evals: int = 40,
    simulate: Callable[..., dict[str, Any]] | None = None,
    source: str = "",
    diff_step: float = 0.1,
    robot: Robot | None = None,
    extrapolate: bool = False,
) -> CalibrationResult:
    """Fit the parameters ``fit`` of the simulation of ``robot`` to measured runs of it.

    Parameters
    ----------
    measurements
        Table of :func:`load_measurements`.
    fit
        Names of :class:`~locopower.sim.params.SimParams` fields to fit (:data:`FITTABLE`).
    start
        Start values and every other parameter (default: the built-in defaults; drive values
        left ``None`` start from the robot's).
    speed_sigma_rel, power_sigma_rel
        Assumed relative measurement uncertainty of the speed and of the net power.
    duration_s
        Simulated time per run [s] (default: the simulation's).
    negative_power
        ``"count"`` or ``"clip"`` regenerated power in the simulated ``P_e``.
    max_evals
        Most evaluations of the whole data set (each simulates every run), a hard cap; at
        least ``1 + 2 len(fit)`` (the start point and its central-difference slopes).
    simulate
        ``simulate(row, params, duration_s, negative_power) -> metrics`` (tests; default MuJoCo
        simulations of ``robot``).
    source
        Name of the measurement file (provenance).
    diff_step
        Step of the central finite differences in the log-parameters (0.1: +-10 %, wide
        enough that the simulation's small non-smoothness does not swamp the derivative).
    robot
        The measured robot (default: the built-in Roller-Walker); every run's ``mass_kg``
        must be its mass (that of its compiled model) within 1 %.
    extrapolate
        Simulate measured runs whose gait parameters lie outside the validated ranges
        (refused by default, before any simulation).

    Returns
    -------
    CalibrationResult
    """
    fit = tuple(fit)
    bad = [f for f in fit if f not in FITTABLE]
    if not fit or bad:
        raise ConfigError(f"--fit {list(fit)}: choose one or more of {list(FITTABLE)}.")
    if len(set(fit)) != len(fit):
        raise ConfigError(f"--fit {list(fit)} names a parameter twice.")
    for name, s in (("speed_sigma_rel", speed_sigma_rel), ("power_sigma_rel", power_sigma_rel)):
        if not (math.isfinite(s) and 0 < s < 1):
            raise ConfigError(f"{name}={s!r} must lie in (0, 1) (a relative uncertainty).")
    need = 1 + 2 * len(fit)  # the start point and its central-difference Jacobian
    if isinstance(max_evals, bool) or not isinstance(max_evals, int) or max_evals < need:
        raise ConfigError(
            f"max_evals={max_evals!r} is below the {need} evaluations of the data set the first "
            f"step needs when fitting {len(fit)} parameter(s) (the start point and 2 per "
            f"parameter for the slopes); give --max-evals >= {need}. It is a hard cap."
        )
    robot = robot or builtin_robot()
    start = (start or SimParams()).for_robot(robot)
    rows = [r for _, r in measurements.iterrows()]
    check_rows(rows, extrapolate, robot)
    sim = simulate or functools.partial(_simulate_row, robot=robot, extrapolate=extrapolate)
    from locopower.sim.model import model_mass_kg

    robot_kg = model_mass_kg(robot)
    for i, r in enumerate(rows):
        if not math.isclose(float(r["mass_kg"]), robot_kg, rel_tol=0.01):
            raise DataError(
                f"measured run {i}: mass_kg={r['mass_kg']} differs from the simulated robot "
                f"{robot.name!r}'s {robot_kg:.4g} kg by more than 1 %; calibrate against runs "
                "of this robot, or give its robot file (--robot FILE)."
            )
    v_meas = np.array([float(r["speed_mps"]) for r in rows])
    p_meas = np.array([float(r["power_total_w"]) - float(r["power_basal_w"]) for r in rows])
    sig = np.concatenate([speed_sigma_rel * v_meas, power_sigma_rel * p_meas])
    cache: dict[tuple[float, ...], tuple[np.ndarray, np.ndarray]] = {}

    p0 = np.array([float(getattr(start, n)) for n in fit])

    def params_at(u: np.ndarray) -> SimParams:
        # u = ln(p / p_start): unit-free, 0 at the start, so relative steps are equal
        values = p0 * np.exp(u)
        return start.with_(**{n: float(v) for n, v in zip(fit, values, strict=True)})

    def model(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = tuple(np.round(u, 12))
        if key not in cache:
            p = params_at(u)
            out = [sim(r, p, duration_s, negative_power) for r in rows]
            cache[key] = (
                np.array([float(o["speed_mps"]) for o in out]),
                np.array([float(o["power_e_w"]) for o in out]),
            )
        return cache[key]

    def residuals(u: np.ndarray) -> np.ndarray:
        v, pe = model(u)
        r = np.concatenate([v - v_meas, pe - p_meas]) / sig
        return np.where(np.isfinite(r), r, 1e3)  # a failed run (NaN) is a very bad fit

    u, fun, jac, converged, message = levenberg_marquardt(
        residuals, len(fit), step=diff_step, max_evals=max_evals
    )
    n_res, n_par = jac.shape
    dof = n_res - n_par
    notes = [
        f"assumed measurement uncertainty: speed {100 * speed_sigma_rel:g} %, net electrical "
        f"power {100 * power_sigma_rel:g} % (the data give none)."
    ]
    identifiable, rel_std, fit_notes = fit_uncertainty(jac, fun, fit)
    notes += fit_notes
    v, pe = model(u)
    runs = pd.DataFrame(
        {
            "gait": [r["gait"] for r in rows],
            "speed_meas_mps": v_meas,
            "speed_sim_mps": v,
            "speed_residual_mps": v - v_meas,
            "speed_residual_sigma": (v - v_meas) / sig[: len(rows)],
            "power_meas_w": p_meas,
            "power_sim_w": pe,
            "power_residual_w": pe - p_meas,
            "power_residual_sigma": (pe - p_meas) / sig[len(rows) :],
        }
    )
    for c in SKATING_COLUMNS:
        if c in measurements.columns:
            runs[c] = measurements[c].to_numpy()
    best = params_at(u)
    return CalibrationResult(
        params=best,
        fitted={n: float(getattr(best, n)) for n in fit},
        rel_std=rel_std,
        identifiable=identifiable,
        runs=runs,
        dof=dof,
        n_evals=len(cache),
        converged=converged,
        message=message,
        notes=tuple(notes),
        settings={
            "measurements": source,
            "robot_name": robot.name,
            "robot_hash": robot.hash,
            "fit": list(fit),
            "start": start.to_dict(),
            "speed_sigma_rel": speed_sigma_rel,
            "power_sigma_rel": power_sigma_rel,
            "duration_s": duration_s,
            "negative_power": negative_power,
        },
    )


class SimCalibrator:
    """Scikit-learn-style estimator of the simulation's uncertain parameters from measured runs
    (as :class:`locopower.xrl.fitting.XrlFitter` is for the XRL power model).

    Parameters
    ----------
    parameters
        Names of :class:`~locopower.sim.params.SimParams` fields to fit (:data:`FITTABLE`).
    start
        Start values and every other parameter (default: the built-in defaults).
    speed_sigma_rel, power_sigma_rel
        Assumed relative measurement uncertainty of the speed and of the net power [-].
    duration_s
        Simulated time per run [s] (default: the simulation's).
    negative_power
        ``"count"`` or ``"clip"`` regenerated power in the simulated ``P_e``.
    max_evals
        Most evaluations of the whole data set (each simulates every run), a hard cap; at
        least ``1 + 2 len(fit)`` (the start point and its central-difference slopes).
    simulate
        ``simulate(row, params, duration_s, negative_power) -> metrics`` (tests; default MuJoCo).
    diff_step
        Step of the central finite differences in the log-parameters (see :func:`calibrate`).
    robot
        The measured robot (default: the built-in Roller-Walker).
    extrapolate
        Simulate measured runs outside the validated gait ranges (see :func:`calibrate`).

    Attributes
    ----------
    result_ : CalibrationResult
        Everything the fit found: values, uncertainties, identifiability, residuals, notes.
    params_ : SimParams
        The start parameters with the fitted ones replaced (what ``--params FILE`` holds).
    fitted_ : dict[str, float]
        The fitted values, by name.
    """

    def __init__(
        self,
        *,
        parameters: Sequence[str] = ("cornering_stiffness_per_rad", "rotor_inertia_kgm2"),
        start: SimParams | None = None,
        speed_sigma_rel: float = 0.02,
        power_sigma_rel: float = 0.05,
        duration_s: float | None = None,
        negative_power: str = "count",
        max_evals: int = 40,
        simulate: Callable[..., dict[str, Any]] | None = None,
        diff_step: float = 0.1,
        robot: Robot | None = None,
        extrapolate: bool = False,
    ) -> None:
        self.parameters = tuple(parameters)
        self.start = start
        self.speed_sigma_rel = speed_sigma_rel
        self.power_sigma_rel = power_sigma_rel
        self.duration_s = duration_s
        self.negative_power = negative_power
        self.max_evals = max_evals
        self.simulate = simulate
        self.diff_step = diff_step
        self.robot = robot
        self.extrapolate = extrapolate

    def fit(
        self, measurements: str | Path | pd.DataFrame, *, source: str | None = None
    ) -> SimCalibrator:
        """Fit to measured runs (a MEASURED.csv file, or the table of :func:`load_measurements`);
        returns ``self``. ``source`` names the data in the result's provenance (default: the
        file's path)."""
        if isinstance(measurements, pd.DataFrame):
            table, name = measurements, ""
        else:
            table, name = load_measurements(measurements), str(measurements)
        self.result_ = calibrate(
            table,
            fit=self.parameters,
            start=self.start,
            speed_sigma_rel=self.speed_sigma_rel,
            power_sigma_rel=self.power_sigma_rel,
            duration_s=self.duration_s,
            negative_power=self.negative_power,
            max_evals=self.max_evals,
            simulate=self.simulate,
            source=name if source is None else source,
            diff_step=self.diff_step,
            robot=self.robot,
            extrapolate=self.extrapolate,
        )
        self.params_ = self.result_.params
        self.fitted_ = dict(self.result_.fitted)
        return self
