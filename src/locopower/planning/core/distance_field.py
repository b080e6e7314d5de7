"""Obstacle-aware lower bound on the distance to the goal: a grid distance field.

A grid of square cells (edge ``h`` [m]) over the world; a cell is *open* unless it lies wholly
inside an obstacle inflated by ``rho = max(r - s / 2, 0)`` (body radius ``r`` less half the
model's collision-check spacing ``s``: every point of a checked plan keeps that clearance, see
:mod:`locopower.planning.tradeoff.visibility`). For an occupancy image the open pixels are
those within ``s / 2`` (plus half a pixel diagonal) of a pixel that is free for the body, and
a cell is open when one of its pixels is. Every point of every plan therefore lies in an open
cell. Distances ``D`` from the goal disc are computed by Dijkstra over the open cells with the
16 moves ``(1, 0), (1, 1), (2, 1)`` and their mirror images, each weighted by its Euclidean
length (no line-of-sight test between cells: a relaxation); the seeds are the cells within
``h`` of the goal disc, at the distance from their centre to the disc.

The bound at a position ``p`` in cell ``c`` is ``(D(c) - sqrt(2) h) / lambda``: ``sqrt(2) h``
for the two ends' offsets from their cells' centres (``h / sqrt(2)`` each), ``lambda =
1 / cos(atan(1/2) / 2) = 1.0275`` the largest ratio of the 16-move length of a straight line
to its Euclidean length. It is admissible along each straight segment of a path; the shortest
path bends at obstacles and each bend may cost the grid path up to about ``h`` more than the
line, which the ``sqrt(2) h`` allowance covers for the two ends only. It is therefore an
*estimate* with a stated allowance, not a proof: the tests compare it with the exact
visibility-graph distance (:mod:`locopower.planning.tradeoff.visibility`) from every cell of
random small worlds and with exhaustive searches, and it is never used as the reported lower
bound. The planner takes ``max(straight-line gap, field bound)`` times the objective's
per-metre rate (:class:`FieldHeuristic`), so it is never weaker than the straight line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["LAMBDA_16", "DistanceField"]

#: Largest ratio of the 16-move grid length of a straight line to its Euclidean length.
LAMBDA_16 = 1.0 / math.cos(0.5 * math.atan(0.5))

_MOVES = np.array(
    [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1),
     (2, 1), (1, 2), (-1, 2), (-2, 1), (-2, -1), (-1, -2), (1, -2), (2, -1)], np.int64,
)  # fmt: skip


@dataclass(frozen=True, eq=False)
class DistanceField:
    """Grid distances [m] to a goal disc over the open cells (module docstring).

    Attributes
    ----------
    x0, y0
        Lower-left corner of cell ``(0, 0)`` [m].
    cell_m
        Cell edge ``h`` [m].
    dist_m
        ``(ny, nx)`` Dijkstra distances [m] (row ``iy`` at ``y0 + iy h``; ``inf``: no open way).
    allowance_m
        ``sqrt(2) h`` subtracted before dividing by :data:`LAMBDA_16`.
    """

    x0: float
    y0: float
    cell_m: float
    dist_m: NDArray[np.float64]
    allowance_m: float

    @classmethod
    def build(cls, world, goal_xy, goal_radius_m: float, check_spacing_m: float = 0.0,
              cell_m: float | None = None, extent_m=None) -> DistanceField:  # fmt: skip
        """The field of a :class:`~locopower.planning.core.world.PlanarWorld` for the goal
        disc; ``cell_m`` default: 0.25 m, coarser for large maps (at most 1024 cells a side);
        ``extent_m`` ``(x_min, x_max, y_min, y_max)`` default: the world's bounds (or its
        image's extent, or its obstacles' with a margin)."""
        ext = _extent(world, goal_xy, extent_m)
        span = max(ext[1] - ext[0], ext[3] - ext[2])
        h = float(cell_m) if cell_m is not None else max(0.25, span / 1024.0)
        nx = max(1, math.ceil((ext[1] - ext[0]) / h))
        ny = max(1, math.ceil((ext[3] - ext[2]) / h))
        x0, y0 = float(ext[0]), float(ext[2])
        rho = max(float(world.body_radius_m) - 0.5 * float(check_spacing_m), 0.0)
        open_ = _open_cells(world, x0, y0, h, nx, ny, rho, float(check_spacing_m))
        cx = x0 + (np.arange(nx) + 0.5) * h
        cy = y0 + (np.arange(ny) + 0.5) * h
        g = np.asarray(goal_xy, float).reshape(2)
        gap = np.hypot(cx[None, :] - g[0], cy[:, None] - g[1]) - goal_radius_m
        seeds = (gap <= h) & open_
        seed_d = np.where(seeds, np.maximum(gap, 0.0), np.inf)
        dist = _dijkstra(open_, seed_d, h)
        return cls(x0, y0, h, dist, math.sqrt(2.0) * h)

    def lower_bound_m(self, xy) -> NDArray[np.float64]:
        """``(k,)`` the field's estimate [m] of the distance to the goal from each position
        ``(k, 2)``, ``max(0, (D - allowance) / lambda)``; 0 outside the grid."""
        p = np.atleast_2d(np.asarray(xy, float))
        ny, nx = self.dist_m.shape
        inv = 1.0 / self.cell_m
        with np.errstate(invalid="ignore"):
            ix = np.floor((p[:, 0] - self.x0) * inv)
            iy = np.floor((p[:, 1] - self.y0) * inv)
        inside = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        out = np.zeros(p.shape[0])
        d = self.dist_m[iy[inside].astype(np.int64), ix[inside].astype(np.int64)]
        out[inside] = np.maximum((d - self.allowance_m) * (1.0 / LAMBDA_16), 0.0)
        return out


def _extent(world, goal_xy, extent_m):
    if extent_m is not None:
        return tuple(float(v) for v in extent_m)
    if world.bounds_m is not None:
        return tuple(world.bounds_m)
    if world.occupancy is not None:
        return world.occupancy.extent_m
    pts = [np.asarray(goal_xy, float).reshape(1, 2)]
    for cx, cy, cr in world.circles:
        pts.append(np.array([[cx - cr, cy - cr], [cx + cr, cy + cr]]))
    for poly in world.polygons:
        pts.append(np.asarray(poly.vertices))
    p = np.vstack(pts)
    m = 5.0 + float(world.body_radius_m)
    lo, hi = p.min(axis=0) - m, p.max(axis=0) + m
    return (float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))


def _open_cells(world, x0, y0, h, nx, ny, rho, spacing) -> NDArray[np.bool_]:
    """``(ny, nx)``: cells not wholly inside an obstacle inflated by ``rho`` (module doc)."""
    open_ = np.ones((ny, nx), dtype=bool)
    half_diag = h / math.sqrt(2.0)
    cx = x0 + (np.arange(nx) + 0.5) * h
    cy = y0 + (np.arange(ny) + 0.5) * h
    for ox, oy, orad in world.circles:
        lim = orad + rho - half_diag  # the whole cell is inside when its centre is this deep
        if lim <= 0:
            continue
        i0, i1 = np.searchsorted(cx, [ox - lim, ox + lim])
        j0, j1 = np.searchsorted(cy, [oy - lim, oy + lim])
        if i0 >= i1 or j0 >= j1:
            continue
        sub = (cx[None, i0:i1] - ox) ** 2 + (cy[j0:j1, None] - oy) ** 2 <= lim * lim
        open_[j0:j1, i0:i1] &= ~sub
    for poly in world.polygons:
        v = np.asarray(poly.vertices, float)
        lo, hi = v.min(axis=0) - rho, v.max(axis=0) + rho
        i0, i1 = np.searchsorted(cx, [lo[0], hi[0]])
        j0, j1 = np.searchsorted(cy, [lo[1], hi[1]])
        if i0 >= i1 or j0 >= j1:
            continue
        px, py = np.meshgrid(cx[i0:i1], cy[j0:j1])
        pts = np.stack([px.ravel(), py.ravel()], axis=1)
        inside = poly.contains_or_near(pts, 0.0)
        a, b = v, np.roll(v, -1, axis=0)
        e = b - a
        u = np.clip(((pts[:, None, :] - a[None]) * e[None]).sum(axis=2) / (e * e).sum(axis=1),
                    0.0, 1.0)  # fmt: skip
        d = np.sqrt(((pts[:, None, :] - (a[None] + u[:, :, None] * e[None])) ** 2).sum(axis=2))
        edge_d = d.min(axis=1)
        # depth inside the inflated polygon: rho + distance to the edges (inside), or
        # rho - distance (outside); the cell is wholly inside when the depth >= h / sqrt(2)
        depth = np.where(inside, rho + edge_d, rho - edge_d)
        open_[j0:j1, i0:i1] &= ~(depth >= half_diag).reshape(px.shape)
    occ = world.occupancy
    if occ is not None:
        from scipy.ndimage import distance_transform_edt

        blocked = world._blocked  # pixels blocked for the body (row 0 at the top)
        mpp = occ.metres_per_pixel
        reach_px = (0.5 * spacing + mpp / math.sqrt(2.0)) / mpp
        near_free = distance_transform_edt(blocked) <= reach_px  # within reach of a free pixel
        hp, wp = near_free.shape
        ox, oy = occ.origin_m
        # each pixel's cell; a cell is open when one of its pixels is
        col = np.floor((ox + (np.arange(wp) + 0.5) * mpp - x0) / h).astype(np.int64)
        row = np.floor((oy + (hp - 1 - np.arange(hp) + 0.5) * mpp - y0) / h).astype(np.int64)
        any_open = np.zeros((ny, nx), dtype=bool)
        rr, cc = np.nonzero(near_free)
        ci, ri = col[cc], row[rr]
        ok = (ci >= 0) & (ci < nx) & (ri >= 0) & (ri < ny)
        any_open[ri[ok], ci[ok]] = True
        # cells outside the image are blocked (positions outside it are)
        cover = np.zeros((ny, nx), dtype=bool)
        ci_all = col[np.arange(wp)]
        ri_all = row[np.arange(hp)]
        cover[np.clip(ri_all, 0, ny - 1)[:, None], np.clip(ci_all, 0, nx - 1)[None, :]] = True
        open_ &= any_open | ~cover
    return open_


def _dijkstra(open_, seed_d, h) -> NDArray[np.float64]:
    """Distances [m] over the open cells from the seeds (16 moves, Euclidean lengths)."""
    try:  # the compiled loop pays numba's start-up (about a second) once per process
        if open_.size < 100_000:
            raise ImportError
        from locopower.planning.core.distance_field_kernel import grid_dijkstra
    except ImportError:  # small or no numba: SciPy's Dijkstra on the same graph
        return _dijkstra_scipy(open_, seed_d, h)
    w = h * np.hypot(_MOVES[:, 0], _MOVES[:, 1]).astype(float)
    return grid_dijkstra(np.ascontiguousarray(open_), np.ascontiguousarray(seed_d), _MOVES, w)


def _dijkstra_scipy(open_, seed_d, h) -> NDArray[np.float64]:
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    ny, nx = open_.shape
    n = ny * nx
    idx = np.arange(n).reshape(ny, nx)
    rows, cols, ws = [], [], []
    for dx, dy in _MOVES:
        ys, ye = max(0, -dy), min(ny, ny - dy)
        xs, xe = max(0, -dx), min(nx, nx - dx)
        a = idx[ys:ye, xs:xe]
        b = idx[ys + dy : ye + dy, xs + dx : xe + dx]
        ok = open_[ys:ye, xs:xe] & open_[ys + dy : ye + dy, xs + dx : xe + dx]
        rows.append(a[ok])
        cols.append(b[ok])
        ws.append(np.full(int(ok.sum()), h * math.hypot(dx, dy)))
    seeds = np.flatnonzero(np.isfinite(seed_d.ravel()))
    src = n  # a super source joined to the seeds at their distances
    rows.append(np.full(seeds.size, src))
    cols.append(seeds)
    ws.append(np.maximum(seed_d.ravel()[seeds], 1e-300))
    g = coo_matrix((np.concatenate(ws), (np.concatenate(rows), np.concatenate(cols))),
                   shape=(n + 1, n + 1)).tocsr()  # fmt: skip
    d = dijkstra(g, directed=True, indices=src)[:n]
    return d.reshape(ny, nx)


class FieldHeuristic:
    """The per-metre rate of an objective's straight-line heuristic times ``max(goal gap,
    field bound)`` (see the module docstring); evaluated as the planners' heuristics (batch,
    scalar and the compiled kernel's ``"field"`` heuristic, the same operations)."""

    def __init__(self, field: DistanceField) -> None:
        self.field = field
        d = field.dist_m
        self.table = np.maximum((d - field.allowance_m) * (1.0 / LAMBDA_16), 0.0)

    def params(self) -> tuple[float, float, float, int, int]:
        """``(x0, y0, 1 / h, nx, ny)`` of the table."""
        ny, nx = self.table.shape
        return (self.field.x0, self.field.y0, 1.0 / self.field.cell_m, nx, ny)

    def scalar_fn(self):
        """``(x, y) -> bound [m]``, the kernel's operations (0 outside the grid)."""
        x0, y0, inv, nx, ny = self.params()
        flat = self.table.ravel().tolist()
        floor = math.floor

        def lb(x: float, y: float) -> float:
            fx = (x - x0) * inv
            fy = (y - y0) * inv
            if not (fx >= 0.0 and fy >= 0.0):
                return 0.0
            ix = floor(fx)
            iy = floor(fy)
            if ix >= nx or iy >= ny:
                return 0.0
            return flat[iy * nx + ix]

        return lb
