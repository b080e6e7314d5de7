"""The least-squares fit of the calibration (:mod:`.calibration`): damped Gauss-Newton
(:func:`levenberg_marquardt`) and the linearised uncertainty and identifiability of its
solution (:func:`fit_uncertainty`)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

__all__ = ["fit_uncertainty", "levenberg_marquardt"]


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


def fit_uncertainty(
    jac: np.ndarray, fun: np.ndarray, fit: Sequence[str]
) -> tuple[dict[str, bool], dict[str, float], list[str]]:
    """Identifiability, relative standard deviation and plain-language notes of a fit.

    ``jac`` ``(n_res, n_par)``: the Jacobian of the residuals ``fun`` ``(n_res,)`` (in sigmas)
    in the log-parameters ``fit`` at the solution. Returns ``(identifiable, rel_std, notes)``
    (see :mod:`.calibration`'s docstring).
    """
    fit = tuple(fit)
    n_res, n_par = jac.shape
    dof = n_res - n_par
    notes: list[str] = []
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
    return identifiable, rel_std, notes
