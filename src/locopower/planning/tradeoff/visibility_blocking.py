"""Blocking tests of the visibility bound (:mod:`.visibility`): whether tangent segments, arcs
and points enter the interior of a disc, a convex blocker or a non-convex polygon, and which
obstacle units a path enters. Any doubt (round-off within ``tol``) counts as free, so the bound
can only get shorter. Also the time budget's deadline check (:class:`OverBudget`)."""

from __future__ import annotations

import math
import time

import numpy as np

from locopower.planning.tradeoff.visibility_obstacles import Obstacles

__all__ = [
    "OverBudget",
    "arcs_blocked",
    "check_deadline",
    "seg_blocker_blocked",
    "seg_concave_blocked",
    "seg_disc_blocked",
    "units_hit",
]

_CHUNK = 1 << 16  # segments tested against the discs at once
_COMPILED_FROM = 2_000_000  # segment-disc pairs from which the compiled loop is used
_DENSE_PAIRS_UP_TO = 300  # discs up to which overlapping pairs are found without a k-d tree


class OverBudget(Exception):
    """A round of the lazy search passed its deadline (its result is dropped)."""


def check_deadline(deadline: float) -> None:
    if time.perf_counter() > deadline:
        raise OverBudget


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


def seg_concave_blocked(a, b, polys, tol) -> np.ndarray:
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


def seg_disc_blocked(a, b, discs, tol, deadline: float = math.inf,
                     compiled: bool = True) -> np.ndarray:  # fmt: skip
    """``(m,)``: whether segment ``a[i] -> b[i]`` enters the interior of some disc (the NumPy
    loop checks ``deadline`` per chunk; ``compiled`` false: never the compiled loop, whose
    first call in a process costs numba's start-up)."""
    out = np.zeros(a.shape[0], dtype=bool)
    if not discs.shape[0]:
        return out
    try:  # the compiled loop pays numba's start-up (about a second) once per process
        if not compiled or a.shape[0] * discs.shape[0] < _COMPILED_FROM:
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
        check_deadline(deadline)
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


def _stacked(blockers):
    """The blockers' arrays padded to one shape: centres ``(n, 2)``, radii ``(n,)``, normals
    ``(n, K, 2)`` (padding: zero normals with ``lo = -inf``, ``hi = inf``: never separate, never
    bound), ``lo``, ``hi`` ``(n, K)``, vertices ``(n, V, 2)`` (padding: the first vertex again)."""
    n = len(blockers)
    k = max(len(b.normals) for b in blockers)
    kv = max(len(b.verts) for b in blockers)
    nrm = np.zeros((n, k, 2))
    lo = np.full((n, k), -np.inf)
    hi = np.full((n, k), np.inf)
    verts = np.empty((n, kv, 2))
    for q, b in enumerate(blockers):
        e = len(b.normals)
        nrm[q, :e], lo[q, :e], hi[q, :e] = b.normals, b.lo, b.hi
        verts[q, : len(b.verts)] = b.verts
        verts[q, len(b.verts) :] = b.verts[0]
    centre = np.array([b.centre for b in blockers]).reshape(n, 2)
    radius = np.array([b.radius for b in blockers], float)
    return centre, radius, nrm, lo, hi, verts


def seg_blocker_blocked(a, b, blockers, tol, deadline: float = math.inf) -> np.ndarray:
    """``(m,)``: whether segment ``a[i] -> b[i]`` enters some convex blocker's interior (a
    separating-axis test: the blocker's edge normals and the segment's normal), for the
    segment-blocker pairs whose segment comes within the blocker's bounding circle."""
    out = np.zeros(a.shape[0], dtype=bool)
    if not blockers or not a.shape[0]:
        return out
    check_deadline(deadline)
    centre, radius, nrm_b, lo, hi, verts = _stacked(blockers)
    d = b - a
    len2 = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
    inv = 1.0 / np.where(len2 > 0, len2, 1.0)
    rx = centre[None, :, 0] - a[:, 0:1]  # (m, n)
    ry = centre[None, :, 1] - a[:, 1:2]
    t = np.clip((rx * d[:, 0:1] + ry * d[:, 1:2]) * inv[:, None], 0.0, 1.0)
    qx, qy = rx - t * d[:, 0:1], ry - t * d[:, 1:2]
    si, bi = np.nonzero(qx * qx + qy * qy < (radius * radius)[None, :])
    if not si.size:
        return out
    check_deadline(deadline)
    nb = nrm_b[bi]  # (P, K, 2)
    pa = nb[:, :, 0] * a[si, 0:1] + nb[:, :, 1] * a[si, 1:2]
    pb = nb[:, :, 0] * b[si, 0:1] + nb[:, :, 1] * b[si, 1:2]
    sep = np.any((np.maximum(pa, pb) <= lo[bi] + tol) | (np.minimum(pa, pb) >= hi[bi] - tol),
                 axis=1)  # fmt: skip
    ln = np.sqrt(len2[si])
    ln = np.where(ln > 0, ln, 1.0)
    nx, ny = -d[si, 1] / ln, d[si, 0] / ln
    v = verts[bi]
    side = (v[:, :, 0] - a[si, 0:1]) * nx[:, None] + (v[:, :, 1] - a[si, 1:2]) * ny[:, None]
    sep |= np.all(side >= -tol, axis=1) | np.all(side <= tol, axis=1)
    out[si[~sep]] = True
    return out


def _points_in_blockers(p, blockers, tol) -> np.ndarray:
    """``(k,)``: whether each point ``(k, 2)`` is strictly inside one of the convex blockers."""
    inside = np.zeros(p.shape[0], dtype=bool)
    if not blockers or not p.shape[0]:
        return inside
    centre, radius, nrm_b, _, hi, _ = _stacked(blockers)
    dx = p[:, 0:1] - centre[None, :, 0]
    dy = p[:, 1:2] - centre[None, :, 1]
    pi, bi = np.nonzero(dx * dx + dy * dy < (radius * radius)[None, :])
    if pi.size:
        nb = nrm_b[bi]
        proj = nb[:, :, 0] * p[pi, 0:1] + nb[:, :, 1] * p[pi, 1:2]
        inside[pi[np.all(proj < hi[bi] - tol, axis=1)]] = True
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


def units_hit(pts, arcs, obs: Obstacles, skip: np.ndarray, tol, deadline: float = math.inf,
              exact_polygons: bool = True) -> np.ndarray:  # fmt: skip
    """Units not in ``skip`` whose obstacles the path (segments between ``pts``, and the arc
    samples ``arcs``) enters (:class:`OverBudget` past ``deadline``); ``exact_polygons``
    false: every polygon whose bounding disc the path enters counts (a superset, cheap)."""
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
    if not exact_polygons:
        hit[cand[near] + nc] = True
        return hit
    for k in cand[near] + nc:
        check_deadline(deadline)
        u = obs.unit(int(k))
        if (
            _seg_disc_hits(a, b, u.discs, tol).any()
            or _pts_disc_hits(arcs, u.discs, tol).any()
            or seg_blocker_blocked(a, b, u.blockers, tol).any()
            or _points_in_blockers(arcs, u.blockers, tol).any()
            or (u.concave is not None and seg_concave_blocked(a, b, (u.concave,), tol).any())
        ):
            hit[k] = True
    return hit


def arcs_blocked(disc, t0, dt, discs, blockers, tol) -> np.ndarray:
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
    rmax = float(discs[:, 2].max())
    if k <= _DENSE_PAIRS_UP_TO:  # all pairs at once (no SciPy import for a few discs)
        ii, jj = np.triu_indices(k, 1)
        near = np.hypot(*(discs[ii, :2] - discs[jj, :2]).T) <= 2.0 * rmax
        pairs = np.column_stack([ii[near], jj[near]])
    else:
        from scipy.spatial import cKDTree

        pairs = cKDTree(discs[:, :2]).query_pairs(2.0 * rmax, output_type="ndarray")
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
