"""Rules of the SBMPO search shared by both backends (:mod:`locopower.planning.backends.python`
and :mod:`locopower.planning.backends.compiled`).

The goal vertex returned once a goal is popped, the partial-result fallback (closest vertex),
the path trace-back, the result messages of searches that stop early, and the cost quantum's
rounding and check; see the rules in :mod:`locopower.planning.backends.python`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from locopower.planning.core.result import PlannerStatus

if TYPE_CHECKING:
    from locopower.planning.core.config import PlannerConfig


def best_goal_vertex(
    goal_ids: list[int], is_goal, g, tie_break, found: int, rel_tolerance: float
) -> int:
    """The goal vertex to return once ``found`` was popped: among the goal vertices generated
    with cost within tolerance of ``g[found]``, the smallest tie-break cost (then cost, index).

    Shared by both backends; ``is_goal``, ``g`` and ``tie_break`` are indexable by vertex id.
    """
    g_star = g[found]
    tol = rel_tolerance * max(g_star, 1.0)
    cands = [w for w in set(goal_ids) if is_goal[w] and g[w] <= g_star + tol]
    return min(cands, key=lambda w: (tie_break[w], g[w], w))


def closest_vertex(goal_distance: np.ndarray, g: np.ndarray) -> int:
    """Index of the vertex closest to the goal region (ties: lower cost)."""
    return int(np.lexsort((g, goal_distance))[0])


def vertex_chain(end: int, parent) -> list[int]:
    """Vertex ids from the root to ``end`` following ``parent[w]`` (root's parent < 0)."""
    chain = []
    w = end
    while w >= 0:
        chain.append(w)
        w = int(parent[w])
    chain.reverse()
    return chain


def quantum_violation(costs, quantum: float) -> str:
    """Why ``costs`` are not all whole multiples of ``quantum`` ('' when they are; relative
    tolerance 1e-9). Shared by both backends."""
    c = np.asarray(costs, dtype=float).ravel()
    r = c / quantum
    bad = np.abs(r - np.rint(r)) > 1e-9 * np.maximum(1.0, np.abs(r))
    if not bad.any():
        return ""
    v = float(c[np.flatnonzero(bad)[0]])
    return (
        f"edge cost {v!r} is not a whole multiple of cost_quantum={quantum!r}; set "
        "cost_quantum to a common step of every edge cost, or 0."
    )


def quantized(h: float, quantum: float) -> float:
    """``quantum * ceil(h / quantum - 1e-9)`` (``h`` itself when infinite or NaN)."""
    return quantum * math.ceil(h / quantum - 1e-9) if h < math.inf else h


def end_vertex(
    status: PlannerStatus,
    config: PlannerConfig,
    expansions: int,
    found: int,
    goal_ids: list[int],
    is_goal,
    g,
    tie_break,
    goal_distances,
    costs,
) -> tuple[int, float, str]:
    """``(vertex the path ends at, its goal distance, result message)`` once a search stops.

    With a goal vertex popped (``found >= 0``): :func:`best_goal_vertex`; otherwise the
    vertex closest to the goal (:func:`closest_vertex`) and :func:`limit_message`.
    ``is_goal``, ``g`` and ``tie_break`` are indexable by vertex id; ``goal_distances()`` and
    ``costs()`` return every vertex's goal distance and cost as arrays (called only when no
    goal was popped).
    """
    if found >= 0:
        end = best_goal_vertex(goal_ids, is_goal, g, tie_break, found, config.cost_rel_tolerance)
        return end, 0.0, reached_message(expansions)
    dist = goal_distances()
    end = closest_vertex(dist, costs())
    best_d = float(dist[end])
    return end, best_d, limit_message(status, config, best_d)


def reached_message(expansions: int) -> str:
    """The result message of a search that popped a goal vertex."""
    return f"goal reached after {expansions} expansions"


def limit_message(status: PlannerStatus, config: PlannerConfig, best_d: float) -> str:
    """The result message of a search that ended without confirming a goal vertex."""
    message = {
        PlannerStatus.ITERATION_LIMIT: f"max_expansions={config.max_expansions} reached",
        PlannerStatus.TIME_LIMIT: f"max_time_s={config.max_time_s:g} reached",
        PlannerStatus.GENERATION_LIMIT: (
            f"no path within max_generations={config.max_generations} (queue exhausted)"
        ),
        PlannerStatus.NO_PATH: "queue exhausted: no path on this control set and grid",
        PlannerStatus.INVALID_PARAMETERS: (
            "the control sampler returned malformed controls or non-positive durations"
        ),
    }[status]
    if best_d == 0.0:
        return message + (
            "; returning a path that ends inside the goal region, but the search stopped "
            "before confirming it is the best one (raise the limit to be sure)."
        )
    return message + (
        "; returning the path to the vertex closest to the goal, "
        f"{best_d:.4g} (m for positions) short of the goal region."
    )


__all__ = [
    "best_goal_vertex",
    "closest_vertex",
    "end_vertex",
    "limit_message",
    "quantized",
    "quantum_violation",
    "vertex_chain",
]
