"""Generic objectives with admissible heuristics: distance and time (the double integrator's
exact time bound: :mod:`.double_integrator_time`).

Every objective has a *primary* edge cost (minimised) and a *tie-break* cost that only orders
paths of equal primary cost (compared lexicographically, see
:mod:`locopower.planning.backends.python`).
Tie-break rules are named (``tie_break_name``) so that reports can state them.

Optional planner hook: ``goal_distance_scale(goal, position_dims) -> float | None``. When it
returns a number ``s``, the heuristic equals ``s`` times the goal-ball distance
``max(|p - c| - radius, 0)`` and the planner reuses the distance it computes anyway (an
energy objective with ``h = e_min_j_per_m * distance`` can offer ``e_min_j_per_m``).

Edge functions have the signature ``fn(edges (b, k+1, n), controls (b, m), durations (b,)) ->
(b,)``; the scalar :class:`~locopower.planning.core.interfaces.Objective` methods wrap them.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import FloatArray, GoalRegion, ObjectiveBase

EdgeFn = Callable[[FloatArray, FloatArray, FloatArray], FloatArray]


def polyline_length_fn(position_dims: tuple[int, ...]) -> EdgeFn:
    """Edge cost: length [m] of the polyline through the edge's states on ``position_dims``."""
    dims = list(position_dims)
    sl = slice(dims[0], dims[-1] + 1) if dims == list(range(dims[0], dims[-1] + 1)) else dims

    def length(edges: FloatArray, controls: FloatArray, durations_s: FloatArray) -> FloatArray:
        d = edges[:, 1:, sl] - edges[:, :-1, sl]  # np.diff along the edge, without copies
        d *= d
        return np.sqrt(d.sum(axis=2)).sum(axis=1)

    return length


def duration_fn(edges: FloatArray, controls: FloatArray, durations_s: FloatArray) -> FloatArray:
    """Edge cost: the edge's duration [s] (the durations array itself; do not modify it)."""
    return np.asarray(durations_s, dtype=float)


def zero_fn(edges: FloatArray, controls: FloatArray, durations_s: FloatArray) -> FloatArray:
    """Edge cost 0 (no tie-break)."""
    return np.zeros(len(durations_s))


def position_gap_m(states: FloatArray, goal: GoalRegion, position_dims: tuple[int, ...]):
    """Lower bound [m] on the straight-line distance from each state ``(b, n)`` to the goal.

    The larger of the gap to the goal ball (distance minus radius) and the Euclidean distance to
    the goal box restricted to ``position_dims``; 0 inside. Shape ``(b,)``.
    """
    states = np.atleast_2d(states)
    dims = list(position_dims)
    c = np.asarray(goal.center)[dims]
    d = states[:, dims] - c
    gap = np.zeros(states.shape[0])
    if goal.radius is not None:
        gap = np.maximum(np.sqrt((d * d).sum(axis=1)) - goal.radius, 0.0)
    if goal.box_tolerance is not None:
        tol = np.asarray(goal.box_tolerance)[dims]
        e = np.maximum(np.abs(d) - tol, 0.0)  # inf tolerance -> 0
        gap = np.maximum(gap, np.sqrt((e * e).sum(axis=1)))
    return gap


def _gap_fn(owner, goal: GoalRegion, position_dims: tuple[int, ...]):
    """``position_gap_m`` specialised (and cached on ``owner``) for one goal; fast for balls."""
    cached = owner.__dict__.get("_gap_cache")
    if cached is not None and cached[0] is goal:
        return cached[1]
    dims = list(position_dims)
    if goal.box_tolerance is None and goal.radius is not None:
        contiguous = dims == list(range(dims[0], dims[-1] + 1))
        sl = slice(dims[0], dims[-1] + 1) if contiguous else dims
        c = np.asarray(goal.center)[dims]
        r = float(goal.radius)

        def fn(states):
            d = states[:, sl] - c
            d *= d
            return np.maximum(np.sqrt(d.sum(axis=1)) - r, 0.0)

    else:

        def fn(states):
            return position_gap_m(states, goal, position_dims)

    owner.__dict__["_gap_cache"] = (goal, fn)
    return fn


def _tie_break(spec: str | EdgeFn, position_dims: tuple[int, ...]) -> tuple[str, EdgeFn]:
    if callable(spec):
        return getattr(spec, "__name__", "custom"), spec
    table = {
        "time": duration_fn,
        "distance": polyline_length_fn(position_dims),
        "none": zero_fn,
    }
    if spec not in table:
        raise ConfigError(
            f"tie_break={spec!r} is not one of {sorted(table)}; or pass a callable "
            "fn(edges, controls, durations) -> (b,)."
        )
    return spec, table[spec]


def fn_value(fn):
    """An edge function as a value: a method bound to an object that has a value (a model, a
    frozen dataclass) as that object's type and value with the function, since two bound
    methods compare their objects by identity; any other function as itself (identity)."""
    owner = getattr(fn, "__self__", None)
    func = getattr(fn, "__func__", None)
    if owner is None or func is None or type(owner).__hash__ is None:
        return fn
    return (type(owner), owner, func)


class BatchedObjective(ObjectiveBase):
    """Base class: scalar Objective methods implemented through the batched ones."""

    name: str = "objective"
    tie_break_name: str = "none"

    def edge_costs(self, edges, controls, durations_s) -> FloatArray:  # pragma: no cover
        raise NotImplementedError

    def tie_break_costs(self, edges, controls, durations_s) -> FloatArray:
        return zero_fn(edges, controls, durations_s)

    def heuristics(self, states: FloatArray, goal: GoalRegion) -> FloatArray:  # pragma: no cover
        raise NotImplementedError

    def edge_cost(self, states: FloatArray, control: FloatArray, duration_s: float) -> float:
        """Primary cost of one edge ``states (k+1, n)``."""
        return float(
            self.edge_costs(
                np.asarray(states)[None], np.atleast_2d(control), np.asarray([duration_s])
            )[0]
        )

    def tie_break_cost(self, states: FloatArray, control: FloatArray, duration_s: float) -> float:
        """Tie-break cost of one edge ``states (k+1, n)``."""
        return float(
            self.tie_break_costs(
                np.asarray(states)[None], np.atleast_2d(control), np.asarray([duration_s])
            )[0]
        )

    def heuristic(self, state: FloatArray, goal: GoalRegion) -> float:
        """Admissible cost-to-go of one state ``(n,)``."""
        return float(self.heuristics(np.asarray(state, dtype=float)[None], goal)[0])


def tabulable_edge_fns(model) -> tuple:
    """Edge-cost functions whose value depends on the control, the duration and the edge's
    initial speed only (never the pose): durations, zero, and the model's exact
    ``edge_lengths_m`` where the model has one (the compiled backend tabulates these)."""
    length = model.edge_lengths_m
    return (duration_fn, zero_fn) + ((length,) if length is not None else ())


#: The methods whose override by a subclass voids the compiled-backend declarations.
_COST_METHODS = ("edge_costs", "tie_break_costs", "heuristics")


def _scaled_gap(obj, goal: GoalRegion, position_dims: tuple[int, ...], ball: bool):
    """``CompiledHeuristic("scaled-gap", (s,))`` from the objective's ``goal_distance_scale``,
    or why not."""
    from locopower.planning.core.kernel_spec import CompiledHeuristic

    scale = obj.goal_distance_scale(goal, position_dims) if ball else None
    if scale is None:
        return "the objective offers no goal-distance scale for this goal"
    return CompiledHeuristic("scaled-gap", (float(scale),))


class DistanceObjective(BatchedObjective):
    """Minimise distance travelled [m]; heuristic: straight-line gap to the goal region.

    Parameters
    ----------
    position_dims
        State dimensions of the workspace position.
    length_fn
        Edge length ``fn(edges, controls, durations) -> (b,)`` [m]. Default: the polyline through
        the edge's states (a slight under-estimate on arcs); pass an exact one where the model
        has it (e.g. ``Unicycle.edge_lengths_m``: ``|v| T``). Either way the straight-line
        heuristic is admissible, since no path is shorter than the straight segment.
    tie_break
        ``"time"`` (default: the fastest of the shortest paths), ``"none"``, ``"distance"`` (the
        cost's own ``length_fn``) or a callable edge function.
    """

    name = "distance"

    def __init__(
        self,
        position_dims: tuple[int, ...] = (0, 1),
        length_fn: EdgeFn | None = None,
        tie_break: str | EdgeFn = "time",
    ) -> None:
        self.position_dims = tuple(position_dims)
        self._length = length_fn or polyline_length_fn(self.position_dims)
        self.tie_break_name, self._tie = _tie_break(tie_break, self.position_dims)
        if tie_break == "distance":  # the same length as the cost
            self._tie = self._length

    def edge_costs(self, edges, controls, durations_s) -> FloatArray:
        """Edge lengths ``(b,)`` [m]."""
        return self._length(edges, controls, durations_s)

    def value_key(self):
        """Declared capability (:class:`~locopower.planning.core.interfaces.ObjectiveBase`):
        this class's value is its position dimensions and its two edge functions
        (:func:`fn_value`); a subclass may hold more, so it is not keyed."""
        if type(self) is not DistanceObjective:
            return None
        return (DistanceObjective, self.position_dims, fn_value(self._length),
                fn_value(self._tie), self.tie_break_name)  # fmt: skip

    def tie_break_costs(self, edges, controls, durations_s) -> FloatArray:
        """Tie-break costs ``(b,)``."""
        return self._tie(edges, controls, durations_s)

    def goal_distance_scale(self, goal: GoalRegion, position_dims: tuple[int, ...]):
        """The heuristic is ``1.0 x`` the planner's goal distance for ball goals (or ``None``)."""
        ball = goal.box_tolerance is None and goal.radius is not None
        return 1.0 if ball and tuple(position_dims) == self.position_dims else None

    def heuristics(self, states: FloatArray, goal: GoalRegion) -> FloatArray:
        """Straight-line gap [m] to the goal region ``(b,)``."""
        return _gap_fn(self, goal, self.position_dims)(np.atleast_2d(states))

    def compiled_costs_why(self, model) -> str:
        """Compiled-backend declaration (:mod:`~locopower.planning.core.kernel_spec`): why the
        costs cannot be tabulated per control ('' when they can)."""
        from locopower.planning.core.kernel_spec import overridden

        over = overridden(self, DistanceObjective, _COST_METHODS)
        if over:
            return f"{type(self).__name__} overrides {over}"
        fns = tabulable_edge_fns(model)
        if self._length not in fns:
            return "DistanceObjective length_fn is not the model's exact edge_lengths_m"
        if self._tie not in fns:
            return f"tie-break {self.tie_break_name!r} depends on edge states (not compiled)"
        return ""

    def compiled_heuristic(self, goal: GoalRegion, position_dims: tuple[int, ...], ball: bool):
        """Compiled-backend declaration: the straight-line gap (scale 1) for ball goals."""
        return _scaled_gap(self, goal, position_dims, ball)


class TimeObjective(BatchedObjective):
    """Minimise travel time [s]; heuristic: straight-line gap / ``max_speed_mps``.

    With ``speed_dim`` and ``max_accel_mps2`` (models whose speed is a state, e.g. a car) the
    heuristic is the shortest time to cover the gap starting at the current speed ``|v|`` and
    accelerating at most ``max_accel_mps2`` up to ``max_speed_mps``, still a lower bound for
    any path (no path is shorter than the gap and no speed profile is faster).

    Parameters
    ----------
    max_speed_mps
        Upper bound of the speed over the whole admissible control set (not only the sampled
        controls), or the heuristic over-estimates.
    position_dims
        State dimensions of the workspace position.
    tie_break
        ``"distance"`` (default: the shortest of the fastest), ``"none"``, ``"time"`` or a callable.
    speed_dim, max_accel_mps2
        Optional: state index of the speed and the largest admissible acceleration [m/s^2].
    length_fn
        Edge length ``fn(edges, controls, durations) -> (b,)`` [m] used by the ``"distance"``
        tie-break (default: the polyline through the edge's states); pass an exact one where
        the model has it (e.g. ``AckermannCar.edge_lengths_m``).
    """

    name = "time"

    def __init__(
        self,
        max_speed_mps: float,
        position_dims: tuple[int, ...] = (0, 1),
        tie_break: str | EdgeFn = "distance",
        *,
        speed_dim: int | None = None,
        max_accel_mps2: float | None = None,
        length_fn: EdgeFn | None = None,
    ) -> None:
        if not (max_speed_mps > 0 and math.isfinite(max_speed_mps)):
            raise ConfigError(f"max_speed_mps={max_speed_mps!r} must be > 0 (the fastest speed).")
        if (speed_dim is None) != (max_accel_mps2 is None):
            raise ConfigError("give both speed_dim and max_accel_mps2, or neither.")
        if max_accel_mps2 is not None and not (max_accel_mps2 > 0):
            raise ConfigError(f"max_accel_mps2={max_accel_mps2!r} must be > 0.")
        self.max_speed_mps = float(max_speed_mps)
        self.position_dims = tuple(position_dims)
        self.speed_dim = speed_dim
        self.max_accel_mps2 = None if max_accel_mps2 is None else float(max_accel_mps2)
        self.tie_break_name, self._tie = _tie_break(tie_break, self.position_dims)
        if tie_break == "distance" and length_fn is not None:
            self._tie = length_fn

    def edge_costs(self, edges, controls, durations_s) -> FloatArray:
        """Edge durations ``(b,)`` [s]."""
        return duration_fn(edges, controls, durations_s)

    def value_key(self):
        """Declared capability (see :meth:`DistanceObjective.value_key`): the top speed, the
        position and speed dimensions, the acceleration bound and the tie-break function."""
        if type(self) is not TimeObjective:
            return None
        return (TimeObjective, self.max_speed_mps, self.position_dims, self.speed_dim,
                self.max_accel_mps2, fn_value(self._tie), self.tie_break_name)  # fmt: skip

    def tie_break_costs(self, edges, controls, durations_s) -> FloatArray:
        """Tie-break costs ``(b,)``."""
        return self._tie(edges, controls, durations_s)

    def goal_distance_scale(self, goal: GoalRegion, position_dims: tuple[int, ...]):
        """``1 / max_speed_mps`` for ball goals without the speed-aware bound, else ``None``."""
        ball = goal.box_tolerance is None and goal.radius is not None
        if ball and self.speed_dim is None and tuple(position_dims) == self.position_dims:
            return 1.0 / self.max_speed_mps
        return None

    def compiled_costs_why(self, model) -> str:
        """Compiled-backend declaration: durations, and a tie-break that depends on the control
        only ('' when so)."""
        from locopower.planning.core.kernel_spec import overridden

        over = overridden(self, TimeObjective, _COST_METHODS)
        if over:
            return f"{type(self).__name__} overrides {over}"
        if self._tie not in tabulable_edge_fns(model):
            return f"tie-break {self.tie_break_name!r} depends on edge states (not compiled)"
        return ""

    def compiled_heuristic(self, goal: GoalRegion, position_dims: tuple[int, ...], ball: bool):
        """Compiled-backend declaration: the speed-aware time bound (ball goals), else the gap
        divided by the top speed."""
        from locopower.planning.core.kernel_spec import CompiledHeuristic

        if self.speed_dim is None:
            return _scaled_gap(self, goal, position_dims, ball)
        if not ball:
            return "the speed-aware time bound is compiled for ball goals only"
        if tuple(position_dims) != self.position_dims:
            return "objective position_dims are not the model's"
        return CompiledHeuristic(
            "speed-aware-time", (self.max_speed_mps, self.max_accel_mps2), int(self.speed_dim)
        )

    def scalar_heuristic_fn(self, goal: GoalRegion):
        """Planner hook: a scalar twin of :meth:`heuristics` for one state (a list of floats),
        bit-identical to it (same operations, see :mod:`locopower.planning.core.goal_distance`);
        offered
        for the speed-aware bound to a ball goal on two position dimensions, else ``None``."""
        if self.speed_dim is None or goal.box_tolerance is not None or goal.radius is None:
            return None
        if len(self.position_dims) != 2:
            return None
        i, j = self.position_dims
        ci, cj, r = float(goal.center[i]), float(goal.center[j]), float(goal.radius)
        vmax, a, k = self.max_speed_mps, self.max_accel_mps2, self.speed_dim
        sqrt = math.sqrt
        vmax2 = vmax * vmax
        two_a = 2.0 * a

        def h(s: list) -> float:
            di = s[i] - ci
            dj = s[j] - cj
            gap = sqrt(di * di + dj * dj) - r
            gap = 0.0 if gap < 0.0 else gap
            v0 = abs(s[k])
            v0 = vmax if v0 > vmax else v0
            d_acc = (vmax2 - v0 * v0) / two_a
            if gap <= d_acc:
                return (sqrt(v0 * v0 + two_a * gap) - v0) / a
            return (vmax - v0) / a + (gap - d_acc) / vmax

        return h

    def heuristics(self, states: FloatArray, goal: GoalRegion) -> FloatArray:
        """Lower bound on the time to go ``(b,)`` [s]."""
        states = np.atleast_2d(states)
        gap = _gap_fn(self, goal, self.position_dims)(states)
        vmax = self.max_speed_mps
        if self.speed_dim is None:
            return gap / vmax
        a = self.max_accel_mps2
        v0 = np.minimum(np.abs(states[:, self.speed_dim]), vmax)
        d_acc = (vmax * vmax - v0 * v0) / (2.0 * a)  # distance to reach top speed
        t_short = (np.sqrt(v0 * v0 + 2.0 * a * gap) - v0) / a
        t_long = (vmax - v0) / a + (gap - d_acc) / vmax
        return np.where(gap <= d_acc, t_short, t_long)
