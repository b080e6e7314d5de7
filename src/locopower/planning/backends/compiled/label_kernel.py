"""Numba kernel of the bi-criteria label search (imported lazily by
:mod:`locopower.planning.tradeoff.compiled_labels`).

The same search as :func:`locopower.planning.tradeoff.labels.label_search` (labels with
``(a, b)`` dominance per grid cell, the planner's edges, validity and grid keys), plus
admissible pruning (see :mod:`locopower.planning.tradeoff.compiled_labels` for the bounds and
why they are admissible):

- ``first`` mode (minimum ``a`` with ``b <= bound_b``): a label whose ``b + d rate_b`` exceeds
  ``bound_b``, whose *joint* bound ``a + d psi((bound_b - b) / d)`` exceeds the incumbent
  ``inc_a``, or whose joint bound is infinite (no rate mix meets the limit) is dropped; labels
  are popped best-first on ``(a + d psi, b + d rate_b)``; a goal label, once generated,
  is the incumbent from then on;
- ``front`` mode (``a`` = time, ``b`` = energy): a label is dropped when every completion its
  bounds allow, ``(a + tau, b + d chi(tau / d))`` for ``tau >= d rate_a``, is strictly dominated
  by an already known plan (the staircase ``stair_a, stair_b``) or by the last front point.

``d`` is a lower bound on the remaining path length (the goal gap rounded up to whole
edges); ``psi``/``chi`` are the lower convex envelopes of the
controls' per-metre rates (``hull_x`` ascending, ``hull_y`` descending).

Its own helpers are :mod:`.label_bounds`, :mod:`.label_successors` and :mod:`.label_store`
(why the loop never grows an array itself); the clock, heap, cell table, edges and obstacle
tests are the planner kernel's (:mod:`.kernel_parts`, :mod:`.kernel_edges`). numba's disk
cache of the label kernel is keyed by the contents of all of them
(:data:`.cache.LABEL_KERNEL_SOURCES`), so an edit of a helper recompiles the kernel.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from locopower.planning.backends.compiled import cache

cache.install()  # before the first @njit(cache=True): one stamp per kernel's sources

from locopower.planning.backends.compiled.kernel_parts import (  # noqa: E402
    cell_key,
    find,
    now,
    pop_fix,
    push,
)
from locopower.planning.backends.compiled.label_bounds import (  # noqa: E402
    dist_lb,
    hull,
    stair_dominated,
)
from locopower.planning.backends.compiled.label_store import (  # noqa: E402
    BEST_LIM,
    COUNTER,
    EXPANSIONS,
    GROW,
    HSIZE,
    INC_LIM,
    MAXCAP,
    NCELL,
    NGOAL,
    NL,
    NMEMO,
    NPOOL,
    POPS,
    PRUNED_B,
    PRUNED_INC,
    STATUS,
    grow,
    new_state,
    new_store,
    short,
)
from locopower.planning.backends.compiled.label_successors import VALID, successors  # noqa: E402

FOUND, ITERATION_LIMIT, TIME_LIMIT, NO_PATH = 0, 1, 2, 3


@njit(cache=True)
def label_kernel(
    start,  # (3,) x, y, yaw
    mode,  # 0: body-frame offsets body[0, j, t] = (dx, dy, dyaw); 1: XRL arcs (omega t, v t, 0)
    body,  # (1, b, K, 3)
    arc_r,  # (b, 2) mode 1: (v / omega, -v / omega)
    straight,  # (b,) bool, mode 1
    ca,  # (b,) edge cost a
    cb,  # (b,) edge cost b
    rate_a,  # a per metre of remaining length, lower bound
    rate_b,
    hx,  # (m,) lower convex envelope, see the module docstring
    hy,
    joint,  # use the envelope
    inv_res,  # (3,)
    gridded,  # (3,) bool
    world,  # a kernel_types.WorldTable (no occupancy image)
    reach,
    goal_c,
    goal_r,
    l_min,  # shortest and longest edge [m] (0: no whole-edge rounding of the bounds)
    l_max,
    first,  # True: constrained ("first"); False: front
    bound_b,
    inc_a,
    st_a,
    st_b,
    rtol,
    max_exp,
    max_time,
    t0,
    capacity,  # labels the arrays first hold (grown on demand)
):
    b = ca.shape[0]
    labels, cells, pool, heap, succ, table, goals = new_store(b, capacity)
    iv, fv = new_state()
    if math.isfinite(inc_a):
        fv[INC_LIM] = inc_a + rtol * (inc_a if inc_a > 1.0 else 1.0)
    # The root label, its cell and its heap entry.
    ls, la, lb, lpar, lctl, lcell, lalive, lgoal = labels
    ckey, coff, csz, ccap, _, _ = cells
    pa, pb, pid = pool
    kx, ky, kw = cell_key(start[0], start[1], start[2], inv_res, gridded)
    ls[0] = start
    la[0] = 0.0
    lb[0] = 0.0
    lpar[0] = -1
    lctl[0] = -1
    lcell[0] = 0
    lalive[0] = True
    lgoal[0] = math.hypot(start[0] - goal_c[0], start[1] - goal_c[1]) - goal_r <= 0.0
    ckey[0, 0], ckey[0, 1], ckey[0, 2] = kx, ky, kw
    coff[0] = 0
    csz[0] = 1
    ccap[0] = 4
    pa[0] = 0.0
    pb[0] = 0.0
    pid[0] = 0
    _, slot = find(table, ckey, kx, ky, kw, table.shape[0] - 1)
    table[slot] = 0
    d0 = dist_lb(start[0], start[1], goal_c[0], goal_c[1], goal_r, l_min, l_max)
    push(heap[0], heap[1], heap[2], heap[3], 0, d0 * rate_a, d0 * rate_b, 0, 0)
    iv[NL], iv[NCELL], iv[NPOOL], iv[HSIZE], iv[MAXCAP] = 1, 1, 4, 1, 4
    iv[STATUS] = NO_PATH
    near = np.empty(world.circles.shape[0], np.int64)
    near_p = np.empty(world.pbounds.shape[0], np.int64)
    scratch = (np.ones((1, b), np.bool_), np.empty(b, np.bool_), np.empty((b, 3)))
    while True:
        code = run(
            mode, body, arc_r, straight, ca, cb, rate_a, rate_b, hx, hy, joint, inv_res,
            gridded, world, reach, goal_c, goal_r, l_min, l_max, first, bound_b, st_a, st_b,
            rtol, max_exp, max_time, t0, near, near_p, scratch,
            labels, cells, pool, heap, succ, table, goals, iv, fv,
        )  # fmt: skip
        if code != GROW:
            break
        labels, cells, pool, heap, succ, table, goals = grow(
            labels, cells, pool, heap, succ, table, goals, iv, b
        )
    status = iv[STATUS]
    ngoal = iv[NGOAL]
    if status == NO_PATH and ngoal > 0:
        status = FOUND
    nl = iv[NL]
    ls, la, lb, lpar, lctl, _, _, _ = labels
    return (
        status,
        goals[:ngoal].copy(),
        iv[EXPANSIONS],
        nl,
        iv[PRUNED_B] != 0,
        iv[PRUNED_INC] != 0,
        ls[:nl].copy(),
        la[:nl].copy(),
        lb[:nl].copy(),
        lpar[:nl].copy(),
        lctl[:nl].copy(),
    )


@njit(cache=True)
def run(
    mode, body, arc_r, straight, ca, cb, rate_a, rate_b, hx, hy, joint, inv_res, gridded,
    world, reach, goal_c, goal_r, l_min, l_max, first, bound_b, st_a, st_b, rtol, max_exp,
    max_time, t0, near, near_p, scratch, labels, cells, pool, heap, succ, table, goals, iv, fv,
):  # fmt: skip
    """The search loop, from the state in ``iv``/``fv`` until the search ends (its status)
    or an expansion might not fit the arrays (:data:`.label_store.GROW`, state saved)."""
    b = ca.shape[0]
    use_bounds, bounds, body_r = world.use_bounds, world.bounds, world.body_r
    circles, discs, pverts, poff = world.circles, world.discs, world.pverts, world.poff
    pbounds, clear_tol = world.pbounds, world.clear_tol
    use_grid, grid_blocked = world.use_grid, world.grid_blocked
    grid_origin, grid_mpp = world.grid_origin, world.grid_mpp
    idx_f, idx_i = world.idx_f, world.idx_i
    finite_b = math.isfinite(bound_b)
    bound_lim = bound_b + rtol * (bound_b if bound_b > 1.0 else 1.0) if finite_b else math.inf
    lb_safe = 1.0 - 1e-9  # bounds shaved by round-off before comparing
    ls, la, lb, lpar, lctl, lcell, lalive, lgoal = labels
    ckey, coff, csz, ccap, mstate, mbase = cells
    pa, pb, pid = pool
    hf, hh, hc, hv = heap
    sx, sy, sw, sflag, skey, scell, sgoal, sdist = succ
    shape_ok, ok, cs = scratch
    tmask = table.shape[0] - 1
    nl, ncell, npool, hsize = iv[NL], iv[NCELL], iv[NPOOL], iv[HSIZE]
    counter, expansions, ngoal, nmemo = iv[COUNTER], iv[EXPANSIONS], iv[NGOAL], iv[NMEMO]
    pops, maxcap = iv[POPS], iv[MAXCAP]
    pruned_b, pruned_inc = iv[PRUNED_B] != 0, iv[PRUNED_INC] != 0
    inc_lim, best_lim = fv[INC_LIM], fv[BEST_LIM]
    status = NO_PATH
    while True:
        if hsize == 0:
            break
        if expansions >= max_exp:
            status = ITERATION_LIMIT
            break
        pops += 1
        if (pops & 255) == 0 and now() - t0 > max_time:
            status = TIME_LIMIT
            break
        if short(nl, hsize, ncell, npool, nmemo, ngoal, maxcap, b, la.shape[0], hf.shape[0],
                 coff.shape[0], tmask + 1, pa.shape[0], sx.shape[0], goals.shape[0]):  # fmt: skip
            status = GROW  # the caller grows the arrays and calls again
            pops -= 1
            break
        fb_pop = hh[0]
        li = hv[0]
        hsize -= 1
        if hsize > 0:
            pop_fix(hf, hh, hc, hv, hsize)
        if not lalive[li]:
            continue
        if not first and fb_pop >= best_lim:
            continue
        if lgoal[li]:
            goals[ngoal] = li
            ngoal += 1
            if first:
                status = FOUND
                break
            best_lim = lb[li] - rtol * (lb[li] if lb[li] > 1.0 else 1.0)
            continue
        expansions += 1
        px, py, pyaw = ls[li, 0], ls[li, 1], ls[li, 2]
        r0 = lcell[li]
        base = mbase[r0]
        if base < 0 or not (mstate[r0, 0] == px and mstate[r0, 1] == py and mstate[r0, 2] == pyaw):
            if base < 0:  # the cell's first expansion: a block of b successors
                base = nmemo
                mbase[r0] = base
                nmemo += b
            mstate[r0, 0], mstate[r0, 1], mstate[r0, 2] = px, py, pyaw
            successors(
                px, py, pyaw, ckey[r0], mode, body, arc_r, straight, shape_ok, inv_res, gridded,
                use_bounds, bounds, body_r, circles, discs, pverts, poff, pbounds, clear_tol,
                use_grid, grid_blocked, grid_origin, grid_mpp, idx_f, idx_i, reach, goal_c,
                goal_r, l_min,
                l_max, near, near_p, ok, cs,
                sx, sy, sw, sflag, skey, scell, sgoal, sdist, base,
            )  # fmt: skip
        ga0 = la[li]
        gb0 = lb[li]
        for j in range(b):
            i = base + j
            if sflag[i] != VALID:
                continue
            a = ga0 + ca[j]
            bb = gb0 + cb[j]
            in_goal = sgoal[i]
            d = sdist[i]
            fb = bb + lb_safe * d * rate_b
            if first:
                if fb > bound_lim:
                    pruned_b = True
                    continue
                fa = a + lb_safe * d * rate_a
                if joint and finite_b and d > 0.0:
                    psi = hull((bound_b - bb) / d, hx, hy)
                    if psi == math.inf:
                        pruned_b = True
                        continue
                    fj = a + lb_safe * d * psi
                    if fj > fa:
                        fa = fj
                if fa > inc_lim:
                    pruned_inc = True
                    continue
                if in_goal and joint:  # a plan that meets the limit: the incumbent from now on
                    lim_a = a + rtol * (a if a > 1.0 else 1.0)
                    if lim_a < inc_lim:
                        inc_lim = lim_a
            else:
                if fb >= best_lim:
                    continue
                fa = a + lb_safe * d * rate_a
                if joint and stair_dominated(a, bb, lb_safe * d, rate_a, hx, hy, st_a, st_b,
                                              rtol):  # fmt: skip
                    pruned_inc = True
                    continue
            # Cell dominance (non-dominated labels of a cell in a list, a ascending).
            r = scell[i]
            if r < 0:
                kx, ky, kw = skey[i, 0], skey[i, 1], skey[i, 2]
                r, slot = find(table, ckey, kx, ky, kw, tmask)
            if r < 0:
                r = ncell
                ncell += 1
                ckey[r, 0], ckey[r, 1], ckey[r, 2] = kx, ky, kw
                coff[r] = npool
                csz[r] = 0
                ccap[r] = 4
                npool += 4
                table[slot] = r
            scell[i] = r
            tol_a = rtol * (a if a > 1.0 else 1.0)
            tol_b = rtol * (bb if bb > 1.0 else 1.0)
            off = coff[r]
            sz = csz[r]
            lo = 0
            hi = sz
            while lo < hi:  # first label with a' >= a
                mid = (lo + hi) >> 1
                if pa[off + mid] < a:
                    lo = mid + 1
                else:
                    hi = mid
            lo2 = lo
            hi = sz
            while lo2 < hi:  # past the last label with a' <= a + tol
                mid = (lo2 + hi) >> 1
                if pa[off + mid] <= a + tol_a:
                    lo2 = mid + 1
                else:
                    hi = mid
            if lo2 > 0 and pb[off + lo2 - 1] <= bb + tol_b:
                continue  # dominated (the smallest b among a' <= a + tol)
            k = lo
            while k < sz and pb[off + k] >= bb:  # the labels it dominates: a contiguous run
                lalive[pid[off + k]] = False
                k += 1
            removed = k - lo
            if removed == 0:
                if sz + 1 > ccap[r]:  # move the cell's block to the pool's end, twice as big
                    ncap = 2 * ccap[r]
                    pa[npool : npool + sz] = pa[off : off + sz]
                    pb[npool : npool + sz] = pb[off : off + sz]
                    pid[npool : npool + sz] = pid[off : off + sz]
                    off = npool
                    coff[r] = off
                    ccap[r] = ncap
                    npool += ncap
                    if ncap > maxcap:
                        maxcap = ncap
                for q in range(sz, lo, -1):
                    pa[off + q] = pa[off + q - 1]
                    pb[off + q] = pb[off + q - 1]
                    pid[off + q] = pid[off + q - 1]
            elif removed > 1:
                sh = removed - 1
                for q in range(k, sz):
                    pa[off + q - sh] = pa[off + q]
                    pb[off + q - sh] = pb[off + q]
                    pid[off + q - sh] = pid[off + q]
            csz[r] = sz - removed + 1
            pa[off + lo] = a
            pb[off + lo] = bb
            pid[off + lo] = nl
            nid = nl
            nl += 1
            ls[nid, 0] = sx[i]
            ls[nid, 1] = sy[i]
            ls[nid, 2] = sw[i]
            la[nid] = a
            lb[nid] = bb
            lpar[nid] = li
            lctl[nid] = j
            lcell[nid] = r
            lalive[nid] = True
            lgoal[nid] = in_goal
            counter += 1
            push(hf, hh, hc, hv, hsize, fa, fb, counter, nid)
            hsize += 1
    iv[NL], iv[NCELL], iv[NPOOL], iv[HSIZE], iv[MAXCAP] = nl, ncell, npool, hsize, maxcap
    iv[COUNTER], iv[EXPANSIONS], iv[NGOAL], iv[NMEMO] = counter, expansions, ngoal, nmemo
    iv[POPS] = pops
    iv[PRUNED_B], iv[PRUNED_INC] = pruned_b, pruned_inc
    fv[INC_LIM], fv[BEST_LIM] = inc_lim, best_lim
    iv[STATUS] = status
    return status
