"""Numba helper of the label kernel: the successors of one state, written into its cell's
block of the successor cache.

Edge costs depend on the control only and the edges' geometry on the parent's state only, so
every label at the same state has the same successors: where they land, whether they are
valid, their grid keys, whether they reach the goal and their remaining-length bound. The
label search keeps one such block per grid cell (for the last state of that cell it expanded)
and recomputes it only when a label of another state of the cell is expanded; labels at one
state are common (the same path taken at other speeds), so most expansions reuse it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from locopower.planning.tradeoff.kernel.cache import install

install()  # before the first @njit(cache=True): one stamp for all the label kernel's sources

from locopower.planning.tradeoff.kernel.bounds import dist_lb, polygon_hit  # noqa: E402
from locopower.planning.tradeoff.kernel.cells import cell_key  # noqa: E402

#: ``flag`` of a cached successor: invalid (collides or leaves the bounds), lands in its
#: parent's cell (the planner's rule: not a successor), or a successor.
INVALID, SAME_CELL, VALID = 0, 1, 2


@njit(cache=True)
def successors(
    px, py, pyaw, pkey, mode, body, arc_r, straight, inv_res, gridded,  # the state, edges, grid
    use_bounds, bounds, body_r, circles, discs, pverts, poff, pbounds, clear_tol, reach,  # world
    goal_c, goal_r, l_min, l_max,  # goal and the remaining-length bound
    near, near_p,  # scratch (nc,), (np,)
    sx, sy, sw, flag, skey, scell, sgoal, sdist, base,  # the cache block from ``base``
):  # fmt: skip
    """Write the successors of state ``(px, py, pyaw)`` (grid key ``pkey``) into the cache
    at ``base .. base + b``: end state ``sx, sy, sw``, ``flag`` (see :data:`VALID`), grid key
    ``skey``, ``scell = -1`` (the cell id, looked up on first use), ``sgoal`` (ends in the
    goal ball) and ``sdist`` (lower bound on the remaining length [m])."""
    b = body.shape[0]
    K = body.shape[1]
    nc = circles.shape[0]
    npoly = pbounds.shape[0]
    two_pi = 2.0 * math.pi
    c0 = math.cos(pyaw)
    s0 = math.sin(pyaw)
    lim = (1.0 + 1e-9) * reach + clear_tol * (1.0 + abs(px) + abs(py))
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
    for j in range(b):
        good = True
        x = px
        y = py
        w = pyaw
        for t in range(1 if check else K - 1, K):
            if mode == 0:
                dx = body[j, t, 0]
                dy = body[j, t, 1]
                x = dx * c0 + dy * (-s0) + px
                y = dx * s0 + dy * c0 + py
                w = pyaw + body[j, t, 2]
            else:
                w = pyaw + body[j, t, 0]
                if straight[j]:
                    dd = body[j, t, 1]
                    x = px + dd * c0
                    y = py + dd * s0
                else:
                    x = px + arc_r[j, 0] * (math.sin(w) - s0)
                    y = py + arc_r[j, 1] * (math.cos(w) - c0)
            if not check:
                break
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
                if ex * ex + ey * ey <= pbounds[q, 2] and polygon_hit(
                    x, y, pverts, poff[q], poff[q + 1], body_r
                ):
                    good = False
                    break
            if not good:
                break
        i = base + j
        scell[i] = -1
        if not good:
            flag[i] = INVALID
            continue
        w = np.remainder(w + math.pi, two_pi) - math.pi
        kx, ky, kw = cell_key(x, y, w, inv_res, gridded)
        if kx == pkey[0] and ky == pkey[1] and kw == pkey[2]:
            flag[i] = SAME_CELL
            continue
        flag[i] = VALID
        sx[i] = x
        sy[i] = y
        sw[i] = w
        skey[i, 0] = kx
        skey[i, 1] = ky
        skey[i, 2] = kw
        in_goal = math.hypot(x - goal_c[0], y - goal_c[1]) - goal_r <= 0.0
        sgoal[i] = in_goal
        sdist[i] = 0.0 if in_goal else dist_lb(x, y, goal_c[0], goal_c[1], goal_r, l_min, l_max)
