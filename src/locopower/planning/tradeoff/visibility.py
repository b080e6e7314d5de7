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

import itertools
import math
import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Obstacles", "VisibilityBound", "relaxed_obstacles", "shortest_length_m",
           "shortest_path_bound"]  # fmt: skip

_CHUNK = 1 << 16  # segments tested against the discs at once
_COMPILED_FROM = 2_000_000  # segment-disc pairs from which the compiled loop is used


@dataclass(frozen=True, eq=False)
class _Blocker:
    """A convex polygon (counter-clockwise vertices ``(k, 2)``) with its edge normals and the
    projections' extent per normal, for the separating-axis test."""

    verts: np.ndarray
    normals: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    centre: np.ndarray
    radius: float


def _blocker(v: np.ndarray) -> _Blocker:
    v = np.asarray(v, float)
    area2 = float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))
    if area2 < 0:
        v = v[::-1]
    e = np.roll(v, -1, axis=0) - v
    keep = np.hypot(e[:, 0], e[:, 1]) > 0
    n = np.stack([e[keep, 1], -e[keep, 0]], axis=1)  # outward for counter-clockwise
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    proj = v @ n.T
    c = 0.5 * (v.min(axis=0) + v.max(axis=0))
    return _Blocker(v, n, proj.min(axis=0), proj.max(axis=0), c,
                    float(np.max(np.linalg.norm(v - c, axis=1))))  # fmt: skip


@dataclass(frozen=True, eq=False)
class _Unit:
    """One polygon's relaxed obstacles: discs ``(k, 3)`` (its vertices, radius ``rho`` when
    convex, else 0), convex blockers, and the polygon itself when it is not convex."""

    discs: np.ndarray
    blockers: tuple[_Blocker, ...]
    concave: np.ndarray | None


@dataclass(frozen=True, eq=False)
class Obstacles:
    """The relaxed obstacles of a world (module docstring), in *units* (one circle or one
    polygon: what the lazy search adds at once): units ``0 .. nc - 1`` the circles, then the
    polygons (their discs and blockers built when first needed, :meth:`unit`).

    Attributes
    ----------
    circles
        ``(nc, 3)``: centre ``x, y`` [m] and radius ``R + rho`` [m].
    polygons
        Vertex arrays ``(k, 2)`` [m] of the polygons.
    poly_bounds
        ``(np, 3)``: a disc holding each inflated polygon (centre, radius [m]).
    rho
        The inflation [m].
    """

    circles: np.ndarray
    polygons: tuple[np.ndarray, ...]
    poly_bounds: np.ndarray
    rho: float
    _units: dict = field(default_factory=dict, repr=False)

    @property
    def n_units(self) -> int:
        return self.circles.shape[0] + len(self.polygons)

    def unit(self, k: int) -> _Unit:
        """The relaxed obstacles of polygon unit ``k`` (``k >= nc``)."""
        u = self._units.get(k)
        if u is None:
            u = _polygon_unit(self.polygons[k - self.circles.shape[0]], self.rho)
            self._units[k] = u
        return u

    def gather(self, units: np.ndarray):
        """``(discs (k, 3), blockers, concave polygons)`` of the units where ``units`` (bool,
        ``(n_units,)``) is true."""
        nc = self.circles.shape[0]
        parts = [self.circles[units[:nc]]]
        blockers: list[_Blocker] = []
        concave: list[np.ndarray] = []
        for k in np.flatnonzero(units[nc:]) + nc:
            u = self.unit(int(k))
            parts.append(u.discs)
            blockers += u.blockers
            if u.concave is not None:
                concave.append(u.concave)
        return np.vstack(parts), tuple(blockers), tuple(concave)


def _polygon_unit(v: np.ndarray, rho: float) -> _Unit:
    if _convex(v):
        b = _blocker(v)  # counter-clockwise, outward normals (edge q: vertex q to q + 1)
        if rho > 0:
            k = len(b.verts)
            pts = [b.verts[q] + rho * b.normals[q - 1] for q in range(k)]
            pts += [b.verts[q] + rho * b.normals[q] for q in range(k)]
            b = _blocker(_hull(np.array(pts)))
        discs = np.column_stack([v, np.full(len(v), rho)])
        return _Unit(discs, (b,), None)
    tris = tuple(_blocker(t) for t in _ear_clip(v))
    return _Unit(np.column_stack([v, np.zeros(len(v))]), tris, v)


def _convex(v: np.ndarray) -> bool:
    e = np.roll(v, -1, axis=0) - v
    cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    return bool(np.all(cross >= -1e-12) or np.all(cross <= 1e-12))


def _ear_clip(v: np.ndarray) -> list[np.ndarray]:
    """Triangles ``(3, 2)`` of a simple polygon ``v (k, 2)`` (ear clipping, O(k^3))."""
    pts = [tuple(p) for p in v]
    area2 = sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(pts, pts[1:] + pts[:1], strict=True))
    if area2 < 0:
        pts = pts[::-1]

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    out = []
    idx = list(range(len(pts)))
    guard = 0
    while len(idx) > 3 and guard < 10 * len(pts) ** 2:
        guard += 1
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = pts[i0], pts[i1], pts[i2]
            if cross(a, b, c) <= 0:
                continue  # reflex or flat: not an ear
            inside = any(
                cross(a, b, pts[q]) >= 0 and cross(b, c, pts[q]) >= 0 and cross(c, a, pts[q]) >= 0
                for q in idx
                if q not in (i0, i1, i2)
            )
            if not inside:
                out.append(np.array([a, b, c]))
                del idx[k]
                break
        else:
            break  # no ear found (degenerate input): the rest is left out (a relaxation)
    if len(idx) == 3:
        out.append(np.array([pts[i] for i in idx]))
    return out


def relaxed_obstacles(world, check_spacing_m: float = 0.0) -> Obstacles:
    """The obstacle subsets of the module docstring for a
    :class:`~locopower.planning.core.world.PlanarWorld`."""
    rho = max(float(world.body_radius_m) - 0.5 * float(check_spacing_m), 0.0)
    c = np.asarray(world.circles, float).reshape(-1, 3).copy()
    c[:, 2] += rho
    c = c[c[:, 2] > 0]
    polys = tuple(np.asarray(p.vertices, float) for p in world.polygons)
    bounds = np.zeros((len(polys), 3))
    for k, v in enumerate(polys):
        mid = 0.5 * (v.min(axis=0) + v.max(axis=0))
        bounds[k, :2] = mid
        bounds[k, 2] = float(np.sqrt(((v - mid) ** 2).sum(axis=1)).max()) * (1 + 1e-9) + rho
    return Obstacles(c, polys, bounds, rho)


def _strictly_inside(p: np.ndarray, v: np.ndarray, tol: float) -> np.ndarray:
    """``(k,)``: whether each point ``p (k, 2)`` is inside polygon ``v`` (even-odd) and farther
    than ``tol`` from its boundary."""
    a, b = v, np.roll(v, -1, axis=0)
    px, py = p[:, 0:1], p[:, 1:2]
    ax, ay, bx, by = a[:, 0], a[:, 1], b[:, 0], b[:, 1]
    crosses = (ay > py) != (by > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        xint = ax + (py - ay) * (bx - ax) / (by - ay)
    inside = np.logical_xor.reduce(crosses & (px < xint), axis=1)
    ex, ey = bx - ax, by - ay
    u = np.clip(((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
    d2 = ((px - (ax + u * ex)) ** 2 + (py - (ay + u * ey)) ** 2).min(axis=1)
    return inside & (d2 > tol * tol)


def _seg_concave_blocked(a, b, polys, tol) -> np.ndarray:
    """``(m,)``: whether the midpoint of segment ``a[i] -> b[i]`` lies strictly inside one of
    the polygons ``polys`` (a segment along a diagonal of their triangulations)."""
    out = np.zeros(a.shape[0], dtype=bool)
    mid = 0.5 * (a + b)
    for v in polys:
        lo, hi = v.min(axis=0), v.max(axis=0)
        near = np.flatnonzero(np.all((mid > lo) & (mid < hi), axis=1) & ~out)
        if near.size:
            out[near] |= _strictly_inside(mid[near], v, tol)
    return out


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


# --- blocking tests ----------------------------------------------------------------------------
def _seg_disc_blocked(a, b, discs, tol) -> np.ndarray:
    """``(m,)``: whether segment ``a[i] -> b[i]`` enters the interior of some disc."""
    out = np.zeros(a.shape[0], dtype=bool)
    if not discs.shape[0]:
        return out
    try:  # the compiled loop pays numba's start-up (about a second) once per process
        if a.shape[0] * discs.shape[0] < _COMPILED_FROM:
            raise ImportError
        from locopower.planning.tradeoff.visibility_kernel import segments_enter_discs
    except ImportError:  # small or no numba: the same test in NumPy
        pass
    else:
        return segments_enter_discs(np.ascontiguousarray(a, float),
                                    np.ascontiguousarray(b, float),
                                    np.ascontiguousarray(discs, float), float(tol))  # fmt: skip
    c, r = discs[:, :2], discs[:, 2]
    step = max(1, _CHUNK // discs.shape[0])
    for s in range(0, a.shape[0], step):
        aa, bb = a[s : s + step], b[s : s + step]
        d = bb - aa
        len2 = (d * d).sum(axis=1)
        rel = c[None, :, :] - aa[:, None, :]  # (m, k, 2)
        t = (rel * d[:, None, :]).sum(axis=2) / np.where(len2 > 0, len2, 1.0)[:, None]
        np.clip(t, 0.0, 1.0, out=t)
        q = rel - t[:, :, None] * d[:, None, :]
        dist2 = (q * q).sum(axis=2)
        lim = r - tol
        out[s : s + aa.shape[0]] = np.any((lim > 0) & (dist2 < lim * lim), axis=1)
    return out


class _OverBudget(Exception):
    """A round of the lazy search passed its deadline (its result is dropped)."""


def _check(deadline: float) -> None:
    if time.perf_counter() > deadline:
        raise _OverBudget


def _seg_blocker_blocked(a, b, blockers, tol, deadline: float = math.inf) -> np.ndarray:
    """``(m,)``: whether segment ``a[i] -> b[i]`` enters some convex blocker's interior."""
    out = np.zeros(a.shape[0], dtype=bool)
    if not blockers:
        return out
    d = b - a
    len2 = (d * d).sum(axis=1)
    nrm = np.stack([-d[:, 1], d[:, 0]], axis=1)
    ln = np.sqrt(len2)
    nz = ln > 0
    nrm[nz] /= ln[nz, None]
    for p in blockers:
        _check(deadline)
        t = np.clip(((p.centre - a) * d).sum(axis=1) / np.where(len2 > 0, len2, 1.0), 0.0, 1.0)
        gap = np.linalg.norm(a + t[:, None] * d - p.centre, axis=1)
        near = np.flatnonzero((gap < p.radius) & ~out)
        if not near.size:
            continue
        pa = a[near] @ p.normals.T
        pb = b[near] @ p.normals.T
        sep = np.any((np.maximum(pa, pb) <= p.lo + tol) | (np.minimum(pa, pb) >= p.hi - tol),
                     axis=1)  # fmt: skip
        side = p.verts @ nrm[near].T - np.einsum("ij,ij->i", a[near], nrm[near])[None, :]
        sep |= np.all(side >= -tol, axis=0) | np.all(side <= tol, axis=0)
        out[near] |= ~sep
    return out


def _points_in_blockers(p, blockers, tol) -> np.ndarray:
    """``(k,)``: whether each point ``(k, 2)`` is strictly inside one of the convex blockers."""
    inside = np.zeros(p.shape[0], dtype=bool)
    for b in blockers:
        inside |= np.all(p @ b.normals.T < b.hi - tol, axis=1)
    return inside


def _seg_disc_hits(a, b, discs, tol) -> np.ndarray:
    """``(k,)``: whether some segment ``a[i] -> b[i]`` enters the interior of disc ``k``."""
    if not discs.shape[0] or not a.shape[0]:
        return np.zeros(discs.shape[0], dtype=bool)
    c, r = discs[:, :2], discs[:, 2]
    d = b - a
    len2 = (d * d).sum(axis=1)
    rel = c[None, :, :] - a[:, None, :]
    t = np.clip((rel * d[:, None, :]).sum(axis=2) / np.where(len2 > 0, len2, 1.0)[:, None],
                0.0, 1.0)  # fmt: skip
    q = rel - t[:, :, None] * d[:, None, :]
    lim = r - tol
    return np.any((lim > 0) & ((q * q).sum(axis=2) < lim * lim), axis=0)


def _pts_disc_hits(p, discs, tol) -> np.ndarray:
    """``(k,)``: whether some point ``p (q, 2)`` is strictly inside disc ``k``."""
    if not discs.shape[0] or not p.shape[0]:
        return np.zeros(discs.shape[0], dtype=bool)
    d2 = ((p[:, None, :] - discs[None, :, :2]) ** 2).sum(axis=2)
    lim = discs[:, 2] - tol
    return np.any((lim > 0) & (d2 < lim * lim), axis=0)


def _units_hit(pts, arcs, obs: Obstacles, skip: np.ndarray, tol) -> np.ndarray:
    """Units not in ``skip`` whose obstacles the path (segments between ``pts``, and the arc
    samples ``arcs``) enters."""
    hit = np.zeros(obs.n_units, dtype=bool)
    if len(pts) < 2:
        return hit
    a, b = pts[:-1], pts[1:]
    nc = obs.circles.shape[0]
    cand = np.flatnonzero(~skip[:nc])
    c = obs.circles[cand]
    hit[cand[_seg_disc_hits(a, b, c, tol) | _pts_disc_hits(arcs, c, tol)]] = True
    cand = np.flatnonzero(~skip[nc:])
    pb = obs.poly_bounds[cand]
    near = _seg_disc_hits(a, b, pb, -tol) | _pts_disc_hits(arcs, pb, -tol)
    for k in cand[near] + nc:
        u = obs.unit(int(k))
        if (
            _seg_disc_hits(a, b, u.discs, tol).any()
            or _pts_disc_hits(arcs, u.discs, tol).any()
            or _seg_blocker_blocked(a, b, u.blockers, tol).any()
            or _points_in_blockers(arcs, u.blockers, tol).any()
            or (u.concave is not None and _seg_concave_blocked(a, b, (u.concave,), tol).any())
        ):
            hit[k] = True
    return hit


# --- the graph ---------------------------------------------------------------------------------
def _bitangents(discs: np.ndarray):
    """Every tangent segment between two discs: ``(i, j, p_i (m, 2), p_j (m, 2))``."""
    k = discs.shape[0]
    i, j = np.triu_indices(k, k=1)
    ci, cj = discs[i, :2], discs[j, :2]
    ri, rj = discs[i, 2], discs[j, 2]
    delta = cj - ci
    dist = np.hypot(delta[:, 0], delta[:, 1])
    ok = dist > 0
    i, j, ci, cj, ri, rj, delta, dist = (x[ok] for x in (i, j, ci, cj, ri, rj, delta, dist))
    u = delta / dist[:, None]
    uperp = np.stack([-u[:, 1], u[:, 0]], axis=1)
    out_i, out_j, out_pi, out_pj = [], [], [], []
    for s2 in (1.0, -1.0):
        cosp = (s2 * rj - ri) / dist
        for sgn in (1.0, -1.0):
            good = np.abs(cosp) <= 1.0
            # points: one tangent line (the four coincide); a point and a disc: two
            if s2 < 0:
                good &= rj > 0
                good &= ri > 0
            if sgn < 0:
                good &= (ri > 0) | (rj > 0)
            if not good.any():
                continue
            c = cosp[good]
            sn = np.sqrt(np.maximum(1.0 - c * c, 0.0))
            n = c[:, None] * u[good] + (sgn * sn)[:, None] * uperp[good]
            out_i.append(i[good])
            out_j.append(j[good])
            out_pi.append(ci[good] - ri[good, None] * n)
            out_pj.append(cj[good] - (s2 * rj[good])[:, None] * n)
    if not out_i:
        z = np.zeros(0, np.int64)
        return z, z, np.zeros((0, 2)), np.zeros((0, 2))
    return (np.concatenate(out_i), np.concatenate(out_j), np.concatenate(out_pi),
            np.concatenate(out_pj))  # fmt: skip


def _arcs_blocked(disc, t0, dt, discs, blockers, tol) -> np.ndarray:
    """``(a,)``: whether the arc of disc ``disc[q]`` (row of ``discs``, whose first two rows are
    the start and the goal) from angle ``t0[q]`` counter-clockwise by ``dt[q]`` has one of five
    sample points strictly inside another disc or a blocker (then no path follows it). Only
    the discs and blockers that overlap the arc's disc are tested."""
    out = np.zeros(disc.size, dtype=bool)
    if not disc.size or (discs.shape[0] <= 3 and not blockers):
        return out
    frac = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    t = t0[:, None] + dt[:, None] * frac[None, :]
    c, r = discs[disc, :2], discs[disc, 2]
    pts = c[:, None, :] + r[:, None, None] * np.stack([np.cos(t), np.sin(t)], axis=2)  # (a, 5, 2)
    # overlapping pairs of discs (d, q), d != q, q a real disc (row >= 2)
    k = discs.shape[0]
    from scipy.spatial import cKDTree

    tree = cKDTree(discs[:, :2])
    rmax = float(discs[:, 2].max())
    pairs = tree.query_pairs(2.0 * rmax, output_type="ndarray")
    if pairs.size:
        pd = np.concatenate([pairs[:, 0], pairs[:, 1]])
        pq = np.concatenate([pairs[:, 1], pairs[:, 0]])
        gap = np.hypot(*(discs[pd, :2] - discs[pq, :2]).T)
        keep = (gap < discs[pd, 2] + discs[pq, 2]) & (pq >= 2) & (discs[pq, 2] > tol)
        pd, pq = pd[keep], pq[keep]
        order = np.argsort(pd, kind="stable")
        pd, pq = pd[order], pq[order]
        counts = np.bincount(pd, minlength=k)
        first = np.concatenate([[0], np.cumsum(counts)[:-1]])
        cnt = counts[disc]
        total = int(cnt.sum())
        if total:
            arc_rep = np.repeat(np.arange(disc.size), cnt)
            within = np.arange(total) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            q = pq[first[disc][arc_rep] + within]
            lim = discs[q, 2] - tol
            d2 = ((pts[arc_rep] - discs[q, None, :2]) ** 2).sum(axis=2)  # (total, 5)
            hit = np.any(d2 < (lim * lim)[:, None], axis=1)
            out[arc_rep[hit]] = True
    for b in blockers:
        near = np.flatnonzero(~out & (np.hypot(*(c - b.centre).T) < r + b.radius))
        if near.size:
            inside = _points_in_blockers(pts[near].reshape(-1, 2), (b,), tol)
            out[near] |= inside.reshape(-1, frac.size).any(axis=1)
    return out


def _shortest(obs_discs, blockers, concave, start, goal, tol, deadline: float = math.inf):
    """Shortest path start -> goal among ``obs``: ``(length, points (p, 2), arc samples (q, 2))``
    (``inf`` and empty arrays when there is none)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    discs = np.vstack([[start[0], start[1], 0.0], [goal[0], goal[1], 0.0], obs_discs])
    i, j, pi, pj = _bitangents(discs)
    _check(deadline)
    blocked = _seg_disc_blocked(pi, pj, discs[2:], tol)
    free = ~blocked
    _check(deadline)
    if blockers:
        idx = np.flatnonzero(free)
        free[idx] = ~_seg_blocker_blocked(pi[idx], pj[idx], blockers, tol, deadline)
    if concave:
        idx = np.flatnonzero(free)
        free[idx] = ~_seg_concave_blocked(pi[idx], pj[idx], concave, tol)
    i, j, pi, pj = i[free], j[free], pi[free], pj[free]
    m = i.size
    # vertices: 0 .. m - 1 the i ends, m .. 2m - 1 the j ends; 2m the source, 2m + 1 the sink
    node_disc = np.concatenate([i, j])
    node_pt = np.vstack([pi, pj])
    rows = [np.arange(m)]
    cols = [np.arange(m) + m]
    w = [np.maximum(np.hypot(*(pj - pi).T), 1e-300)]
    order = np.argsort(node_disc, kind="stable")
    nd = node_disc[order]
    starts = np.flatnonzero(np.r_[True, nd[1:] != nd[:-1]])
    ends = np.r_[starts[1:], nd.size]
    arc_a, arc_b, arc_w, arc_disc, arc_t0, arc_dt = [], [], [], [], [], []
    for s, e in zip(starts, ends, strict=True):
        ids = order[s:e]
        dsc = nd[s]
        if dsc < 2:  # the start or the goal: joined to the source or sink at no cost
            rows.append(np.full(ids.size, 2 * m + dsc))
            cols.append(ids)
            w.append(np.full(ids.size, 1e-300))
            continue
        if ids.size < 2:
            continue
        c, r = discs[dsc, :2], discs[dsc, 2]
        ang = np.arctan2(node_pt[ids, 1] - c[1], node_pt[ids, 0] - c[0])
        o = np.argsort(ang)
        ids, ang = ids[o], ang[o]
        gaps = np.diff(np.r_[ang, ang[0] + 2 * math.pi])  # counter-clockwise to the next
        arc_a.append(ids)
        arc_b.append(np.roll(ids, -1))
        arc_w.append(np.maximum(gaps * r, 1e-300))
        arc_disc.append(np.full(ids.size, dsc))
        arc_t0.append(ang)
        arc_dt.append(gaps)
    _check(deadline)
    if arc_a:
        a_, b_, w_ = np.concatenate(arc_a), np.concatenate(arc_b), np.concatenate(arc_w)
        ok = ~_arcs_blocked(np.concatenate(arc_disc), np.concatenate(arc_t0),
                            np.concatenate(arc_dt), discs, blockers, tol)  # fmt: skip
        rows.append(a_[ok])
        cols.append(b_[ok])
        w.append(w_[ok])
    n = 2 * m + 2
    g = coo_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))),
                   shape=(n, n)).tocsr()  # fmt: skip
    dist, pred = dijkstra(g, directed=False, indices=2 * m, return_predecessors=True)
    length = float(dist[2 * m + 1])
    if not math.isfinite(length):
        return math.inf, np.zeros((0, 2)), np.zeros((0, 2))
    seq = []
    v = int(pred[2 * m + 1])
    while v >= 0 and v != 2 * m:
        seq.append(v)
        v = int(pred[v])
    seq.reverse()
    pts = node_pt[seq]
    arcs = []
    for a, b in itertools.pairwise(seq):
        dsc = node_disc[a]
        if dsc == node_disc[b] and dsc >= 2 and discs[dsc, 2] > 0:
            c, r = discs[dsc, :2], discs[dsc, 2]
            a0 = math.atan2(*(node_pt[a] - c)[::-1])
            a1 = math.atan2(*(node_pt[b] - c)[::-1])
            da = (a1 - a0 + math.pi) % (2 * math.pi) - math.pi  # the arc used (< pi: shorter)
            t = a0 + da * np.linspace(0.0, 1.0, 9)[1:-1]
            arcs.append(c + r * np.stack([np.cos(t), np.sin(t)], axis=1))
    return length, pts, (np.vstack(arcs) if arcs else np.zeros((0, 2)))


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
                        check_spacing_m: float = 0.0,
                        time_budget_s: float | None = None) -> VisibilityBound:  # fmt: skip
    """Lower bound on the length of every path of the disc robot from ``start_xy`` to the
    goal disc that is collision-checked at most ``check_spacing_m`` apart (module docstring).
    ``time_budget_s``: stop adding obstacles after this long (the bound then holds for the
    subset used; ``None``: until exact)."""
    import scipy.sparse.csgraph  # noqa: F401  (its import is not part of the budget)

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
        gaps_g = [_point_blocker_gap(g, b) for b in u.blockers]
        gaps_s = [_point_blocker_gap(s, b) for b in u.blockers]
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
    while True:
        rounds += 1
        t_round = time.perf_counter()
        deadline = math.inf if time_budget_s is None or rounds == 1 else t0 + time_budget_s
        try:  # (the first round, the straight line among no obstacle, always completes)
            length, pts, arcs = _shortest(*obs.gather(used), s, g, tol, deadline)
        except _OverBudget:
            return VisibilityBound(max(last - goal_radius_m, 0.0), False, int(last_used),
                                   int(keep.sum()), rounds - 1)  # fmt: skip
        hits = np.zeros(obs.n_units, bool)
        if math.isfinite(length):
            hits = _units_hit(pts, arcs, obs, used | drop, tol)
        now = time.perf_counter()
        # stop when the next round would end past the budget: its graph has (m'/m)^2 times
        # the tangents, each tested against (m'/m) times the discs
        m_now = 2 + int(used[:nc].sum()) + 5 * int(used[nc:].sum())
        m_next = m_now + int(hits[:nc].sum()) + 5 * int(hits[nc:].sum())
        grow = (m_next / m_now) ** 3 if m_now >= 20 else 2.0  # (small graphs: overheads)
        over = time_budget_s is not None and now + grow * (now - t_round) - t0 > time_budget_s
        if not hits.any() or over:
            return VisibilityBound(max(length - goal_radius_m, 0.0), not hits.any(),
                                   int(used.sum()), int(keep.sum()), rounds)  # fmt: skip
        last, last_used = length, used.sum()
        used |= hits


def _point_blocker_gap(p: np.ndarray, b: _Blocker) -> float:
    """Distance [m] from ``p`` to the convex blocker ``b`` (0 inside)."""
    proj = b.normals @ p
    if np.all(proj <= b.hi):
        return 0.0
    a = b.verts
    e = np.roll(a, -1, axis=0) - a
    u = np.clip(((p - a) * e).sum(axis=1) / np.maximum((e * e).sum(axis=1), 1e-300), 0.0, 1.0)
    return float(np.min(np.linalg.norm(p - (a + u[:, None] * e), axis=1)))


def shortest_length_m(world, start_xy, goal_xy, goal_radius_m: float,
                      check_spacing_m: float = 0.0) -> float:  # fmt: skip
    """:func:`shortest_path_bound`'s length [m], exact (no time budget)."""
    return shortest_path_bound(world, start_xy, goal_xy, goal_radius_m, check_spacing_m).length_m
