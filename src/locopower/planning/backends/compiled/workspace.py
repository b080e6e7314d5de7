"""The planner kernel's arrays, kept between searches (no numba here).

A search of the compiled kernel (:func:`.kernel.search`) needs about a dozen arrays that grow
with it (:class:`~.kernel_types.Workspace`). Allocated afresh for every search, the large ones
are mapped from the system and paged in again each time, and a growing search copies them and
rehashes its cell table several times: on problem A (30 000 vertices) that was about a sixth of
the plan time. So the arrays are kept, one set per state dimension, in this process: a search
takes a set (:func:`take`), the kernel grows it where short and leaves its cell table empty,
and the set comes back (:func:`give`) for the next search. A search that fails never gives its
set back, so a set in the pool is always empty.

The cell table is kept at the size its last search needed: a table four or more times
larger (left by an earlier, larger search) is replaced by a small one when the set comes
back, because a small search probing a table spread over megabytes misses the caches on
almost every probe (problem B after problem A r=0.10: about 5 % slower). The vertex arrays
and the heap are kept whole: a search touches only their first rows.

A set larger than :data:`MAX_KEPT_BYTES` is not kept (the memory goes back to the system with
it); :func:`release` drops every kept set, and a forked process starts with none. Threads
planning at once each take their own set (one of them then starts from fresh arrays), so
results never share arrays.
"""

from __future__ import annotations

import os
import threading

import numpy as np

from locopower.planning.backends.compiled.kernel_types import (
    _DTYPES,  # (the kernel's dtypes)
    WORKSPACE_TYPES,
    Workspace,
    parse_type,
)

__all__ = ["FIRST_VERTICES", "MAX_KEPT_BYTES", "give", "kept_bytes", "new", "release", "take"]

#: Vertices a new set holds before the kernel grows it (the kernel doubles on demand).
FIRST_VERTICES = 1 << 12
#: A set larger than this is not kept after its search [bytes].
MAX_KEPT_BYTES = 64 << 20

_LINE = 64  # bytes
_OWN_SHAPES = ("vs", "heap", "goals", "table")  # (the other arrays: one entry per vertex)
#: Bytes per vertex of the one-dimensional vertex arrays (all but ``vs``, the state rows).
_ROW_BYTES = sum(
    np.dtype(_DTYPES[parse_type(kind)[0]]).itemsize
    for name, kind in WORKSPACE_TYPES.items()
    if name not in _OWN_SHAPES
)
_lock = threading.Lock()
_kept: dict[int, Workspace] = {}  # state dimension -> an empty set


def new(n: int, vertices: int = FIRST_VERTICES) -> Workspace:
    """A fresh set for states of ``n`` dimensions and ``vertices`` vertices (its cell table,
    the next power of two of at least twice as many slots, empty)."""
    if n < 1 or vertices < 1:
        raise ValueError(f"a workspace needs n >= 1 and vertices >= 1, got n={n}, {vertices}")
    rows = {"vs": (vertices, n), "heap": (vertices, 4), "goals": (1024,)}
    arrays = {
        name: _aligned(rows.get(name, (vertices,)), _DTYPES[parse_type(kind)[0]])
        for name, kind in WORKSPACE_TYPES.items()
        if name != "table"
    }
    return Workspace(**arrays, table=_table(vertices))


def _slots(vertices: int) -> int:
    """Slots of a cell table for ``vertices`` vertices: a power of two, at least twice as many
    (the kernel grows it at half full, :func:`.kernel_store.short`)."""
    slots = 2
    while slots < 2 * vertices:
        slots *= 2
    return slots


def _table(vertices: int) -> np.ndarray:
    """An empty cell table (rows ``(kx, ky, kw, id)``, id -1) for ``vertices`` vertices."""
    table = _aligned((_slots(vertices), 4), np.int64)
    table[:, 3] = -1
    return table


def _aligned(shape: tuple[int, ...], dtype) -> np.ndarray:
    """An uninitialised C-contiguous array that starts on a 64-byte boundary (a cache line), so
    that no 32-byte row of the heap or the cell table straddles two lines (numpy's own arrays
    start only 16 bytes apart). No difference was measured on problems A and B: it is there so
    that the rows' placement does not depend on where numpy's allocator put the array."""
    dtype = np.dtype(dtype)
    nbytes = int(np.prod(shape)) * dtype.itemsize
    raw = np.empty(nbytes + _LINE, np.uint8)
    skip = -raw.ctypes.data % _LINE
    return raw[skip : skip + nbytes].view(dtype).reshape(shape)


def take(n: int) -> Workspace:
    """An empty set for states of ``n`` dimensions: the kept one, else a new one."""
    with _lock:
        ws = _kept.pop(n, None)
    return ws if ws is not None else new(n)


def give(ws: Workspace, vertices: int | None = None) -> None:
    """Keep ``ws`` (returned by a search of ``vertices`` vertices, its cell table empty) for the
    next search, unless it is larger than :data:`MAX_KEPT_BYTES`; its table shrunk to that
    search's size where it is four or more times larger."""
    if _nbytes(ws) > MAX_KEPT_BYTES:
        return
    if vertices is not None:
        floor = max(vertices, FIRST_VERTICES)
        if ws.table.shape[0] >= 4 * _slots(floor):
            ws = ws._replace(table=_table(floor))
    with _lock:
        _kept[ws.vs.shape[1]] = ws


def _nbytes(ws: Workspace) -> int:
    """The memory of ``ws``'s arrays [bytes] (cheaper than summing its 15 arrays' sizes)."""
    return (ws.vs.shape[0] * (ws.vs.shape[1] * 8 + _ROW_BYTES) + ws.heap.nbytes
            + ws.goals.nbytes + ws.table.nbytes)  # fmt: skip


def kept_bytes() -> int:
    """The memory the kept sets hold [bytes]."""
    with _lock:
        return sum(_nbytes(ws) for ws in _kept.values())


def release() -> None:
    """Drop every kept set (their memory goes back to the system)."""
    with _lock:
        _kept.clear()


def _after_fork_in_child() -> None:
    """A forked process starts with a fresh lock and no kept sets (the parent's lock may have
    been held by another of its threads at the fork)."""
    global _lock
    _lock = threading.Lock()
    _kept.clear()


os.register_at_fork(after_in_child=_after_fork_in_child)
