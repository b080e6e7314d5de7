"""The relaxed obstacles of the visibility bound (:mod:`.visibility`'s docstring says which
subsets and why they give a lower bound): circles inflated by ``rho``; convex polygons as the
discs of their vertices and their inflated, corner-cut hull; non-convex polygons as their
ear-clipping triangles. Built per *unit* (one circle or one polygon), lazily."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Obstacles", "point_blocker_gap", "relaxed_obstacles"]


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
        """``(discs (k, 3), blockers, concave polygons, groups (k,))`` of the units where
        ``units`` (bool, ``(n_units,)``) is true; ``groups[q]`` is the unit number of disc
        ``q`` when it belongs to a convex polygon (whose discs and blocker make one convex
        obstacle), else -1."""
        nc = self.circles.shape[0]
        parts = [self.circles[units[:nc]]]
        groups = [np.full(parts[0].shape[0], -1, np.int64)]
        blockers: list[_Blocker] = []
        concave: list[np.ndarray] = []
        for k in np.flatnonzero(units[nc:]) + nc:
            u = self.unit(int(k))
            parts.append(u.discs)
            groups.append(np.full(u.discs.shape[0], -1 if u.concave is not None else k))
            blockers += u.blockers
            if u.concave is not None:
                concave.append(u.concave)
        return np.vstack(parts), tuple(blockers), tuple(concave), np.concatenate(groups)


def _polygon_unit(v: np.ndarray, rho: float) -> _Unit:
    if _convex(v):
        b = _blocker(v)  # counter-clockwise, outward normals (edge q: vertex q to q + 1)
        if rho > 0 and len(b.normals) == len(b.verts):
            # each vertex pushed out along its two edge normals, in order: already convex
            # and counter-clockwise (the polygon inflated by rho with its corners cut)
            pts = np.empty((2 * len(b.verts), 2))
            pts[0::2] = b.verts + rho * np.roll(b.normals, 1, axis=0)
            pts[1::2] = b.verts + rho * b.normals
            b = _blocker(pts)
        elif rho > 0:  # repeated vertices: the hull of the pushed points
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
    if polys:  # all at once: every vertex in one array, reduced per polygon
        lens = np.array([len(v) for v in polys])
        starts = np.r_[0, np.cumsum(lens)[:-1]]
        allv = np.concatenate(polys)
        mid = 0.5 * (np.minimum.reduceat(allv, starts) + np.maximum.reduceat(allv, starts))
        bounds[:, :2] = mid
        far = np.maximum.reduceat(np.hypot(*(allv - np.repeat(mid, lens, axis=0)).T), starts)
        bounds[:, 2] = far * (1 + 1e-9) + rho
    return Obstacles(c, polys, bounds, rho)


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


def point_blocker_gap(p: np.ndarray, b: _Blocker) -> float:
    """Distance [m] from ``p`` to the convex blocker ``b`` (0 inside)."""
    proj = b.normals @ p
    if np.all(proj <= b.hi):
        return 0.0
    a = b.verts
    e = np.roll(a, -1, axis=0) - a
    u = np.clip(((p - a) * e).sum(axis=1) / np.maximum((e * e).sum(axis=1), 1e-300), 0.0, 1.0)
    return float(np.min(np.linalg.norm(p - (a + u[:, None] * e), axis=1)))
