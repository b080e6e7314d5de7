"""Numba kernel of the compiled SBMPO backend (imported lazily by :mod:`.compiled` only).

The search semantics are those of :mod:`locopower.planning.backends.python` (see its docstring). The
kernel knows four edge generators (``mode``):

- ``0`` planar *body-frame offsets* rotated by the parent's heading and translated to its
  position (the unicycle under an explicit control set);
- ``1`` closed-form XRL arcs (``body = (omega t, v t)``, ``arc_r = (v / omega, -v / omega)``);
- ``2`` planar *edge shapes* per speed/steering state (the Ackermann car): the edge of control
  ``j`` from a vertex in shape ``sh`` is ``body[sh, j]`` (relative ``x, y, yaw``) rotated and
  translated, its validity ``shape_ok[sh, j]``, its child's extra state ``shape_extra[sh, j]``
  and shape ``shape_child[sh, j]`` (the speed/steering dynamics do not depend on the pose, so
  they form a finite automaton built by the caller);
- ``3`` the 1-D double integrator, exact (state ``(x, v)``, no world).

Edge and tie-break costs are tables ``(shapes, controls)``; with a cost quantum the heap key
is rounded as in :mod:`locopower.planning.backends.python`. Goals: a ball on ``(x, y)``
(``gmode 0``) or a box on one or two state dimensions (``gmode 1``). Heuristics (``hmode``):
``0`` a multiple of the ball gap, ``1`` the speed-aware time bound, ``2`` the double
integrator's bang-bang time to the box (see :mod:`.kernel_parts`). Edges and obstacle tests
are shared with the label kernel (:mod:`.kernel_edges`); the loop (:func:`run`) never grows an
array itself (:mod:`.kernel_store` says why).

This module imports numba at import time; nothing in the package imports it at import time.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from locopower.planning.backends.compiled import cache

cache.install()  # before the first @njit(cache=True): one stamp per kernel's sources

from locopower.planning.backends.compiled.kernel_edges import (  # noqa: E402
    edge_discs,
    edges_free,
)
from locopower.planning.backends.compiled.kernel_parts import (  # noqa: E402
    ball_gap,
    box_gap,
    box_min_time,
    cell_key,
    field_h,
    now,
    speed_aware_time,
)
from locopower.planning.backends.compiled.kernel_parts import slot as home_slot  # noqa: E402
from locopower.planning.backends.compiled.kernel_store import (  # noqa: E402
    COUNTER,
    EXPANSIONS,
    FOUND_V,
    GROW,
    HSIZE,
    MAX_DEPTH,
    N_IV,
    NGL,
    NV,
    PRUNED,
    STATUS,
    cell_index,
    clear_cells,
    find_cell,
    grow,
    heap_pop_fix,
    heap_push,
    prefetch_row,
    put_cell,
    short,
)

# Status codes returned by the kernel (mapped to PlannerStatus by the caller).
FOUND, ITERATION_LIMIT, TIME_LIMIT, NO_PATH, GENERATION_LIMIT = 0, 1, 2, 3, 4


@njit(cache=True)
def _goal_terms(goal, objective):
    """The goal and heuristic tables' entries as scalars, for :func:`_gap_h`: ``(gmode, gx,
    gy, gr, nb, d0, d1, c0, c1, t0, t1, hmode, p0 .. p5, speed_dim)`` (0 where unused)."""
    bdims, bc, bt, hpar = goal.bdims, goal.bc, goal.bt, objective.hpar
    nb = bdims.shape[0]
    d1, c1, t1 = (bdims[1], bc[1], bt[1]) if nb > 1 else (0, 0.0, 0.0)
    p = np.zeros(6)
    k = min(6, hpar.shape[0])
    p[:k] = hpar[:k]
    return (goal.gmode, goal.goal_c[0], goal.goal_c[1], goal.goal_r, nb, bdims[0], d1, bc[0],
            c1, bt[0], t1, objective.hmode, p[0], p[1], p[2], p[3], p[4], p[5],
            objective.speed_dim)  # fmt: skip


@njit(cache=True, forceinline=True, _nrt=False)
def _gap_h(s, i, gmode, gx, gy, gr, nb, d0, d1, c0, c1, t0, t1, hmode, p0, p1, p2, p3, p4, p5,
           speed_dim):  # fmt: skip
    """``(goal gap, heuristic)`` of state ``s[i]`` (:func:`_goal_terms`): a ball (``gmode 0``)
    or a box; heuristic ``hmode`` 0 ``p0`` times the gap, 1 the speed-aware time bound
    (``vmax, a = p0, p1``, weight ``p2``), 2 the bang-bang time to the box (``p0 .. p4``,
    weight ``p5``). Compiled without reference counting and inlined by LLVM (its array
    argument costs no reference count per call)."""
    if gmode == 0:
        gd = ball_gap(s[i, 0], s[i, 1], gx, gy, gr)
    else:
        gd = box_gap(s[i, d0], s[i, d1], nb, c0, c1, t0, t1)
    if hmode == 0 or hmode == 3:  # (3: the caller applies the field, field_h)
        return gd, (gd if p0 == 1.0 else p0 * gd)
    if hmode == 1:
        h = speed_aware_time(gd, s[i, speed_dim], p0, p1)
        return gd, (h if p2 == 1.0 else p2 * h)
    h = box_min_time(s[i, 0], s[i, 1], p0, p1, p2, p3, p4)
    return gd, (h if p5 == 1.0 else p5 * h)


@njit(cache=True, inline="always")
def _f_value(g, h, quantum, h_weight):
    """``f = g + h``; with a cost quantum ``q > 0``: ``g + w q ceil(h / q - 1e-9)`` (``h``
    unweighted), the same as ``sbmpo``'s rule."""
    if quantum == 0.0:
        return g + h
    hq = quantum * np.ceil(h / quantum - 1e-9) if h < math.inf else h
    return g + (hq if h_weight == 1.0 else h_weight * hq)


@njit(cache=True)
def search(start, model, objective, goal, world, limits, t0, ws):
    """SBMPO from ``start`` ``(n,)``; the tables are those of :mod:`.kernel_types` (field
    types and meanings there); ``t0``: the clock reading the time limit counts from [s];
    ``ws``: the search's arrays (a :class:`~.kernel_types.Workspace` for states of ``n``
    dimensions, its cell table empty), grown here where short. Returns the fields of
    :class:`~.kernel_types.KernelOutput`, in order: the search's vertices are the first ``nv``
    rows of the workspace returned (the same arrays, or their grown copies), whose cell table
    is empty again."""
    n = start.shape[0]
    b = objective.c_edge.shape[1]
    verts = (ws.vs, ws.vg, ws.vtb, ws.vpar, ws.vctl, ws.vce, ws.vdep, ws.vsh, ws.vclosed,
             ws.vgoal, ws.vcnt, ws.vgate)  # fmt: skip
    heap, goals, table = ws.heap, ws.goals, ws.table
    vs, vg, vtb, vpar, vctl, vce, vdep, vsh, vclosed, vgoal, vcnt, vgate = verts
    (g_mode, g_x, g_y, g_r, g_nb, g_d0, g_d1, g_c0, g_c1, g_t0, g_t1, h_mode,
     h_p0, h_p1, h_p2, h_p3, h_p4, h_p5, h_dim) = _goal_terms(goal, objective)  # fmt: skip
    d0, h0 = _gap_h(start.reshape((1, n)), 0, g_mode, g_x, g_y, g_r, g_nb, g_d0, g_d1, g_c0, g_c1,
                    g_t0, g_t1, h_mode, h_p0, h_p1, h_p2, h_p3, h_p4, h_p5, h_dim)  # fmt: skip
    if h_mode == 3:
        h0 = field_h(start[0], start[1], d0, objective.hpar)
    vs[0] = start
    vg[0] = 0.0
    vtb[0] = 0.0
    vpar[0] = -1
    vctl[0] = -1
    vce[0] = 0.0
    vdep[0] = 0
    vsh[0] = model.start_shape
    vclosed[0] = False
    vgoal[0] = d0 <= 0.0
    vcnt[0] = 0
    vgate[0] = limits.rtol
    g = limits.gdims
    kx, ky, kw = cell_key(start[g[0]], start[g[1]], start[g[2]], limits.inv_res, limits.gridded)
    _, slot = find_cell(table, kx, ky, kw, table.shape[0] - 1)
    put_cell(table, slot, kx, ky, kw, 0)
    iv = np.zeros(N_IV, np.int64)
    if d0 <= 0.0:
        goals[0] = 0
        iv[NGL] = 1
    heap[0, 0], heap[0, 1] = _f_value(0.0, h0, limits.quantum, limits.h_weight), h0
    heap[0, 2], heap[0, 3] = 0.0, 0.0
    iv[NV], iv[HSIZE], iv[FOUND_V], iv[STATUS] = 1, 1, -1, NO_PATH
    terms = (g_mode, g_x, g_y, g_r, g_nb, g_d0, g_d1, g_c0, g_c1, g_t0, g_t1, h_mode,
             h_p0, h_p1, h_p2, h_p3, h_p4, h_p5, h_dim)  # fmt: skip
    scratch = _scratch(model, world, n, b)
    while True:
        code = run(
            model, objective, world, limits, t0, terms, scratch, goals, table, iv, *verts, heap
        )
        if code != GROW:
            break
        verts, heap, goals, table = grow(verts, heap, goals, table, iv, b)
    status = iv[STATUS]
    if status == NO_PATH and iv[PRUNED] != 0:
        status = GENERATION_LIMIT
    nv, ngl = iv[NV], iv[NGL]
    vs, vg, vtb, vpar, vctl, vce, _, _, _, vgoal, vcnt, _ = verts
    end = -1
    if iv[FOUND_V] >= 0:
        end = best_goal(goals, ngl, vgoal, vg, vtb, iv[FOUND_V], limits.rtol)
    path = chain(end, vpar)
    clear_cells(table, vs, nv, vcnt, g, limits.inv_res, limits.gridded)  # (vcnt: spent)
    ws_out = verts + (heap, goals, table)  # noqa: RUF005 (tuple concatenation: numba types it)
    return status, iv[FOUND_V], iv[EXPANSIONS], iv[MAX_DEPTH], nv, ngl, end, path, ws_out


@njit(cache=True)
def best_goal(gl, ngl, vgoal, vg, vtb, found, rtol):
    """:func:`~locopower.planning.core.search_rules.best_goal_vertex`, compiled: among the goal
    vertices ``gl[:ngl]`` whose cost is within the tolerance of ``vg[found]``, the least
    ``(tie-break cost, cost, id)``."""
    g_star = vg[found]
    lim = g_star + rtol * (g_star if g_star > 1.0 else 1.0)
    best = -1
    for q in range(ngl):
        w = gl[q]
        if not (vgoal[w] and vg[w] <= lim):
            continue
        if best < 0:
            best = w
        elif vtb[w] != vtb[best]:
            if vtb[w] < vtb[best]:
                best = w
        elif vg[w] != vg[best]:
            if vg[w] < vg[best]:
                best = w
        elif w < best:
            best = w
    return best


@njit(cache=True)
def chain(end, vpar):
    """:func:`~locopower.planning.core.search_rules.vertex_chain`, compiled: the vertex ids
    from the start to ``end`` (empty for ``end < 0``)."""
    k = 0
    w = end
    while w >= 0:
        k += 1
        w = vpar[w]
    out = np.empty(k, np.int64)
    w = end
    for i in range(k - 1, -1, -1):
        out[i] = w
        w = vpar[w]
    return out


@njit(cache=True)
def _scratch(model, world, n, b):
    """The loop's scratch arrays (:func:`run`): the obstacles near a parent (circle ids, their
    gaps, those near one edge, polygon ids), the edges' verdicts, the children's states,
    kept children (control, vertex, counter), the children's cells, and each edge's disc
    (:func:`.kernel_edges.edge_discs`)."""
    nc = world.circles.shape[0]
    mode = model.mode
    if mode != 3:
        edge_disc = edge_discs(mode, model.body, model.nodes, model.reach_m)
    else:
        edge_disc = np.zeros((1, b, 3))
    return (
        np.empty(nc, np.int64), np.empty(nc, np.int64), np.empty(nc),
        np.empty(world.pbounds.shape[0], np.int64), np.empty(b, np.bool_), np.empty((b, n)),
        np.empty(b, np.int64), np.empty(b, np.int64), np.empty(b, np.int64),
        np.empty((b, 3), np.int64), edge_disc,
    )  # fmt: skip


@njit(cache=True, _nrt=False)
def run(model, objective, world, limits, t0, terms, scratch, gl, table, iv,
        vs, vg, vtb, vpar, vctl, vce, vdep, vsh, vclosed, vgoal, vcnt, vgate,  # vertices
        hp):  # fmt: skip
    """The search loop, from the state in ``iv`` until the search ends (its status) or an
    expansion might not fit the arrays (:data:`.kernel_store.GROW`, state saved). The arrays
    come one by one, not in the tuples of :mod:`.kernel_store`: read from a tuple argument in
    the loop, they cost about a third more time (measured on problem A). ``terms``: the goal
    and heuristic scalars (:func:`_goal_terms`), ``scratch``: :func:`_scratch`'s arrays.

    Compiled without numba's reference counting (``_nrt=False``: it allocates nothing, the
    caller does): with it, each expansion's call of :func:`.kernel_edges.edges_free` cost
    21 atomic increments and as many decrements of its array arguments' counts.
    """
    # Unpacked once: the loop below reads plain arrays and scalars, and never reassigns one.
    mode, body, nodes, arc_r, straight = (
        model.mode, model.body, model.nodes, model.arc_r, model.straight
    )  # fmt: skip
    shape_ok, shape_child, shape_extra = model.shape_ok, model.shape_child, model.shape_extra
    di_acc, di_dur, v_limit = model.di_acc, model.di_dur, model.v_limit
    dyaw_min, dyaw_max, reach_m = model.dyaw_min, model.dyaw_max, model.reach_m
    c_edge, c_tie = objective.c_edge, objective.c_tie
    hpar = objective.hpar
    use_bounds, bounds, body_r = world.use_bounds, world.bounds, world.body_r
    circles, discs, pverts, poff = world.circles, world.discs, world.pverts, world.poff
    pbounds, clear_tol = world.pbounds, world.clear_tol
    use_grid, grid_blocked = world.use_grid, world.grid_blocked
    grid_origin, grid_mpp = world.grid_origin, world.grid_mpp
    idx_f, idx_i = world.idx_f, world.idx_i
    gdims, inv_res, gridded = limits.gdims, limits.inv_res, limits.gridded
    quantum, h_weight, rtol = limits.quantum, limits.h_weight, limits.rtol
    max_exp, max_gen, max_time = limits.max_exp, limits.max_gen, limits.max_time
    n = vs.shape[1]
    b = c_edge.shape[1]
    (g_mode, g_x, g_y, g_r, g_nb, g_d0, g_d1, g_c0, g_c1, g_t0, g_t1, h_mode,
     h_p0, h_p1, h_p2, h_p3, h_p4, h_p5, h_dim) = terms  # fmt: skip
    near, near_j, near_d, near_p, ok, cs, kept_i, kept_v, kept_c, ckey, edge_disc = scratch
    planar = mode != 3
    neg_inf = -math.inf
    check_time = math.isfinite(max_time)
    g0, g1, g2 = gdims[0], gdims[1], gdims[2]
    ir0, ir1, ir2 = inv_res[0], inv_res[1], inv_res[2]
    on0, on1, on2 = gridded[0], gridded[1], gridded[2]
    tmask = table.shape[0] - 1
    n_verts, n_heap, n_goals = vg.shape[0], hp.shape[0], gl.shape[0]
    nv, hsize, ngl, counter = iv[NV], iv[HSIZE], iv[NGL], iv[COUNTER]
    expansions, max_depth, pruned = iv[EXPANSIONS], iv[MAX_DEPTH], iv[PRUNED] != 0
    found = iv[FOUND_V]
    status = NO_PATH

    while hsize > 0:
        if expansions >= max_exp:
            status = ITERATION_LIMIT
            break
        if check_time and now() - t0 > max_time:
            status = TIME_LIMIT
            break
        if short(nv, hsize, ngl, b, n_verts, n_heap, n_goals, tmask + 1):
            status = GROW  # the caller grows the arrays and calls again
            break
        cnt = int(hp[0, 2])
        vid = int(hp[0, 3])
        hsize -= 1
        if hsize > 0:
            heap_pop_fix(hp, hsize)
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
        sh = vsh[vid]
        any_ok = False
        if planar:
            pyaw = vs[vid, 2]
            wrap = mode != 0 or not (-math.pi <= pyaw + dyaw_min and pyaw + dyaw_max < math.pi)
            any_ok = edges_free(
                mode, body, arc_r, straight, shape_ok, sh, nodes[sh], vs[vid, 0], vs[vid, 1],
                pyaw, wrap, reach_m[sh], use_bounds, bounds, body_r, circles, discs, pverts,
                poff, pbounds, clear_tol, use_grid, grid_blocked, grid_origin, grid_mpp, idx_f,
                idx_i, near, near_p, ok, cs, None, near_d, near_j, edge_disc,
            )  # fmt: skip
            if n > 3:
                for j in range(b):
                    if ok[j]:
                        for e in range(n - 3):
                            cs[j, 3 + e] = shape_extra[sh, j, e]
        else:  # the double integrator, exact: x = (x0 + v0 t) + ((a / 2) t) t, v = v0 + a t
            px, pv = vs[vid, 0], vs[vid, 1]
            for j in range(b):
                t = di_dur[j]
                a = di_acc[j]
                v = pv + a * t
                good = abs(v) <= v_limit  # |v| is convex in t: the end nodes bound it
                ok[j] = good
                if good:
                    any_ok = True
                    cs[j, 0] = (px + pv * t) + ((0.5 * a) * t) * t
                    cs[j, 1] = v
        if not any_ok:
            continue
        cdepth = depth + 1
        if cdepth > max_depth:
            max_depth = cdepth
        gpar = vg[vid]
        tbpar = vtb[vid]
        nk = 0
        # The children's cells, their home slots announced to the CPU (prefetch_row).
        for j in range(b):
            if ok[j]:
                kx = cell_index(cs[j, g0], ir0, on0)  # (cell_key, from scalars)
                ky = cell_index(cs[j, g1], ir1, on1)
                kw = cell_index(cs[j, g2], ir2, on2)
                ckey[j, 0], ckey[j, 1], ckey[j, 2] = kx, ky, kw
                prefetch_row(table, home_slot(kx, ky, kw, tmask))
        # Pass 1: merge into the grid.
        for j in range(b):
            if not ok[j]:
                continue
            gj = gpar + c_edge[sh, j]
            tbj = tbpar + c_tie[sh, j]
            kx, ky, kw = ckey[j, 0], ckey[j, 1], ckey[j, 2]
            r, slot = find_cell(table, kx, ky, kw, tmask)
            if r < 0:
                counter += 1
                r = nv
                nv += 1
                put_cell(table, slot, kx, ky, kw, r)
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
            for e in range(n):
                vs[r, e] = cs[j, e]
            vg[r] = gj
            vtb[r] = tbj
            vpar[r] = vid
            vctl[r] = j
            vce[r] = c_edge[sh, j]
            vdep[r] = cdepth
            vsh[r] = shape_child[sh, j]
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
            gd, hj = _gap_h(cs, j, g_mode, g_x, g_y, g_r, g_nb, g_d0, g_d1, g_c0, g_c1, g_t0,
                            g_t1, h_mode, h_p0, h_p1, h_p2, h_p3, h_p4, h_p5, h_dim)  # fmt: skip
            if h_mode == 3:
                hj = field_h(cs[j, 0], cs[j, 1], gd, hpar)
            fj = _f_value(gpar + c_edge[sh, j], hj, quantum, h_weight)
            heap_push(hp, hsize, fj, hj, float(kept_c[q]), float(r))
            hsize += 1
            if gd <= 0.0:
                vgoal[r] = True
                gl[ngl] = r
                ngl += 1
            else:
                vgoal[r] = False

    iv[NV], iv[HSIZE], iv[NGL], iv[COUNTER] = nv, hsize, ngl, counter
    iv[EXPANSIONS], iv[MAX_DEPTH], iv[PRUNED] = expansions, max_depth, 1 if pruned else 0
    iv[FOUND_V], iv[STATUS] = found, status
    return status
