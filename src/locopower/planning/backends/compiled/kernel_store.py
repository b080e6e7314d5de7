"""The planner kernel's arrays (vertices, heap, goal list, cell table) and their growth (numba).

The search loop (:func:`.kernel.run`) never reassigns an array: numba counts the references of
an array variable that is reassigned inside a loop on every iteration, which cost about half
of the label search's time (the same structure as :mod:`.label_store`). Instead the loop
returns :data:`GROW` before an expansion that might not fit (:func:`short`), the caller grows
what is short (:func:`grow`) and calls the loop again; the loop's scalars live in the state
vector ``iv`` (indices below). The arrays themselves are the caller's, kept between searches
(:mod:`.workspace`): the search hands them back, grown where it needed more, with its cell table
emptied (:func:`clear_cells`).

Two layouts are the planner's own (the label kernel keeps the four-array heap and the id table
of :mod:`.kernel_parts`): the heap is one array of rows ``(f, h, counter, id)`` (the counter and
the id as exact float64 integers, below 2**53), so a sift step reads one row rather than four
arrays; and the cell table holds each slot's key beside its id, ``(kx, ky, kw, id)``, so a probe
reads one row rather than the slot and then the vertex's key. Each expansion first computes
its children's cells and prefetches their home rows (:func:`prefetch_row`), so the table's
cache misses overlap. Together with the reference-count-free helpers below and the per-edge
obstacle reach of :func:`.kernel_edges.edges_free`, the kernel takes 0.71-0.81x its former
time on problem A and 0.73x on B (2026-12-23, the two builds alternated in one process on the
loaded 2-core machine), with the same expansions and costs.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from locopower.planning.backends.compiled import cache

cache.install()  # before the first @njit(cache=True): one stamp per kernel's sources

from locopower.planning.backends.compiled.kernel_parts import (  # noqa: E402
    cell_key,
    grow1,
    grow2,
    slot,
)

#: ``iv`` entries: vertices, heap size, goal vertices, push counter, expansions, deepest
#: generation, whether a vertex was pruned by the generation limit, the goal vertex found
#: (-1: none), the status (or :data:`GROW`).
NV, HSIZE, NGL, COUNTER, EXPANSIONS, MAX_DEPTH, PRUNED, FOUND_V, STATUS = range(9)
N_IV = 9
#: The loop's return code asking for :func:`grow`.
GROW = -1


@njit(cache=True)
def new_table(size):
    """An empty cell table of ``size`` slots (rows ``(kx, ky, kw, id)``, id -1: empty)."""
    table = np.empty((size, 4), np.int64)
    table[:, 3] = -1
    return table


@njit(cache=True, forceinline=True, _nrt=False)
def find_cell(table, kx, ky, kw, mask):
    """``(id or -1, slot)`` of cell ``(kx, ky, kw)`` (linear probing from its home slot,
    :func:`.kernel_parts.slot`)."""
    i = slot(kx, ky, kw, mask)
    while True:
        v = table[i, 3]
        if v < 0:
            return -1, i
        if table[i, 0] == kx and table[i, 1] == ky and table[i, 2] == kw:
            return v, i
        i = (i + 1) & mask


@njit(cache=True, forceinline=True, _nrt=False)
def put_cell(table, i, kx, ky, kw, v):
    """Slot ``i`` (empty, from :func:`find_cell`) takes cell ``(kx, ky, kw)`` of id ``v``."""
    table[i, 0] = kx
    table[i, 1] = ky
    table[i, 2] = kw
    table[i, 3] = v


@njit(cache=True)
def clear_cells(table, vs, nv, scratch, gdims, inv_res, gridded):
    """Empty the cell table ``table`` of the search whose vertex states are ``vs[:nv]``, for the
    next search of its workspace. A table much larger than the search (a workspace grown by an
    earlier, larger search) is emptied slot by slot: each vertex's own cell (the key of its
    state, from which it was entered) is found first, into ``scratch[:nv]``, and emptied after
    all are found (emptying a slot breaks the probe sequences through it).

    The probe is written out here rather than calling :func:`find_cell`: a second caller of
    that LLVM-inlined helper changed how LLVM compiled the search loop, which then ran 17 %
    slower on problem B (the two builds interleaved in one process)."""
    size = table.shape[0]
    if size <= 16 * nv:
        table[:, 3] = -1
        return
    mask = size - 1
    for v in range(nv):
        kx, ky, kw = cell_key(vs[v, gdims[0]], vs[v, gdims[1]], vs[v, gdims[2]], inv_res,
                              gridded)  # fmt: skip
        i = slot(kx, ky, kw, mask)
        while not (table[i, 0] == kx and table[i, 1] == ky and table[i, 2] == kw):
            i = (i + 1) & mask  # (every vertex's cell is in the table)
        scratch[v] = i
    for v in range(nv):
        table[scratch[v], 3] = -1


@njit(cache=True)
def rehash_cells(table, size):
    """The cells of ``table`` in a new table of ``size`` slots."""
    out = new_table(size)
    mask = size - 1
    for i in range(table.shape[0]):
        v = table[i, 3]
        if v >= 0:
            kx, ky, kw = table[i, 0], table[i, 1], table[i, 2]
            _, j = find_cell(out, kx, ky, kw, mask)
            put_cell(out, j, kx, ky, kw, v)
    return out


@intrinsic
def prefetch_row(typingctx, table, i):
    """A hint to the CPU to load row ``i`` of the 2-D ``table`` into its caches (LLVM's
    ``llvm.prefetch``, read, high locality); no effect on any value. The cells of an
    expansion's children are looked up one after the other, each a likely cache miss in a
    large table: announced together, the misses overlap."""
    if not (isinstance(table, types.Array) and table.ndim == 2 and isinstance(i, types.Integer)):
        return None

    def codegen(context, builder, signature, args):
        aryty, _ = signature.args
        ary = context.make_array(aryty)(context, builder, args[0])
        zero = ir.Constant(ir.IntType(64), 0)
        ptr = cgutils.get_item_pointer2(
            context, builder, data=ary.data, shape=cgutils.unpack_tuple(builder, ary.shape),
            strides=cgutils.unpack_tuple(builder, ary.strides), layout=aryty.layout,
            inds=[args[1], zero], wraparound=False, boundscheck=False,
        )  # fmt: skip
        i8p = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0")
        cast = builder.bitcast(ptr, i8p)
        builder.call(fn, [cast, ir.Constant(i32, 0), ir.Constant(i32, 3), ir.Constant(i32, 1)])
        return context.get_dummy_value()

    return types.void(table, i), codegen


# The table's and the heap's operations run once or more per child: compiled without numba's
# reference counting (``_nrt=False``: they allocate nothing) and inlined by LLVM, they cost no
# reference-count call per use (numba's own inlining copies the array arguments, counted).

# The heap: rows (f, h, counter, id), ordered as Python tuples (f, h, counter), four children
# per row (rows 4i+1 .. 4i+4: half the depth of a binary heap, the children of a row in two
# cache lines); counters are unique, so every valid heap pops the same sequence (Python's
# binary heapq included). Sifts move a hole rather than swapping.


@njit(cache=True, inline="always")
def row_less(hp, i, f, h, c):
    """Whether row ``i`` orders before the entry ``(f, h, c)``."""
    fi = hp[i, 0]
    if fi != f:
        return fi < f
    hi = hp[i, 1]
    if hi != h:
        return hi < h
    return hp[i, 2] < c


@njit(cache=True, forceinline=True, _nrt=False)
def heap_push(hp, size, f, h, c, v):
    """Add entry ``(f, h, c, v)`` to the heap of ``size`` rows (room for one more)."""
    i = size
    while i > 0:
        p = (i - 1) >> 2
        if not row_less(hp, p, f, h, c):  # (unique counters: the parent is not equal)
            hp[i, 0], hp[i, 1], hp[i, 2], hp[i, 3] = hp[p, 0], hp[p, 1], hp[p, 2], hp[p, 3]
            i = p
        else:
            break
    hp[i, 0], hp[i, 1], hp[i, 2], hp[i, 3] = f, h, c, v


@njit(cache=True, forceinline=True, _nrt=False)
def heap_pop_fix(hp, size):
    """After taking the root: row ``size`` (the last) sifted down from the root (``size``:
    rows after the pop)."""
    f, h, c, v = hp[size, 0], hp[size, 1], hp[size, 2], hp[size, 3]
    i = 0
    while True:
        k = 4 * i + 1
        if k >= size:
            break
        end = k + 4 if k + 4 < size else size
        best = k
        for q in range(k + 1, end):
            if row_less(hp, q, hp[best, 0], hp[best, 1], hp[best, 2]):
                best = q
        if row_less(hp, best, f, h, c):
            hp[i, 0], hp[i, 1], hp[i, 2], hp[i, 3] = (
                hp[best, 0], hp[best, 1], hp[best, 2], hp[best, 3]
            )  # fmt: skip
            i = best
        else:
            break
    hp[i, 0], hp[i, 1], hp[i, 2], hp[i, 3] = f, h, c, v


@njit(cache=True, inline="always")
def cell_index(x, inv, on):
    """The cell index of the gridded value ``x`` (``inv``: 1 / resolution; 0 where not
    gridded, ``on`` false): :func:`.kernel_parts.cell_key` for one dimension, from scalars."""
    return int(np.floor(x * inv)) if on else 0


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
                 grow1(verts[9], n), grow1(verts[10], n), grow1(verts[11], n))  # fmt: skip
    n = iv[HSIZE] + b
    if n > heap.shape[0]:
        heap = grow2(heap, n)
    n = iv[NGL] + b
    if n > goals.shape[0]:
        goals = grow1(goals, n)
    if 2 * (iv[NV] + b) > table.shape[0]:
        size = table.shape[0]
        while 2 * (iv[NV] + b) > size:
            size *= 2
        table = rehash_cells(table, size)
    return verts, heap, goals, table
