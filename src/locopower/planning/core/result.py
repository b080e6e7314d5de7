"""Planner status and result object (path, costs, search statistics, table and plot)."""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from locopower.planning.core.interfaces import FloatArray


class PlannerStatus(enum.StrEnum):
    """Why a search ended (OMPL style: a status, never an exception, for "no path")."""

    FOUND = "found"
    ITERATION_LIMIT = "iteration_limit"  # max_expansions reached
    GENERATION_LIMIT = "generation_limit"  # queue emptied while max_generations pruned vertices
    TIME_LIMIT = "time_limit"
    NO_PATH = "no_path"  # queue emptied: no path on this control lattice and grid
    INVALID_START = "invalid_start"
    INVALID_GOAL = "invalid_goal"
    INVALID_PARAMETERS = "invalid_parameters"


@dataclass(frozen=True, eq=False)
class SearchOutcome:
    """What a backend's search returns (the search's own part of a :class:`PlanResult`).

    :func:`locopower.planning.planner.plan` wraps it in the :class:`PlanResult` with what
    every result shares (state, control and objective names, the backend note), in one place
    for both backends. Fields as in :class:`PlanResult`; ``plan_time_s`` is measured by the
    backend (the compiled one excludes its one-time kernel load, stated in ``load_note``).
    """

    status: PlannerStatus
    states: FloatArray
    controls: FloatArray
    durations_s: FloatArray
    edge_costs: FloatArray
    cost: float
    tie_break_cost: float
    expansions: int
    vertices: int
    generations: int
    plan_time_s: float
    goal_reached: bool
    goal_distance: float
    message: str
    edges: tuple[FloatArray, ...] | Callable[[], tuple[FloatArray, ...]] = field(
        default=(), repr=False
    )
    backend: str = "python"
    load_note: str = ""
    kernel: str = ""

    def dense_edges(self) -> tuple[FloatArray, ...]:
        """``edges``; a backend may hand a function building them instead (the compiled one:
        the dense path is not part of the search), called here on first use and kept."""
        e = self.edges
        if callable(e):
            e = tuple(e())
            object.__setattr__(self, "edges", e)  # (built once; the outcome is otherwise fixed)
        return e

    def __getstate__(self) -> dict[str, Any]:
        """Pickled with its edges built (a function of the backend's is not pickled)."""
        self.dense_edges()
        return dict(self.__dict__)


class _FromOutcome:
    """A :class:`PlanResult` attribute read from its :class:`SearchOutcome` (not copied)."""

    def __set_name__(self, owner, name: str) -> None:
        self.name = name

    def __get__(self, obj, objtype=None):
        return self if obj is None else getattr(obj.outcome, self.name)


class _EdgesFromOutcome:
    """:attr:`PlanResult.edges`: the outcome's edges, built on first use
    (:meth:`SearchOutcome.dense_edges`)."""

    def __get__(self, obj, objtype=None):
        return self if obj is None else obj.outcome.dense_edges()


@dataclass(frozen=True, eq=False)
class PlanResult:
    """A plan (or the best partial plan) and how the search went.

    Attributes
    ----------
    status
        Why the search ended. ``FOUND``: the path ends in the goal region. Otherwise the path
        leads to the generated vertex closest to the goal (empty for invalid inputs).
    states
        ``(N + 1, n)`` vertex states, the start first; each is the real propagated state.
    controls
        ``(N, m)`` control applied on each edge.
    durations_s
        ``(N,)`` edge durations [s].
    edge_costs
        ``(N,)`` primary cost of each edge.
    cost
        Total primary cost (objective units).
    tie_break_cost
        Total tie-break cost (objective's ``tie_break_name`` units).
    expansions, vertices, generations
        Vertices expanded, vertices created (grid cells visited), deepest generation created.
    plan_time_s
        Wall time of the search [s].
    goal_reached
        Whether the last state lies in the goal region (may be true on a limit).
    goal_distance
        Distance of the last state from the goal region (0 inside).
    message
        Human-readable explanation (what limit, what was invalid).
    edges
        Dense states ``(k_i + 1, n)`` of each edge, as checked for validity (for plots); built
        on first use (not part of ``plan_time_s``: the search does not need them).
    backend
        Search implementation that produced the result: ``"python"`` or ``"compiled"``.
    backend_note
        Why the ``"auto"`` backend fell back to Python, or (compiled) that this first plan of
        the process loaded the kernel and how long that took (empty otherwise).
    kernel
        Which compiled kernel ran: ``"aot"`` (built ahead of time, a C extension),
        ``"jit"`` (numba's, loaded at run time); ``""`` for the Python backend.
    outcome
        The search's :class:`SearchOutcome`: the attributes above but the names and the
        backend note are read from it (the result wraps it, it does not copy it).
    """

    outcome: SearchOutcome
    state_names: tuple[str, ...] = ()
    control_names: tuple[str, ...] = ()
    objective_name: str = ""
    tie_break_name: str = ""
    backend_note: str = ""

    status = _FromOutcome()
    states = _FromOutcome()
    controls = _FromOutcome()
    durations_s = _FromOutcome()
    edge_costs = _FromOutcome()
    cost = _FromOutcome()
    tie_break_cost = _FromOutcome()
    expansions = _FromOutcome()
    vertices = _FromOutcome()
    generations = _FromOutcome()
    plan_time_s = _FromOutcome()
    goal_reached = _FromOutcome()
    goal_distance = _FromOutcome()
    message = _FromOutcome()
    edges = _EdgesFromOutcome()
    backend = _FromOutcome()
    kernel = _FromOutcome()

    @classmethod
    def of(cls, outcome: SearchOutcome, model, objective_name: str, tie_break_name: str,
           backend_note: str = "") -> PlanResult:  # fmt: skip
        """The result of a search's ``outcome`` on ``model`` (its state and control names)."""
        return cls(
            outcome,
            state_names=tuple(model.state_names),
            control_names=tuple(model.control_names),
            objective_name=objective_name,
            tie_break_name=tie_break_name,
            backend_note=backend_note,
        )

    def with_outcome(self, **changes: Any) -> PlanResult:
        """This result with ``changes`` to its outcome's fields (e.g. ``expansions=...``)."""
        return dataclasses.replace(self, outcome=dataclasses.replace(self.outcome, **changes))

    @property
    def found(self) -> bool:
        """``status is FOUND``."""
        return self.status is PlannerStatus.FOUND

    @property
    def times_s(self) -> FloatArray:
        """``(N + 1,)`` time [s] at each vertex, 0 at the start."""
        return np.concatenate([[0.0], np.cumsum(self.durations_s)])

    @property
    def n_edges(self) -> int:
        """Number of edges ``N`` of the path."""
        return int(self.controls.shape[0])

    @classmethod
    def failed(
        cls,
        status: PlannerStatus,
        message: str,
        n: int,
        m: int,
        *,
        start: FloatArray | None = None,
        plan_time_s: float = 0.0,
        state_names: tuple[str, ...] = (),
        control_names: tuple[str, ...] = (),
    ) -> PlanResult:
        """A result without a search (invalid inputs): empty path (or the start alone)."""
        states = np.empty((0, n)) if start is None else np.asarray(start, float).reshape(1, n)
        outcome = SearchOutcome(
            status=status,
            states=states,
            controls=np.empty((0, m)),
            durations_s=np.empty(0),
            edge_costs=np.empty(0),
            cost=math.inf,
            tie_break_cost=math.inf,
            expansions=0,
            vertices=0,
            generations=0,
            plan_time_s=plan_time_s,
            goal_reached=False,
            goal_distance=math.inf,
            message=message,
        )
        return cls(outcome, state_names=state_names, control_names=control_names)

    def to_dataframe(self):
        """One row per vertex: step, time_s, states, the control *leaving* it, its edge cost.

        The last row has NaN controls (no edge leaves the final vertex).
        """
        import pandas as pd

        n_rows = self.states.shape[0]
        snames = self.state_names or tuple(f"x{i}" for i in range(self.states.shape[1]))
        cnames = self.control_names or tuple(f"u{i}" for i in range(self.controls.shape[1]))
        data: dict[str, Any] = {"step": np.arange(n_rows)}
        data["time_s"] = self.times_s if n_rows else np.empty(0)
        for i, name in enumerate(snames):
            data[name] = self.states[:, i]
        pad = max(n_rows - self.n_edges, 0)
        for i, name in enumerate(cnames):
            data[name] = np.concatenate([self.controls[:, i], np.full(pad, np.nan)])[:n_rows]
        data["duration_s"] = np.concatenate([self.durations_s, np.full(pad, np.nan)])[:n_rows]
        data["edge_cost"] = np.concatenate([self.edge_costs, np.full(pad, np.nan)])[:n_rows]
        data["cost_to_here"] = np.concatenate([[0.0], np.cumsum(self.edge_costs)])[:n_rows]
        return pd.DataFrame(data)

    def summary(self) -> dict[str, Any]:
        """Scalars for reports and ``--json`` output."""
        return {
            "status": self.status.value,
            "goal_reached": self.goal_reached,
            "cost": self.cost,
            "objective": self.objective_name,
            "tie_break_cost": self.tie_break_cost,
            "tie_break": self.tie_break_name,
            "edges": self.n_edges,
            "duration_s": float(np.sum(self.durations_s)),
            "expansions": self.expansions,
            "vertices": self.vertices,
            "generations": self.generations,
            "plan_time_s": self.plan_time_s,
            "goal_distance": self.goal_distance,
            "message": self.message,
        }

    def plot(self, ax=None, *, world=None, position_dims: tuple[int, int] = (0, 1), **line_kw):
        """Plot the path in the plane (dense edges), over ``world`` if given; returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        if world is not None and world.plot is not None:
            world.plot(ax)
        i, j = position_dims
        if self.edges:
            dense = np.vstack([e if k == 0 else e[1:] for k, e in enumerate(self.edges)])
        else:
            dense = self.states
        if dense.shape[0]:
            kw = {"lw": 1.5, "label": f"{self.objective_name or 'path'} ({self.status.value})"}
            kw.update(line_kw)
            ax.plot(dense[:, i], dense[:, j], **kw)
            ax.plot(self.states[:, i], self.states[:, j], ".", ms=3, color="k")
            ax.plot(*self.states[0, [i, j]], "o", color="tab:green")
            ax.plot(*self.states[-1, [i, j]], "*", color="tab:red", ms=10)
        ax.set_aspect("equal")
        ax.set_xlabel(f"{(self.state_names or ('x',) * 2)[i]}")
        ax.set_ylabel(f"{(self.state_names or ('x', 'y'))[j]}")
        return ax
