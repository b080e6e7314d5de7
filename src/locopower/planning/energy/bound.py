"""A certified lower bound on an XRL robot's energy per metre over its whole control box.

The energy heuristic of the planner is ``d * e_min`` (straight-line distance to the goal times
the least energy per metre any control can achieve). It is admissible only if ``e_min`` is a
true *lower* bound; a minimum over sampled or locally optimised points errs *high*. This
module computes ``e_min`` from the closed form of the models ``fit`` produces:

- per side ``P = a(rho) v + b(rho)`` with ``a, b`` curves ``A exp(-B rho) + C`` (``B >= 0``,
  any sign of ``A`` and ``C``), so the energy per metre of a control is

  ``e(v, rho) = (a_i + a_o)(rho) + (b_i + b_o)(rho) / v``;

- ``v = k f`` over the frequency range ``[f0, f1]`` and ``rho = A_r exp(-B_r t_g) + C_r``
  (monotonic) over the turn-gain range, so ``rho`` spans an interval ``[r0, r1]``;
- straight motion costs ``e(v, inf)`` (``"limit"``: every curve at its limit) or
  ``e(v, rho_max)`` (``"gentlest-arc"``).

At fixed ``rho``, ``e`` is affine in ``1/v``, so over ``v`` its minimum lies at ``v0`` or
``v1`` (exact). Over ``rho`` it is a sum of four exponentials ``w A exp(-B rho)`` (weights
``w = 1`` for ``a``, ``1/v`` for ``b``) plus a constant; each term is monotonic, so on any
sub-interval ``[l, u]`` the sum of the per-term minima at ``l`` or ``u`` is a lower bound
(interval arithmetic). A branch-and-bound over ``[r0, r1]`` splits the interval with the
lowest bound until that bound is within ``rtol`` of the best value found at a real point. The
returned ``lower_j_per_m`` is the smallest bound over all leaves, less a round-off margin: no
control in the box has a lower energy per metre (a proof, not a sample), and it is within
``rtol`` of the true minimum.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.memo import ModelMemo
from locopower.xrl.curves import ExpCurve
from locopower.xrl.model import XrlModel
from locopower.xrl.power_model import PowerModel
from locopower.xrl.skid_steer import PhysicsPowerModel

__all__ = ["EnergyPerMetreBound", "energy_per_metre_bound", "xrl_energy_per_metre_bound"]

#: Relative round-off margin taken off the bound (the terms are evaluated in float64).
_ROUND_OFF = 1e-12


@dataclass(frozen=True)
class EnergyPerMetreBound:
    """The certified minimum of the energy per metre over a control box.

    Attributes
    ----------
    lower_j_per_m
        Certified lower bound [J/m]: ``P / v >= lower_j_per_m`` at every control of the box.
    best_j_per_m
        Energy per metre actually attained at (``speed_mps``, ``turn_radius_m``) [J/m]; the true
        minimum lies in ``[lower_j_per_m, best_j_per_m]``.
    speed_mps, turn_radius_m
        Where ``best_j_per_m`` is attained (``turn_radius_m = inf`` when straight).
    straight
        Whether the best control is straight motion.
    method
        How ``lower_j_per_m`` was obtained: ``"certified"`` (branch and bound over the
        empirical model's closed form: a proof) or ``"grid"`` (the physics model: a fine grid
        less a slope margin, valid for a smooth curve but not a proof).
    """

    lower_j_per_m: float
    best_j_per_m: float
    speed_mps: float
    turn_radius_m: float
    straight: bool
    method: str = "certified"


def _terms(power: PowerModel, speed_mps: float) -> tuple[float, list[tuple[float, float]]]:
    """``e(speed, rho) = const + sum_k c_k exp(-beta_k rho)``: return (const, [(c_k, beta_k)])."""
    const = 0.0
    terms: list[tuple[float, float]] = []
    for side in (power.inner, power.outer):
        for curve, w in ((side.a, 1.0), (side.b, 1.0 / speed_mps)):
            if curve.is_constant:
                const += w * float(curve(0.0))
            else:
                const += w * curve.C
                terms.append((w * curve.A, curve.B))
    return const, terms


def _value(const: float, terms: list[tuple[float, float]], rho: float) -> float:
    return const + sum(c * math.exp(-b * rho) for c, b in terms)


def _interval_lower(const: float, terms: list[tuple[float, float]], lo: float, hi: float) -> float:
    """Lower bound of ``e(rho) = const + sum c exp(-b rho)`` over ``rho in [lo, hi]``.

    The larger of two valid bounds: (1) each term is monotonic, so its minimum is at an end;
    (2) Taylor's theorem at the midpoint ``m`` with the remainder bounded below,
    ``e(rho) >= e(m) + e'(m) (rho - m) + q (rho - m)^2 / 2`` with ``q <= e''`` on the interval
    (each term of ``e'' = sum c b^2 exp(-b rho)`` is monotonic too), minimised over the
    interval. (2) closes the gap quadratically as intervals shrink.
    """
    ends = const + sum(min(c * math.exp(-b * lo), c * math.exp(-b * hi)) for c, b in terms)
    m, h = 0.5 * (lo + hi), 0.5 * (hi - lo)
    e_m = _value(const, terms, m)
    d1 = sum(-b * c * math.exp(-b * m) for c, b in terms)
    q = sum(min(c * b * b * math.exp(-b * lo), c * b * b * math.exp(-b * hi)) for c, b in terms)
    cands = [e_m - d1 * h + 0.5 * q * h * h, e_m + d1 * h + 0.5 * q * h * h]
    if q > 0 and abs(d1) <= q * h:
        cands.append(e_m - d1 * d1 / (2 * q))
    return max(ends, min(cands))


def _min_over_radius(
    const: float,
    terms: list[tuple[float, float]],
    lo: float,
    hi: float,
    rtol: float,
    max_splits: int,
) -> tuple[float, float, float]:
    """(certified lower bound, best attained value, its radius) over ``[lo, hi]``."""
    best_rho = min((lo, hi), key=lambda r: _value(const, terms, r))
    best = _value(const, terms, best_rho)
    heap = [(_interval_lower(const, terms, lo, hi), lo, hi)]
    for _ in range(max_splits):
        low, a, b = heap[0]
        if best - low <= rtol * max(abs(best), 1e-300):
            break
        heapq.heappop(heap)
        mid = 0.5 * (a + b)
        v_mid = _value(const, terms, mid)
        if v_mid < best:
            best, best_rho = v_mid, mid
        for x, y in ((a, mid), (mid, b)):
            heapq.heappush(heap, (_interval_lower(const, terms, x, y), x, y))
    return heap[0][0], best, best_rho


def _straight_value(power: PowerModel, speed_mps: float) -> float:
    rho = power.radius_range_m[1] if power.straight == "gentlest-arc" else math.inf
    total = 0.0
    for side in (power.inner, power.outer):
        for curve, w in ((side.a, 1.0), (side.b, 1.0 / speed_mps)):
            total += w * _curve_at(curve, rho)
    return total


def _curve_at(curve: ExpCurve, rho: float) -> float:
    return curve.limit_at_infinity if math.isinf(rho) else float(curve(rho))


def energy_per_metre_bound(
    power: PowerModel,
    speed_range_mps: tuple[float, float],
    radius_range_m: tuple[float, float],
    *,
    include_straight: bool = True,
    rtol: float = 1e-9,
    max_splits: int = 20_000,
) -> EnergyPerMetreBound:
    """Certified minimum of ``(P_i + P_o) / v`` over speeds and turn radii (and straight).

    Parameters
    ----------
    power
        The power model (its own validity ranges are not applied: the box is given here).
    speed_range_mps
        ``(v0, v1)``, ``0 < v0 <= v1`` [m/s].
    radius_range_m
        ``(r0, r1)``, ``0 < r0 <= r1 < inf`` [m]: the turn radii the controls can reach.
    include_straight
        Also count straight motion (as the model's :attr:`PowerModel.straight` says).
    rtol
        Relative gap between the bound and the best attained value at which the search stops.
    max_splits
        Cap on interval splits per speed end (the bound stays valid, only looser, if reached).

    Returns
    -------
    EnergyPerMetreBound
    """
    if isinstance(power, PhysicsPowerModel):
        return physics_energy_per_metre_bound(
            power, speed_range_mps, radius_range_m, include_straight=include_straight
        )
    v0, v1 = (float(x) for x in speed_range_mps)
    r0, r1 = (float(x) for x in radius_range_m)
    if not (0 < v0 <= v1 < math.inf):
        raise ConfigError(f"speed_range_mps={speed_range_mps} must satisfy 0 < v0 <= v1 < inf.")
    if not (0 < r0 <= r1 < math.inf):
        raise ConfigError(f"radius_range_m={radius_range_m} must satisfy 0 < r0 <= r1 < inf.")
    if not (0 < rtol < 1):
        raise ConfigError(f"rtol={rtol!r} must lie in (0, 1).")
    lower = math.inf
    best: tuple[float, float, float, bool] = (math.inf, v0, r0, False)
    for v in sorted({v0, v1}):  # affine in 1/v at fixed rho: the minimum is at a speed end
        const, terms = _terms(power, v)
        low, val, rho = _min_over_radius(const, terms, r0, r1, rtol, max_splits)
        lower = min(lower, low)
        if val < best[0]:
            best = (val, v, rho, False)
        if include_straight:
            e_s = _straight_value(power, v)
            lower = min(lower, e_s)
            if e_s < best[0]:
                best = (e_s, v, math.inf, True)
    margin = _ROUND_OFF * (abs(lower) + abs(best[0]))
    return EnergyPerMetreBound(
        lower_j_per_m=lower - margin,
        best_j_per_m=best[0],
        speed_mps=best[1],
        turn_radius_m=best[2],
        straight=best[3],
    )


def physics_energy_per_metre_bound(
    power: PhysicsPowerModel,
    speed_range_mps: tuple[float, float],
    radius_range_m: tuple[float, float],
    *,
    include_straight: bool = True,
    n_grid: int = 801,
) -> EnergyPerMetreBound:
    """Lower bound of ``(P_i + P_o) / v`` for the skid-steer physics model.

    Its power is ``A(rho) v + B(rho)`` per side too (``A, B >= 0`` from the mechanics, no closed
    form), so at fixed ``rho`` the minimum over speed is at a speed end (exact). Over ``rho`` the
    energy per metre is evaluated on ``n_grid`` geometric radii; on each cell the bound is the
    lower end value less twice the largest slope of the cell and its neighbours times the
    half-cell (a Lipschitz margin, valid while the slope varies by less than a factor 2 over
    three cells of 0.3 % of the radius each: the curve is smooth). Straight motion is exact.
    """
    v0, v1 = (float(x) for x in speed_range_mps)
    r0, r1 = (float(x) for x in radius_range_m)
    if not (0 < v0 <= v1 < math.inf) or not (0 < r0 <= r1 < math.inf):
        raise ConfigError(
            f"speed_range_mps={speed_range_mps} and radius_range_m={radius_range_m} must be "
            "finite, positive and ordered."
        )
    rho = np.geomspace(r0, r1, n_grid) if r1 > r0 else np.array([r0])
    a, b = power.side_coefficients(rho)
    a_sum, b_sum = a.sum(axis=0), b.sum(axis=0)
    lower, best = math.inf, (math.inf, v0, r0, False)
    a_s, b_s = power.side_coefficients([math.inf])
    for v in sorted({v0, v1}):
        e = a_sum + b_sum / v
        k = int(np.argmin(e))
        cell_low = float(e[k])
        if rho.size > 1:  # per cell: the lower end less twice the neighbourhood's slope x h/2
            h = np.diff(rho)
            slope = np.abs(np.diff(e) / h)
            near = np.maximum(slope, np.maximum(np.r_[slope[1:], 0.0], np.r_[0.0, slope[:-1]]))
            cell_low = float(np.min(np.minimum(e[:-1], e[1:]) - near * h))
        lower = min(lower, cell_low)
        if e[k] < best[0]:
            best = (float(e[k]), v, float(rho[k]), False)
        if include_straight:
            e_s = float(a_s.sum() + b_s.sum() / v)
            lower = min(lower, e_s)
            if e_s < best[0]:
                best = (e_s, v, math.inf, True)
    margin = _ROUND_OFF * (abs(lower) + abs(best[0]))
    return EnergyPerMetreBound(lower - margin, best[0], best[1], best[2], best[3], "grid")


def xrl_energy_per_metre_bound(robot: XrlModel, *, rtol: float = 1e-9) -> EnergyPerMetreBound:
    """:func:`energy_per_metre_bound` over an XRL model's control box: frequencies and turn
    gains in its kinematic model's tested ranges, and straight motion (computed once per
    model and ``rtol`` in a process: the plan's heuristic and its reported bound share it)."""
    return _XRL_BOUND(robot, float(rtol))


def xrl_model_key(robot: XrlModel) -> tuple[str, str]:
    """The value of an XRL model that its energy figures depend on (kinematics and power)."""
    return repr(robot.kinematics.to_dict()), repr(robot.power.to_dict())


def _xrl_energy_per_metre_bound(robot: XrlModel, rtol: float) -> EnergyPerMetreBound:
    kin = robot.kinematics
    f0, f1 = kin.frequency_range_hz
    g0, g1 = kin.turn_gain_range
    v = np.asarray(kin.speed_mps(np.array([f0, f1])), dtype=float)
    rho = np.asarray(kin.turn_radius_m(np.array([g0, g1])), dtype=float)  # monotonic in t_g
    return energy_per_metre_bound(
        robot.power,
        (float(v.min()), float(v.max())),
        (float(rho.min()), float(rho.max())),
        rtol=rtol,
    )


#: Once per model value and ``rtol`` in a process (the model's ``to_dict`` key costs ~50 us).
_XRL_BOUND = ModelMemo(_xrl_energy_per_metre_bound, xrl_model_key)
