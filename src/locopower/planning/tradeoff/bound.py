"""The path-length lower bound of a scenario (duck-typed: its ``model``, ``start``, ``goal``
and ``world``); the cost bounds built on it and the gap of a plan to them are in
:mod:`locopower.planning.scenarios.bounds`.

``L`` is a lower bound on the length of every plan from the start position to the goal
region: the larger of the straight-line distance (obstacles ignored) and the visibility-graph
shortest path around the obstacles inflated by the body radius less half the model's
collision-check spacing (:mod:`.visibility`; a plan checked at nodes that far apart keeps at
least that clearance everywhere). ``method`` names the one used.

- distance: ``L`` [m];
- energy: ``L * e_min`` [J], ``e_min`` the minimum motor energy per metre over the model's
  whole control box (:func:`locopower.planning.energy.objectives.min_energy_per_metre`, the
  certified branch-and-bound minimum of :mod:`locopower.planning.energy.bound`);
- time: the time objective's admissible heuristic at the start (straight line), or ``L``
  times its per-metre rate ``1 / v_max`` (with power limits, the tighter admissible speed
  bound of :class:`XrlTimeObjective`) when that is larger.

``gap_pct = 100 (cost - bound) / bound``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["path_length_bound", "straight_line_m", "visibility_length_m"]


def straight_line_m(scenario) -> float:
    """``L`` [m]: start position to the goal region, obstacles ignored."""
    dims = tuple(scenario.model.position_dims)
    goal = scenario.goal
    if goal.radius is not None and goal.box_tolerance is None:  # a ball: its closed form
        gap = math.dist([float(scenario.start[d]) for d in dims], [goal.center[d] for d in dims])
        return max(gap - float(goal.radius), 0.0)
    return float(goal.distance(np.asarray(scenario.start, float)[None], dims)[0])


def _check_spacing_m(model) -> float:
    """The model's declared node spacing [m] (0 when it declares none)."""
    v = model.node_spacing_m
    return 0.0 if v is None else float(v)


#: The bounds computed in this process, keyed by the world's identity (worlds are frozen;
#: hashing one walks all its obstacles, which cost more than a straight-line bound).
_VISIBILITY_CACHE: dict[tuple, tuple] = {}


def _visibility(world, start, goal, radius, spacing, budget, work):
    key = (id(world), start, goal, radius, spacing, budget, work)
    hit = _VISIBILITY_CACHE.get(key)
    if hit is not None and hit[0] is world:
        return hit[1]
    from locopower.planning.tradeoff.visibility import shortest_path_bound

    res = shortest_path_bound(world, start, goal, radius, spacing, budget, work)
    if len(_VISIBILITY_CACHE) >= 32:
        _VISIBILITY_CACHE.pop(next(iter(_VISIBILITY_CACHE)))
    _VISIBILITY_CACHE[key] = (world, res)
    return res


def visibility_length_m(scenario, time_budget_s: float | None = None,
                        work_budget: float | None = None):  # fmt: skip
    """The visibility-graph lower bound on the path length
    (:class:`~locopower.planning.tradeoff.visibility.VisibilityBound`, see the module
    docstring; ``time_budget_s``: its budget, ``None`` exact), or ``None`` where it does not
    apply (not a planar world of circles and polygons, or a goal that is not a ball on the
    position)."""
    from locopower.planning.core.world import PlanarWorld

    w, goal, model = scenario.world, scenario.goal, scenario.model
    if type(w) is not PlanarWorld or w.occupancy is not None:
        return None
    if tuple(model.position_dims) != (0, 1) or goal.box_tolerance is not None:
        return None
    if goal.radius is None:
        return None
    from locopower.planning.tradeoff.visibility import VisibilityBound, straight_line_only

    if straight_line_only(len(w.circles), len(w.polygons), work_budget):  # (nothing to build)
        line = straight_line_m(scenario)
        return VisibilityBound(line, False, 0, len(w.circles) + len(w.polygons), 1, 0.0)
    start = tuple(float(v) for v in np.asarray(scenario.start, float)[:2])
    centre = tuple(float(v) for v in np.asarray(goal.center, float)[:2])
    return _visibility(w, start, centre, float(goal.radius), _check_spacing_m(model),
                       time_budget_s, work_budget)  # fmt: skip


def path_length_bound(scenario, time_budget_s: float | None = None,
                      work_budget: float | None = None) -> tuple[float, str]:  # fmt: skip
    """``(L [m], how)``: the larger of the straight line and the visibility-graph length
    (``time_budget_s``, ``work_budget``: the visibility graph's budgets, in seconds and in
    the units of :func:`~locopower.planning.tradeoff.visibility.shortest_path_bound`, ``None``:
    exact; past one the graph holds only the obstacles added so far, a weaker bound that
    ``how`` names)."""
    line = straight_line_m(scenario)
    res = visibility_length_m(scenario, time_budget_s, work_budget)
    vis = None if res is None else res.length_m
    part = ""
    if res is not None and not res.exact:
        what = [f"time budget {time_budget_s:.3g} s"] if time_budget_s is not None else []
        if work_budget is not None:
            what.append(f"work budget of {work_budget:.3g} expansion-equivalents")
        part = (f"; {' or '.join(what)} reached: only {res.used} of the "
                f"{res.total} obstacles in the graph (a relaxation, weaker)")  # fmt: skip
    if vis is not None and vis > line * (1 + 1e-12):
        rho = max(scenario.world.body_radius_m - 0.5 * _check_spacing_m(scenario.model), 0.0)
        return vis, (
            f"visibility-graph shortest path {vis:.4g} m around the obstacles inflated by "
            f"{rho:.3g} m (body radius less half the check spacing; straight line "
            f"{line:.4g} m{part})"
        )
    return line, f"straight-line {line:.4g} m (obstacles ignored{part})"
