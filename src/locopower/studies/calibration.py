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
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower.errors import ConfigError, DataError, OutOfValidityRangeError
from locopower.sim.params import SimParams
from locopower.sim.robot import Robot, builtin_robot

#: Parameters ``calibrate`` can fit (all positive; fitted in log space).
FITTABLE: tuple[str, ...] = (
    "cornering_stiffness_per_rad",
    "fds_k_mps_per_n",
    "rotor_inertia_kgm2",
    "eta_forward",
)
SKATING_COLUMNS: tuple[str, ...] = ("d0_m", "theta0_rad", "omega_radps", "phi_rad")
#: Range of each number of a measurement row (low, high, unit): SI values of any robot that
#: skates or walks; 1000 m/s, 1e-300 m/s, inf W or a negative basal power are refused with the
#: row named (ceilings: :data:`locopower.plausibility.MAX_SPEED_MPS` and ``MAX_POWER_W``).
MEASUREMENT_RANGES: dict[str, tuple[float, float, str]] = {
    "d0_m": (0.0, 0.5, "m"),
    "theta0_rad": (-math.pi, math.pi, "rad"),
    "omega_radps": (1e-3, 200.0, "rad/s"),
    "phi_rad": (-2 * math.pi, 2 * math.pi, "rad"),
    "crawl_speed_mps": (1e-4, 1.0, "m/s"),
    "mass_kg": (0.01, 1e4, "kg"),
    "speed_mps": (1e-4, 30.0, "m/s"),
    "power_total_w": (0.0, 1e5, "W"),
    "power_basal_w": (0.0, 1e5, "W"),
}
REQUIRED_COLUMNS: tuple[str, ...] = (
    "gait",
    "mass_kg",
    "speed_mps",
    "power_total_w",
    "power_basal_w",
)


def shipped_measurement() -> Path:
    """Path of the shipped Roller-Walker hardware measurement (``locopower/data/
    roller_walker_hardware.csv``; source in its header: the seed paper's experiments)."""
    from importlib import resources

    return Path(str(resources.files("locopower").joinpath("data/roller_walker_hardware.csv")))


def load_measurements(path: str | Path) -> pd.DataFrame:
    """Read and check a measurement file (see the module docstring).

    Raises
    ------
    DataError
        For a missing file or column, an unknown gait, or a non-positive speed or power.
    """
    from locopower.fileio import read_table
    from locopower.numbers import check_column

    p = Path(path)
    df = read_table(
        p, "measurement file", fix="give a CSV of measured runs (see --help)", other_as_csv=True
    )
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise DataError(
            f"{p}: missing column(s) {missing}; a measured run needs {list(REQUIRED_COLUMNS)} "
            f"plus {list(SKATING_COLUMNS)} (skating) or crawl_speed_mps (crawl)."
        )
    if df.empty:
        raise DataError(f"{p}: no measured runs (the file has a header only).")
    for i, gait in enumerate(df["gait"]):
        if gait not in ("skating", "crawl"):
            raise DataError(f"{p} row {i + 1}: gait={gait!r} must be 'skating' or 'crawl'.")
        need = SKATING_COLUMNS if gait == "skating" else ("crawl_speed_mps",)
        for c in need:
            if c not in df.columns or pd.isna(df[c].iloc[i]):
                raise DataError(f"{p} row {i + 1}: {gait} needs a number in column {c!r}.")
    df = df.copy()
    for c, (low, high, unit) in MEASUREMENT_RANGES.items():
        if c in df.columns:
            df[c] = check_column(
                df[c], c, low=low, high=high, unit=unit, allow_missing=c not in REQUIRED_COLUMNS,
                where=f"{p} ", fix="Check the units (SI: m, rad, rad/s, kg, m/s, W).",
                error=DataError,
            )  # fmt: skip
    net = df["power_total_w"] - df["power_basal_w"]
    bad = np.flatnonzero(~(net > 0))
    if bad.size:
        i = int(bad[0])
        raise DataError(
            f"{p} row {i + 1}: power_total_w - power_basal_w = {net.iloc[i]:g} W must be > 0 "
            "(the simulation is compared with the net power)."
        )
    return df


def _row_point(row: pd.Series) -> dict[str, float]:
    """The gait parameters of a measured run (names of :mod:`locopower.sim.gait_table`)."""
    if row["gait"] == "crawl":
        return {"speed_mps": float(row["crawl_speed_mps"])}
    return {k: float(row[k]) for k in SKATING_COLUMNS}


def _check_rows(rows: Sequence[pd.Series], extrapolate: bool, robot: Robot | None) -> None:
    """Refuse, before any simulation, a measured run outside the gait's validity range for
    ``robot``'s workspace (unless ``extrapolate``), naming the run and the fix."""
    from locopower.sim import gait_table

    for i, r in enumerate(rows):
        for name, v in _row_point(r).items():
            p = gait_table.for_robot(gait_table.parameter(name), robot)
            if not extrapolate and not (p.low <= v <= p.high):
                raise OutOfValidityRangeError(
                    f"measured run {i}: {name}={v:g} {p.unit} is outside the {p.gait} gait's "
                    f"validity range {p.range_text()}; calibrate against runs inside it, or "
                    "pass extrapolate=True (calibrate --extrapolate) to simulate them anyway."
                )
            p.check(v, extrapolate=True, what=f"measured run {i}: {name}")  # finite, > 0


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
        _row_point(row),
        duration_s=duration_s,
        negative_power=negative_power,  # type: ignore[arg-type]
        params=params,
        robot=robot,
        extrapolate=extrapolate,
    )


@dataclass(frozen=True)
class CalibrationResult:
    """Fitted parameters, their uncertainty, and the per-run residuals.

    Attributes
    ----------
    params
        The calibrated :class:`~locopower.sim.params.SimParams` (start values for the rest).
    fitted
        Fitted value of each parameter, by name.
    rel_std
        Relative standard deviation of each fitted value (linearised; NaN if not identifiable).
    identifiable
        Whether the data determine each parameter.
    runs
        One row per measured run: measured and simulated speed [m/s] and net power [W], their
        residuals (simulated - measured) absolute and in sigmas.
    dof
        Residuals minus fitted parameters (0: exactly determined).
    n_evals, converged, message
        Simulations of the whole data set, solver verdict and its message.
    notes
        Plain-language statements about the fit (assumed sigmas, determinacy, identifiability).
    settings
        What produced the fit (file, sigmas, duration, start parameters).
    """

    params: SimParams
    fitted: dict[str, float]
    rel_std: dict[str, float]
    identifiable: dict[str, bool]
    runs: pd.DataFrame
    dof: int
    n_evals: int
    converged: bool
    message: str
    notes: tuple[str, ...] = ()
    settings: dict[str, Any] = field(default_factory=dict)

    def to_dataframe(self) -> pd.DataFrame:
        """The per-run table (measured, simulated, residuals)."""
        return self.runs.copy()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (the parameter-file format of :meth:`write_params_file`)."""
        return {
            "params": self.params.to_dict(),
            "fit": {
                "fitted": self.fitted,
                "rel_std": self.rel_std,
                "identifiable": self.identifiable,
                "dof": self.dof,
                "n_evals": self.n_evals,
                "converged": self.converged,
                "message": self.message,
                "notes": list(self.notes),
                "runs": self.runs.to_dict(orient="records"),
            },
            "provenance": {
                **self.settings,
                "created_utc": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
            },
        }

    def write_params_file(self, path: str | Path) -> Path:
        """Write the parameter file that ``--params FILE`` reads (with the fit's provenance)."""
        from locopower.jsonio import to_json

        p = Path(path)
        p.write_text(to_json(self.to_dict()) + "\n", encoding="utf-8")
        return p

    def plot(self, ax=None):
        """Measured versus simulated speed and net power of every run (relative to measured)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 3.5))
        n = len(self.runs)
        x = np.arange(n)
        speed_ratio = self.runs["speed_sim_mps"] / self.runs["speed_meas_mps"]
        ax.bar(x - 0.2, speed_ratio, 0.4, label="speed")
        ax.bar(
            x + 0.2, self.runs["power_sim_w"] / self.runs["power_meas_w"], 0.4, label="net power"
        )
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_xticks(x, [f"run {i}" for i in range(n)])
        ax.set_ylabel("simulated / measured")
        ax.set_title("calibration: " + ", ".join(f"{k}={v:.3g}" for k, v in self.fitted.items()))
        ax.legend(fontsize=8)
        return ax


def levenberg_marquardt(
    residuals: Callable[[np.ndarray], np.ndarray],
    n: int,
    *,
    step: float,
    max_evals: int,
    xtol: float = 1e-3,
    ftol: float = 1e-6,
    max_iter: int = 30,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool, str]:
    """Minimise ``sum(residuals(u)**2)`` from ``u = 0`` by damped Gauss-Newton.

    The Jacobian comes from central differences of half-width ``step`` (a wide, noise-robust
    step: the residuals of a simulation are slightly non-smooth in its parameters, which made
    SciPy's default narrow differences stall). Returns ``(u, residuals, jacobian at u,
    converged, message)``; ``residuals`` caches nothing itself (the caller's does).
    """
    u = np.zeros(n)
    r = residuals(u)
    cost = float(r @ r)
    evals = 1
    lam = 1e-3

    def jacobian(x: np.ndarray) -> np.ndarray:
        cols = []
        for k in range(n):
            e = np.zeros(n)
            e[k] = step
            cols.append((residuals(x + e) - residuals(x - e)) / (2 * step))
        return np.stack(cols, axis=1)

    jac = jacobian(u)
    evals += 2 * n
    for _ in range(max_iter):
        if evals + 1 > max_evals:
            return u, r, jac, False, f"stopped after {evals} evaluations (max_evals)"
        g = jac.T @ r
        a = jac.T @ jac
        delta = np.linalg.solve(a + lam * np.diag(np.maximum(np.diag(a), 1e-12)), -g)
        r_new = residuals(u + delta)
        evals += 1
        cost_new = float(r_new @ r_new)
        if cost_new < cost:
            small = np.max(np.abs(delta)) < xtol or cost - cost_new <= ftol * max(cost, 1e-300)
            u, r, cost = u + delta, r_new, cost_new
            lam = max(lam / 10.0, 1e-9)
            if evals + 2 * n > max_evals:
                return u, r, jac, False, f"stopped after {evals} evaluations (max_evals)"
            jac = jacobian(u)
            evals += 2 * n
            if small or cost <= ftol:
                return u, r, jac, True, "converged (step or cost change below tolerance)"
        else:
            lam *= 10.0
            if lam > 1e8:
                return u, r, jac, True, "converged (no step lowers the cost)"
    return u, r, jac, False, f"stopped after {max_iter} iterations"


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
    _check_rows(rows, extrapolate, robot)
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
    col_norm = np.linalg.norm(jac, axis=0)
    # a parameter whose residuals do not move (over a 3 % step) is not seen by the data
    seen = col_norm > max(1e-6, 1e-3 * float(col_norm.max(initial=0.0)))
    identifiable = {n: bool(seen[k]) for k, n in enumerate(fit)}
    rel_std = {n: math.nan for n in fit}
    sub = jac[:, seen]
    sv = np.linalg.svd(sub, compute_uv=False) if sub.size else np.zeros(0)
    if sv.size and sv.min() > 1e-6 * sv.max():
        cov = np.linalg.inv(sub.T @ sub)
        dof_seen = n_res - sub.shape[1]
        if dof_seen > 0:
            cov *= max(float(np.sum(fun**2)) / dof_seen, 1.0)
        for j, k in enumerate(np.flatnonzero(seen)):
            rel_std[fit[k]] = float(math.sqrt(max(cov[j, j], 0.0)))
    elif sub.size:
        for k in np.flatnonzero(seen):
            identifiable[fit[k]] = False
        notes.append(
            "the data do not determine the fitted parameters jointly (collinear effects): "
            "measure more runs (other theta0, omega) or fit fewer parameters."
        )
    for n, ok in identifiable.items():
        if not ok:
            notes.append(f"{n} is not identifiable from these data: its value is the start value.")
    worst = float(np.max(np.abs(fun))) if fun.size else 0.0
    if worst > 1.0:
        notes.append(
            f"the best fit leaves a residual of {worst:.2g} sigma: within the start point's "
            "other parameters the model cannot match every measured quantity."
        )
    if dof == 0 and worst <= 1.0:
        notes.append(
            "exactly determined: as many measured quantities as parameters, so the residuals "
            "are ~0 by construction and do not test the model; the uncertainties only "
            "propagate the assumed measurement errors."
        )
    elif dof < 0:
        notes.append(
            f"under-determined: {n_res} measured quantities for {n_par} parameters; the "
            "values are one solution among many."
        )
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
