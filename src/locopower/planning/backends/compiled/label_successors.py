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

from numba import njit

from locopower.planning.backends.compiled import cache

cache.install()  # before the first @njit(cache=True): one stamp per kernel's sources

from locopower.planning.backends.compiled.kernel_edges import edges_free  # noqa: E402
from locopower.planning.backends.compiled.kernel_parts import cell_key  # noqa: E402
from locopower.planning.backends.compiled.label_bounds import dist_lb  # noqa: E402

#: ``flag`` of a cached successor: invalid (collides or leaves the bounds), lands in its
#: parent's cell (the planner's rule: not a successor), or a successor.
INVALID, SAME_CELL, VALID = 0, 1, 2


@njit(cache=True)
def successors(
    px, py, pyaw, pkey, mode, body, arc_r, straight, shape_ok, inv_res, gridded,  # the edges
    use_bounds, bounds, body_r, circles, discs, pverts, poff, pbounds, clear_tol, use_grid,
    grid_blocked, grid_origin, grid_mpp, idx_f, idx_i,  # the world (a WorldTable's fields)
    reach,  # [m]
    goal_c, goal_r, l_min, l_max,  # goal and the remaining-length bound
    near, near_p, ok, cs,  # scratch (nc,), (np,), (b,), (b, 3)
    sx, sy, sw, flag, skey, scell, sgoal, sdist, base,  # the cache block from ``base``
):  # fmt: skip
    """Write the successors of state ``(px, py, pyaw)`` (grid key ``pkey``) into the cache
    at ``base .. base + b``: end state ``sx, sy, sw``, ``flag`` (see :data:`VALID`), grid key
    ``skey``, ``scell = -1`` (the cell id, looked up on first use), ``sgoal`` (ends in the
    goal ball) and ``sdist`` (lower bound on the remaining length [m]). ``body`` (1, b, K, 3),
    ``shape_ok`` (1, b) and the other edge arrays as in :class:`~.kernel_types.ModelTable`
    (modes 0 and 1); the edges and their tests are the planner's (:func:`.edges_free`)."""
    b = body.shape[1]
    edges_free(
        mode, body, arc_r, straight, shape_ok, 0, body.shape[2], px, py, pyaw, True, reach,
        use_bounds, bounds, body_r, circles, discs, pverts, poff, pbounds, clear_tol, use_grid,
        grid_blocked, grid_origin, grid_mpp, idx_f, idx_i, near, near_p, ok, cs,
    )  # fmt: skip
    for j in range(b):
        i = base + j
        scell[i] = -1
        if not ok[j]:
            flag[i] = INVALID
            continue
        x, y, w = cs[j, 0], cs[j, 1], cs[j, 2]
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
