"""Shortest collision-free path length in the plane (a tangent visibility graph): a lower bound.

The robot is a disc of radius ``r``; a plan is collision-checked at nodes at most ``s`` apart
along its path (the model's check spacing). Every point of such a path lies within ``s / 2``
of a checked, free node, so the path keeps at least ``r - s / 2`` from every obstacle: it
avoids the obstacles inflated by ``rho = max(r - s / 2, 0)``. The shortest path avoiding
*subsets* of those inflated obstacles is no longer, so it is a lower bound on every plan's
length. The subsets used here (exact for circles and convex polygons):

- a circle ``(c, R)``: the disc of radius ``R + rho`` itself;
- a convex polygon: the discs of radius ``rho`` around its vertices and the convex hull of the
  vertices pushed out by ``rho`` along both adjacent edge normals (together: the polygon
  inflated by ``rho``, its corners rounded);
- a non-convex polygon: the triangles of an ear-clipping triangulation, not inflated, with its
  vertices as points (a segment along a diagonal of the triangulation is not seen as blocked:
  a relaxation).

Obstacles that meet the goal disc or hold the start are dropped (a relaxation), so that the
distance to the goal disc is the distance to its centre minus its radius; the map's bounds are
ignored (another relaxation).

Among discs and convex blockers the shortest path is made of bitangent segments of the discs
(points are discs of radius 0: the start, the goal, the polygon vertices) and arcs of the discs
between tangent points: a graph whose vertices are the tangent points of the bitangents that
enter no obstacle's interior, whose edges are those segments and the arcs between angularly
adjacent tangent points of a disc (the shorter way round, arcs never tested: the graph can only
get shorter), searched with Dijkstra (SciPy). A segment counts as blocked only when it provably
enters an interior (distance to a centre below the radius less a round-off allowance; a
separating-axis test for the convex blockers), so any doubt shortens the path.

**Obstacles added lazily** (constraint generation): the graph is first built over no obstacle;
then the obstacles that the current shortest path enters are added and the graph rebuilt, until
the path is free of every obstacle (then it is the shortest path among them all:
:attr:`VisibilityBound.exact`) or a time budget runs out. Each round's length is the shortest
path among a subset of the obstacles, so every round's value is a valid lower bound, and the
values never decrease; far obstacles never enter the graph, so its size follows the path's
neighbourhood, not the map.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from locopower.planning.tradeoff.visibility_blocking import OverBudget, units_hit
from locopower.planning.tradeoff.visibility_graph import graph_shortest_path
from locopower.planning.tradeoff.visibility_obstacles import (
    Obstacles,
    point_blocker_gap,
    relaxed_obstacles,
)

__all__ = ["ROUND_WORK", "Obstacles", "VisibilityBound", "relaxed_obstacles",
           "shortest_length_m", "shortest_path_bound"]  # fmt: skip

#: The fixed work of one round of the lazy graph, in the work budget's units of about 10 us
#: (one expansion of the compiled planner on the shared 2-core machine): measured rounds over
#: ``k`` discs (start and goal included) took about ``1.5 ms + k^2 x 10 us`` (circles: 7.6 ms
#: at 23 discs, 36 ms at 54; polygons, their tangents filtered: 43 ms at 86; SciPy's Dijkstra
#: makes larger graphs cheaper than that: 128 ms at 260), so a round counts ``150 + k^2``.
ROUND_WORK = 150.0


@dataclass(frozen=True)
class VisibilityBound:
    """The result of :func:`shortest_path_bound`.

    Attributes
    ----------
    length_m
        Lower bound [m] on the length of every plan to the goal disc (``inf``: no way).
    exact
        Whether it is the shortest path among all the relaxed obstacles (the lazy search
        converged); else the shortest path among ``used`` of them (the time budget ran out).
    used, total
        Obstacle units in the final graph, and in the world (after the start/goal drops).
    rounds
        Graphs built.
    """

    length_m: float
    exact: bool
    used: int
    total: int
    rounds: int


def shortest_path_bound(world, start_xy, goal_xy, goal_radius_m: float,
                        check_spacing_m: float = 0.0, time_budget_s: float | None = None,
                        work_budget: float | None = None) -> VisibilityBound:  # fmt: skip
    """Lower bound on the length of every path of the disc robot from ``start_xy`` to the
    goal disc that is collision-checked at most ``check_spacing_m`` apart (module docstring).
    ``time_budget_s``: stop adding obstacles after this long; ``work_budget``: stop before a
    round that would bring the work past this many units (a round over ``k`` discs counts
    ``ROUND_WORK + k^2`` units of about 10 us: machine-independent, so the same bound on every
    run); either way the bound then holds for the subset used (``None``: until exact)."""
    t0 = time.perf_counter()
    obs = relaxed_obstacles(world, check_spacing_m)
    g = np.asarray(goal_xy, float).reshape(2)
    s = np.asarray(start_xy, float).reshape(2)
    scale = 1.0 + float(np.abs(obs.circles[:, :2]).max(initial=0.0))
    scale += float(np.abs(obs.poly_bounds[:, :2]).max(initial=0.0))
    scale += float(np.abs(s).max()) + float(np.abs(g).max())
    tol = 1e-9 * scale
    # drop the units that meet the goal disc or hold the start
    nc = obs.circles.shape[0]
    drop = np.zeros(obs.n_units, dtype=bool)
    c, r = obs.circles[:, :2], obs.circles[:, 2]
    drop[:nc] = (np.hypot(*(c - g).T) - r <= goal_radius_m) | (np.hypot(*(c - s).T) - r <= 0)
    pc, pr = obs.poly_bounds[:, :2], obs.poly_bounds[:, 2]
    near = (np.hypot(*(pc - g).T) - pr <= goal_radius_m) | (np.hypot(*(pc - s).T) - pr <= 0)
    for k in np.flatnonzero(near) + nc:
        u = obs.unit(int(k))
        gaps_g = [point_blocker_gap(g, b) for b in u.blockers]
        gaps_s = [point_blocker_gap(s, b) for b in u.blockers]
        dg = np.hypot(*(u.discs[:, :2] - g).T) - u.discs[:, 2]
        ds = np.hypot(*(u.discs[:, :2] - s).T) - u.discs[:, 2]
        drop[k] = (
            min([*gaps_g, float(dg.min())]) <= goal_radius_m
            or min([*gaps_s, float(ds.min())]) <= 0.0
        )
    keep = ~drop
    used = np.zeros(obs.n_units, dtype=bool)
    rounds = 0
    last, last_used = 0.0, 0  # the last completed round's length and obstacle count
    spent = 0.0  # the work of the rounds so far, in segment-disc tests (work_budget)
    while True:
        rounds += 1
        t_round = time.perf_counter()
        deadline = math.inf if time_budget_s is None else t0 + time_budget_s
        try:  # (the first round, the straight line among no obstacle, always completes)
            if rounds == 1:  # no obstacle: the straight line (no graph to build)
                length, pts, arcs = float(np.hypot(*(g - s))), np.vstack([s, g]), np.zeros((0, 2))
            else:
                discs, blockers, concave, groups = obs.gather(used)
                length, pts, arcs = graph_shortest_path(discs, blockers, concave, s, g, tol,
                                                        deadline, groups)  # fmt: skip
        except OverBudget:
            return VisibilityBound(max(last - goal_radius_m, 0.0), False, int(last_used),
                                   int(keep.sum()), rounds - 1)  # fmt: skip
        hits = np.zeros(obs.n_units, bool)
        # no next round fits the work budget: the test only says if this one is exact, and a
        # polygon near the path counts as entered without its exact test (then "not exact")
        k_now = 2 + int(used[:nc].sum())
        k_now += sum(len(obs.polygons[q - nc]) for q in np.flatnonzero(used[nc:]) + nc)
        last_round = work_budget is not None and spent + ROUND_WORK + (k_now + 1) ** 2 > work_budget
        if math.isfinite(length):
            try:  # this round's length is a bound already; the test says if it is exact
                hits = units_hit(pts, arcs, obs, used | drop, tol, deadline,
                                 exact_polygons=not last_round)  # fmt: skip
            except OverBudget:
                return VisibilityBound(max(length - goal_radius_m, 0.0), False,
                                       int(used.sum()), int(keep.sum()), rounds)  # fmt: skip
        now = time.perf_counter()
        # stop when the next round would end past the budget: its graph has (m'/m)^2 times
        # the tangents, each tested against (m'/m) times the discs
        m_now = 2 + int(used[:nc].sum()) + 5 * int(used[nc:].sum())
        m_next = m_now + int(hits[:nc].sum()) + 5 * int(hits[nc:].sum())
        grow = (m_next / m_now) ** 3 if m_now >= 20 else 2.0  # (small graphs: overheads)
        over = time_budget_s is not None and now + grow * (now - t_round) - t0 > time_budget_s
        if hits.any() and work_budget is not None:  # the next round's work, in pair tests
            k_next = 2 + int((used | hits)[:nc].sum())
            k_next += sum(
                len(obs.polygons[q - nc]) for q in np.flatnonzero((used | hits)[nc:]) + nc
            )
            cost = ROUND_WORK + float(k_next) ** 2  # (module constant: measured round times)
            over = over or spent + cost > work_budget
            spent += cost
        if not hits.any() or over:
            return VisibilityBound(max(length - goal_radius_m, 0.0), not hits.any(),
                                   int(used.sum()), int(keep.sum()), rounds)  # fmt: skip
        last, last_used = length, used.sum()
        used |= hits


def shortest_length_m(world, start_xy, goal_xy, goal_radius_m: float,
                      check_spacing_m: float = 0.0) -> float:  # fmt: skip
    """:func:`shortest_path_bound`'s length [m], exact (no time budget)."""
    return shortest_path_bound(world, start_xy, goal_xy, goal_radius_m, check_spacing_m).length_m
