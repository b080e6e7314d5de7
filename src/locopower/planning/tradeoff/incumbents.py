"""Incumbents of the constrained label search: known lattice plans, re-timed on their routes.

A plan the planner found (say its minimum-energy plan) is a path of the lattice: a sequence of
controls of the sampler's set. Controls whose edges have the *same geometry* (the same nodes
from any parent state, e.g. the XRL's gait frequencies when every edge is one step length of
arc) differ only in their costs, so swapping a control for another of its geometry class keeps
every state of the path (up to round-off: the caller re-propagates and re-checks it), hence its
validity and its goal: the result is again a plan of the lattice's controls.
:func:`best_retiming` picks, for each edge of a route, the member of its class
that gives a small total ``a`` with total ``b <= bound_b`` (the knapsack's greedy along each
class's convex hull, at most one step from the best re-timing). Its ``a`` is an upper bound on the
constrained optimum, which the search uses to prune (a tighter incumbent prunes more labels
before they are stored).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Retiming",
    "best_retiming",
    "control_indices",
    "geometry_classes",
    "plan_routes",
    "retiming_front",
]


def geometry_classes(
    body: np.ndarray, arc_r: np.ndarray, straight: np.ndarray, decimals: int = 9
) -> np.ndarray:
    """Class id (b,) per control: equal ids for controls whose edges have the same geometry.

    ``body`` (b, K, 3), ``arc_r`` (b, 2) and ``straight`` (b,) are the kernel's edge arrays
    (:class:`~locopower.planning.tradeoff.compiled_labels.KernelProblem`), compared after
    rounding to ``decimals`` places [m, rad]: the same arc computed from another frequency
    differs in its last bits, so a swap moves the states of a path by round-off only, and the
    caller re-checks the re-timed path (validity, goal) before trusting it.
    """
    b = body.shape[0]
    key = np.concatenate(
        [body.reshape(b, -1), np.asarray(arc_r, float).reshape(b, -1),
         np.asarray(straight, float).reshape(b, 1)], axis=1,
    )  # fmt: skip
    _, inv = np.unique(np.round(key, decimals), axis=0, return_inverse=True)
    return np.asarray(inv, dtype=np.int64).reshape(b)


def control_indices(controls: np.ndarray, durations: np.ndarray, u: np.ndarray, d: np.ndarray):
    """Indices (n,) into the sampler's set ``(u, d)`` of a plan's ``controls`` (n, m) and
    ``durations`` (n,), or ``None`` if some edge is not one of the set (exact match)."""
    if len(durations) == 0:
        return np.zeros(0, dtype=np.int64)
    c = np.asarray(controls, float).reshape(len(durations), -1)
    hit = np.all(c[:, None, :] == u[None, :, :], axis=2) & (
        np.asarray(durations, float)[:, None] == d[None, :]
    )  # (n, b)
    if not hit.any(axis=1).all():
        return None
    return np.argmax(hit, axis=1).astype(np.int64)


def plan_routes(problem, kp, plans) -> tuple[np.ndarray, list[np.ndarray]]:
    """``(classes, routes)``: the geometry classes of the kernel problem ``kp``'s controls
    and the control indices of every plan of ``plans`` that reached the goal on them."""
    u, d = (np.asarray(x, float) for x in problem.sampler.samples(problem.start))
    classes = geometry_classes(kp.body, kp.arc_r, kp.straight)
    routes = []
    for p in plans:
        if p.found and p.goal_reached:
            route = control_indices(p.controls, p.durations_s, u, d)
            if route is not None:
                routes.append(route)
    return classes, routes


@dataclass(frozen=True)
class Retiming:
    """The best re-timing of a route: control indices (n,) and its totals ``a``, ``b``."""

    controls: np.ndarray
    a: float
    b: float


def best_retiming(
    route: np.ndarray,
    classes: np.ndarray,
    ca: np.ndarray,
    cb: np.ndarray,
    bound_b: float,
    rel_tolerance: float = 1e-9,
) -> Retiming | None:
    """A re-timing of ``route`` (control indices (n,)) with total ``b <= bound_b`` and a small
    total ``a`` (``None`` if even the least ``b`` on every edge exceeds ``bound_b``);
    ``classes`` from :func:`geometry_classes`, ``ca``/``cb`` (b,) the controls' edge costs.

    The greedy of the multiple-choice knapsack: every edge starts at its class's least-``a``
    member; the steps along each class's lower convex hull of ``(b, a)`` (less ``b`` for more
    ``a``) are taken in increasing order of ``da / db`` until the total ``b`` meets the limit,
    the last one being the cheapest next step of any edge that meets it; then the dearest
    steps taken that the slack left can pay for are undone. Near the best re-timing (the
    continuous relaxation's optimum is at most one step below the greedy's last but one); as
    an incumbent it need only be a plan that meets the limit.
    """
    route = np.asarray(route, dtype=np.int64)
    n = route.size
    lim = bound_b + rel_tolerance * max(abs(bound_b), 1.0) if math.isfinite(bound_b) else math.inf
    hulls = {int(c): _hull(np.flatnonzero(classes == c), ca, cb) for c in np.unique(classes[route])}
    start = np.array([hulls[int(classes[j])][0] for j in route], dtype=np.int64)
    total_b = float(cb[start].sum())
    out = start.copy()
    if total_b > lim:
        steps = []  # (ratio, rank along the hull, edge, control after the step, db)
        for i, j in enumerate(route):
            h = hulls[int(classes[j])]
            for k in range(1, len(h)):
                db = cb[h[k - 1]] - cb[h[k]]
                steps.append(((ca[h[k]] - ca[h[k - 1]]) / db, k, i, h[k], db))
        steps.sort()
        taken = []
        pos = np.zeros(n, dtype=np.int64)  # each edge's place on its hull
        for step in steps:
            _, k, i, j, db = step
            if total_b - db <= lim:
                # The step that meets the limit: the cheapest next step of any edge that does.
                i, j, k, db = _cheapest_closing(route, classes, hulls, pos, ca, cb, total_b - lim)
                out[i] = j
                pos[i] = k
                total_b -= db
                taken.append((0.0, k, i, j, db))
                break
            out[i] = j
            pos[i] = k
            total_b -= db
            taken.append(step)
        else:
            return None
        # The last step may overshoot: undo the dearest steps (last taken first, so an edge's
        # later steps before its earlier ones) that the slack left can pay for.
        prev = {}
        for _, k, i, j, _ in steps:
            prev[(i, j)] = hulls[int(classes[route[i]])][k - 1]
        for _, _, i, j, db in reversed(taken[:-1]):
            if out[i] == j and total_b + db <= lim:
                out[i] = prev[(i, j)]
                total_b += db
        total_b = float(cb[out].sum())
        if total_b > lim:
            return None
    return Retiming(out, float(ca[out].sum()), total_b) if n else Retiming(out, 0.0, 0.0)


def _cheapest_closing(route, classes, hulls, pos, ca, cb, deficit):
    """``(edge, control, hull place, db)`` of the least-``da`` next hull step, over all edges,
    whose ``db`` covers ``deficit`` (the greedy's own next step is one of them)."""
    best = None
    for i, j in enumerate(route):
        h = hulls[int(classes[j])]
        k = int(pos[i]) + 1
        if k >= len(h):
            continue
        db = cb[h[k - 1]] - cb[h[k]]
        if db < deficit:
            continue
        da = ca[h[k]] - ca[h[k - 1]]
        if best is None or da < best[0]:
            best = (da, i, h[k], k, db)
    return best[1:]


def _hull(members: np.ndarray, ca: np.ndarray, cb: np.ndarray) -> list[int]:
    """Members on the lower convex hull of ``(b, a)`` from the least-``a`` one (least ``b``
    among ties) to the least-``b`` one, ``b`` decreasing and ``a`` increasing."""
    order = sorted(members.tolist(), key=lambda j: (ca[j], cb[j]))
    hull = [order[0]]
    for j in sorted(members.tolist(), key=lambda j: (-cb[j], ca[j])):
        if cb[j] >= cb[hull[-1]]:
            continue  # no less b than the last hull point: never a step
        while len(hull) >= 2:
            p, q = hull[-2], hull[-1]
            # q above (or on) the chord from p to j: drop it
            if (ca[q] - ca[p]) * (cb[p] - cb[j]) >= (ca[j] - ca[p]) * (cb[p] - cb[q]):
                hull.pop()
            else:
                break
        hull.append(j)
    return hull


def retiming_front(
    route: np.ndarray, classes: np.ndarray, ca: np.ndarray, cb: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every non-dominated re-timing of ``route`` (control indices (n,)): ``a`` (k,) ascending,
    ``b`` (k,) descending and their controls (k, n). Exact: a dynamic programme over the
    edges keeping the non-dominated ``(a, b)`` partial sums, with back-pointers."""
    route = np.asarray(route, dtype=np.int64)
    sa, sb = np.zeros(1), np.zeros(1)
    back: list[tuple[np.ndarray, np.ndarray]] = []
    for j in route:
        m = np.flatnonzero(classes == classes[j])
        na = (sa[:, None] + ca[m][None, :]).ravel()
        nb = (sb[:, None] + cb[m][None, :]).ravel()
        par = np.repeat(np.arange(sa.size), m.size)
        ctl = np.tile(m, sa.size)
        order = np.lexsort((nb, na))  # a ascending, then b
        na, nb, par, ctl = na[order], nb[order], par[order], ctl[order]
        prev_min = np.minimum.accumulate(np.concatenate([[math.inf], nb[:-1]]))
        keep = nb < prev_min  # strictly less b than every point with less (or equal) a
        sa, sb = na[keep], nb[keep]
        back.append((par[keep], ctl[keep]))
    k = np.arange(sa.size)
    controls = np.empty((sa.size, route.size), dtype=np.int64)
    for i in range(route.size - 1, -1, -1):
        par, ctl = back[i]
        controls[:, i] = ctl[k]
        k = par[k]
    return sa, sb, controls
