"""Compiled loop of the visibility bound (:mod:`.visibility`): which tangent segments enter a
disc. Imported lazily (it imports numba); :mod:`.visibility_blocking` falls back to NumPy
without it."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def segments_enter_discs(a, b, discs, tol):  # pragma: no cover - compiled
    """``(m,)``: whether segment ``a[i] -> b[i]`` (``(m, 2)`` each) comes closer than
    ``radius - tol`` to the centre of some disc of ``discs (k, 3)`` (stops at the first)."""
    m = a.shape[0]
    k = discs.shape[0]
    out = np.zeros(m, np.bool_)
    for i in range(m):
        ax, ay = a[i, 0], a[i, 1]
        dx, dy = b[i, 0] - ax, b[i, 1] - ay
        len2 = dx * dx + dy * dy
        lo_x, hi_x = min(ax, b[i, 0]), max(ax, b[i, 0])
        lo_y, hi_y = min(ay, b[i, 1]), max(ay, b[i, 1])
        for q in range(k):
            lim = discs[q, 2] - tol
            if lim <= 0.0:
                continue
            cx, cy = discs[q, 0], discs[q, 1]
            if cx + lim < lo_x or cx - lim > hi_x or cy + lim < lo_y or cy - lim > hi_y:
                continue
            rx, ry = cx - ax, cy - ay
            t = (rx * dx + ry * dy) / len2 if len2 > 0.0 else 0.0
            t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
            qx, qy = rx - t * dx, ry - t * dy
            if qx * qx + qy * qy < lim * lim:
                out[i] = True
                break
    return out
