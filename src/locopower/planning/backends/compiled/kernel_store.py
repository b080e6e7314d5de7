"""The planner kernel's arrays (vertices, heap, goal list, cell table) and their growth (numba).

The search loop (:func:`.kernel.run`) never reassigns an array: numba counts the references of
an array variable that is reassigned inside a loop on every iteration, which cost about half
of the label search's time (the same structure as :mod:`.label_store`). Instead the loop
returns :data:`GROW` before an expansion that might not fit (:func:`short`), the caller grows
what is short (:func:`grow`) and calls the loop again; the loop's scalars live in the state
vector ``iv`` (indices below).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from locopower.planning.backends.compiled import cache

cache.install()  # before the first @njit(cache=True): one stamp per kernel's sources

from locopower.planning.backends.compiled.kernel_parts import grow1, grow2, rehash  # noqa: E402

#: ``iv`` entries: vertices, heap size, goal vertices, push counter, expansions, deepest
#: generation, whether a vertex was pruned by the generation limit, the goal vertex found
#: (-1: none), the status (or :data:`GROW`).
NV, HSIZE, NGL, COUNTER, EXPANSIONS, MAX_DEPTH, PRUNED, FOUND_V, STATUS = range(9)
N_IV = 9
#: The loop's return code asking for :func:`grow`.
GROW = -1
#: Vertices the arrays hold before the first :func:`grow`. Small on purpose: arrays of 64 KiB
#: and more are mapped fresh from the system on every call (about 0.22 ms per search at
#: 16 384 vertices on the 2-core CI machine, a fifth of a small plan), while doubling on demand
#: costs the large searches almost nothing.
INITIAL_VERTICES = 1 << 12


@njit(cache=True)
def new_store(n, cap):
    """Empty arrays for states of ``n`` dimensions and about ``cap`` vertices (grown on
    demand): ``(verts, heap, goals, table)``."""
    verts = (
        np.empty((cap, n)),  # state
        np.empty(cap),  # cost-to-come
        np.empty(cap),  # tie-break cost-to-come
        np.empty(cap, np.int64),  # parent
        np.empty(cap, np.int64),  # control of the edge from the parent
        np.empty(cap),  # that edge's cost
        np.empty(cap, np.int64),  # generation
        np.empty(cap, np.int64),  # shape (mode 2)
        np.zeros(cap, np.bool_),  # closed
        np.zeros(cap, np.bool_),  # in the goal
        np.empty(cap, np.int64),  # counter of its live heap entry
        np.empty(cap),  # gate: a child is merged only below it
        np.empty((cap, 3), np.int64),  # grid key
    )
    heap = (np.empty(cap), np.empty(cap), np.empty(cap, np.int64), np.empty(cap, np.int64))
    size = 2  # the hash table: a power of two, at least half empty
    while size < 2 * cap:
        size *= 2
    return verts, heap, np.empty(1024, np.int64), np.full(size, -1, np.int64)


@njit(cache=True, inline="always")
def short(nv, hsize, ngl, b, n_verts, n_heap, n_goals, n_table):
    """Whether one more expansion (at most ``b`` children) might not fit."""
    return nv + b > n_verts or hsize + b > n_heap or ngl + b > n_goals or 2 * (nv + b) > n_table


@njit(cache=True)
def grow(verts, heap, goals, table, iv, b):
    """The arrays, those short for one more expansion grown (twice the size or more)."""
    n = iv[NV] + b
    if n > verts[1].shape[0]:
        verts = (grow2(verts[0], n), grow1(verts[1], n), grow1(verts[2], n),
                 grow1(verts[3], n), grow1(verts[4], n), grow1(verts[5], n),
                 grow1(verts[6], n), grow1(verts[7], n), grow1(verts[8], n),
                 grow1(verts[9], n), grow1(verts[10], n), grow1(verts[11], n),
                 grow2(verts[12], n))  # fmt: skip
    n = iv[HSIZE] + b
    if n > heap[0].shape[0]:
        heap = (grow1(heap[0], n), grow1(heap[1], n), grow1(heap[2], n), grow1(heap[3], n))
    n = iv[NGL] + b
    if n > goals.shape[0]:
        goals = grow1(goals, n)
    if 2 * (iv[NV] + b) > table.shape[0]:
        size = table.shape[0]
        while 2 * (iv[NV] + b) > size:
            size *= 2
        table = rehash(verts[12], iv[NV], size)
    return verts, heap, goals, table
