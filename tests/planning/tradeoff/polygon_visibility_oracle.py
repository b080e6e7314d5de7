"""Shortest collision-free path length in the plane (a visibility graph): a lower bound.

The robot is a disc of radius ``r``; a plan is collision-checked at nodes at most ``s`` apart
along its path (the model's check spacing). Every point of such a path lies within ``s / 2``
of a checked, free node, so the path keeps at least ``r - s / 2`` from every obstacle: it
avoids the obstacles inflated by ``rho = max(r - s / 2, 0)``. The shortest path avoiding
*subsets* of those inflated obstacles is no longer, so it is a lower bound on every plan's
length. The subsets used here:

- a circle ``(c, R)``: the regular ``n``-gon inscribed in the circle of radius ``R + rho``;
- a convex polygon: the convex hull of ``n`` points on the circle of radius ``rho`` around each
  vertex (inscribed in the rounded, inflated polygon);
- a non-convex polygon: the polygon itself, not inflated.

Obstacles that meet the goal disc are dropped (a relaxation), so that the distance to the goal
disc is the distance to its centre minus its radius. The map's bounds are ignored (another
relaxation). The shortest path among convex polygons runs through their vertices (a visibility
graph, Dijkstra from the goal centre, SciPy); segments may graze an obstacle's boundary. A
segment counts as blocked only when it provably enters a polygon's interior (separating-axis
test for convex polygons; a proper edge crossing or an interior midpoint for the others), so
any doubt shortens the path and keeps the bound valid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["VisibilityGraph", "relaxed_obstacles", "shortest_length_m"]

_EPS = 1e-9


def _convex(v: np.ndarray) -> bool:
    e = np.roll(v, -1, axis=0) - v
    cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    return bool(np.all(cross >= -1e-12) or np.all(cross <= 1e-12))


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (counter-clockwise) of ``points`` (k, 2): Andrew's monotone chain."""
    pts = sorted({(float(x), float(y)) for x, y in points})

    def half(seq):
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2:
                (x1, y1), (x2, y2) = out[-2], out[-1]
                if (x2 - x1) * (p[1] - y1) - (y2 - y1) * (p[0] - x1) <= 0:
                    out.pop()
                else:
                    break
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1])


def relaxed_obstacles(world, check_spacing_m: float = 0.0, n_arc: int = 24):
    """``(convex, other)``: lists of vertex arrays (k, 2) of the obstacle subsets described in
    the module docstring, for a :class:`~locopower.planning.core.world.PlanarWorld`."""
    rho = max(float(world.body_radius_m) - 0.5 * float(check_spacing_m), 0.0)
    ang = 2.0 * math.pi * np.arange(n_arc) / n_arc
    ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    convex, other = [], []
    for cx, cy, cr in world.circles:
        if cr + rho > 0:
            convex.append(np.array([cx, cy]) + (cr + rho) * ring)
    for poly in world.polygons:
        v = np.asarray(poly.vertices, float)
        if _convex(v):
            pts = (v[:, None, :] + rho * ring[None, :, :]).reshape(-1, 2) if rho > 0 else v
            convex.append(_hull(pts))
        else:
            other.append(v)
    return convex, other


@dataclass(frozen=True, eq=False)
class _Poly:
    verts: np.ndarray  # (k, 2)
    normals: np.ndarray  # (k, 2) edge normals (convex) or empty
    lo: np.ndarray  # (k,) projections' min per normal
    hi: np.ndarray


def _prep(v: np.ndarray, convex: bool) -> _Poly:
    if not convex:
        return _Poly(v, np.zeros((0, 2)), np.zeros(0), np.zeros(0))
    e = np.roll(v, -1, axis=0) - v
    n = np.stack([-e[:, 1], e[:, 0]], axis=1)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    proj = v @ n.T  # (k vertices, k normals)
    return _Poly(v, n, proj.min(axis=0), proj.max(axis=0))


def _blocked(a: np.ndarray, b: np.ndarray, polys: list[_Poly], convex: list[bool]) -> np.ndarray:
    """Whether each segment ``a[i] -> b[i]`` (m, 2) enters some polygon's interior."""
    out = np.zeros(a.shape[0], dtype=bool)
    for p, cvx in zip(polys, convex, strict=True):
        # Pre-filter: only segments that come within the polygon's bounding circle can enter.
        c = p.verts.mean(axis=0)
        rad = float(np.max(np.linalg.norm(p.verts - c, axis=1))) + 1e-9
        dd = b - a
        len2 = (dd * dd).sum(axis=1)
        t = np.clip(((c - a) * dd).sum(axis=1) / np.where(len2 > 0, len2, 1.0), 0.0, 1.0)
        near = np.flatnonzero(np.linalg.norm(a + t[:, None] * dd - c, axis=1) < rad)
        if near.size:
            out[near] |= _blocked_one(a[near], b[near], p, cvx)
    return out


def _blocked_one(a: np.ndarray, b: np.ndarray, p: _Poly, cvx: bool) -> np.ndarray:
    out = np.zeros(a.shape[0], dtype=bool)
    d = b - a
    if cvx:
        pa = a @ p.normals.T
        pb = b @ p.normals.T
        smin, smax = np.minimum(pa, pb), np.maximum(pa, pb)
        sep = np.any((smax <= p.lo + _EPS) | (smin >= p.hi - _EPS), axis=1)
        nrm = np.stack([-d[:, 1], d[:, 0]], axis=1)
        ln = np.linalg.norm(nrm, axis=1)
        ok = ln > 0
        nrm[ok] /= ln[ok, None]
        pv = p.verts @ nrm.T  # (k, m)
        s0 = np.einsum("ij,ij->i", a, nrm)
        side = pv - s0[None, :]
        sep |= np.all(side >= -_EPS, axis=0) | np.all(side <= _EPS, axis=0)
        out |= ~sep
    else:
        v = p.verts
        w = np.roll(v, -1, axis=0)
        for q0, q1 in zip(v, w, strict=True):
            e = q1 - q0

            def orient(o, u, pt):
                return (u[..., 0] - o[..., 0]) * (pt[..., 1] - o[..., 1]) - (
                    u[..., 1] - o[..., 1]
                ) * (pt[..., 0] - o[..., 0])

            o1 = orient(a, b, np.broadcast_to(q0, a.shape))
            o2 = orient(a, b, np.broadcast_to(q1, a.shape))
            o3 = e[0] * (a[:, 1] - q0[1]) - e[1] * (a[:, 0] - q0[0])
            o4 = e[0] * (b[:, 1] - q0[1]) - e[1] * (b[:, 0] - q0[0])
            out |= (o1 * o2 < -_EPS) & (o3 * o4 < -_EPS)
        mid = 0.5 * (a + b)
        from locopower.planning.core.world import Polygon

        out |= Polygon(tuple(map(tuple, v))).contains_or_near(mid, 0.0)
    return out


class VisibilityGraph:
    """Shortest obstacle-avoiding distances to a goal point among polygonal obstacles.

    Parameters
    ----------
    convex, other
        Vertex arrays (k, 2) of convex and non-convex obstacle polygons [m].
    goal_xy
        The goal point (2,) [m].
    """

    def __init__(self, convex, other, goal_xy) -> None:
        self.polys = [_prep(np.asarray(v, float), True) for v in convex] + [
            _prep(np.asarray(v, float), False) for v in other
        ]
        self.is_convex = [True] * len(convex) + [False] * len(other)
        g = np.asarray(goal_xy, float).reshape(2)
        verts = [p.verts for p in self.polys]
        self.nodes = np.vstack([g[None, :], *verts]) if verts else g[None, :]
        n = self.nodes.shape[0]
        i, j = np.triu_indices(n, k=1)
        ok = ~_blocked(self.nodes[i], self.nodes[j], self.polys, self.is_convex)
        w = np.linalg.norm(self.nodes[i] - self.nodes[j], axis=1)
        weights = np.full((n, n), math.inf)
        weights[i[ok], j[ok]] = w[ok]
        weights[j[ok], i[ok]] = w[ok]
        self.dist = _dijkstra(weights, 0)

    def distance_m(self, points) -> np.ndarray:
        """Shortest obstacle-avoiding distance [m] from each point (k, 2) to the goal point."""
        p = np.atleast_2d(np.asarray(points, float))
        n = self.nodes.shape[0]
        out = np.full(p.shape[0], math.inf)
        for k in range(p.shape[0]):
            a = np.broadcast_to(p[k], (n, 2))
            vis = ~_blocked(a, self.nodes, self.polys, self.is_convex)
            cand = np.linalg.norm(self.nodes - p[k], axis=1) + self.dist
            cand[~vis] = math.inf
            out[k] = cand.min()
        return out


def _dijkstra(weights: np.ndarray, source: int) -> np.ndarray:
    """Distances from ``source`` on a dense graph (``inf``: no edge); O(n^2)."""
    n = weights.shape[0]
    dist = np.full(n, math.inf)
    dist[source] = 0.0
    done = np.zeros(n, dtype=bool)
    for _ in range(n):
        k = int(np.argmin(np.where(done, math.inf, dist)))
        if done[k] or not math.isfinite(dist[k]):
            break
        done[k] = True
        np.minimum(dist, dist[k] + weights[k], out=dist)
    return dist


def shortest_length_m(world, start_xy, goal_xy, goal_radius_m: float,
                      check_spacing_m: float = 0.0, n_arc: int = 24) -> float:  # fmt: skip
    """Lower bound [m] on the length of every path of the disc robot from ``start_xy`` to the
    goal disc that is collision-checked at most ``check_spacing_m`` apart (module docstring).
    ``inf`` when the relaxed obstacles leave no way."""
    convex, other = relaxed_obstacles(world, check_spacing_m, n_arc)
    g = np.asarray(goal_xy, float)
    s = np.asarray(start_xy, float)

    def keep(v, cvx):
        gap_goal = _point_poly_distance(g, v) - goal_radius_m
        inside_start = _point_poly_distance(s, v) <= 0.0
        return gap_goal > 0.0 and not inside_start

    convex = [v for v in convex if keep(v, True)]
    other = [v for v in other if keep(v, False)]
    vg = VisibilityGraph(convex, other, g)
    return max(float(vg.distance_m(s[None, :])[0]) - goal_radius_m, 0.0)


def _point_poly_distance(p: np.ndarray, v: np.ndarray) -> float:
    """Distance [m] from ``p`` to polygon ``v`` (0 inside)."""
    from locopower.planning.core.world import Polygon

    if bool(Polygon(tuple(map(tuple, v))).contains_or_near(p[None, :], 0.0)[0]):
        return 0.0
    a = v
    b = np.roll(v, -1, axis=0)
    e = b - a
    u = np.clip(((p - a) * e).sum(axis=1) / (e * e).sum(axis=1), 0.0, 1.0)
    return float(np.min(np.linalg.norm(p - (a + u[:, None] * e), axis=1)))
