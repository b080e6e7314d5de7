"""A planning problem: model, start, goal region, world, objective and control samples."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.goal_distance import scalar_goal_distance_fn
from locopower.planning.core.interfaces import (
    ControlSampler,
    FloatArray,
    GoalRegion,
    Objective,
    SystemModel,
    World,
    undeclared,
)
from locopower.planning.core.result import PlannerStatus
from locopower.planning.core.samplers import is_fixed
from locopower.planning.core.world import FreeSpace


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything but the search parameters.

    Parameters
    ----------
    model
        System model (propagation and state validity).
    start
        Start state ``(n,)``.
    goal
        Goal region.
    world
        Obstacles and bounds on the model's ``position_dims``; ``None``: free space.
    objective
        Cost with an admissible heuristic.
    sampler
        Control samples (and their durations) at each state.
    name
        Label for reports.

    Inputs are checked by :meth:`validate`, which *returns* a status instead of raising, so the
    planner can report ``invalid start`` / ``invalid goal`` / ``invalid parameters``.
    """

    model: SystemModel
    start: FloatArray
    goal: GoalRegion
    world: World | None
    objective: Objective
    sampler: ControlSampler
    name: str = ""

    def __post_init__(self) -> None:
        start = np.array(self.start, dtype=float)
        start.setflags(write=False)
        object.__setattr__(self, "start", start)
        if self.world is None:
            object.__setattr__(self, "world", FreeSpace())
        why = undeclared(self.model, self.world, self.objective)
        if why:
            raise ConfigError(f"Problem: {why}")

    @property
    def n_states(self) -> int:
        """State dimension ``n``."""
        return len(self.model.state_names)

    @property
    def n_controls(self) -> int:
        """Control dimension ``m``."""
        return len(self.model.control_names)

    def with_start(self, start: FloatArray) -> Problem:
        """The same problem from another start state (receding-horizon re-planning)."""
        return dataclasses.replace(self, start=np.asarray(start, dtype=float))

    def states_valid(self, states: FloatArray) -> np.ndarray:
        """Model validity and collision-freedom of each row of ``states`` (k, n)."""
        states = np.atleast_2d(states)
        pos = states[:, list(self.model.position_dims)]
        return np.asarray(self.model.states_valid(states), bool) & np.asarray(
            self.world.positions_free(pos), bool
        )

    def validate(self) -> tuple[PlannerStatus | None, str]:
        """``(None, "")`` when the problem is well posed, else ``(status, explanation)``.

        Checked on the first call and remembered (a problem and its parts are immutable), so
        re-planning one problem does not check it again.
        """
        verdict = self.__dict__.get("_verdict")
        if verdict is None:
            verdict = self._check()
            self.__dict__["_verdict"] = verdict
        return verdict

    def _check(self) -> tuple[PlannerStatus | None, str]:
        """:meth:`validate`, computed."""
        n, m = self.n_states, self.n_controls
        dims = tuple(self.model.position_dims)
        if not dims or any(not (0 <= d < n) for d in dims):
            return PlannerStatus.INVALID_PARAMETERS, (
                f"model position_dims={dims} must index the {n}-dimensional state."
            )
        s = self.start
        if s.shape != (n,) or not all(map(math.isfinite, s.tolist())):
            return PlannerStatus.INVALID_START, (
                f"start {s.tolist()} must be {n} finite values {self.model.state_names}."
            )
        g = self.goal
        goal_ok = len(g.center) == n and all(map(math.isfinite, g.center))
        # One collision query for the start and (when well formed) the goal's centre.
        sl = s.tolist()
        pts = [[sl[d] for d in dims]] + ([[float(g.center[d]) for d in dims]] if goal_ok else [])
        free = np.asarray(self.world.positions_free(np.array(pts)), bool)
        if not (bool(np.asarray(self.model.states_valid(s[None]), bool)[0]) and free[0]):
            return PlannerStatus.INVALID_START, (
                f"start {s.tolist()} violates the model's state limits or is in collision."
            )
        if not goal_ok:
            return PlannerStatus.INVALID_GOAL, (
                f"goal centre {g.center} must be {n} finite values {self.model.state_names}."
            )
        if not (free[1] or self._goal_reachable_in_world()):
            return PlannerStatus.INVALID_GOAL, (
                f"the goal region around {[g.center[d] for d in dims]} lies entirely in "
                "obstacles or outside the bounds; move the goal or enlarge its radius."
            )
        try:
            u, d = self.sampler.samples(s)
            u = np.asarray(u, dtype=float)
            d = np.asarray(d, dtype=float)
        except ValueError as exc:
            return PlannerStatus.INVALID_PARAMETERS, f"control sampler failed at the start: {exc}"
        if u.ndim != 2 or u.shape[1] != m or d.shape != (u.shape[0],):
            return PlannerStatus.INVALID_PARAMETERS, (
                f"sampler returned controls {u.shape} and durations {d.shape}; expected (b, {m}) "
                "and (b,)."
            )
        # (A fixed ExplicitSampler checked its arrays when it was made.)
        fixed = is_fixed(self.sampler)
        if not (fixed or (np.isfinite(u).all() and np.isfinite(d).all() and (d > 0).all())):
            return PlannerStatus.INVALID_PARAMETERS, (
                "sampler controls must be finite and durations positive and finite [s]."
            )
        h = self._start_heuristic(sl)
        if not (h >= 0 and np.isfinite(h)):
            return PlannerStatus.INVALID_PARAMETERS, (
                f"heuristic at the start is {h!r}; it must be finite and >= 0."
            )
        return None, ""

    def _start_heuristic(self, start: list[float]) -> float:
        """The heuristic at the start as the planners evaluate it: the objective's multiple of
        the ball goal's distance where it declares one (``goal_distance_scale``), else its
        scalar twin, else :meth:`heuristic`."""
        obj, g = self.objective, self.goal
        dims = tuple(self.model.position_dims)
        scale_fn = obj.goal_distance_scale
        ball = g.box_tolerance is None and g.radius is not None
        scale = scale_fn(g, dims) if scale_fn is not None and ball else None
        gd = scalar_goal_distance_fn(g, dims) if scale is not None else None
        if gd is not None:
            return float(scale) * gd(start)
        scalar = obj.scalar_heuristic_fn  # (its bit-identical scalar twin)
        one = scalar(g) if scalar is not None else None
        return float(one(start)) if one is not None else float(obj.heuristic(self.start, g))

    def _goal_reachable_in_world(self) -> bool:
        """Whether any of the goal's centre and sample points around it is free (:meth:`_check`
        asks only when the centre, tested with the start, is not)."""
        dims = list(self.model.position_dims)
        c = np.asarray(self.goal.center, dtype=float)[dims]
        pts = [c]
        if self.goal.radius and len(dims) == 2:
            ang = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
            for frac in (0.5, 1.0):
                r = frac * self.goal.radius
                pts.append(c + r * np.column_stack([np.cos(ang), np.sin(ang)]))
        elif self.goal.box_tolerance is not None:
            tol = np.asarray(self.goal.box_tolerance)[dims]
            tol = np.where(np.isfinite(tol), tol, 0.0)
            pts.append(c + tol)
            pts.append(c - tol)
        return bool(np.asarray(self.world.positions_free(np.vstack(pts))).any())
