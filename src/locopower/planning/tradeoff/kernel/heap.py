"""Numba helpers of the label kernel: the binary heap of open labels (ordered on
``(f, h, counter)``) and array growth."""

from __future__ import annotations

import numpy as np
from numba import njit

from locopower.planning.tradeoff.kernel.cache import install

install()  # before the first @njit(cache=True): one stamp for all the label kernel's sources


@njit(cache=True)
def grow1(a, n):
    out = np.empty(max(2 * a.shape[0], n), a.dtype)
    out[: a.shape[0]] = a
    return out


@njit(cache=True)
def grow2(a, n):
    out = np.empty((max(2 * a.shape[0], n), a.shape[1]), a.dtype)
    out[: a.shape[0]] = a
    return out


@njit(cache=True, inline="always")
def less(hf, hh, hc, i, j):
    if hf[i] != hf[j]:
        return hf[i] < hf[j]
    if hh[i] != hh[j]:
        return hh[i] < hh[j]
    return hc[i] < hc[j]


@njit(cache=True, inline="always")
def swap(hf, hh, hc, hv, i, j):
    hf[i], hf[j] = hf[j], hf[i]
    hh[i], hh[j] = hh[j], hh[i]
    hc[i], hc[j] = hc[j], hc[i]
    hv[i], hv[j] = hv[j], hv[i]


@njit(cache=True, inline="always")
def push(hf, hh, hc, hv, size, f, h, c, v):
    i = size
    hf[i], hh[i], hc[i], hv[i] = f, h, c, v
    while i > 0:
        p = (i - 1) >> 1
        if less(hf, hh, hc, i, p):
            swap(hf, hh, hc, hv, i, p)
            i = p
        else:
            break


@njit(cache=True, inline="always")
def pop_fix(hf, hh, hc, hv, size):
    """Move the last entry to the root and sift it down (``size``: entries after the pop)."""
    hf[0], hh[0], hc[0], hv[0] = hf[size], hh[size], hc[size], hv[size]
    i = 0
    while True:
        lft = 2 * i + 1
        if lft >= size:
            break
        c = lft
        if lft + 1 < size and less(hf, hh, hc, lft + 1, lft):
            c = lft + 1
        if less(hf, hh, hc, c, i):
            swap(hf, hh, hc, hv, i, c)
            i = c
        else:
            break
