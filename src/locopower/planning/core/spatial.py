"""A uniform-grid bucket index over discs, for the reach filter of the collision checks.

The planners test an expansion's edges only against the obstacles within reach of the parent
(:meth:`~locopower.planning.core.world.PlanarWorld.local_check`, the compiled kernels'
``edges_free``): the discs ``(x, y, r)`` (the inflated circles and the polygons' bounding
circles) with ``hypot(px - x, py - y) - r <= lim``. Scanning every disc made the time per
expansion grow with the obstacle count; :class:`DiscGrid` buckets each disc in the grid cells
its bounding box overlaps, so a query visits only the cells of the box ``[px - lim, px + lim]
x [py - lim, py + lim]`` and returns a superset of the discs within reach (every disc within
reach overlaps that box); the callers then apply the very same distance test, so the discs
kept, and every collision result, are those of the full scan.

A disc met in several cells of a query is reported once: from the first cell (lowest column,
then lowest row) of the overlap of its own cell range with the query's, known from its first
cell ``(cx0[q], cy0[q])`` alone. The compiled kernels read the same arrays
(:class:`~locopower.planning.core.kernel_spec.CompiledWorld`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["DiscGrid"]


@dataclass(frozen=True, eq=False)
class DiscGrid:
    """Discs bucketed in a uniform grid (see the module docstring).

    Attributes
    ----------
    x0, y0
        Lower-left corner of the grid [m].
    inv_cell
        1 / cell size [1/m].
    nx, ny
        Columns and rows (0 when there are no discs).
    start
        ``(nx ny + 1,)`` CSR offsets: the discs of cell ``(ix, iy)`` are
        ``items[start[k]:start[k + 1]]``, ``k = iy nx + ix``, in increasing index order.
    items
        Disc indices.
    cx0, cy0
        ``(k,)`` each disc's first column and row.
    """

    x0: float
    y0: float
    inv_cell: float
    nx: int
    ny: int
    start: NDArray[np.int64]
    items: NDArray[np.int64]
    cx0: NDArray[np.int64]
    cy0: NDArray[np.int64]

    def __post_init__(self) -> None:  # Python lists for the scalar query
        object.__setattr__(self, "_lists", (self.start.tolist(), self.items.tolist(),
                                            self.cx0.tolist(), self.cy0.tolist()))  # fmt: skip

    @classmethod
    def build(cls, discs: NDArray[np.float64]) -> DiscGrid:
        """Index ``discs (k, 3)`` (centre ``x, y`` and radius [m]); the cell edge is about the
        mean spacing of the discs, ``sqrt(area / k)`` of their bounding box, and at least the
        mean disc diameter, so a cell holds a few discs and a disc a few cells."""
        d = np.asarray(discs, float).reshape(-1, 3)
        k = d.shape[0]
        if k == 0:
            z = np.zeros(0, np.int64)
            return cls(0.0, 0.0, 1.0, 0, 0, np.zeros(1, np.int64), z, z, z)
        lo = (d[:, :2] - d[:, 2:3]).min(axis=0)
        hi = (d[:, :2] + d[:, 2:3]).max(axis=0)
        span = np.maximum(hi - lo, 1e-9)
        cell = max(math.sqrt(float(span[0] * span[1]) / k), 2.0 * float(d[:, 2].mean()), 1e-6)
        nx = int(min(max(1, math.ceil(span[0] / cell)), 4 * k + 4))
        ny = int(min(max(1, math.ceil(span[1] / cell)), 4 * k + 4))
        cell = max(cell, float(span[0]) / nx, float(span[1]) / ny)
        inv = 1.0 / cell
        x0, y0 = float(lo[0]), float(lo[1])
        cx0 = cls._col(d[:, 0] - d[:, 2], x0, inv, nx)
        cx1 = cls._col(d[:, 0] + d[:, 2], x0, inv, nx)
        cy0 = cls._col(d[:, 1] - d[:, 2], y0, inv, ny)
        cy1 = cls._col(d[:, 1] + d[:, 2], y0, inv, ny)
        cells, owners = [], []
        for q in range(k):
            ix = np.arange(cx0[q], cx1[q] + 1)
            iy = np.arange(cy0[q], cy1[q] + 1)
            cells.append((iy[:, None] * nx + ix[None, :]).ravel())
            owners.append(np.full(cells[-1].size, q))
        c = np.concatenate(cells)
        o = np.concatenate(owners)
        order = np.lexsort((o, c))
        start = np.zeros(nx * ny + 1, np.int64)
        np.cumsum(np.bincount(c, minlength=nx * ny), out=start[1:])
        return cls(x0, y0, inv, nx, ny, start, o[order].astype(np.int64), cx0, cy0)

    @staticmethod
    def _col(v, origin: float, inv: float, n: int) -> NDArray[np.int64]:
        return np.clip(np.floor((v - origin) * inv), 0, n - 1).astype(np.int64)

    def candidates(self, x: float, y: float, lim: float) -> list[int]:
        """Indices (increasing) of the discs whose cells meet the box of half-width ``lim``
        [m] around ``(x, y)``: a superset of those within ``lim`` of their rim."""
        if self.nx == 0:
            return []
        inv = self.inv_cell
        ix0 = math.floor((x - lim - self.x0) * inv)
        ix1 = math.floor((x + lim - self.x0) * inv)
        iy0 = math.floor((y - lim - self.y0) * inv)
        iy1 = math.floor((y + lim - self.y0) * inv)
        if ix1 < 0 or iy1 < 0 or ix0 >= self.nx or iy0 >= self.ny:
            return []
        ix0, iy0 = max(ix0, 0), max(iy0, 0)
        ix1, iy1 = min(ix1, self.nx - 1), min(iy1, self.ny - 1)
        start, items, cx0, cy0 = self._lists
        out: list[int] = []
        for iy in range(iy0, iy1 + 1):
            row = iy * self.nx
            for ix in range(ix0, ix1 + 1):
                for q in items[start[row + ix] : start[row + ix + 1]]:
                    if max(cx0[q], ix0) == ix and max(cy0[q], iy0) == iy:
                        out.append(q)
        out.sort()
        return out
