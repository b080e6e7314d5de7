"""Goal-distance functions specialised for the planner's hot loop, vectorised and scalar.

The planner evaluates goal distances and heuristics only for the few children of an expansion
that survive grid merging (typically 1-5). For so few rows a numpy call costs more than the
arithmetic, so where possible a *scalar twin* on Python floats is used. A twin performs the
very same IEEE operations in the same order as its vectorised counterpart (``+ - * /``,
``sqrt``, ``min``/``max``; sums over at most two terms, where every summation order agrees),
so both give bit-identical values and the search is unchanged whichever is used.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from locopower.planning.core.interfaces import FloatArray, GoalRegion

ScalarFn = Callable[[list], float]


def index_of(dims: tuple[int, ...]):
    """A slice for contiguous dimensions (cheap views), else the index list."""
    if dims and list(dims) == list(range(dims[0], dims[-1] + 1)):
        return slice(dims[0], dims[-1] + 1)
    return list(dims)


def goal_distance_fn(goal: GoalRegion, position_dims: tuple[int, ...]):
    """``states (b, n) -> (b,)`` distance to the goal; fast paths for ball-only and box goals."""
    if goal.box_tolerance is None and goal.radius is not None:
        sl = index_of(position_dims)
        c = np.asarray(goal.center)[list(position_dims)]
        r = goal.radius

        def ball(states: FloatArray) -> FloatArray:
            dd = states[:, sl] - c
            return np.maximum(np.sqrt((dd * dd).sum(axis=1)) - r, 0.0)

        return ball
    if goal.radius is None and not goal.angle_dims:
        tol = np.asarray(goal.box_tolerance)
        dims = np.flatnonzero(np.isfinite(tol))
        c = np.asarray(goal.center)[dims]
        t = tol[dims]

        def box(states: FloatArray) -> FloatArray:
            e = np.abs(states[:, dims] - c)
            e -= t
            np.maximum(e, 0.0, out=e)
            e *= e
            return np.sqrt(e.sum(axis=1))

        return box
    return lambda states: goal.distance(states, position_dims)


def scalar_goal_distance_fn(goal: GoalRegion, position_dims: tuple[int, ...]) -> ScalarFn | None:
    """The scalar twin of :func:`goal_distance_fn` for one state (a list of floats), or ``None``.

    Offered for ball goals on at most two position dimensions and box goals with at most two
    finite tolerances (sums of at most two squares: bit-identical to the vectorised form).
    """
    sqrt = math.sqrt
    if goal.box_tolerance is None and goal.radius is not None:
        r = float(goal.radius)
        if len(position_dims) == 1:
            (i,) = position_dims
            ci = float(goal.center[i])

            def ball1(s: list) -> float:
                d = s[i] - ci
                g = sqrt(d * d) - r
                return 0.0 if g < 0.0 else g  # like np.maximum(g, 0): NaN stays NaN

            return ball1
        if len(position_dims) == 2:
            i, j = position_dims
            ci, cj = float(goal.center[i]), float(goal.center[j])

            def ball2(s: list) -> float:
                di = s[i] - ci
                dj = s[j] - cj
                g = sqrt(di * di + dj * dj) - r
                return 0.0 if g < 0.0 else g

            return ball2
        return None
    if goal.radius is None and not goal.angle_dims:
        tol = goal.box_tolerance
        dims = [k for k, t in enumerate(tol) if math.isfinite(t)]
        if len(dims) == 2:
            i, j = dims
            ci, cj = float(goal.center[i]), float(goal.center[j])
            ti, tj = float(tol[i]), float(tol[j])

            def box2(s: list) -> float:
                ei = abs(s[i] - ci) - ti
                ej = abs(s[j] - cj) - tj
                ei = 0.0 if ei < 0.0 else ei
                ej = 0.0 if ej < 0.0 else ej
                return sqrt(ei * ei + ej * ej)

            return box2
        if len(dims) == 1:
            (i,) = dims
            ci, ti = float(goal.center[i]), float(tol[i])

            def box1(s: list) -> float:
                ei = abs(s[i] - ci) - ti
                ei = 0.0 if ei < 0.0 else ei
                return sqrt(ei * ei)

            return box1
    return None
