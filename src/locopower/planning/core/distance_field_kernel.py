"""Compiled Dijkstra of :mod:`.distance_field` over a grid (imported lazily: it imports numba;
:mod:`.distance_field` falls back to SciPy's Dijkstra on the same graph without it)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _grown(hd, hi, size):  # pragma: no cover - compiled
    """The heap's arrays with twice the room, their first ``size`` entries kept."""
    hd2 = np.empty(2 * hd.shape[0])
    hi2 = np.empty(2 * hd.shape[0], np.int64)
    hd2[:size] = hd[:size]
    hi2[:size] = hi[:size]
    return hd2, hi2


@njit(cache=True)
def _push(hd, hi, size, d, idx):  # pragma: no cover - compiled
    """Put ``(d, idx)`` at slot ``size`` (there is room) and sift it up the binary heap."""
    k = size
    hd[k], hi[k] = d, idx
    while k > 0:
        p = (k - 1) >> 1
        if hd[k] < hd[p]:
            hd[k], hd[p] = hd[p], hd[k]
            hi[k], hi[p] = hi[p], hi[k]
            k = p
        else:
            break


@njit(cache=True)
def grid_dijkstra(open_, seed_d, moves, weights):  # pragma: no cover - compiled
    """Distances over the cells where ``open_ (ny, nx)`` is true, from the finite entries of
    ``seed_d (ny, nx)``, with the moves ``(dx, dy)`` of ``moves (k, 2)`` of lengths
    ``weights (k,)`` (a binary heap with lazy deletion)."""
    ny, nx = open_.shape
    dist = np.full((ny, nx), np.inf)
    hd = np.empty(1024)
    hi = np.empty(1024, np.int64)
    size = 0
    for iy in range(ny):
        for ix in range(nx):
            d0 = seed_d[iy, ix]
            if open_[iy, ix] and d0 < dist[iy, ix]:
                dist[iy, ix] = d0
                if size == hd.shape[0]:
                    hd, hi = _grown(hd, hi, size)
                _push(hd, hi, size, d0, iy * nx + ix)
                size += 1
    while size > 0:
        d = hd[0]
        c = hi[0]
        size -= 1
        hd[0], hi[0] = hd[size], hi[size]
        k = 0
        while True:
            lft = 2 * k + 1
            if lft >= size:
                break
            m = lft
            if lft + 1 < size and hd[lft + 1] < hd[lft]:
                m = lft + 1
            if hd[m] < hd[k]:
                hd[k], hd[m] = hd[m], hd[k]
                hi[k], hi[m] = hi[m], hi[k]
                k = m
            else:
                break
        iy = c // nx
        ix = c - iy * nx
        if d > dist[iy, ix]:
            continue  # stale
        for q in range(moves.shape[0]):
            jx = ix + moves[q, 0]
            jy = iy + moves[q, 1]
            if jx < 0 or jy < 0 or jx >= nx or jy >= ny or not open_[jy, jx]:
                continue
            nd = d + weights[q]
            if nd < dist[jy, jx]:
                dist[jy, jx] = nd
                if size == hd.shape[0]:
                    hd, hi = _grown(hd, hi, size)
                _push(hd, hi, size, nd, jy * nx + jx)
                size += 1
    return dist
