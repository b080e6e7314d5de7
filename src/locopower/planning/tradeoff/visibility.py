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

__all__ = [
    "EXPANSION_US",
    "Obstacles",
    "VisibilityBound",
    "check_work",
    "relaxed_obstacles",
    "round_work",
    "setup_work",
    "shortest_length_m",
    "shortest_path_bound",
]  # fmt: skip

#: The work model of the plans' budget (``work_budget``), in *expansion-equivalents*: one
#: expansion of the compiled planner, :data:`EXPANSION_US`. Every step of the lazy search is
#: charged *before* it runs, from the sizes it will see (never from the clock, so the same
#: problem and budget give the same rounds and bound on every run and machine), and a step
#: that does not fit is not started. Calibration (``python benchmarks/bound_work.py``, fresh
#: worker processes after a compiled plan, as ``plan`` runs them; the shared 2-core machine,
#: load 3-4, 2026-12-23): the compiled planner's expansions took 4.7-8 us on the
#: ``benchmarks/scale.py`` worlds (the least: 122 610 in 0.573 s), so the unit is 4.5 us; the
#: steps' measured upper envelopes are below, each charged :data:`WORK_MARGIN` times. With
#: these constants the steps measured at most 2.6 us per charged unit (load 0.8-1.5), against
#: expansions of 3.7 us and more; a faster kernel needs a smaller unit (rerun the benchmark).
EXPANSION_US = 4.5
#: Factor on every measured cost (a loaded machine's spread and the first calls of a process).
WORK_MARGIN = 1.5


def _us(microseconds: float) -> float:
    """``microseconds`` of measured cost in expansion-equivalents, with the margin."""
    return WORK_MARGIN * microseconds / EXPANSION_US


#: Setting up the relaxed obstacles and the start/goal drops: 200 us, 1 us per circle and
#: 10 us per polygon (0.05-1.5 ms for 5-2 560 circles, 0.3-6.3 ms for 40-640 polygons).
SETUP_WORK, SETUP_CIRCLE_WORK, SETUP_POLYGON_WORK = _us(200.0), _us(1.0), _us(10.0)
#: Testing one polygon exactly against a path, its relaxed obstacles built if need be (0.5-1.8
#: ms each); also charged for the build when a polygon enters the graph untested.
POLYGON_WORK = _us(2000.0)
#: Testing a path against the unused obstacles: 500 us and 0.3 us per (segment or arc sample)
#: x (circle or polygon) pair (0.15-0.3 ms for the straight line, 0.7 ms against 2 560
#: circles, 4.8-6.0 ms for 11 500-32 000 pairs).
CHECK_WORK, CHECK_PAIR_WORK = _us(500.0), _us(0.3)
#: One round of the graph over ``k`` discs (start and goal included): 4 ms + 5 us x ``k^2`` +
#: 0.25 us x ``k^3`` (up to ``2 k^2`` tangents, each tested against ``k`` discs by NumPy at
#: 0.11 us a pair: a work budget never uses the compiled loop, whose start-up is a second).
#: Measured: circles 1.6-6.4 ms at 3-13 discs, 6 ms at 27, 29-60 ms at 52-54, 84-115 ms at
#: 69, 0.37 s at 108, 4.8 s at 260; polygons, their tangents filtered: 25 ms at 83 discs,
#: 241 ms at 246.
ROUND_WORK, ROUND_K2_WORK, ROUND_K3_WORK = _us(4000.0), _us(5.0), _us(0.25)


def round_work(k: int) -> float:
    """The work charged for one round of the graph over ``k`` discs."""
    return ROUND_WORK + ROUND_K2_WORK * float(k) ** 2 + ROUND_K3_WORK * float(k) ** 3


def check_work(samples: int, obstacles: int) -> float:
    """The work charged for testing ``samples`` segments and arc points against
    ``obstacles`` circles and polygons' bounding discs."""
    return CHECK_WORK + CHECK_PAIR_WORK * float(samples) * float(obstacles)


def setup_work(circles: int, polygons: int) -> float:
    """The work charged for the relaxed obstacles of a world and its start/goal drops."""
    return SETUP_WORK + SETUP_CIRCLE_WORK * circles + SETUP_POLYGON_WORK * polygons


def straight_line_only(circles: int, polygons: int, work_budget: float | None) -> bool:
    """Whether ``work_budget`` allows :func:`shortest_path_bound` no round beyond the first
    (the straight line) in a world of that many circles and polygons: the set-up, the first
    blocking test and the smallest next round do not fit together."""
    if work_budget is None:
        return False
    need = setup_work(circles, polygons) + check_work(1, circles + polygons) + round_work(3)
    return need > float(work_budget)


@dataclass(frozen=True)
class VisibilityBound:
    """The result of :func:`shortest_path_bound`.

    Attributes
    ----------
    length_m
        Lower bound [m] on the length of every plan to the goal disc (``inf``: no way).
    exact
        Whether it is the shortest path among all the relaxed obstacles (the lazy search
        converged); else the shortest path among ``used`` of them (a budget ran out).
    used, total
        Obstacle units in the final graph, and in the world (after the start/goal drops; the
        world's count when the work budget stopped before they were computed).
    rounds
        Paths found (the first, the straight line, counts).
    work
        The work charged, in expansion-equivalents (:func:`round_work` and the other
        steps' models; counted with or without a work budget).
    """

    length_m: float
    exact: bool
    used: int
    total: int
    rounds: int
    work: float = 0.0


def shortest_path_bound(world, start_xy, goal_xy, goal_radius_m: float,
                        check_spacing_m: float = 0.0, time_budget_s: float | None = None,
                        work_budget: float | None = None) -> VisibilityBound:  # fmt: skip
    """Lower bound on the length of every path of the disc robot from ``start_xy`` to the
    goal disc that is collision-checked at most ``check_spacing_m`` apart (module docstring).
    ``time_budget_s``: stop adding obstacles after this long; ``work_budget``: start no step
    that would bring the work past this many expansion-equivalents (the work model above:
    machine-independent, so the same bound on every run). A blocking test runs only when it
    and the smallest next round fit: with a budget that allows no round beyond the first (the
    straight line), nothing else is computed (microseconds). Either way the bound holds for
    the subset of obstacles used (``None``: until exact)."""
    t0 = time.perf_counter()
    budget = math.inf if work_budget is None else float(work_budget)
    g = np.asarray(goal_xy, float).reshape(2)
    s = np.asarray(start_xy, float).reshape(2)
    line = max(math.hypot(g[0] - s[0], g[1] - s[1]) - goal_radius_m, 0.0)
    n_c, n_p = len(world.circles), len(world.polygons)
    if straight_line_only(n_c, n_p, budget):
        return VisibilityBound(line, False, 0, n_c + n_p, 1, 0.0)
    spent = setup_work(n_c, n_p)
    obs = relaxed_obstacles(world, check_spacing_m)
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
    if spent + POLYGON_WORK * int(near.sum()) > budget:  # (dropping more: a relaxation too)
        drop[nc:] = near
        near[:] = False
    spent += POLYGON_WORK * int(near.sum())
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
    total = int(keep.sum())
    used = np.zeros(obs.n_units, dtype=bool)
    built = np.zeros(obs.n_units, dtype=bool)  # polygon units built (charged once)
    built[nc:] = near
    rounds = 1  # the first round: the straight line among no obstacle (no graph to build)
    length, pts, arcs = float(np.hypot(*(g - s))), np.vstack([s, g]), np.zeros((0, 2))
    last, last_used = length, 0  # the last completed round's length and obstacle count
    deadline = math.inf if time_budget_s is None else t0 + time_budget_s

    def result(length_m, exact, n_used, n_rounds):
        return VisibilityBound(max(length_m - goal_radius_m, 0.0), exact, int(n_used), total,
                               n_rounds, spent)  # fmt: skip

    def discs_in(units) -> int:
        return (
            2
            + int(units[:nc].sum())
            + sum(len(obs.polygons[q - nc]) for q in np.flatnonzero(units[nc:]) + nc)
        )

    while True:
        t_round = time.perf_counter()
        if not math.isfinite(length):
            return result(length, True, used.sum(), rounds)
        # the blocking test: only when it and the smallest next round fit the budget (else
        # this round's length is the bound, not known to be exact)
        k_now = discs_in(used)
        cost = check_work(len(pts) - 1 + len(arcs), int((~(used | drop)).sum()))
        if spent + cost + round_work(k_now + 1) > budget:
            return result(length, False, used.sum(), rounds)
        spent += cost
        try:
            hits = units_hit(pts, arcs, obs, used | drop, tol, deadline, exact_polygons=False)
            cand = np.flatnonzero(hits[nc:]) + nc  # polygons whose bounding disc it enters
            # their exact tests, when they and the smallest next round fit (else they count
            # as entered: a superset, still a subset of the obstacles)
            if cand.size and spent + POLYGON_WORK * cand.size + round_work(k_now + 1) <= budget:
                spent += POLYGON_WORK * cand.size
                built[cand] = True
                only = np.ones(obs.n_units, dtype=bool)
                only[cand] = False
                hits[nc:] = units_hit(pts, arcs, obs, only, tol, deadline)[nc:]
        except OverBudget:
            return result(length, False, used.sum(), rounds)
        if not hits.any():
            return result(length, True, used.sum(), rounds)
        now = time.perf_counter()
        # the time budget: stop when the next round would end past it (its graph has
        # (m'/m)^2 times the tangents, each tested against (m'/m) times the discs)
        m_now = 2 + int(used[:nc].sum()) + 5 * int(used[nc:].sum())
        m_next = m_now + int(hits[:nc].sum()) + 5 * int(hits[nc:].sum())
        grow = (m_next / m_now) ** 3 if m_now >= 20 else 2.0  # (small graphs: overheads)
        if time_budget_s is not None and now + grow * (now - t_round) - t0 > time_budget_s:
            return result(length, False, used.sum(), rounds)
        nxt = used | hits
        cost = round_work(discs_in(nxt)) + POLYGON_WORK * int((hits & ~built)[nc:].sum())
        if spent + cost > budget:
            return result(length, False, used.sum(), rounds)
        spent += cost
        built |= hits & (np.arange(obs.n_units) >= nc)
        last, last_used = length, used.sum()
        used = nxt
        rounds += 1
        try:
            discs, blockers, concave, groups = obs.gather(used)
            length, pts, arcs = graph_shortest_path(discs, blockers, concave, s, g, tol,
                                                    deadline, groups,
                                                    compiled=work_budget is None)  # fmt: skip
        except OverBudget:
            return result(last, False, last_used, rounds - 1)


def shortest_length_m(world, start_xy, goal_xy, goal_radius_m: float,
                      check_spacing_m: float = 0.0) -> float:  # fmt: skip
    """:func:`shortest_path_bound`'s length [m], exact (no time budget)."""
    return shortest_path_bound(world, start_xy, goal_xy, goal_radius_m, check_spacing_m).length_m
