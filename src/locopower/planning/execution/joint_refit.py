"""The power model refitted on an executed run together with the training logs it came from.

An executed run logs the *total* power ``P_i + P_o`` along the path; the empirical XRL model
(xrl-hexapod.md s. 7) is fitted per *side*, ``P_s(v, rho) = a_s(rho) v + b_s(rho)`` with
``a_s, b_s = A exp(-B rho) + C`` (or a constant). With every decay rate ``B`` held at the
model's value, the power is linear in the remaining coefficients ``theta`` (each curve's ``A``
and ``C``; a constant curve's value), 8 at most. A run at one gait frequency over two or three
turn radii (scenario E's plan) determines only a few combinations of them: it cannot split the
power between the sides, nor the speed slope ``a`` from the intercept ``b``. The training logs
(per-trial side powers over the tested speeds and radii, the table ``locopower fit --summary``
reads) determine all of them. So ``theta`` is fitted by one weighted least-squares problem ::

    min_theta  sum_k  (Pbar_k - x_k . theta)^2 / sigma_k^2                   (run edges)
             + w_logs * sum_{i,s} (P_{s,i} - x_{s,i} . theta)^2 / sigma_s^2    (log trials)

- run rows: one per complete edge, its mean measured power ``Pbar_k = E_k / d_k`` [W] against
  the sum of the two sides' features ``x_k``; ``sigma_k`` is the edge's own noise estimate
  (``noise_pct`` of :mod:`.edge_measures`) with a floor of
  :data:`~.check_config.MIN_SIGNIFICANT_PCT` of ``Pbar_k`` (the model family is not meant to
  be closer than that);
- log rows: one per trial and side, ``P_{s,i}`` against that side's features; ``sigma_s`` is
  the residual standard deviation of the logs' own fit of that side (same basis,
  ``RSS / (n - p)``);
- ``w_logs`` (``logs_weight``, default 1) is the explicit weight of the logs: 1 is ordinary
  inverse-variance weighting, right when the robot that ran is the robot that was logged;
  a value in (0, 1) discounts the logs as a *power prior* (Ibrahim & Chen 2000, Stat. Sci.
  15:46), for a robot that may have changed since: every combination the run measures then
  follows the run, while the logs still fix what the run cannot see. Where the run is
  silent, the fit keeps the *power* the logs measured (not each coefficient): a robot that
  drew more on straights only (its ``C`` terms) is refitted with its turning terms lowered so
  the logged turns keep their power. When the joint fit misses the run by more than
  :data:`RUN_MISFIT_LIMIT` times its noise, :attr:`JointRefit.note` says so. Why not the run alone:
  its design is rank-deficient (see :attr:`JointRefit.run_rank`), so it has no unique fit;
  the two-factor correction of :mod:`.refit` is the run-alone method, and assumes instead that
  the straight-line and the turning part each changed by one factor.

Every row is whitened by its ``sigma``, so the fitted coefficients come with standard errors
``sqrt(diag((X^T W X)^-1))``, and the model's held-out error is the leave-one-edge-out mean
relative error of the run's edge energies (as for the two-factor correction). Only the
empirical model is linear so; the skid-steer physics model is refused.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from locopower.errors import ConfigError, DataError
from locopower.planning.execution.check_config import MIN_SIGNIFICANT_PCT
from locopower.xrl.curves import ExpCurve
from locopower.xrl.model import XrlModel
from locopower.xrl.power_model import PowerModel, SidePowerModel

SIDES = ("inner", "outer")
#: a joint fit missing the run's edges by more than this many noise sigmas (rms) is noted: with
#: run and logs agreeing the rms is about 1 or less (the noise floor of 1 % makes it smaller),
#: and over 30 edges its spread is about 1/sqrt(60) = 0.13, so 1.5 is far out
RUN_MISFIT_LIMIT = 1.5
#: singular values below this fraction of the largest are rank-deficient directions
RANK_RTOL = 1e-8


@dataclass(frozen=True)
class Slot:
    """One linear coefficient: ``side`` (inner/outer), ``curve`` (``a``: slope [W s/m], ``b``:
    intercept [W]) and ``term`` (``A``: the turning part, ``C``: the limit; ``K``: a constant
    curve's value), with the curve's fixed decay rate ``B`` [1/m]."""

    side: str
    curve: str
    term: str
    B: float

    @property
    def name(self) -> str:
        return f"{self.curve}_{self.side}.{self.term}"


def _slots(power: PowerModel) -> list[Slot]:
    out = []
    for side in SIDES:
        for curve in ("a", "b"):
            c = getattr(getattr(power, side), curve)
            if c.is_constant:
                out.append(Slot(side, curve, "K", 0.0))
            else:
                out.extend([Slot(side, curve, "A", c.B), Slot(side, curve, "C", c.B)])
    return out


def _values(power: PowerModel, slots: list[Slot]) -> np.ndarray:
    vals = []
    for s in slots:
        c = getattr(getattr(power, s.side), s.curve)
        if s.term == "K":
            vals.append(c.A + c.C if c.B == 0 else c.C)
        else:
            vals.append(getattr(c, s.term))
    return np.array(vals, float)


def _effective_radius(power: PowerModel, rho: np.ndarray) -> np.ndarray:
    if power.straight == "gentlest-arc":
        return np.where(np.isinf(rho), power.radius_range_m[1], rho)
    return rho


def side_features(
    power: PowerModel, slots: list[Slot], side: str, speed_mps, turn_radius_m
) -> np.ndarray:
    """(n, p) features of ``side``'s power at ``(v, rho)``: ``P_side = X @ theta``."""
    v = np.asarray(speed_mps, float)
    rho = _effective_radius(power, np.asarray(turn_radius_m, float))
    X = np.zeros((v.size, len(slots)))
    for j, s in enumerate(slots):
        if s.side != side:
            continue
        mult = v if s.curve == "a" else np.ones(v.size)
        if s.term == "A":
            with np.errstate(over="ignore"):
                X[:, j] = np.exp(-s.B * rho) * mult
        else:
            X[:, j] = mult
    return X


def total_features(power: PowerModel, slots: list[Slot], speed_mps, turn_radius_m) -> np.ndarray:
    """(n, p) features of the total power ``P_i + P_o``."""
    return sum(side_features(power, slots, s, speed_mps, turn_radius_m) for s in SIDES)


def power_with(power: PowerModel, slots: list[Slot], theta: np.ndarray) -> PowerModel:
    """``power`` with the coefficients ``theta`` (decay rates unchanged)."""
    parts: dict[tuple[str, str], dict[str, float]] = {}
    for s, x in zip(slots, theta, strict=True):
        parts.setdefault((s.side, s.curve), {"B": s.B})[s.term] = float(x)

    def curve(side, name):
        d = parts[(side, name)]
        return ExpCurve.constant(d["K"]) if "K" in d else ExpCurve(d["A"], d["B"], d["C"])

    sides = {s: SidePowerModel(curve(s, "a"), curve(s, "b")) for s in SIDES}
    return replace(power, inner=sides["inner"], outer=sides["outer"])


def _whitened_lstsq(X: np.ndarray, y: np.ndarray, w: np.ndarray):
    sw = np.sqrt(w)
    A = X * sw[:, None]
    theta, _, rank, _ = np.linalg.lstsq(A, y * sw, rcond=RANK_RTOL)
    return theta, int(rank), A


@dataclass(frozen=True, eq=False)
class JointRefit:
    """The model refitted on the run and the training logs (see the module docstring).

    Attributes
    ----------
    coefficients
        One row per linear coefficient: ``coefficient`` (e.g. ``a_inner.A``), ``B`` (its
        curve's fixed decay rate [1/m]), ``before`` (the plan's model), ``logs_only`` (the
        logs' own fit), ``after`` (the joint fit), ``stderr``, ``change_pct``.
    edges, log_rows
        Rows fitted: complete edges of the run, and trials x sides of the logs.
    run_rank
        Rank of the run's rows alone (of ``len(coefficients)``): below it, the run alone
        cannot determine the model.
    logs_weight
        ``w_logs``.
    logs_sigma_w
        ``{"inner": sigma, "outer": sigma}`` [W] of the log rows.
    fit_error_pct, held_out_error_pct
        Mean relative error [%] of the run's edge energies, in-sample and leave-one-edge-out.
    run_misfit_sigma
        RMS of the run rows' residuals in units of their noise (about 1 when run and logs
        agree).
    logs_error_pct
        Mean relative error [%] of the refitted model on the logged total power (the trials'
        ``P_i + P_o``).
    model
        The refitted model (``validation_error_pct.power.total``: ``held_out_error_pct``).
    """

    coefficients: pd.DataFrame
    edges: int
    log_rows: int
    run_rank: int
    logs_weight: float
    logs_sigma_w: dict
    fit_error_pct: float
    held_out_error_pct: float
    logs_error_pct: float
    run_misfit_sigma: float
    model: XrlModel

    @property
    def note(self) -> str | None:
        """A warning when the logs pull the fit off the run (see :data:`RUN_MISFIT_LIMIT`)."""
        if self.run_misfit_sigma <= RUN_MISFIT_LIMIT:
            return None
        return (
            f"the refitted model misses the run's edges by {self.run_misfit_sigma:.3g} x their "
            f"noise (rms) at logs weight {self.logs_weight:g}: either the robot changed since it "
            "was logged (a smaller --logs-weight lets the run decide what it measures) or the "
            "run differs in a way the model's curves cannot take (see the residual per edge)."
        )

    def to_dict(self) -> dict:
        return {
            "method": "joint weighted least squares (run edges + training logs)",
            "edges": self.edges,
            "log_rows": self.log_rows,
            "coefficients_fitted": len(self.coefficients),
            "run_rank": self.run_rank,
            "logs_weight": self.logs_weight,
            "logs_sigma_w": self.logs_sigma_w,
            "fit_error_pct": self.fit_error_pct,
            "held_out_error_pct": self.held_out_error_pct,
            "logs_error_pct": self.logs_error_pct,
            "run_misfit_sigma": self.run_misfit_sigma,
            "note": self.note,
            "coefficients": self.coefficients.to_dict("records"),
            "model": self.model.name,
        }


def fit_joint(
    model: XrlModel,
    speed_mps: np.ndarray,
    turn_radius_m: np.ndarray,
    duration_s: np.ndarray,
    measured_energy_j: np.ndarray,
    noise_pct: np.ndarray,
    logs: pd.DataFrame,
    *,
    logs_weight: float = 1.0,
    source: str = "",
) -> JointRefit:
    """Fit the model's linear coefficients on the run's complete edges (arrays (k,)) and the
    training ``logs`` (a summary table as :func:`~locopower.xrl.logs.load_summary` returns,
    with ``power_inner_w, power_outer_w``).

    Raises
    ------
    ConfigError
        A physics power model, or ``logs_weight`` outside (0, 1].
    DataError
        Fewer than 2 edges, non-finite energies, logs without side power, or logs and run
        together not determining every coefficient.
    """
    pw = model.power
    if not isinstance(pw, PowerModel):
        raise ConfigError(
            "--logs refits the empirical power model (P = a(rho) v + b(rho) per side); the "
            "plan's model is the skid-steer physics model, which is not linear in its "
            "parameters. Drop --logs (the two-factor correction still applies)."
        )
    if not (
        isinstance(logs_weight, int | float)
        and not isinstance(logs_weight, bool)
        and np.isfinite(logs_weight)
        and 0 < logs_weight <= 1
    ):
        raise ConfigError(
            f"logs_weight={logs_weight!r} must be a number in (0, 1] (1: the logged robot is "
            "the robot that ran; smaller: trust the logs less; CLI: --logs-weight)."
        )
    e = np.asarray(measured_energy_j, float)
    d = np.asarray(duration_s, float)
    v = np.asarray(speed_mps, float)
    rho = np.asarray(turn_radius_m, float)
    if e.size < 2 or not (np.isfinite(e).all() and np.isfinite(d).all() and (d > 0).all()):
        raise DataError(
            f"a refit needs >= 2 complete edges with finite energy and duration; got {e.size}."
        )
    for col in ("power_inner_w", "power_outer_w"):
        if col not in logs:
            raise DataError(
                f"the training logs have no {col!r} column: the refit needs the side powers "
                "(a summary table as `locopower fit --summary` reads)."
            )
    slots = _slots(pw)
    p = len(slots)
    # --- run rows -------------------------------------------------------------------------
    y_run = e / d
    noise = np.nan_to_num(np.asarray(noise_pct, float), nan=0.0)
    sig_run = np.abs(y_run) * np.maximum(noise, MIN_SIGNIFICANT_PCT) / 100.0
    X_run = total_features(pw, slots, v, rho)
    _, run_rank, _ = _whitened_lstsq(X_run, y_run, 1.0 / sig_run**2)
    # --- log rows -------------------------------------------------------------------------
    lv = logs["speed_mps"].to_numpy(float)
    lr = logs["turn_radius_m"].to_numpy(float)
    X_log, y_log, w_log, sigmas = [], [], [], {}
    for side in SIDES:
        X = side_features(pw, slots, side, lv, lr)
        y = logs[f"power_{side}_w"].to_numpy(float)
        cols = [j for j, s in enumerate(slots) if s.side == side]
        Xs = X[:, cols]
        th, rank, _ = _whitened_lstsq(Xs, y, np.ones(y.size))
        if rank < len(cols) or y.size <= len(cols):
            raise DataError(
                f"the training logs ({y.size} trials) cannot determine the {side} side's "
                f"{len(cols)} coefficients (rank {rank}); give the logs the model was fitted on."
            )
        rss = float(np.sum((y - Xs @ th) ** 2))
        sigmas[side] = max(np.sqrt(rss / (y.size - len(cols))), 1e-9 * float(np.abs(y).max()))
        X_log.append(X)
        y_log.append(y)
        w_log.append(np.full(y.size, logs_weight / sigmas[side] ** 2))
    X_log, y_log, w_log = np.vstack(X_log), np.concatenate(y_log), np.concatenate(w_log)
    theta_logs = np.zeros(p)
    for side in SIDES:
        m = np.array([s.side == side for s in slots])
        rows = slice(0, lv.size) if side == "inner" else slice(lv.size, 2 * lv.size)
        theta_logs[m], *_ = np.linalg.lstsq(X_log[rows][:, m], y_log[rows], rcond=None)
    # --- joint ----------------------------------------------------------------------------
    X = np.vstack([X_run, X_log])
    y = np.concatenate([y_run, y_log])
    w = np.concatenate([1.0 / sig_run**2, w_log])
    theta, rank, A = _whitened_lstsq(X, y, w)
    if rank < p:
        raise DataError(
            f"the run and the logs together determine {rank} of the model's {p} coefficients; "
            "give the logs the model was fitted on."
        )
    cov = np.linalg.inv(A.T @ A)
    stderr = np.sqrt(np.diag(cov))
    pred = X_run @ theta * d
    fit_err = float(np.mean(np.abs(pred - e) / np.abs(e)) * 100.0)
    loo = []
    for k in range(e.size):
        keep = np.ones(y.size, bool)
        keep[k] = False
        th, *_ = _whitened_lstsq(X[keep], y[keep], w[keep])
        loo.append(abs(X_run[k] @ th * d[k] - e[k]) / abs(e[k]))
    held = float(np.mean(loo) * 100.0)
    misfit = float(np.sqrt(np.mean(((y_run - X_run @ theta) / sig_run) ** 2)))
    before = _values(pw, slots)
    new_power = power_with(pw, slots, theta)
    log_total = logs["power_inner_w"].to_numpy(float) + logs["power_outer_w"].to_numpy(float)
    log_pred = (X_log[: lv.size] + X_log[lv.size :]) @ theta
    logs_err = float(np.mean(np.abs(log_pred - log_total) / np.abs(log_total)) * 100.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        change = np.where(before != 0, 100.0 * (theta - before) / np.abs(before), np.nan)
    table = pd.DataFrame(
        {
            "coefficient": [s.name for s in slots],
            "B": [s.B for s in slots],
            "before": before,
            "logs_only": theta_logs,
            "after": theta,
            "stderr": stderr,
            "change_pct": change,
        }
    )
    new = replace(
        model,
        power=new_power,
        name=f"{model.name} refitted on run + logs",
        source=f"refitted on run {source} and {len(logs)} logged trials".strip(),
        validation_error_pct={
            "power": {"total": held},
            "method": "leave-one-edge-out on the run's edge energies (joint fit with the logs)",
            "base_model": model.validation_error_pct,
        },
        meta={
            **model.meta,
            "refit": {
                "method": "joint weighted least squares, run edges + training logs",
                "logs_weight": float(logs_weight),
                "logs_trials": len(logs),
                "edges": int(e.size),
                "base_model": model.name,
            },
        },
    )
    return JointRefit(
        table,
        int(e.size),
        int(y_log.size),
        run_rank,
        float(logs_weight),
        {k: float(v) for k, v in sigmas.items()},
        fit_err,
        held,
        logs_err,
        misfit,
        new,
    )
