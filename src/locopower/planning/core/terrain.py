"""Terrain: which surface (floor type) lies under each position of the plane.

A :class:`SurfaceMap` labels the plane with surface names: a default surface everywhere, then a
surface image (a PNG/PGM whose pixel colours map to surfaces through a legend, at a given
metres-per-pixel scale and origin), then labelled polygons on top (a later polygon wins where
polygons overlap). Robots with locomotion modes (:mod:`locopower.planning.models.legwheel`)
look up the surface under the body centre to decide which modes may be there and at what cost.
Obstacles stay in :mod:`locopower.planning.core.world`. Lookups are vectorised over ``(k, 2)``
position arrays.
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import FloatArray
from locopower.planning.core.world import Polygon

__all__ = ["SurfaceImage", "SurfaceMap", "parse_colour"]


def parse_colour(value) -> tuple[int, int, int]:
    """An RGB colour from ``"#rrggbb"``, a grey level ``0..255`` or ``[r, g, b]`` (0..255)."""
    if isinstance(value, str) and value.startswith("#") and len(value) == 7:
        try:
            return tuple(int(value[i : i + 2], 16) for i in (1, 3, 5))  # type: ignore[return-value]
        except ValueError:
            pass
    elif isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 255:
        return (value, value, value)
    elif isinstance(value, list | tuple) and len(value) == 3:
        if all(isinstance(v, int) and not isinstance(v, bool) and 0 <= v <= 255 for v in value):
            return (int(value[0]), int(value[1]), int(value[2]))
    raise ConfigError(
        f"colour {value!r} is not a colour; write '#rrggbb', a grey level 0..255 or [r, g, b]."
    )


@dataclass(frozen=True, eq=False)
class SurfaceImage:
    """A raster of surface labels: ``labels (H, W)`` indices into the map's surface names,
    row 0 at the top.

    Parameters
    ----------
    labels
        Surface index of each pixel.
    metres_per_pixel
        Pixel edge length [m].
    origin_m
        World position ``(x, y)`` [m] of the image's lower-left corner.
    """

    labels: NDArray[np.int64]
    metres_per_pixel: float
    origin_m: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        lab = np.asarray(self.labels, dtype=np.int64)
        if lab.ndim != 2 or lab.size == 0:
            raise ConfigError(f"surface image labels must be a 2-D array; got shape {lab.shape}.")
        if not (self.metres_per_pixel > 0 and math.isfinite(self.metres_per_pixel)):
            raise ConfigError(
                f"surface image metres_per_pixel={self.metres_per_pixel!r} must be > 0 m/px."
            )
        object.__setattr__(self, "labels", lab)

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        legend: Mapping[tuple[int, int, int], int],
        metres_per_pixel: float,
        origin_m: tuple[float, float] = (0.0, 0.0),
        names: tuple[str, ...] = (),
    ) -> SurfaceImage:
        """Read a PNG/PGM image; ``legend`` maps each RGB colour to a surface index.

        Every pixel colour must be in the legend (else a :class:`ConfigError` naming the first
        unknown colour, where it is, and the legend).
        """
        from locopower.fileio import read_image

        rgb = read_image(path, "surface image", mode="RGB").astype(np.int64)
        code = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]
        labels = np.full(code.shape, -1, dtype=np.int64)
        for (r, g, b), idx in legend.items():
            labels[code == ((r << 16) | (g << 8) | b)] = idx
        if (labels < 0).any():
            row, col = (int(v[0]) for v in np.nonzero(labels < 0))
            c = tuple(int(v) for v in rgb[row, col])
            known = ", ".join(
                f"#{r:02x}{g:02x}{b:02x} -> {names[i] if i < len(names) else i}"
                for (r, g, b), i in legend.items()
            )
            raise ConfigError(
                f"surface image {path!s}: pixel (row {row}, column {col}) has colour "
                f"#{c[0]:02x}{c[1]:02x}{c[2]:02x}, which is not in the legend ({known}); add "
                "it to the legend or repaint the pixel."
            )
        return cls(labels, metres_per_pixel, origin_m)

    @property
    def extent_m(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` [m] covered by the image."""
        h, w = self.labels.shape
        x0, y0 = self.origin_m
        return (x0, x0 + w * self.metres_per_pixel, y0, y0 + h * self.metres_per_pixel)

    def lookup(self, positions: FloatArray) -> NDArray[np.int64]:
        """Surface index at each position ``(k, 2)``; ``-1`` outside the image."""
        h, w = self.labels.shape
        with np.errstate(invalid="ignore"):
            col = np.floor((positions[:, 0] - self.origin_m[0]) / self.metres_per_pixel)
            up = np.floor((positions[:, 1] - self.origin_m[1]) / self.metres_per_pixel)
        inside = (col >= 0) & (col < w) & (up >= 0) & (up < h)
        out = np.full(positions.shape[0], -1, dtype=np.int64)
        out[inside] = self.labels[
            (h - 1 - up[inside]).astype(np.int64), col[inside].astype(np.int64)
        ]
        return out


@dataclass(frozen=True, eq=False)
class SurfaceMap:
    """Surface names over the plane: default, then image, then polygons (later ones on top).

    Parameters
    ----------
    names
        The surface names indices refer to (e.g. the mode table's surfaces).
    default
        The surface wherever no image pixel or polygon says otherwise.
    regions
        ``(surface name, polygon)`` pairs, drawn in order (a later one wins where they overlap).
    image
        An optional :class:`SurfaceImage` (indices into ``names``); outside it, the default.
    """

    names: tuple[str, ...]
    default: str
    regions: tuple[tuple[str, Polygon], ...] = ()
    image: SurfaceImage | None = None

    def __post_init__(self) -> None:
        names = tuple(self.names)
        if not names or len(set(names)) != len(names):
            raise ConfigError(f"surface names {names} must be non-empty and unique.")
        object.__setattr__(self, "names", names)
        for what, name in [("default surface", self.default)] + [
            (f"regions[{i}] surface", s) for i, (s, _) in enumerate(self.regions)
        ]:
            if name not in names:
                raise ConfigError(
                    f"{what} {name!r} is unknown; the surfaces are {', '.join(names)}."
                )
        if self.image is not None and (
            self.image.labels.min() < 0 or self.image.labels.max() >= len(names)
        ):
            raise ConfigError(f"surface image labels must index the {len(names)} surfaces.")
        # Per region: (surface index, bounding box, whether the polygon is its bounding box,
        # edge arrays) so that a lookup tests only the positions inside each bounding box.
        fast = []
        for s, poly in self.regions:
            v = np.asarray(poly.vertices, dtype=float)
            lo, hi = v.min(axis=0), v.max(axis=0)
            on_box = np.all((np.isclose(v, lo) | np.isclose(v, hi)), axis=1).all()
            is_box = bool(on_box and len(v) == 4)
            fast.append((names.index(s), lo, hi, is_box, v, np.roll(v, -1, axis=0)))
        object.__setattr__(self, "_fast", tuple(fast))
        boxes = _box_table(fast) if fast else None
        object.__setattr__(self, "_boxes", boxes)
        lists = None if boxes is None else (boxes[0].tolist(), boxes[1].tolist(), boxes[2].tolist())
        object.__setattr__(self, "_box_lists", lists)  # (the same, for :meth:`surface_at`)

    def index_of(self, name: str) -> int:
        """Index of surface ``name`` in :attr:`names`."""
        return self.names.index(name)

    def surface_index(self, positions: FloatArray) -> NDArray[np.int64]:
        """Surface index ``(k,)`` under each position ``(k, 2)`` [m]."""
        p = np.asarray(positions, dtype=float).reshape(-1, 2)
        out = np.full(p.shape[0], self.names.index(self.default), dtype=np.int64)
        if self.image is not None:
            lab = self.image.lookup(p)
            hit = lab >= 0
            out[hit] = lab[hit]
        px, py = p[:, 0], p[:, 1]
        if self._boxes is not None:  # rect regions only: one look-up in the box table
            xs, ys, table = self._boxes
            ix = np.searchsorted(xs, px, "left") + np.searchsorted(xs, px, "right")
            iy = np.searchsorted(ys, py, "left") + np.searchsorted(ys, py, "right")
            lab = table[ix, iy]
            hit = lab >= 0
            out[hit] = lab[hit]
            return out
        for idx, lo, hi, is_box, a, b in self._fast:
            cand = (px >= lo[0]) & (px <= hi[0]) & (py >= lo[1]) & (py <= hi[1])
            if is_box or not cand.any():
                out[cand] = idx
                continue
            j = np.flatnonzero(cand)
            qx, qy = px[j, None], py[j, None]
            # even-odd rule: crossings of a ray towards +x (as Polygon.contains_or_near)
            crosses = (a[:, 1] > qy) != (b[:, 1] > qy)
            with np.errstate(divide="ignore", invalid="ignore"):
                xint = a[:, 0] + (qy - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
            inside = np.logical_xor.reduce(crosses & (qx < xint), axis=1)
            out[j[inside]] = idx
        return out

    def surface_at(self, x: float, y: float) -> int:
        """Surface index under one position [m] (:meth:`surface_index` for one point, without
        arrays where the regions are all boxes and there is no image)."""
        if self._boxes is None or self.image is not None:
            return int(self.surface_index(np.array([[x, y]]))[0])
        if not (x == x and y == y):  # NaN: no region (as the vectorised lookup)
            return self.names.index(self.default)
        xs, ys, rows = self._box_lists
        lab = rows[bisect_left(xs, x) + bisect_right(xs, x)][
            bisect_left(ys, y) + bisect_right(ys, y)
        ]
        return lab if lab >= 0 else self.names.index(self.default)

    def surfaces_at(self, positions: FloatArray) -> list[str]:
        """Surface names under each position ``(k, 2)``."""
        return [self.names[i] for i in self.surface_index(positions)]

    def plot(self, ax=None, *, colours: Mapping[str, str] | None = None, alpha: float = 0.35):
        """Fill the image and polygons with one colour per surface (legend entries by name)."""
        import matplotlib.pyplot as plt
        from matplotlib.colors import ListedColormap, to_rgba
        from matplotlib.patches import Patch
        from matplotlib.patches import Polygon as MplPolygon

        if ax is None:
            _, ax = plt.subplots()
        palette = ["#dddddd", "#f4c27a", "#a0522d", "#9ecae1", "#c7e9c0", "#d4b9da"]
        col = {
            n: (colours or {}).get(n, palette[i % len(palette)]) for i, n in enumerate(self.names)
        }
        if self.image is not None:
            cmap = ListedColormap([to_rgba(col[n]) for n in self.names])
            ax.imshow(self.image.labels, cmap=cmap, vmin=-0.5, vmax=len(self.names) - 0.5,
                      origin="upper", extent=self.image.extent_m, alpha=alpha)  # fmt: skip
        for name, poly in self.regions:
            ax.add_patch(MplPolygon(np.asarray(poly.vertices), closed=True, color=col[name],
                                    alpha=alpha, lw=0))  # fmt: skip
        used = [self.default, *(s for s, _ in self.regions)]
        if self.image is not None:
            used += [self.names[i] for i in np.unique(self.image.labels)]
        handles = [
            Patch(
                color=col[n],
                alpha=alpha,
                label=f"{n}" + (" (default)" if n == self.default else ""),
            )
            for n in dict.fromkeys(used)
        ]
        ax.set_aspect("equal")
        return ax, handles


def _box_table(fast) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """For regions that are all axis-aligned boxes (``SurfaceMap._fast`` rows), the surface
    of every cell of the grid their edges cut the plane into, ``(xs, ys, table)``: ``xs``,
    ``ys`` the sorted distinct edge coordinates, ``table[i, j]`` the surface index (-1: no
    box) of the cells ``i = searchsorted(xs, x, "left") + searchsorted(xs, x, "right")``
    (even ``i``: the open interval between two edges, odd: on an edge) and ``j`` alike in
    ``y``. Every position of a cell lies in the same closed boxes, so one test of a point of
    each cell, the boxes painted in order, gives the lookup of the region-by-region test
    exactly (NaN sorts past every edge: no box). ``None`` when a region is not a box."""
    if not all(f[3] for f in fast):
        return None

    def cells(edges: np.ndarray) -> np.ndarray:
        # a point of each cell: before the first edge, on each edge, between edges, after
        mids = 0.5 * (edges[:-1] + edges[1:])
        pts = np.empty(2 * edges.size + 1)
        pts[0], pts[-1] = edges[0] - 1.0, edges[-1] + 1.0
        pts[1::2] = edges
        pts[2:-1:2] = mids
        return pts

    xs = np.unique(np.concatenate([[f[1][0], f[2][0]] for f in fast]))
    ys = np.unique(np.concatenate([[f[1][1], f[2][1]] for f in fast]))
    cx, cy = cells(xs), cells(ys)
    table = np.full((cx.size, cy.size), -1, dtype=np.int64)
    for idx, lo, hi, _is_box, _a, _b in fast:
        inx = (cx >= lo[0]) & (cx <= hi[0])
        iny = (cy >= lo[1]) & (cy <= hi[1])
        table[np.ix_(inx, iny)] = idx
    return xs, ys, table
