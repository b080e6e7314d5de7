"""Building blocks shared by the compiled kernels (numba; imported lazily by them only).

The planner's kernel (:mod:`.kernel`) and the label kernel (:mod:`.label_kernel`) both use the
clock, array growth, the binary heap of ``(f, h, counter, id)`` entries (Python tuple order) and
the open-addressing hash table of grid cells; the edges and obstacle tests they share are in
:mod:`.kernel_edges`. Last come the goal distances and heuristics of the planner's kernel. Each
goal/heuristic function repeats, operation for operation, the scalar twin the Python search uses
(:mod:`locopower.planning.core.goal_distance`, :mod:`locopower.planning.core.objectives`), so
both backends compute bit-identical values.
"""

from __future__ import annotations

import math
import struct
import time

import numba
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from locopower.planning.backends.compiled import cache
from locopower.planning.backends.compiled.kernel_types import clock_is_monotonic_gettime

cache.install()  # before the first @njit(cache=True): one stamp for all kernel sources


#: ``CLOCK_MONOTONIC`` of Linux's ``<time.h>``.
_CLOCK_MONOTONIC = 1


@intrinsic
def _clock_monotonic_s(typingctx):
    """``clock_gettime(CLOCK_MONOTONIC)`` in seconds: the clock of ``time.perf_counter`` on
    Linux (:func:`~.kernel_types.clock_is_monotonic_gettime`), read by a C call that both the
    JIT and an ahead-of-time build link (``objmode`` cannot be built ahead of time)."""

    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        timespec = ir.LiteralStructType([i64, i64])  # (tv_sec, tv_nsec): 64-bit Linux
        fnty = ir.FunctionType(ir.IntType(32), [ir.IntType(32), timespec.as_pointer()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "clock_gettime")
        ts = cgutils.alloca_once(builder, timespec)
        builder.call(fn, [ir.Constant(ir.IntType(32), _CLOCK_MONOTONIC), ts])
        f64 = ir.DoubleType()
        sec = builder.sitofp(builder.load(cgutils.gep_inbounds(builder, ts, 0, 0)), f64)
        nsec = builder.sitofp(builder.load(cgutils.gep_inbounds(builder, ts, 0, 1)), f64)
        return builder.fadd(sec, builder.fmul(nsec, ir.Constant(f64, 1e-9)))

    return types.float64(), codegen


if clock_is_monotonic_gettime() and struct.calcsize("P") == 8:

    @njit(cache=True)
    def now() -> float:
        return _clock_monotonic_s()

else:  # pragma: no cover - not Linux: call back into Python (JIT only, no AOT build)

    @njit(cache=True)
    def now() -> float:
        with numba.objmode(t="float64"):
            t = time.perf_counter()
        return t


@njit(cache=True)
def grow1(a, n):
    """``a`` copied into a new array of ``max(2 len(a), n)`` entries (the rest uninitialised)."""
    out = np.empty(max(2 * a.shape[0], n), a.dtype)
    out[: a.shape[0]] = a
    return out


@njit(cache=True)
def grow2(a, n):
    """As :func:`grow1` for the rows of a 2-D array."""
    out = np.empty((max(2 * a.shape[0], n), a.shape[1]), a.dtype)
    out[: a.shape[0]] = a
    return out


# The binary heap of entries (f, h, counter, vertex) in four arrays ---------------------------


@njit(cache=True, inline="always")
def less(hf, hh, hc, i, j):
    """Python tuple order of heap entries ``(f, h, counter)``: counters are unique."""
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
def sift_up(hf, hh, hc, hv, i):
    while i > 0:
        p = (i - 1) >> 1
        if less(hf, hh, hc, i, p):
            swap(hf, hh, hc, hv, i, p)
            i = p
        else:
            break


@njit(cache=True, inline="always")
def sift_down(hf, hh, hc, hv, i, size):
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


@njit(cache=True, inline="always")
def push(hf, hh, hc, hv, size, f, h, c, v):
    """Add entry ``(f, h, c, v)`` to the heap of ``size`` entries (room for one more)."""
    hf[size], hh[size], hc[size], hv[size] = f, h, c, v
    sift_up(hf, hh, hc, hv, size)


@njit(cache=True, inline="always")
def pop_fix(hf, hh, hc, hv, size):
    """Move the last entry to the root and sift it down (``size``: entries after the pop)."""
    hf[0], hh[0], hc[0], hv[0] = hf[size], hh[size], hc[size], hv[size]
    sift_down(hf, hh, hc, hv, 0, size)


# The implicit grid: an open-addressing hash table (linear probing, power-of-two size) of ids
# keyed by exact int64 cell indices stored per id ---------------------------------------------


@njit(cache=True, inline="always")
def cell_key(a, b, c, inv_res, gridded):
    """Cell indices of the (up to three) gridded values ``a, b, c`` (0 where not gridded)."""
    kx = int(np.floor(a * inv_res[0])) if gridded[0] else 0
    ky = int(np.floor(b * inv_res[1])) if gridded[1] else 0
    kw = int(np.floor(c * inv_res[2])) if gridded[2] else 0
    return (kx, ky, kw)


@njit(cache=True, inline="always")
def slot(kx, ky, kw, mask):
    """Home slot of cell ``(kx, ky, kw)``: multiplicative mixing (int64 wraps), then a fold."""
    h = kx * 0x27D4EB2F165667C5 + ky * 0x165667B19E3779F9 + kw * 0x1B873593
    h ^= h >> 29
    return h & mask


@njit(cache=True)
def find(table, keys, kx, ky, kw, mask):
    """``(id or -1, slot)`` of cell ``(kx, ky, kw)``; ``keys[id]`` is the cell of ``id``."""
    i = slot(kx, ky, kw, mask)
    while True:
        v = table[i]
        if v < 0:
            return -1, i
        if keys[v, 0] == kx and keys[v, 1] == ky and keys[v, 2] == kw:
            return v, i
        i = (i + 1) & mask


@njit(cache=True)
def rehash(keys, n, size):
    """A table of ``size`` slots holding ids ``0 .. n - 1`` (cells ``keys[:n]``)."""
    table = np.full(size, -1, np.int64)
    mask = size - 1
    for v in range(n):
        _, i = find(table, keys, keys[v, 0], keys[v, 1], keys[v, 2], mask)
        table[i] = v
    return table


# Goal distances (``core.goal_distance.scalar_goal_distance_fn``) -------------------------------


@njit(cache=True, inline="always")
def ball_gap(x, y, cx, cy, r):
    """Gap to the goal ball on ``(x, y)``: ``max(|p - c| - r, 0)``."""
    di = x - cx
    dj = y - cy
    g = math.sqrt(di * di + dj * dj) - r
    return 0.0 if g < 0.0 else g


@njit(cache=True, inline="always")
def box_gap(x0, x1, nb, c0, c1, t0, t1):
    """Distance to the goal box on its finite dimensions (``nb``: one or two), the state's
    values there ``x0, x1``, the box's centres ``c0, c1`` and tolerances ``t0, t1``."""
    e0 = abs(x0 - c0) - t0
    e0 = 0.0 if e0 < 0.0 else e0
    if nb == 1:
        return math.sqrt(e0 * e0)
    e1 = abs(x1 - c1) - t1
    e1 = 0.0 if e1 < 0.0 else e1
    return math.sqrt(e0 * e0 + e1 * e1)


# Heuristics (``objectives``' scalar twins) ---------------------------------------------------


@njit(cache=True, inline="always")
def speed_aware_time(gap, v, vmax, a):
    """``TimeObjective.scalar_heuristic_fn``: time to cover ``gap`` from speed ``|v|`` with
    acceleration ``<= a`` up to ``vmax``."""
    v0 = abs(v)
    v0 = vmax if v0 > vmax else v0
    d_acc = (vmax * vmax - v0 * v0) / (2.0 * a)
    if gap <= d_acc:
        return (math.sqrt(v0 * v0 + (2.0 * a) * gap) - v0) / a
    return (vmax - v0) / a + (gap - d_acc) / vmax


@njit(cache=True, inline="always")
def field_h(x, y, gd, hpar):
    """``FieldHeuristicObjective.scalar_heuristic_fn``: ``rate x max(gd, bound)``, the bound
    the table entry of ``(x, y)``'s cell (0 outside), ``hpar = (rate, weight, x0, y0, 1 / h,
    nx, ny, table...)``; the weight applied last, as the Python backend does."""
    fx = (x - hpar[2]) * hpar[4]
    fy = (y - hpar[3]) * hpar[4]
    b = 0.0
    if fx >= 0.0 and fy >= 0.0:
        ix = int(np.floor(fx))
        iy = int(np.floor(fy))
        nx = int(hpar[5])
        if ix < nx and iy < int(hpar[6]):
            b = hpar[7 + iy * nx + ix]
    h = hpar[0] * (gd if gd >= b else b)
    return h if hpar[1] == 1.0 else hpar[1] * h


@njit(cache=True)
def _bang_bang(x0, v0, x1, v1, vv0, one_av0, a):
    dx = x1 - x0
    base = 0.5 * (vv0 + v1 * v1)
    tol_s = -(1e-12 * (1.0 + base + a * abs(dx)))
    tol = 1e-9 * (one_av0 + abs(v1))
    adx = a * dx
    s_up = base + adx
    vs_up = math.sqrt(0.0 if s_up < 0.0 else s_up)
    t = math.inf
    if s_up >= tol_s and vs_up >= v0 - tol and vs_up >= v1 - tol:
        t = (2.0 * vs_up - v0 - v1) / a
    s_dn = base - adx
    vs_dn = -math.sqrt(0.0 if s_dn < 0.0 else s_dn)
    if s_dn >= tol_s and vs_dn <= v0 + tol and vs_dn <= v1 + tol:
        t_dn = (v0 + v1 - 2.0 * vs_dn) / a
        if t_dn < t:
            t = t_dn
    return t


@njit(cache=True, inline="always")
def _clip_try(best, xc, vc, x0, v0, xl, xh, vl, vh, vv0, one_av0, a):
    x1 = xl if xc < xl else (xh if xc > xh else xc)
    v1 = vl if vc < vl else (vh if vc > vh else vc)
    t = _bang_bang(x0, v0, x1, v1, vv0, one_av0, a)
    return t if t < best else best


@njit(cache=True)
def box_min_time(x0, v0, xl, xh, vl, vh, a):
    """``double_integrator_time.min_time_to_box_scalar``: bang-bang minimum time into the box,
    over the same 16 candidates in the same order."""
    if xl <= x0 <= xh and vl <= v0 <= vh:
        return 0.0
    two_a = 2.0 * a
    vv0 = v0 * v0
    one_av0 = 1.0 + abs(v0)
    best = math.inf
    best = _clip_try(best, xl, vl, x0, v0, xl, xh, vl, vh, vv0, one_av0, a)
    best = _clip_try(best, xl, vh, x0, v0, xl, xh, vl, vh, vv0, one_av0, a)
    best = _clip_try(best, xh, vl, x0, v0, xl, xh, vl, vh, vv0, one_av0, a)
    best = _clip_try(best, xh, vh, x0, v0, xl, xh, vl, vh, vv0, one_av0, a)
    for q in range(4):
        ve = vl if q % 2 == 0 else vh
        s = 1.0 if q < 2 else -1.0
        best = _clip_try(
            best, x0 + s * (ve * ve - vv0) / two_a, ve, x0, v0, xl, xh, vl, vh, vv0, one_av0, a
        )
    for sign in (1.0, -1.0):  # (xe, sq) then (xe, -sq): sq recomputed, identical values
        for q in range(4):
            xe = xl if q % 2 == 0 else xh
            s = 1.0 if q < 2 else -1.0
            z = vv0 + two_a * s * (xe - x0)
            sq = math.sqrt(0.0 if z < 0.0 else z)
            best = _clip_try(best, xe, sign * sq, x0, v0, xl, xh, vl, vh, vv0, one_av0, a)
    return best if best > 0.0 else 0.0
