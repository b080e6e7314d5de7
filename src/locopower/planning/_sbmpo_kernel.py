"""Numba kernel of the compiled SBMPO backend (imported lazily by :mod:`.compiled` only).

The search semantics are those of :mod:`locopower.planning.sbmpo` (see its docstring), for a
planar model whose edges are fixed body-frame offsets rotated by the parent's heading and
translated to its position (the unicycle under an explicit control set), a world of bounds and
inflated circles, a ball goal on position, and per-control constant edge and tie-break costs.

This module imports numba at import time; nothing in the package imports it at import time.
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np
from numba import njit

# Status codes returned by the kernel (mapped to PlannerStatus by the caller).
FOUND, ITERATION_LIMIT, TIME_LIMIT, NO_PATH, GENERATION_LIMIT = 0, 1, 2, 3, 4


@njit(cache=True)
def _now() -> float:
    with numba.objmode(t="float64"):
        t = time.perf_counter()
    return t


@njit(cache=True)
def _grow1(a, n):
    out = np.empty(max(2 * a.shape[0], n), a.dtype)
    out[: a.shape[0]] = a
    return out


@njit(cache=True)
def _grow2(a, n):
    out = np.empty((max(2 * a.shape[0], n), a.shape[1]), a.dtype)
    out[: a.shape[0]] = a
    return out


@njit(cache=True)
def _less(hf, hh, hc, i, j):
    # Python tuple order of heap entries (f, h, counter): counters are unique.
    if hf[i] != hf[j]:
        return hf[i] < hf[j]
    if hh[i] != hh[j]:
        return hh[i] < hh[j]
    return hc[i] < hc[j]


@njit(cache=True)
def _swap(hf, hh, hc, hv, i, j):
    hf[i], hf[j] = hf[j], hf[i]
    hh[i], hh[j] = hh[j], hh[i]
    hc[i], hc[j] = hc[j], hc[i]
    hv[i], hv[j] = hv[j], hv[i]


@njit(cache=True)
def _sift_up(hf, hh, hc, hv, i):
    while i > 0:
        p = (i - 1) >> 1
        if _less(hf, hh, hc, i, p):
            _swap(hf, hh, hc, hv, i, p)
            i = p
        else:
            break


@njit(cache=True)
def _sift_down(hf, hh, hc, hv, i, size):
    while True:
        lft = 2 * i + 1
        if lft >= size:
            break
        c = lft
        if lft + 1 < size and _less(hf, hh, hc, lft + 1, lft):
            c = lft + 1
        if _less(hf, hh, hc, c, i):
            _swap(hf, hh, hc, hv, i, c)
            i = c
        else:
            break


@njit(cache=True)
def _key(x, y, yaw, inv_res, gridded):
    kx = int(np.floor(x * inv_res[0])) if gridded[0] else 0
    ky = int(np.floor(y * inv_res[1])) if gridded[1] else 0
    kw = int(np.floor(yaw * inv_res[2])) if gridded[2] else 0
    return (kx, ky, kw)


@njit(cache=True)
def _slot(kx, ky, kw, mask):
    # Multiplicative mixing of the three cell indices (int64 arithmetic wraps), then a fold.
    h = kx * 0x27D4EB2F165667C5 + ky * 0x165667B19E3779F9 + kw * 0x1B873593
    h ^= h >> 29
    return h & mask


@njit(cache=True)
def _find(table, vkey, kx, ky, kw, mask):
    """``(vertex or -1, slot)`` of cell ``(kx, ky, kw)`` in the open-addressing table."""
    i = _slot(kx, ky, kw, mask)
    while True:
        v = table[i]
        if v < 0:
            return -1, i
        if vkey[v, 0] == kx and vkey[v, 1] == ky and vkey[v, 2] == kw:
            return v, i
        i = (i + 1) & mask


@njit(cache=True)
def _rehash(vkey, nv, size):
    table = np.full(size, -1, np.int64)
    mask = size - 1
    for v in range(nv):
        _, i = _find(table, vkey, vkey[v, 0], vkey[v, 1], vkey[v, 2], mask)
        table[i] = v
    return table


@njit(cache=True, inline="always")
def _edge_state(mode, body, arc_r, straight, j, t, px, py, pyaw, c0, s0):
    """State ``t`` of control ``j``'s edge from ``(px, py, pyaw)`` (``c0, s0``: its cos, sin);
    yaw not wrapped. The same operations, in the same order, as the models' batch code."""
    if mode == 0:  # Unicycle: body-frame offsets rotated by the heading (one matrix product)
        dx = body[j, t, 0]
        dy = body[j, t, 1]
        return dx * c0 + dy * (-s0) + px, dx * s0 + dy * c0 + py, pyaw + body[j, t, 2]
    th = pyaw + body[j, t, 0]  # XRL: closed-form arcs (body = (omega t, v t))
    if straight[j]:
        d = body[j, t, 1]
        return px + d * c0, py + d * s0, th
    return px + arc_r[j, 0] * (math.sin(th) - s0), py + arc_r[j, 1] * (math.cos(th) - c0), th


@njit(cache=True)
def _polygon_hit(x, y, pverts, a0, a1, margin):
    """Whether ``(x, y)`` is inside polygon ``pverts[a0:a1]`` or closer than ``margin``."""
    inside = False
    best = math.inf
    for q in range(a0, a1):
        ax, ay = pverts[q, 0], pverts[q, 1]
        nq = q + 1 if q + 1 < a1 else a0
        bx, by = pverts[nq, 0], pverts[nq, 1]
        if (ay > y) != (by > y):
            if x < ax + (y - ay) * (bx - ax) / (by - ay):
                inside = not inside
        if margin > 0:
            ex = bx - ax
            ey = by - ay
            u = ((x - ax) * ex + (y - ay) * ey) / (ex * ex + ey * ey)
            u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
            ddx = x - (ax + u * ex)
            ddy = y - (ay + u * ey)
            d2 = ddx * ddx + ddy * ddy
            if d2 < best:
                best = d2
    return inside or (margin > 0 and best < margin * margin)


@njit(cache=True)
def search(
    start,  # (3,) x, y, yaw
    mode,  # 0: Unicycle body-frame offsets; 1: XRL arcs
    body,  # (b, K, 3) mode 0: offsets (dx, dy, dyaw); mode 1: (omega t, v t, unused)
    arc_r,  # (b, 2) mode 1: (v / omega, -v / omega)
    straight,  # (b,) bool, mode 1: straight controls
    dyaw_min,
    dyaw_max,
    reach_m,  # max |v| T over the controls
    c_edge,  # (b,) primary edge cost per control
    c_tie,  # (b,) tie-break edge cost per control
    inv_res,  # (3,) 1 / r_i (any value where not gridded)
    gridded,  # (3,) bool
    use_bounds,
    bounds,  # (4,) x_min, x_max, y_min, y_max
    body_r,
    circles,  # (nc, 3) cx, cy, (cr + body_r)^2
    discs,  # (nc + np, 3) cx, cy, cr + body_r (reach filter; polygons: bounding circles)
    pverts,  # (total, 2) polygon vertices, polygon k = pverts[poff[k]:poff[k + 1]]
    poff,  # (np + 1,) int64
    pbounds,  # (np, 3) bounding circle (x, y, squared radius with margin): pre-filter
    clear_tol,
    goal_c,  # (2,)
    goal_r,
    h_scale,  # heuristic = h_scale * goal distance (1.0: the distance itself)
    rtol,
    max_exp,
    max_gen,
    max_time,
    t0,
):
    b = body.shape[0]
    kk = body.shape[1]
    nc = circles.shape[0]
    npoly = pbounds.shape[0]
    unicycle = mode == 0
    two_pi = 2.0 * math.pi
    reach_lim0 = (1.0 + 1e-9) * reach_m
    neg_inf = -math.inf
    check_time = math.isfinite(max_time)

    cap = 1 << 14
    vs = np.empty((cap, 3))
    vg = np.empty(cap)
    vtb = np.empty(cap)
    vpar = np.empty(cap, np.int64)
    vctl = np.empty(cap, np.int64)
    vce = np.empty(cap)
    vdep = np.empty(cap, np.int64)
    vclosed = np.zeros(cap, np.bool_)
    vgoal = np.zeros(cap, np.bool_)
    vcnt = np.empty(cap, np.int64)
    vgate = np.empty(cap)
    hcap = 1 << 14
    hf = np.empty(hcap)
    hh = np.empty(hcap)
    hc = np.empty(hcap, np.int64)
    hv = np.empty(hcap, np.int64)
    gl = np.empty(1024, np.int64)
    ngl = 0

    # The implicit grid: an open-addressing hash table of vertex ids keyed by cell indices
    # (exact int64 keys, stored per vertex), kept at most half full.
    vkey = np.empty((cap, 3), np.int64)
    tsize = 1 << 15
    table = np.full(tsize, -1, np.int64)
    tmask = tsize - 1

    sx, sy, syaw = start[0], start[1], start[2]
    di = sx - goal_c[0]
    dj = sy - goal_c[1]
    d = math.sqrt(di * di + dj * dj) - goal_r
    d0 = 0.0 if d < 0.0 else d
    h0 = d0 if h_scale == 1.0 else h_scale * d0
    vs[0, 0], vs[0, 1], vs[0, 2] = sx, sy, syaw
    vg[0] = 0.0
    vtb[0] = 0.0
    vpar[0] = -1
    vctl[0] = -1
    vce[0] = 0.0
    vdep[0] = 0
    vclosed[0] = False
    vgoal[0] = d0 <= 0.0
    vcnt[0] = 0
    vgate[0] = rtol
    nv = 1
    kx, ky, kw = _key(sx, sy, syaw, inv_res, gridded)
    vkey[0, 0], vkey[0, 1], vkey[0, 2] = kx, ky, kw
    _, slot = _find(table, vkey, kx, ky, kw, tmask)
    table[slot] = 0
    if d0 <= 0.0:
        gl[0] = 0
        ngl = 1
    hf[0], hh[0], hc[0], hv[0] = h0, h0, 0, 0
    hsize = 1
    counter = 0
    expansions = 0
    max_depth = 0
    pruned = False
    found = -1
    status = NO_PATH

    near = np.empty(nc, np.int64)
    near_p = np.empty(npoly, np.int64)
    ok = np.empty(b, np.bool_)
    cx_ = np.empty(b)
    cy_ = np.empty(b)
    cw_ = np.empty(b)
    kept_i = np.empty(b, np.int64)
    kept_v = np.empty(b, np.int64)
    kept_c = np.empty(b, np.int64)

    while hsize > 0:
        if expansions >= max_exp:
            status = ITERATION_LIMIT
            break
        if check_time and _now() - t0 > max_time:
            status = TIME_LIMIT
            break
        cnt = hc[0]
        vid = hv[0]
        hsize -= 1
        if hsize > 0:
            hf[0], hh[0], hc[0], hv[0] = hf[hsize], hh[hsize], hc[hsize], hv[hsize]
            _sift_down(hf, hh, hc, hv, 0, hsize)
        if vclosed[vid] or vcnt[vid] != cnt:
            continue  # stale entry
        if vgoal[vid]:
            found = vid
            status = FOUND
            break
        vclosed[vid] = True
        vgate[vid] = neg_inf
        expansions += 1
        depth = vdep[vid]
        if depth >= max_gen:
            pruned = True
            continue
        px, py, pyaw = vs[vid, 0], vs[vid, 1], vs[vid, 2]
        c0 = math.cos(pyaw)
        s0 = math.sin(pyaw)
        wrap = mode != 0 or not (-math.pi <= pyaw + dyaw_min and pyaw + dyaw_max < math.pi)

        # Obstacles within reach (the others cannot be touched by any edge of this expansion).
        lim = reach_lim0 + clear_tol * (1.0 + abs(px) + abs(py))
        chk_bounds = False
        if use_bounds:
            m = min(px - bounds[0], bounds[1] - px, py - bounds[2], bounds[3] - py)
            chk_bounds = m - body_r <= lim
        nn = 0
        for q in range(nc):
            if math.hypot(px - discs[q, 0], py - discs[q, 1]) - discs[q, 2] <= lim:
                near[nn] = q
                nn += 1
        npn = 0
        for q in range(npoly):
            if math.hypot(px - discs[nc + q, 0], py - discs[nc + q, 1]) - discs[nc + q, 2] <= lim:
                near_p[npn] = q
                npn += 1
        check = chk_bounds or nn > 0 or npn > 0
        any_ok = False
        for j in range(b):
            good = True
            if check:
                for t in range(1, kk):
                    if unicycle:  # (inline: the hot loop)
                        dx = body[j, t, 0]
                        dy = body[j, t, 1]
                        x = dx * c0 + dy * (-s0) + px
                        y = dx * s0 + dy * c0 + py
                    else:
                        x, y, _ = _edge_state(
                            mode, body, arc_r, straight, j, t, px, py, pyaw, c0, s0
                        )
                    if chk_bounds:
                        if not (
                            x >= bounds[0] + body_r
                            and x <= bounds[1] - body_r
                            and y >= bounds[2] + body_r
                            and y <= bounds[3] - body_r
                        ):
                            good = False
                            break
                    for qq in range(nn):
                        q = near[qq]
                        ex = x - circles[q, 0]
                        ey = y - circles[q, 1]
                        if not (ex * ex + ey * ey >= circles[q, 2]):
                            good = False
                            break
                    if not good:
                        break
                    for qq in range(npn):
                        q = near_p[qq]
                        ex = x - pbounds[q, 0]
                        ey = y - pbounds[q, 1]
                        if ex * ex + ey * ey <= pbounds[q, 2] and _polygon_hit(
                            x, y, pverts, poff[q], poff[q + 1], body_r
                        ):
                            good = False
                            break
                    if not good:
                        break
            ok[j] = good
            if good:
                any_ok = True
                if unicycle:
                    dx = body[j, kk - 1, 0]
                    dy = body[j, kk - 1, 1]
                    x = dx * c0 + dy * (-s0) + px
                    y = dx * s0 + dy * c0 + py
                    w = pyaw + body[j, kk - 1, 2]
                else:
                    x, y, w = _edge_state(
                        mode, body, arc_r, straight, j, kk - 1, px, py, pyaw, c0, s0
                    )
                cx_[j] = x
                cy_[j] = y
                if wrap:
                    w = np.remainder(w + math.pi, two_pi) - math.pi
                cw_[j] = w
        if not any_ok:
            continue
        cdepth = depth + 1
        if cdepth > max_depth:
            max_depth = cdepth
        gpar = vg[vid]
        tbpar = vtb[vid]
        nk = 0
        # Pass 1: merge into the grid.
        for j in range(b):
            if not ok[j]:
                continue
            gj = gpar + c_edge[j]
            tbj = tbpar + c_tie[j]
            kx, ky, kw = _key(cx_[j], cy_[j], cw_[j], inv_res, gridded)
            r, slot = _find(table, vkey, kx, ky, kw, tmask)
            if r < 0:
                counter += 1
                if nv >= vs.shape[0]:
                    vs = _grow2(vs, nv + 1)
                    vg = _grow1(vg, nv + 1)
                    vtb = _grow1(vtb, nv + 1)
                    vpar = _grow1(vpar, nv + 1)
                    vctl = _grow1(vctl, nv + 1)
                    vce = _grow1(vce, nv + 1)
                    vdep = _grow1(vdep, nv + 1)
                    vclosed = _grow1(vclosed, nv + 1)
                    vgoal = _grow1(vgoal, nv + 1)
                    vcnt = _grow1(vcnt, nv + 1)
                    vgate = _grow1(vgate, nv + 1)
                    vkey = _grow2(vkey, nv + 1)
                r = nv
                nv += 1
                vkey[r, 0], vkey[r, 1], vkey[r, 2] = kx, ky, kw
                table[slot] = r
                if 2 * nv > tsize:
                    tsize *= 2
                    tmask = tsize - 1
                    table = _rehash(vkey, nv, tsize)
            elif gj > vgate[r]:
                continue  # closed (the parent's own cell included), or not cheaper
            else:
                if vclosed[r]:
                    continue
                gw = vg[r]
                tol = rtol * (gw if gw > 1.0 else 1.0)
                if not (gj < gw - tol or (gj <= gw + tol and tbj < vtb[r])):
                    continue
                counter += 1
            vs[r, 0], vs[r, 1], vs[r, 2] = cx_[j], cy_[j], cw_[j]
            vg[r] = gj
            vtb[r] = tbj
            vpar[r] = vid
            vctl[r] = j
            vce[r] = c_edge[j]
            vdep[r] = cdepth
            vclosed[r] = False
            vgoal[r] = False
            vcnt[r] = counter
            vgate[r] = gj + rtol * (gj if gj > 1.0 else 1.0)
            kept_i[nk] = j
            kept_v[nk] = r
            kept_c[nk] = counter
            nk += 1
        # Pass 2: heap entries, in the same order (and with the same counters).
        for q in range(nk):
            j = kept_i[q]
            r = kept_v[q]
            di = cx_[j] - goal_c[0]
            dj = cy_[j] - goal_c[1]
            gd = math.sqrt(di * di + dj * dj) - goal_r
            gd = 0.0 if gd < 0.0 else gd
            hj = gd if h_scale == 1.0 else h_scale * gd
            if hsize >= hf.shape[0]:
                hf = _grow1(hf, hsize + 1)
                hh = _grow1(hh, hsize + 1)
                hc = _grow1(hc, hsize + 1)
                hv = _grow1(hv, hsize + 1)
            hf[hsize] = (gpar + c_edge[j]) + hj
            hh[hsize] = hj
            hc[hsize] = kept_c[q]
            hv[hsize] = r
            hsize += 1
            _sift_up(hf, hh, hc, hv, hsize - 1)
            if gd <= 0.0:
                vgoal[r] = True
                if ngl >= gl.shape[0]:
                    gl = _grow1(gl, ngl + 1)
                gl[ngl] = r
                ngl += 1
            else:
                vgoal[r] = False

    if status == NO_PATH and pruned:
        status = GENERATION_LIMIT
    return (
        status,
        found,
        expansions,
        max_depth,
        vs[:nv].copy(),
        vg[:nv].copy(),
        vtb[:nv].copy(),
        vpar[:nv].copy(),
        vctl[:nv].copy(),
        vce[:nv].copy(),
        vgoal[:nv].copy(),
        gl[:ngl].copy(),
    )
