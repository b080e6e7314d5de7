"""Numba helpers of the label kernel: grid-cell keys ``(kx, ky, kw)`` and the
open-addressing hash table from them to cell ids (linear probing, power-of-two size)."""

from __future__ import annotations

import numpy as np
from numba import njit

from locopower.planning.tradeoff.kernel.cache import install

install()  # before the first @njit(cache=True): one stamp for all the label kernel's sources


@njit(cache=True, inline="always")
def cell_key(x, y, w, inv_res, gridded):
    """The grid key ``(kx, ky, kw)`` of a state ``(x, y, yaw)`` (0 where not gridded)."""
    kx = int(np.floor(x * inv_res[0])) if gridded[0] else 0
    ky = int(np.floor(y * inv_res[1])) if gridded[1] else 0
    kw = int(np.floor(w * inv_res[2])) if gridded[2] else 0
    return kx, ky, kw


@njit(cache=True, inline="always")
def slot(kx, ky, kw, mask):
    h = kx * 0x27D4EB2F165667C5 + ky * 0x165667B19E3779F9 + kw * 0x1B873593
    h ^= h >> 29
    return h & mask


@njit(cache=True)
def find(table, ckey, kx, ky, kw, mask):
    i = slot(kx, ky, kw, mask)
    while True:
        c = table[i]
        if c < 0:
            return -1, i
        if ckey[c, 0] == kx and ckey[c, 1] == ky and ckey[c, 2] == kw:
            return c, i
        i = (i + 1) & mask


@njit(cache=True)
def rehash(ckey, nc, size):
    table = np.full(size, -1, np.int64)
    mask = size - 1
    for c in range(nc):
        _, i = find(table, ckey, ckey[c, 0], ckey[c, 1], ckey[c, 2], mask)
        table[i] = c
    return table
