"""Edges and obstacle tests shared by the compiled kernels (numba; imported lazily by them).

Both the planner's kernel (:mod:`.kernel`) and the label kernel (:mod:`.label_successors`)
generate the edges of an expansion and test them node by node against the arrays of a
:class:`~.kernel_types.WorldTable` (bounds, inflated circles, polygons, an occupancy image),
keeping only the obstacles within the edges' reach of their parent: :func:`edges_free`.
Edge generators (``mode``, the fields of :class:`~.kernel_types.ModelTable`): ``0`` body-frame
offsets, ``1`` closed-form XRL arcs, ``2`` the car's edge shapes (see :mod:`.kernel`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from locopower.planning.backends.compiled import cache

cache.install()  # before the first @njit(cache=True): one stamp per kernel's sources


@njit(cache=True, inline="always")
def polygon_hit(x, y, pverts, a0, a1, margin):
    """Whether ``(x, y)`` is inside polygon ``pverts[a0:a1]`` (even-odd) or closer than
    ``margin``: ``Polygon.contains_or_near`` for one point."""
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


@njit(cache=True, inline="always")
def edge_state(mode, body, arc_r, straight, sh, j, t, px, py, pyaw, c0, s0):
    """Position and unwrapped yaw of node ``t`` of control ``j``'s edge (shape ``sh``) from
    ``(px, py, pyaw)`` (``c0, s0``: its cos, sin). The same operations, in the same order, as
    the models' batch code."""
    if mode == 0:  # Unicycle: body-frame offsets rotated by the heading (one matrix product)
        dx = body[0, j, t, 0]
        dy = body[0, j, t, 1]
        return dx * c0 + dy * (-s0) + px, dx * s0 + dy * c0 + py, pyaw + body[0, j, t, 2]
    if mode == 2:  # Ackermann: the shape rotated, then translated
        rx = body[sh, j, t, 0]
        ry = body[sh, j, t, 1]
        return (rx * c0 - ry * s0) + px, (rx * s0 + ry * c0) + py, body[sh, j, t, 2] + pyaw
    th = pyaw + body[0, j, t, 0]  # XRL: closed-form arcs (body = (omega t, v t))
    if straight[j]:
        d = body[0, j, t, 1]
        return px + d * c0, py + d * s0, th
    return px + arc_r[j, 0] * (math.sin(th) - s0), py + arc_r[j, 1] * (math.cos(th) - c0), th


@njit(cache=True, forceinline=True, _nrt=False)
def edges_free(
    mode, body, arc_r, straight, shape_ok, sh, kk, px, py, pyaw, wrap, reach,  # the edges
    use_bounds, bounds, body_r, circles, discs, pverts, poff, pbounds, clear_tol,  # the world
    use_grid, grid_blocked, grid_origin, grid_mpp, idx_f, idx_i,
    near, near_p, ok, cs,  # scratch (nc,), (np,); out (b,), (b, >= 3)
    edge_reach=None, near_d=None, near_j=None,  # optional: per-edge reach (shapes, b) [m]
    edge_disc=None,  # optional: per-edge bounding disc (shapes, b, 3), with near_j
):  # fmt: skip
    """Which edges from ``(px, py, pyaw)`` in shape ``sh`` (``kk`` nodes each) are valid
    (``shape_ok``) and free, node ``1 .. kk - 1`` each, into ``ok[j]``; the end of each
    valid one into ``cs[j, :3]`` (its yaw wrapped to ``[-pi, pi)`` when ``wrap``). Returns
    whether any is. Only the obstacles within ``reach`` [m] of ``(px, py)`` are tested (the
    others cannot be touched by any edge here). One call per expansion: the node loop reads
    plain arguments (an array handed to a helper per node costs numba a reference count).

    With ``edge_reach`` (the farthest node of each shape's edges from their start,
    :func:`edge_reaches`) and the scratch ``near_d`` (nc,) float and ``near_j`` (nc,) int, each
    edge is tested against the obstacles within *its own* reach only (by the same rule:
    the others cannot be touched by that edge), so short edges skip the node tests more
    often; the verdicts are the same.

    With ``edge_disc`` instead (each edge's nodes' bounding disc in the parent's frame,
    ``(x, y, radius)``, :func:`edge_discs`; and the scratch ``near_j``), each edge is tested
    against the obstacles its own disc, rotated and moved with the edge, comes within reach
    of (the others cannot be touched by any of its nodes): about half the radius of the
    reach from the parent, so more edges skip their node tests; the verdicts are the same."""
    b = ok.shape[0]
    c0 = math.cos(pyaw)
    s0 = math.sin(pyaw)
    tol = clear_tol * (1.0 + abs(px) + abs(py))
    lim = (1.0 + 1e-9) * reach + tol
    chk_bounds = False
    m = math.inf
    if use_bounds:
        m = min(px - bounds[0], bounds[1] - px, py - bounds[2], bounds[3] - py)
        chk_bounds = m - body_r <= lim
    nc = circles.shape[0]
    nn = 0
    npn = 0
    # The discs within reach, from the grid buckets of the query box (core.spatial.DiscGrid:
    # each disc once, from the first cell of the box it overlaps).
    nx, ny = idx_i[0], idx_i[1]
    if nx > 0:
        inv = idx_f[2]
        ix0 = int(np.floor((px - lim - idx_f[0]) * inv))
        ix1 = int(np.floor((px + lim - idx_f[0]) * inv))
        iy0 = int(np.floor((py - lim - idx_f[1]) * inv))
        iy1 = int(np.floor((py + lim - idx_f[1]) * inv))
        if ix1 >= 0 and iy1 >= 0 and ix0 < nx and iy0 < ny:
            ix0 = ix0 if ix0 > 0 else 0
            iy0 = iy0 if iy0 > 0 else 0
            ix1 = ix1 if ix1 < nx - 1 else nx - 1
            iy1 = iy1 if iy1 < ny - 1 else ny - 1
            o_items = 2 + nx * ny + 1
            nd = discs.shape[0]
            o_cx = o_items + idx_i[2 + nx * ny]
            o_cy = o_cx + nd
            for iy in range(iy0, iy1 + 1):
                for ix in range(ix0, ix1 + 1):
                    c = 2 + iy * nx + ix
                    for e in range(idx_i[c], idx_i[c + 1]):
                        q = idx_i[o_items + e]
                        fx = idx_i[o_cx + q]
                        fy = idx_i[o_cy + q]
                        if (fx if fx > ix0 else ix0) != ix or (fy if fy > iy0 else iy0) != iy:
                            continue  # met in an earlier cell of the box
                        ex = px - discs[q, 0]
                        ey = py - discs[q, 1]
                        # (sqrt, not hypot: a filter with a margin, and libm's hypot cost
                        # 6 % of problem B's search)
                        gap = math.sqrt(ex * ex + ey * ey) - discs[q, 2]
                        if gap <= lim:
                            if q < nc:
                                near[nn] = q
                                if edge_reach is not None:
                                    near_d[nn] = gap
                                nn += 1
                            else:
                                near_p[npn] = q - nc
                                npn += 1
    check = use_grid or chk_bounds or nn > 0 or npn > 0
    unicycle = mode == 0
    grid_h = grid_blocked.shape[0]
    grid_w = grid_blocked.shape[1]
    two_pi = 2.0 * math.pi
    any_ok = False
    for j in range(b):
        good = shape_ok[sh, j]
        nnj = nn
        cbj = chk_bounds
        if edge_reach is not None and good and check:
            limj = (1.0 + 1e-9) * edge_reach[sh, j] + tol
            nnj = 0
            for qq in range(nn):
                if near_d[qq] <= limj:
                    near_j[nnj] = near[qq]
                    nnj += 1
            cbj = chk_bounds and m - body_r <= limj
        elif edge_disc is not None and good and check:
            mx = edge_disc[sh, j, 0]
            my = edge_disc[sh, j, 1]
            ex = mx * c0 + my * (-s0) + px  # (the disc's centre, as the nodes are placed)
            ey = mx * s0 + my * c0 + py
            limj = (1.0 + 1e-9) * edge_disc[sh, j, 2] + tol
            nnj = 0
            for qq in range(nn):
                q = near[qq]
                dx = ex - discs[q, 0]
                dy = ey - discs[q, 1]
                rr = discs[q, 2] + limj
                if dx * dx + dy * dy <= rr * rr:
                    near_j[nnj] = q
                    nnj += 1
            if chk_bounds:
                mj = min(ex - bounds[0], bounds[1] - ex, ey - bounds[2], bounds[3] - ey)
                cbj = mj - body_r <= limj
        if good and (use_grid or cbj or nnj > 0 or npn > 0):
            for t in range(1, kk):
                if unicycle:  # (inline: the hot loop)
                    dx = body[0, j, t, 0]
                    dy = body[0, j, t, 1]
                    x = dx * c0 + dy * (-s0) + px
                    y = dx * s0 + dy * c0 + py
                else:
                    x, y, _ = edge_state(mode, body, arc_r, straight, sh, j, t, px, py, pyaw,
                                         c0, s0)  # fmt: skip
                if cbj:
                    if not (
                        x >= bounds[0] + body_r
                        and x <= bounds[1] - body_r
                        and y >= bounds[2] + body_r
                        and y <= bounds[3] - body_r
                    ):
                        good = False
                        break
                for qq in range(nnj):
                    q = near[qq] if edge_reach is None and edge_disc is None else near_j[qq]
                    ex = x - circles[q, 0]
                    ey = y - circles[q, 1]
                    if not (ex * ex + ey * ey >= circles[q, 2]):
                        good = False
                        break
                if not good:
                    break
                if use_grid:  # as PlanarWorld._grid_free (outside the image: blocked)
                    col = np.floor((x - grid_origin[0]) / grid_mpp)
                    row_up = np.floor((y - grid_origin[1]) / grid_mpp)
                    if not (0 <= col < grid_w and 0 <= row_up < grid_h):
                        good = False
                        break
                    if grid_blocked[grid_h - 1 - int(row_up), int(col)]:
                        good = False
                        break
                for qq in range(npn):
                    q = near_p[qq]
                    ex = x - pbounds[q, 0]
                    ey = y - pbounds[q, 1]
                    if ex * ex + ey * ey <= pbounds[q, 2] and polygon_hit(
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
                dx = body[0, j, kk - 1, 0]
                dy = body[0, j, kk - 1, 1]
                x = dx * c0 + dy * (-s0) + px
                y = dx * s0 + dy * c0 + py
                w = pyaw + body[0, j, kk - 1, 2]
            else:
                x, y, w = edge_state(mode, body, arc_r, straight, sh, j, kk - 1, px, py, pyaw,
                                     c0, s0)  # fmt: skip
            cs[j, 0] = x
            cs[j, 1] = y
            if wrap:
                w = np.remainder(w + math.pi, two_pi) - math.pi
            cs[j, 2] = w
    return any_ok


@njit(cache=True)
def edge_reaches(mode, body, nodes, reach_m):
    """The farthest node of each edge from its start, ``(shapes, b)`` [m], for
    :func:`edges_free`: ``|(dx, dy)|`` of the body-frame nodes (modes 0 and 2: the rotation
    keeps lengths), the arc length ``|v t|`` (mode 1: no chord is longer); never more than the
    shape's ``reach_m``."""
    ns, b = body.shape[0], body.shape[1]
    out = np.zeros((ns, b))
    for s in range(ns):
        for j in range(b):
            r = 0.0
            for t in range(1, nodes[s]):
                if mode == 1:
                    d = abs(body[s, j, t, 1])
                else:
                    d = math.hypot(body[s, j, t, 0], body[s, j, t, 1])
                r = d if d > r else r
            out[s, j] = r if r < reach_m[s] else reach_m[s]
    return out


@njit(cache=True)
def edge_discs(mode, body, nodes, reach_m):
    """A disc holding nodes ``1 .. nodes - 1`` (those :func:`edges_free` tests) of each edge,
    in its parent's frame, ``(shapes, b, 3)``: ``(x, y, radius)`` [m], the centre that of the
    nodes' bounding box. Modes 0 and 2 (body-frame nodes: the edge is its nodes rotated by the
    parent's heading and moved to its position, so the disc moves with it); mode 1 (arcs):
    the parent-centred disc of :func:`edge_reaches`."""
    ns, b = body.shape[0], body.shape[1]
    out = np.zeros((ns, b, 3))
    if mode == 1:
        out[:, :, 2] = edge_reaches(mode, body, nodes, reach_m)
        return out
    for s in range(ns):
        for j in range(b):
            if nodes[s] < 2:
                continue
            x0 = x1 = body[s, j, 1, 0]
            y0 = y1 = body[s, j, 1, 1]
            for t in range(2, nodes[s]):
                x, y = body[s, j, t, 0], body[s, j, t, 1]
                x0, x1 = min(x0, x), max(x1, x)
                y0, y1 = min(y0, y), max(y1, y)
            cx = 0.5 * (x0 + x1)
            cy = 0.5 * (y0 + y1)
            r = 0.0
            for t in range(1, nodes[s]):
                d = math.hypot(body[s, j, t, 0] - cx, body[s, j, t, 1] - cy)
                r = d if d > r else r
            out[s, j, 0], out[s, j, 1], out[s, j, 2] = cx, cy, r
    return out
