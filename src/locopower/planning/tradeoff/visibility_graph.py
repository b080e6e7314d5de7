"""The tangent visibility graph of the bound (:mod:`.visibility`): the bitangent segments of the
discs, the arcs between angularly adjacent tangent points of a disc, the blocked ones removed
(:mod:`.visibility_blocking`), and the shortest path through it (Dijkstra: SciPy's on large
graphs, a binary heap in Python on small ones, where importing ``scipy.sparse.csgraph``, about
0.3 s, would cost more than the whole search and double a small plan's process time)."""

from __future__ import annotations

import itertools
import math

import numpy as np

from locopower.planning.tradeoff.visibility_blocking import (
    arcs_blocked,
    check_deadline,
    seg_blocker_blocked,
    seg_concave_blocked,
    seg_disc_blocked,
)

__all__ = ["SMALL_GRAPH_VERTICES", "graph_shortest_path"]

#: Graphs of at most this many vertices are searched without SciPy (:func:`_dijkstra_small`;
#: a few milliseconds at this size).
SMALL_GRAPH_VERTICES = 4000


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


def _supporting(i, j, pi, pj, discs, groups, tol) -> np.ndarray:
    """``(m,)``: whether the line of each tangent ``pi -> pj`` (of discs ``i``, ``j``) leaves
    every disc of the convex obstacle of disc ``i`` on one side, and likewise for ``j``
    (``groups``: a convex obstacle's number per disc, -1 for a disc that is its own).

    A tangent that fails cannot be on a shortest path (it is the reduced visibility graph's
    rule): its end ``p`` on disc ``i`` lies either inside the convex obstacle ``A`` of that
    disc (then the segment enters ``A``'s interior) or on ``A``'s boundary, where ``A``,
    convex and holding the disc, has the disc's tangent line as its supporting line, so all
    of ``A`` is on one side of it. Only a side crossed by more than ``tol`` fails (any doubt
    keeps the tangent, as the blocking tests do)."""
    keep = np.ones(i.size, dtype=bool)
    if not i.size or not (groups >= 0).any():
        return keep
    order = np.argsort(groups, kind="stable")
    g_sorted = groups[order]
    first = np.searchsorted(g_sorted, groups)  # each disc's group's first member (sorted)
    count = np.searchsorted(g_sorted, groups, side="right") - first
    kmax = int(count.max())
    d = pj - pi
    ln = np.hypot(d[:, 0], d[:, 1])
    nx_, ny_ = -d[:, 1] / np.where(ln > 0, ln, 1.0), d[:, 0] / np.where(ln > 0, ln, 1.0)
    for end, p in ((i, pi), (j, pj)):
        rows = np.flatnonzero((groups[end] >= 0) & (ln > 0))
        if not rows.size:
            continue
        e = end[rows]
        slot = first[e][:, None] + np.arange(kmax)[None, :]  # (r, kmax)
        valid = np.arange(kmax)[None, :] < count[e][:, None]
        mem = order[np.minimum(slot, order.size - 1)]
        cx, cy, cr = discs[mem, 0], discs[mem, 1], discs[mem, 2]
        sd = (cx - p[rows, 0:1]) * nx_[rows, None] + (cy - p[rows, 1:2]) * ny_[rows, None]
        left = np.where(valid, sd - cr, np.inf).min(axis=1) >= -tol
        right = np.where(valid, sd + cr, -np.inf).max(axis=1) <= tol
        keep[rows] &= left | right
    return keep


def graph_shortest_path(obs_discs, blockers, concave, start, goal, tol, deadline: float = math.inf,
                        groups=None, compiled: bool = True):  # fmt: skip
    """Shortest path start -> goal among ``obs``: ``(length, points (p, 2), arc samples (q, 2))``
    (``inf`` and empty arrays when there is none). ``groups`` ``(k,)``: the convex obstacle
    of each disc of ``obs_discs``, -1 for none (:meth:`.Obstacles.gather`); ``None``: all -1.
    ``compiled`` false: the segment-disc tests never use the compiled loop (its start-up,
    about a second once per process, would break a work budget's cost model)."""
    discs = np.vstack([[start[0], start[1], 0.0], [goal[0], goal[1], 0.0], obs_discs])
    i, j, pi, pj = _bitangents(discs)
    if groups is not None:
        grp = np.concatenate([[-1, -1], np.asarray(groups, np.int64)])
        ok = _supporting(i, j, pi, pj, discs, grp, tol)
        i, j, pi, pj = i[ok], j[ok], pi[ok], pj[ok]
    check_deadline(deadline)
    blocked = seg_disc_blocked(pi, pj, discs[2:], tol, deadline, compiled)
    free = ~blocked
    check_deadline(deadline)
    if blockers:
        idx = np.flatnonzero(free)
        free[idx] = ~seg_blocker_blocked(pi[idx], pj[idx], blockers, tol, deadline)
    if concave:
        idx = np.flatnonzero(free)
        free[idx] = ~seg_concave_blocked(pi[idx], pj[idx], concave, tol)
    i, j, pi, pj = i[free], j[free], pi[free], pj[free]
    m = i.size
    # vertices: 0 .. m - 1 the i ends, m .. 2m - 1 the j ends; 2m the source, 2m + 1 the sink
    node_disc = np.concatenate([i, j])
    node_pt = np.vstack([pi, pj])
    rows = [np.arange(m)]
    cols = [np.arange(m) + m]
    w = [np.maximum(np.hypot(*(pj - pi).T), 1e-300)]
    # the start's and the goal's tangent ends: joined to the source or sink at no cost
    for dsc in (0, 1):
        ids = np.flatnonzero(node_disc == dsc)
        rows.append(np.full(ids.size, 2 * m + dsc))
        cols.append(ids)
        w.append(np.full(ids.size, 1e-300))
    # arcs: the tangent ends of each real disc in counter-clockwise order, each joined to the
    # next (the last to the first)
    ids = np.flatnonzero(node_disc >= 2)
    dsc = node_disc[ids]
    ang = np.arctan2(node_pt[ids, 1] - discs[dsc, 1], node_pt[ids, 0] - discs[dsc, 0])
    o = np.lexsort((ang, dsc))
    ids, dsc, ang = ids[o], dsc[o], ang[o]
    if ids.size:
        new_disc = np.r_[True, dsc[1:] != dsc[:-1]]
        start_of = np.maximum.accumulate(np.where(new_disc, np.arange(ids.size), 0))
        last = np.r_[new_disc[1:], True]
        nxt = np.where(last, start_of, np.arange(ids.size) + 1)  # next in the disc, cyclic
        gaps = np.where(last, ang[nxt] + 2 * math.pi, ang[nxt]) - ang
        counts = np.bincount(start_of, minlength=ids.size)[start_of]
        two = counts >= 2  # a disc with one tangent end has no arc
        check_deadline(deadline)
        ok = two.copy()
        ok[two] = ~arcs_blocked(dsc[two], ang[two], gaps[two], discs, blockers, tol)
        rows.append(ids[ok])
        cols.append(ids[nxt][ok])
        w.append(np.maximum(gaps[ok] * discs[dsc[ok], 2], 1e-300))
    n = 2 * m + 2
    rows_, cols_, w_all = np.concatenate(rows), np.concatenate(cols), np.concatenate(w)
    if n <= SMALL_GRAPH_VERTICES:
        dist, pred = _dijkstra_small(n, rows_, cols_, w_all, 2 * m, deadline)
    else:  # (SciPy's graph package imported here, when first needed: ~0.3 s, in the budget)
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import dijkstra

        check_deadline(deadline)

        g = coo_matrix((w_all, (rows_, cols_)), shape=(n, n)).tocsr()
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


def _dijkstra_small(n: int, rows, cols, w, source: int, deadline: float = math.inf):
    """Distances and predecessors (``-9999``: none, as SciPy's) from ``source`` over the
    undirected edges ``rows[e] -- cols[e]`` of lengths ``w[e]`` (a parallel pair: the shorter
    counts, as ``dijkstra(directed=False)``); a binary heap with lazy deletion (the deadline
    checked every 512 settled vertices)."""
    import heapq

    a = np.concatenate([rows, cols])
    order = np.argsort(a, kind="stable")
    to = np.concatenate([cols, rows])[order].tolist()
    length = np.concatenate([w, w])[order].tolist()
    first = np.searchsorted(a[order], np.arange(n + 1)).tolist()
    dist = [math.inf] * n
    pred = [-9999] * n
    done = [False] * n
    dist[source] = 0.0
    heap = [(0.0, source)]
    settled = 0
    while heap:
        d, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        settled += 1
        if not settled & 511:
            check_deadline(deadline)
        for e in range(first[u], first[u + 1]):
            v, nd = to[e], d + length[e]
            if nd < dist[v]:
                dist[v], pred[v] = nd, u
                heapq.heappush(heap, (nd, v))
    return np.array(dist), np.array(pred, dtype=np.int64)
