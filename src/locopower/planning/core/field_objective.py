"""An objective whose heuristic sees the obstacles: :class:`FieldHeuristicObjective`.

It wraps an objective whose heuristic is a per-metre rate times the straight-line goal gap
(``goal_distance_scale``: the least energy per metre, 1 / top speed, 1 for distance) and
replaces that gap by ``max(gap, field bound)``, the grid distance field of
:mod:`locopower.planning.core.distance_field` (read its docstring for what the bound is and
is not). Costs, tie-breaks and the compiled declarations are the wrapped objective's; the
heuristic is offered in the three forms the planners use (batch, scalar, and the compiled
kernel's ``"field"`` kind, operation for operation the same).

Choose it with :func:`with_heuristic` (``"straight"``: the objective unchanged, the
default; ``"field"``).
"""

from __future__ import annotations

import math

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.distance_field import DistanceField, FieldHeuristic
from locopower.planning.core.goal_distance import goal_distance_fn, scalar_goal_distance_fn
from locopower.planning.core.interfaces import ObjectiveBase

__all__ = ["HEURISTICS", "FieldHeuristicObjective", "with_heuristic"]

#: The heuristics a plan can use (:func:`with_heuristic`).
HEURISTICS: tuple[str, ...] = ("straight", "field")


class FieldHeuristicObjective(ObjectiveBase):
    """``objective`` with the heuristic ``rate x max(goal gap, field bound)`` (module doc).

    Parameters
    ----------
    objective
        The wrapped objective (its ``goal_distance_scale`` gives the rate).
    field
        The distance field to the goal of the problem.
    rate
        Cost per metre of the wrapped objective's straight-line heuristic.
    position_dims
        The state's position dimensions (the field is over the first two).
    """

    def __init__(self, objective, field: DistanceField, rate: float,
                 position_dims: tuple[int, ...] = (0, 1)) -> None:  # fmt: skip
        self.objective = objective
        self.field = field
        self.rate = float(rate)
        self.position_dims = tuple(int(d) for d in position_dims)
        self._h = FieldHeuristic(field)
        self.name = objective.name
        self.tie_break_name = getattr(objective, "tie_break_name", "")

    def __getattr__(self, item):  # everything else is the wrapped objective's
        if item in ("objective", "field", "rate", "_h", "position_dims"):
            raise AttributeError(item)
        return getattr(self.objective, item)

    # costs: the wrapped objective's
    @property
    def edge_costs(self):
        return self.objective.edge_costs

    @property
    def tie_break_costs(self):
        return self.objective.tie_break_costs

    def edge_cost(self, states, control, duration_s):
        return self.objective.edge_cost(states, control, duration_s)

    def tie_break_cost(self, states, control, duration_s):
        return self.objective.tie_break_cost(states, control, duration_s)

    goal_distance_scale = None  # the heuristic is no longer a multiple of the gap

    def _lb(self, states: np.ndarray) -> np.ndarray:
        x0, y0, inv, nx, ny = self._h.params()
        fx = (states[:, 0] - x0) * inv
        fy = (states[:, 1] - y0) * inv
        with np.errstate(invalid="ignore"):
            ix = np.floor(fx)
            iy = np.floor(fy)
        ok = (fx >= 0.0) & (fy >= 0.0) & (ix < nx) & (iy < ny)
        out = np.zeros(states.shape[0])
        out[ok] = self._h.table[iy[ok].astype(np.int64), ix[ok].astype(np.int64)]
        return out

    def heuristics(self, states, goal):
        """``(b,)`` heuristic of states ``(b, n)``."""
        s = np.atleast_2d(np.asarray(states, dtype=float))
        gd = goal_distance_fn(goal, self.position_dims)(s)
        lb = self._lb(s)
        return self.rate * np.where(gd >= lb, gd, lb)

    def heuristic(self, state, goal) -> float:
        return float(self.heuristics(np.asarray(state, dtype=float)[None, :], goal)[0])

    def scalar_heuristic_fn(self, goal):
        """Scalar twin of :meth:`heuristics` (a state as a list)."""
        gap = scalar_goal_distance_fn(goal, self.position_dims)
        if gap is None:
            return None
        lb = self._h.scalar_fn()
        rate = self.rate

        def h(s: list) -> float:
            gd = gap(s)
            b = lb(s[0], s[1])
            return rate * (gd if gd >= b else b)

        return h

    def compiled_costs_why(self, model) -> str:
        return self.objective.compiled_costs_why(model)

    def compiled_heuristic(self, goal, position_dims, ball):
        """Compiled-backend declaration: kind ``"field"``, the rate and the bound table."""
        from locopower.planning.core.kernel_spec import CompiledHeuristic

        if not ball or tuple(position_dims) != (0, 1):
            return "the field heuristic needs a ball goal on (x, y)"
        x0, y0, inv, nx, ny = self._h.params()
        return CompiledHeuristic("field", (self.rate, x0, y0, inv, float(nx), float(ny)),
                                 table=self._h.table)  # fmt: skip

    def describe(self) -> str:
        inner = getattr(self.objective, "describe", None)
        base = inner() if inner is not None else self.name
        return f"{base}; heuristic: distance field ({self.field.cell_m:g} m cells)"


def with_heuristic(objective, heuristic: str, problem_world, goal, model):
    """``objective`` with the heuristic ``heuristic`` (one of :data:`HEURISTICS`) for plans
    to ``goal`` in ``problem_world`` with ``model``; ``"straight"`` returns it unchanged."""
    if heuristic not in HEURISTICS:
        raise ConfigError(
            f"heuristic={heuristic!r} is not one of {', '.join(HEURISTICS)}; use 'straight' "
            "(straight-line distance, obstacles ignored) or 'field' (distance field)."
        )
    if heuristic == "straight":
        return objective
    from locopower.planning.core.world import PlanarWorld

    dims = tuple(model.position_dims)
    ball = goal.box_tolerance is None and goal.radius is not None
    scale_fn = objective.goal_distance_scale
    rate = None if scale_fn is None or not ball else scale_fn(goal, dims)
    if type(problem_world) is not PlanarWorld or dims != (0, 1) or rate is None:
        raise ConfigError(
            "heuristic 'field' needs a planar world of circles, polygons or an occupancy "
            "image, a ball goal on (x, y) and an objective whose heuristic is a per-metre "
            "rate times the goal distance; use heuristic 'straight'."
        )
    spacing = model.node_spacing_m
    field = DistanceField.build(problem_world, np.asarray(goal.center, float)[:2],
                                float(goal.radius),
                                0.0 if spacing is None else float(spacing))  # fmt: skip
    if not math.isfinite(float(rate)) or rate < 0:
        raise ConfigError(f"the objective's per-metre rate {rate!r} is not finite")
    return FieldHeuristicObjective(objective, field, float(rate), dims)
