"""Minimum time of a 1-D double integrator ``(x, v)`` into a goal box, and its objective.

Bang-bang control under ``|a| <= a_max`` (closed form, one switch); the heuristic of
:class:`DoubleIntegratorTimeObjective` is that exact time, so it is admissible and consistent for
any control samples within ``[-a_max, a_max]``. The compiled backend has a twin
(``backends/compiled/kernel_parts.box_min_time``).
"""

from __future__ import annotations

import math

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import FloatArray, GoalRegion
from locopower.planning.core.objectives import (
    _COST_METHODS,
    BatchedObjective,
    EdgeFn,
    _tie_break,
    duration_fn,
    zero_fn,
)

__all__ = [
    "DoubleIntegratorTimeObjective",
    "min_time_double_integrator",
    "min_time_to_box",
    "min_time_to_box_scalar",
]


def _min_time(x0, v0, x1, v1, a: float) -> FloatArray:
    """Bang-bang minimum time for broadcastable arrays (no argument checking)."""
    dx = x1 - x0
    base = 0.5 * (v0 * v0 + v1 * v1)
    # Round-off allowances (relative), so that at least one family is always feasible.
    tol_s = 1e-12 * (1.0 + base + a * np.abs(dx))
    tol = 1e-9 * (1.0 + np.abs(v0) + np.abs(v1))
    s_up = base + a * dx
    vs_up = np.sqrt(np.maximum(s_up, 0.0))
    ok_up = (s_up >= -tol_s) & (vs_up >= v0 - tol) & (vs_up >= v1 - tol)
    t_up = np.where(ok_up, (2.0 * vs_up - v0 - v1) / a, np.inf)
    s_dn = base - a * dx
    vs_dn = -np.sqrt(np.maximum(s_dn, 0.0))
    ok_dn = (s_dn >= -tol_s) & (vs_dn <= v0 + tol) & (vs_dn <= v1 + tol)
    t_dn = np.where(ok_dn, (v0 + v1 - 2.0 * vs_dn) / a, np.inf)
    return np.maximum(np.minimum(t_up, t_dn), 0.0)


def min_time_to_box_scalar(
    x0: float, v0: float, x_range: tuple[float, float], v_range: tuple[float, float], a: float
) -> float:
    """Scalar twin of :func:`min_time_to_box` for one state (bit-identical values)."""
    xl, xh = x_range
    vl, vh = v_range
    if xl <= x0 <= xh and vl <= v0 <= vh:
        return 0.0
    two_a = 2.0 * a
    vv0 = v0 * v0
    best = math.inf
    cands = [(xl, vl), (xl, vh), (xh, vl), (xh, vh)]
    for ve, s in ((vl, 1.0), (vh, 1.0), (vl, -1.0), (vh, -1.0)):
        cands.append((x0 + s * (ve * ve - vv0) / two_a, ve))
    sqs = []
    for xe, s in ((xl, 1.0), (xh, 1.0), (xl, -1.0), (xh, -1.0)):
        q = vv0 + two_a * s * (xe - x0)
        sqs.append((xe, math.sqrt(0.0 if q < 0.0 else q)))
    cands += sqs
    cands += [(xe, -sq) for xe, sq in sqs]
    # :func:`_min_time` per candidate, inlined (the planner's hot loop for problem D).
    one_av0 = 1.0 + abs(v0)
    sqrt = math.sqrt
    for xc, vc in cands:
        x1 = xl if xc < xl else (xh if xc > xh else xc)
        v1 = vl if vc < vl else (vh if vc > vh else vc)
        dx = x1 - x0
        base = 0.5 * (vv0 + v1 * v1)
        tol_s = -(1e-12 * (1.0 + base + a * abs(dx)))
        tol = 1e-9 * (one_av0 + abs(v1))
        adx = a * dx
        s_up = base + adx
        vs_up = sqrt(0.0 if s_up < 0.0 else s_up)
        t = math.inf
        if s_up >= tol_s and vs_up >= v0 - tol and vs_up >= v1 - tol:
            t = (2.0 * vs_up - v0 - v1) / a
        s_dn = base - adx
        vs_dn = -sqrt(0.0 if s_dn < 0.0 else s_dn)
        if s_dn >= tol_s and vs_dn <= v0 + tol and vs_dn <= v1 + tol:
            t_dn = (v0 + v1 - 2.0 * vs_dn) / a
            if t_dn < t:
                t = t_dn
        if t < best:
            best = t
    return best if best > 0.0 else 0.0


def min_time_double_integrator(x0, v0, x1, v1, max_accel_mps2: float) -> FloatArray:
    """Minimum time [s] from ``(x0, v0)`` to ``(x1, v1)`` with ``|a| <= max_accel_mps2``.

    Bang-bang: accelerate with ``+a`` then ``-a`` (or the reverse) switching at velocity ``v_s``
    with ``v_s^2 = (v0^2 + v1^2) / 2 +- a (x1 - x0)``; the faster feasible family wins.
    Vectorised over array arguments.
    """
    x0, v0, x1, v1 = np.broadcast_arrays(*(np.asarray(z, dtype=float) for z in (x0, v0, x1, v1)))
    return _min_time(x0, v0, x1, v1, float(max_accel_mps2))


def min_time_to_box(x0, v0, x_range, v_range, max_accel_mps2: float) -> FloatArray:
    """Exact minimum time [s] from states ``(x0, v0)`` (arrays ``(b,)``) into a box.

    The box is ``x in x_range, v in v_range``. Outside the box the minimiser of the point-to-
    point time ``T(s, p)`` over the box lies on its boundary, and on each edge either at a
    corner or where the edge meets one of the two single-bang parabolas through ``s``
    (``x = x0 +- (v^2 - v0^2) / (2a)``): along a line ``v = const`` ``T`` is quasi-convex with
    its minimum on such a parabola; along ``x = const`` the "+-" family's time decreases and
    the "-+" family's increases with ``v``, so the minimum is at an end of a family's
    feasible range, i.e. a corner or a parabola point. The minimum over these 16 candidates
    (each clipped into the box, so every candidate is a box point) is therefore exact.
    """
    a = float(max_accel_mps2)
    x0 = np.asarray(x0, dtype=float)[:, None]
    v0 = np.asarray(v0, dtype=float)[:, None]
    xl, xh = (float(z) for z in x_range)
    vl, vh = (float(z) for z in v_range)
    b = x0.shape[0]
    xs = np.empty((b, 16))
    vs = np.empty((b, 16))
    xs[:, 0:4] = (xl, xl, xh, xh)
    vs[:, 0:4] = (vl, vh, vl, vh)
    ve = np.array([vl, vh, vl, vh])
    sign = np.array([1.0, 1.0, -1.0, -1.0])
    xs[:, 4:8] = x0 + sign * (ve * ve - v0 * v0) / (2.0 * a)
    vs[:, 4:8] = ve
    xe = np.array([xl, xh, xl, xh])
    sq = np.sqrt(np.maximum(v0 * v0 + 2.0 * a * sign * (xe - x0), 0.0))
    xs[:, 8:12] = xe
    xs[:, 12:16] = xe
    vs[:, 8:12] = sq
    vs[:, 12:16] = -sq
    np.clip(xs, xl, xh, out=xs)
    np.clip(vs, vl, vh, out=vs)
    t = _min_time(x0, v0, xs, vs, a).min(axis=1)
    inside = (x0[:, 0] >= xl) & (x0[:, 0] <= xh) & (v0[:, 0] >= vl) & (v0[:, 0] <= vh)
    return np.where(inside, 0.0, t)


class DoubleIntegratorTimeObjective(BatchedObjective):
    """Minimum time [s] for a 1-D double integrator ``(x, v)`` to a goal box.

    The heuristic is the exact minimum time to enter the goal box
    ``|x - x_g| <= dx, |v - v_g| <= dv`` under ``|a| <= max_accel_mps2`` (bang-bang, see
    :func:`min_time_to_box`), hence admissible and consistent w.r.t. any control samples within
    ``[-a, a]``. With an unbounded velocity tolerance it is the first time ``x`` can enter the
    position band; with an unbounded position tolerance, ``(|v - v_g| - dv)^+ / a``.
    """

    name = "time"

    def __init__(
        self,
        max_accel_mps2: float,
        position_dim: int = 0,
        velocity_dim: int = 1,
        tie_break: str | EdgeFn = "none",
    ) -> None:
        if not (max_accel_mps2 > 0 and math.isfinite(max_accel_mps2)):
            raise ConfigError(f"max_accel_mps2={max_accel_mps2!r} must be positive and finite.")
        self.max_accel_mps2 = float(max_accel_mps2)
        self.position_dim = position_dim
        self.velocity_dim = velocity_dim
        self.tie_break_name, self._tie = _tie_break(tie_break, (position_dim,))

    def edge_costs(self, edges, controls, durations_s) -> FloatArray:
        """Edge durations ``(b,)`` [s]."""
        return duration_fn(edges, controls, durations_s)

    def tie_break_costs(self, edges, controls, durations_s) -> FloatArray:
        """Tie-break costs ``(b,)``."""
        return self._tie(edges, controls, durations_s)

    def compiled_costs_why(self, model) -> str:
        """Compiled-backend declaration: durations and a control-only tie-break, on ``(x, v) =
        (0, 1)`` ('' when so)."""
        from locopower.planning.core.kernel_spec import overridden

        over = overridden(self, DoubleIntegratorTimeObjective, _COST_METHODS)
        if over:
            return f"{type(self).__name__} overrides {over}"
        if (self.position_dim, self.velocity_dim) != (0, 1):
            return "objective dimensions are not (x, v) = (0, 1)"
        if self._tie not in (duration_fn, zero_fn):
            return f"tie-break {self.tie_break_name!r} depends on edge states (not compiled)"
        return ""

    def compiled_heuristic(self, goal: GoalRegion, position_dims: tuple[int, ...], ball: bool):
        """Compiled-backend declaration: the bang-bang minimum time into the goal box (finite
        tolerances only)."""
        from locopower.planning.core.kernel_spec import CompiledHeuristic

        xg, vg, dx, dv = self._goal_band(goal)
        if not (math.isfinite(dx) and math.isfinite(dv)):
            return "the double integrator's heuristic needs finite goal tolerances"
        band = (float(xg - dx), float(xg + dx), float(vg - dv), float(vg + dv))
        return CompiledHeuristic("bang-bang-box", (*band, self.max_accel_mps2))

    def _goal_band(self, goal: GoalRegion) -> tuple[float, float, float, float]:
        """Goal position and velocity ``(xg, vg)`` and their half-widths ``(dx, dv)`` (``inf``:
        unconstrained); a ball radius tightens the position half-width."""
        xg = goal.center[self.position_dim]
        vg = goal.center[self.velocity_dim]
        tol = goal.box_tolerance or tuple(math.inf for _ in goal.center)
        dx = tol[self.position_dim]
        dv = tol[self.velocity_dim]
        if goal.radius is not None:
            dx = min(dx, goal.radius)
        return xg, vg, dx, dv

    def scalar_heuristic_fn(self, goal: GoalRegion):
        """Planner hook: a scalar twin of :meth:`heuristics` for one state (a list of floats),
        bit-identical to it; offered when both tolerances are finite, else ``None``."""
        a = self.max_accel_mps2
        xg, vg, dx, dv = self._goal_band(goal)
        if not (math.isfinite(dx) and math.isfinite(dv)):
            return None
        xr = (float(xg - dx), float(xg + dx))
        vr = (float(vg - dv), float(vg + dv))
        i, j = self.position_dim, self.velocity_dim

        def h(s: list) -> float:
            return min_time_to_box_scalar(s[i], s[j], xr, vr, a)

        return h

    def heuristics(self, states: FloatArray, goal: GoalRegion) -> FloatArray:
        """Admissible time to go ``(b,)`` [s] to the goal box."""
        states = np.atleast_2d(states)
        a = self.max_accel_mps2
        x = states[:, self.position_dim]
        v = states[:, self.velocity_dim]
        xg, vg, dx, dv = self._goal_band(goal)
        if math.isfinite(dx) and math.isfinite(dv):
            return min_time_to_box(x, v, (xg - dx, xg + dx), (vg - dv, vg + dv), a)
        h = np.zeros(states.shape[0])
        if math.isfinite(dv):
            h = np.maximum(np.abs(v - vg) - dv, 0.0) / a
        if math.isfinite(dx):
            gap = np.maximum(np.abs(x - xg) - dx, 0.0)
            toward = v * np.sign(xg - x)  # speed component towards the band
            h_pos = (np.sqrt(toward * toward + 2.0 * a * gap) - toward) / a
            h = np.maximum(h, np.where(gap > 0, h_pos, 0.0))
        return h
