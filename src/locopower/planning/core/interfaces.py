"""The contracts between system models, problems and the SBMPO planner.

Arrays: a state is ``(n,)``, a control ``(m,)``; a propagated edge is ``(k + 1, n)`` states
from the parent state (row 0) to the child state (row ``k``), sampled finely enough that checking
each row for validity cannot tunnel through the thinnest obstacle of the world.

Optional capabilities are declared, not discovered: models derive from
:class:`SystemModelBase`, worlds from :class:`WorldBase` and objectives from
:class:`ObjectiveBase`, which define every optional capability with its default (``None``: not
provided; ``always_valid = False``; ``angle_dims = ()``). A class overrides the ones it
provides and the planner reads them as plain attributes. Each optional method is a pure
speed-up or extra information: it must give exactly what the plain call would, so the search
is unchanged.

Model (:class:`SystemModelBase`):

- ``propagate_batch(state (n,), controls (b, m), durations (b,)) -> (b, k+1, n)``; edges of
  one batch share ``k`` (default: one ``propagate`` per control, padded, see
  :func:`batch_propagator`).
- ``path_edges(states (E, n), controls (b, m), durations (b,), which (E,)) -> E arrays``:
  edge ``e`` is ``propagate_batch(states[e], controls, durations)[which[e]]``, bit for bit,
  for all of a result's edges at once (a result's dense path).
- ``edge_states_valid(state, controls, durations) -> (b (k+1),)``: the model's
  ``states_valid`` of the flattened rows of ``propagate_batch`` (e.g. cached).
- ``reach_m(state, controls, durations) -> float``: an upper bound [m] on the distance between
  ``state``'s position and any state of ``propagate_batch(state, ...)``.
- ``edge_lengths_m(edges, controls, durations) -> (b,)``: exact edge lengths [m].
- ``control_limits() -> (low (m,), high (m,))``: the published validity box of the controls
  (trajectory refinement stays inside it; without it, inside the sampled controls' range).
- ``why_invalid(state (n,)) -> str``: why ``states_valid`` refuses ``state``, in words ('' when
  it accepts it); scenario loading names it in the error for an invalid start.
- ``always_valid``: ``True`` when ``states_valid`` accepts every state (the search skips it).
- ``node_spacing_m``: the most travel [m] between consecutive checked states of an edge
  (lower bounds around obstacles shrink the body by half of it).
- ``angle_dims``: state dimensions that are angles [rad] (goal boxes wrap them).

World (:class:`WorldBase`):

- ``local_check(position, reach_m) -> None | fn``: ``None`` when every position within
  ``reach_m`` is free, else ``fn(positions (k, d)) -> (k,)`` equal to ``positions_free`` for
  such positions (testing only nearby obstacles).
- ``clearance_m(position) -> float``: a distance within which every position is free (used
  when ``local_check`` is not provided).
- ``bounds_m``: ``(x_min, x_max, y_min, y_max)`` [m] or ``None`` (unbounded).
- ``plot(ax=None)``: draw the world (results draw their path over it).

Objective (:class:`ObjectiveBase`):

- ``edge_costs / tie_break_costs(edges (b, k+1, n), controls (b, m), durations (b,)) -> (b,)``
  and ``heuristics(states (b, n), goal) -> (b,)``: all three or none (default: loops over
  the scalar methods).
- ``goal_distance_scale(goal, position_dims) -> float | None``: the heuristic is that
  multiple of the ball-goal distance ``max(|p - c| - radius, 0)``.
- ``scalar_heuristic_fn(goal) -> fn | None``: ``fn(state as list of floats) -> float``
  returning bit-identical values to ``heuristics`` (see
  :mod:`locopower.planning.core.goal_distance`).
- ``tie_break_name``: label of the tie-break cost for reports.
- ``value_key() -> hashable | None``: a value that determines everything the objective
  computes (two objectives with equal keys give equal costs and heuristics), so that what is
  built from it can be shared between equal objectives of different problems (the compiled
  backend's cost tables); ``None``: not shared.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from locopower.errors import ConfigError

FloatArray = NDArray[np.float64]


@runtime_checkable
class SystemModel(Protocol):
    """Discrete-time model ``x_{k+1} = F(x_k, u_k, T)`` with state limits.

    Attributes
    ----------
    state_names, control_names
        Names with units, e.g. ``("x_m", "y_m", "yaw_rad")``.
    position_dims
        Indices of the workspace position inside the state (used by worlds and goal distance).
    """

    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    position_dims: tuple[int, ...]

    def propagate(self, state: FloatArray, control: FloatArray, duration_s: float) -> FloatArray:
        """Integrate from ``state`` (n,) under ``control`` (m,) for ``duration_s``; ``(k+1, n)``."""
        ...

    def states_valid(self, states: FloatArray) -> NDArray[np.bool_]:
        """Model-side validity of each row of ``states`` (k, n) (e.g. speed, steering limits)."""
        ...


@runtime_checkable
class World(Protocol):
    """The workspace: obstacles and bounds for a robot body of a given radius."""

    def positions_free(self, positions: FloatArray) -> NDArray[np.bool_]:
        """Whether the body centred at each row of ``positions`` (k, 2) is collision-free."""
        ...


@runtime_checkable
class Objective(Protocol):
    """Edge cost ``c >= 0`` with an admissible heuristic.

    ``edge_cost`` returns the primary cost of one edge. ``tie_break_cost`` returns a secondary
    cost used only to order paths of equal primary cost (lexicographic), e.g. duration so that a
    minimum-distance plan is the fastest of the shortest. ``heuristic`` must never over-estimate
    the primary cost to go (goal radius already subtracted).
    """

    name: str

    def edge_cost(self, states: FloatArray, control: FloatArray, duration_s: float) -> float: ...

    def tie_break_cost(
        self, states: FloatArray, control: FloatArray, duration_s: float
    ) -> float: ...

    def heuristic(self, state: FloatArray, goal: GoalRegion) -> float: ...


class SystemModelBase:
    """Base of every system model: its optional capabilities, declared with their defaults.

    A model derives from this class, implements :class:`SystemModel` (``propagate``,
    ``states_valid``, names, ``position_dims``) and overrides the capabilities it provides
    (see the module docstring). ``None`` means "not provided".
    """

    angle_dims: tuple[int, ...] = ()
    always_valid: bool = False
    propagate_batch = None
    path_edges = None
    edge_states_valid = None
    reach_m = None
    edge_lengths_m = None
    control_limits = None
    why_invalid = None
    node_spacing_m: float | None = None


class WorldBase:
    """Base of every world: its optional capabilities, declared with their defaults.

    A world derives from this class, implements :class:`World` (``positions_free``) and
    overrides the capabilities it provides (see the module docstring). ``None``: not provided.
    """

    bounds_m: tuple[float, float, float, float] | None = None
    local_check = None
    clearance_m = None
    plot = None


class ObjectiveBase:
    """Base of every objective: its optional capabilities, declared with their defaults.

    An objective derives from this class, implements :class:`Objective` (``name``,
    ``edge_cost``, ``tie_break_cost``, ``heuristic``) and overrides the capabilities it provides
    (see the module docstring). ``None``: not provided.
    """

    name: str = ""
    tie_break_name: str = ""
    edge_costs = None
    tie_break_costs = None
    heuristics = None
    goal_distance_scale = None
    scalar_heuristic_fn = None
    value_key = None


def undeclared(model, world, objective) -> str:
    """Which of ``model``, ``world``, ``objective`` does not derive from its declaring base
    class, as an error message with the fix ('' when all do)."""
    for what, obj, base in (
        ("model", model, SystemModelBase),
        ("world", world, WorldBase),
        ("objective", objective, ObjectiveBase),
    ):
        if not isinstance(obj, base):
            return (
                f"the {what} {type(obj).__name__} does not derive from "
                f"locopower.planning.core.interfaces.{base.__name__}, which declares the "
                f"optional capabilities the planner reads; add {base.__name__} to its bases "
                "(it changes nothing else)."
            )
    return ""


@runtime_checkable
class ControlSampler(Protocol):
    """The branch-out set ``U_s`` at a state: controls ``(b, m)`` and their durations ``(b,)`` [s].

    Durations are per control so that slow, economical controls still leave their grid cell.
    """

    def samples(self, state: FloatArray) -> tuple[FloatArray, FloatArray]: ...


@dataclass(frozen=True)
class GoalRegion:
    """Goal set: Euclidean ball on ``position_dims`` and/or a box on any state dimensions.

    Parameters
    ----------
    center
        Goal state values, one per state dimension (unused dimensions may be 0).
    radius
        Radius [m] of the ball around ``center`` on the model's position dimensions, or ``None``.
    box_tolerance
        Per-dimension half-widths (``inf`` = unconstrained), or ``None``.
    angle_dims
        State dimensions that are angles [rad]: their box difference is wrapped to [-pi, pi).

    The region is the intersection of the ball and the box (when both are given).
    """

    center: tuple[float, ...]
    radius: float | None = None
    box_tolerance: tuple[float, ...] | None = None
    angle_dims: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if self.radius is None and self.box_tolerance is None:
            raise ConfigError("GoalRegion needs a radius, a box_tolerance, or both.")
        if self.radius is not None and not (self.radius >= 0):
            raise ConfigError(f"goal radius={self.radius!r} must be >= 0 m.")
        if self.box_tolerance is not None:
            if len(self.box_tolerance) != len(self.center):
                raise ConfigError(
                    f"box_tolerance has {len(self.box_tolerance)} entries; the goal state has "
                    f"{len(self.center)}."
                )
            if any(not (t >= 0) for t in self.box_tolerance):
                raise ConfigError(f"box_tolerance={self.box_tolerance} must be >= 0.")
        if any(not (0 <= d < len(self.center)) for d in self.angle_dims):
            raise ConfigError(
                f"angle_dims={self.angle_dims} must index the goal state "
                f"(0..{len(self.center) - 1})."
            )
        object.__setattr__(self, "center", tuple(float(c) for c in self.center))

    def _excess(self, states: FloatArray, position_dims: tuple[int, ...]) -> FloatArray:
        """Per row of ``states`` (k, n): ball excess [m] and box excess, shape (k, 2)."""
        states = np.atleast_2d(np.asarray(states, dtype=float))
        c = np.asarray(self.center)
        out = np.zeros((states.shape[0], 2))
        if self.radius is not None:
            d = states[:, position_dims] - c[list(position_dims)]
            out[:, 0] = np.maximum(np.sqrt(np.einsum("ij,ij->i", d, d)) - self.radius, 0.0)
        if self.box_tolerance is not None:
            diff = states - c
            for a in self.angle_dims:
                diff[:, a] = (diff[:, a] + np.pi) % (2.0 * np.pi) - np.pi
            tol = np.asarray(self.box_tolerance)
            finite = np.isfinite(tol)
            e = np.maximum(np.abs(diff[:, finite]) - tol[finite], 0.0)
            out[:, 1] = np.sqrt(np.einsum("ij,ij->i", e, e))
        return out

    def contains(self, states: FloatArray, position_dims: tuple[int, ...]) -> NDArray[np.bool_]:
        """Whether each row of ``states`` (k, n) lies in the goal region; shape (k,)."""
        e = self._excess(states, position_dims)
        return (e[:, 0] <= 0.0) & (e[:, 1] <= 0.0)

    def distance(self, states: FloatArray, position_dims: tuple[int, ...]) -> FloatArray:
        """How far each row of ``states`` (k, n) is from the region (0 inside); shape (k,).

        The Euclidean norm of the ball excess [m] and the box excess (in state units); used to
        pick the vertex closest to the goal for partial results, not as a heuristic.
        """
        e = self._excess(states, position_dims)
        return np.hypot(e[:, 0], e[:, 1])


def batch_propagator(model):
    """``f(state, controls, durations) -> (m, k, n)`` edges of ``model`` for m controls.

    The model's own ``propagate_batch`` where it has one; otherwise one ``propagate`` call per
    control, the shorter edges padded by repeating their final state.
    """
    if model.propagate_batch is not None:
        return model.propagate_batch

    def fallback(state, controls, durations):
        edges = [
            np.asarray(model.propagate(state, u, d), float)
            for u, d in zip(controls, durations, strict=True)
        ]
        k = max(e.shape[0] for e in edges)
        out = np.empty((len(edges), k, state.shape[0]))
        for i, e in enumerate(edges):
            out[i, : e.shape[0]] = e
            out[i, e.shape[0] :] = e[-1]  # pad by repeating the final state
        return out

    return fallback
