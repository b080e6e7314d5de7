"""Planar worlds: rectangular bounds, circles, polygons and occupancy-grid images.

A position ``(x, y)`` [m] is *free* when a disc of radius ``body_radius_m`` centred there lies
inside the bounds and overlaps no obstacle (touching is allowed). All checks are vectorised over
``(k, 2)`` position arrays.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import FloatArray, WorldBase
from locopower.planning.core.spatial import DiscGrid


def _self_intersects(v: NDArray[np.float64]) -> bool:
    """Whether two non-adjacent edges of the closed ring ``v (p, 2)`` cross or touch."""
    a, b = v, np.roll(v, -1, axis=0)
    p = len(v)

    def orient(o, q, r):  # sign of the cross product (q - o) x (r - o), broadcast over pairs
        return np.sign(
            (q[..., 0] - o[..., 0]) * (r[..., 1] - o[..., 1])
            - (q[..., 1] - o[..., 1]) * (r[..., 0] - o[..., 0])
        )

    a1, b1 = a[:, None, :], b[:, None, :]
    a2, b2 = a[None, :, :], b[None, :, :]
    d1, d2 = orient(a1, b1, a2), orient(a1, b1, b2)
    d3, d4 = orient(a2, b2, a1), orient(a2, b2, b1)
    cross = (d1 * d2 <= 0) & (d3 * d4 <= 0)
    # collinear edges that do not overlap satisfy the test above spuriously: require overlap
    lo1, hi1 = np.minimum(a1, b1), np.maximum(a1, b1)
    lo2, hi2 = np.minimum(a2, b2), np.maximum(a2, b2)
    boxes = np.all((lo1 <= hi2) & (lo2 <= hi1), axis=-1)
    i, j = np.indices((p, p))
    adjacent = (np.abs(i - j) <= 1) | (np.abs(i - j) == p - 1)
    return bool(np.any(cross & boxes & ~adjacent))


@dataclass(frozen=True)
class Polygon:
    """A simple polygon (convex or not) given by its vertices ``(p, 2)`` [m] in order."""

    vertices: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        v = np.asarray(self.vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3 or not np.isfinite(v).all():
            raise ConfigError(
                f"Polygon needs >= 3 finite (x, y) vertices; got an array of shape {v.shape}."
            )
        pts = ", ".join(f"({a:g}, {b:g})" for a, b in v[:5]) + (", ..." if len(v) > 5 else "")
        # a repeated vertex (e.g. the first one again to close the ring) is a zero-length edge,
        # which disabled the body-radius margin of the whole polygon: drop it (same shape)
        keep = np.any(v != np.roll(v, -1, axis=0), axis=1)
        v = v[keep] if keep.any() else v[:1]
        if v.shape[0] >= 3 and _self_intersects(v):
            raise ConfigError(
                f"Polygon [{pts}] crosses itself; list its corners in order around the outline "
                "(or split it into several polygons)."
            )
        x, y = v[:, 0], v[:, 1]
        area = 0.5 * abs(float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))
        if v.shape[0] < 3 or area == 0.0:
            raise ConfigError(
                f"Polygon [{pts}] has no area (fewer than 3 distinct vertices, or all on one "
                "line); give the obstacle's corners in order."
            )
        object.__setattr__(self, "vertices", tuple((float(a), float(b)) for a, b in v))
        # the edges as the containment test reads them (not a field: equality, hashing and the
        # repr stay the vertices'; rebuilding them per call was most of a test's time)
        a = np.asarray(self.vertices, dtype=float)
        b = np.roll(a, -1, axis=0)
        edges = (a[:, 0], a[:, 1], b[:, 1], b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])
        for e in edges:
            e.setflags(write=False)
        object.__setattr__(self, "_edges", edges)

    def contains_or_near(self, positions: FloatArray, margin_m: float) -> NDArray[np.bool_]:
        """Whether each position ``(k, 2)`` is inside the polygon or closer than ``margin_m``."""
        ax, ay, by, ex, ey = self._edges
        px = positions[:, 0:1]
        py = positions[:, 1:2]
        # Even-odd rule: count edge crossings of a ray towards +x.
        crosses = (ay > py) != (by > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = ax + (py - ay) * ex / ey
        inside = np.logical_xor.reduce(crosses & (px < xint), axis=1)
        if margin_m <= 0:
            return inside
        len2 = ex * ex + ey * ey
        u = np.clip(((px - ax) * ex + (py - ay) * ey) / len2, 0.0, 1.0)
        dx = px - (ax + u * ex)
        dy = py - (ay + u * ey)
        near = (dx * dx + dy * dy).min(axis=1) < margin_m * margin_m
        return inside | near


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """An occupancy image: ``occupied (H, W)`` booleans, row 0 at the top.

    Parameters
    ----------
    occupied
        ``True`` where a pixel is an obstacle.
    metres_per_pixel
        Pixel edge length [m].
    origin_m
        World position ``(x, y)`` [m] of the image's lower-left corner.

    Positions outside the image are treated as occupied.
    """

    occupied: NDArray[np.bool_]
    metres_per_pixel: float
    origin_m: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        occ = np.asarray(self.occupied, dtype=bool)
        if occ.ndim != 2 or occ.size == 0:
            raise ConfigError(f"occupied must be a non-empty 2-D array; got shape {occ.shape}.")
        if not (self.metres_per_pixel > 0 and math.isfinite(self.metres_per_pixel)):
            raise ConfigError(
                f"metres_per_pixel={self.metres_per_pixel!r} must be positive and finite."
            )
        object.__setattr__(self, "occupied", occ)

    @classmethod
    def from_png(
        cls,
        path: str | Path,
        metres_per_pixel: float,
        origin_m: tuple[float, float] = (0.0, 0.0),
        threshold: float = 0.5,
    ) -> OccupancyGrid:
        """Read an image; pixels darker than ``threshold`` (0..1 grey level) are obstacles."""
        from locopower.fileio import read_image

        grey = read_image(path, "occupancy image", mode="L").astype(float) / 255.0
        if not 0.0 < threshold <= 1.0:
            raise ConfigError(f"threshold={threshold!r} must be in (0, 1] (grey level).")
        return cls(grey < threshold, metres_per_pixel, origin_m)

    @property
    def extent_m(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` [m] covered by the image."""
        h, w = self.occupied.shape
        x0, y0 = self.origin_m
        return (x0, x0 + w * self.metres_per_pixel, y0, y0 + h * self.metres_per_pixel)

    def blocked_for_body(self, body_radius_m: float) -> NDArray[np.bool_]:
        """Pixels whose centre is within ``body_radius_m`` of an occupied pixel centre."""
        if body_radius_m <= 0:
            return self.occupied
        from scipy.ndimage import distance_transform_edt

        dist_px = distance_transform_edt(~self.occupied)
        return dist_px * self.metres_per_pixel <= body_radius_m


#: The collision-check methods the compiled backend's copy of :class:`PlanarWorld` repeats.
_CHECKS = ("positions_free", "local_check", "clearance_m", "_free", "_grid_free")


#: At most this many positions are tested one by one in Python (:meth:`PlanarWorld._point_free`)
#: rather than as arrays.
_FEW = 4


@dataclass(frozen=True)
class PlanarWorld(WorldBase):
    """Obstacles and bounds in the plane for a disc-shaped robot body.

    Parameters
    ----------
    bounds_m
        ``(x_min, x_max, y_min, y_max)`` [m]; the whole body must stay inside. ``None``: no bounds.
    circles
        Obstacles ``(x, y, radius)`` [m].
    polygons
        Polygon obstacles (convex or not).
    occupancy
        An occupancy image (pixel resolution; positions outside the image are blocked).
    body_radius_m
        Robot body radius [m]; obstacles are inflated by it.
    """

    bounds_m: tuple[float, float, float, float] | None = None
    circles: tuple[tuple[float, float, float], ...] = ()
    polygons: tuple[Polygon, ...] = ()
    occupancy: OccupancyGrid | None = None
    body_radius_m: float = 0.0
    _blocked: NDArray[np.bool_] | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not (self.body_radius_m >= 0 and math.isfinite(self.body_radius_m)):
            raise ConfigError(f"body_radius_m={self.body_radius_m!r} must be >= 0 and finite.")
        if self.bounds_m is not None:
            b = tuple(float(v) for v in self.bounds_m)
            if len(b) != 4 or not (b[0] < b[1] and b[2] < b[3]):
                raise ConfigError(
                    f"bounds_m={self.bounds_m} must be (x_min, x_max, y_min, y_max), min < max."
                )
            object.__setattr__(self, "bounds_m", b)
        circles = tuple(tuple(float(v) for v in c) for c in self.circles)
        for c in circles:
            if len(c) != 3 or not (c[2] >= 0) or not all(math.isfinite(v) for v in c):
                raise ConfigError(f"circle {c} must be (x, y, radius) with a finite radius >= 0.")
        object.__setattr__(self, "circles", circles)
        polys = tuple(p if isinstance(p, Polygon) else Polygon(tuple(p)) for p in self.polygons)
        object.__setattr__(self, "polygons", polys)
        self._cache_arrays()

    def _cache_arrays(self) -> None:
        c = np.asarray(self.circles, dtype=float).reshape(-1, 3)
        object.__setattr__(self, "_cx", c[:, 0].copy())
        object.__setattr__(self, "_cy", c[:, 1].copy())
        object.__setattr__(self, "_cr2", (c[:, 2] + self.body_radius_m) ** 2)
        # The same circles as Python floats, for positions tested one at a time (_point_free).
        object.__setattr__(
            self, "_circle_rows", tuple(zip(self._cx.tolist(), self._cy.tolist(),
                                            self._cr2.tolist(), strict=True))
        )  # fmt: skip
        # Clearance bound: circles and polygon bounding circles (x, y, inflated radius) as
        # Python floats, and a round-off allowance scaled by the world's coordinates.
        r = self.body_radius_m
        discs = [(cx, cy, cr + r) for cx, cy, cr in self.circles]
        scale = max([abs(v) for d in discs for v in d] + [1.0])
        for poly in self.polygons:
            v = np.asarray(poly.vertices)
            mid = 0.5 * (v.min(axis=0) + v.max(axis=0))
            rad = float(np.sqrt(((v - mid) ** 2).sum(axis=1)).max())
            discs.append((float(mid[0]), float(mid[1]), rad + r))
            scale = max(scale, float(np.abs(v).max()))
        if self.bounds_m is not None:
            scale = max(scale, *(abs(b) for b in self.bounds_m))
        object.__setattr__(self, "_discs", tuple(discs))
        object.__setattr__(self, "_index", DiscGrid.build(np.asarray(discs, float)))
        # Squared bounding-circle radii of the polygons, with a margin (a pre-filter only).
        object.__setattr__(
            self,
            "_poly_bounds",
            tuple(
                (cx, cy, ((cr + 1e-6 * (1.0 + cr)) ** 2))
                for cx, cy, cr in discs[len(self.circles) :]
            ),
        )
        object.__setattr__(self, "_clear_tol", 1e-9 * (1.0 + scale + r))
        if self.occupancy is not None:
            object.__setattr__(
                self, "_blocked", self.occupancy.blocked_for_body(self.body_radius_m)
            )

    @classmethod
    def from_circles(
        cls,
        circles: Sequence[tuple[float, float, float]],
        bounds_m: tuple[float, float, float, float] | None = None,
        body_radius_m: float = 0.0,
    ) -> PlanarWorld:
        """A world of circular obstacles ``(x, y, radius)`` [m]."""
        return cls(bounds_m=bounds_m, circles=tuple(circles), body_radius_m=body_radius_m)

    def positions_free(self, positions: FloatArray) -> NDArray[np.bool_]:
        """Whether the body centred at each row of ``positions`` (k, 2) [m] is collision-free."""
        p = np.asarray(positions, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2:
            raise ConfigError(f"positions must have shape (k, 2); got {p.shape}.")
        if p.shape[0] <= _FEW and not self.polygons and self.occupancy is None:
            # (a handful, e.g. a problem's start and goal: Python floats, a few times faster)
            return np.array([self._point_free(x, y) for x, y in p.tolist()], dtype=bool)
        return self._free(p, self.bounds_m is not None, None, range(len(self.polygons)))

    def _point_free(self, x: float, y: float) -> bool:
        """:meth:`_free` of one position against the bounds and circles (a world without
        polygons or an image), with the same operations in the same order: the same verdict,
        NaN and infinities included."""
        r = self.body_radius_m
        b = self.bounds_m
        if b is not None and not (
            x >= b[0] + r and x <= b[1] - r and y >= b[2] + r and y <= b[3] - r
        ):
            return False
        rows = self._circle_rows
        if b is None and not rows:
            return math.isfinite(x) and math.isfinite(y)
        for cx, cy, cr2 in rows:
            dx = x - cx
            dy = y - cy
            if not (dx * dx + dy * dy >= cr2):
                return False
        return True

    def _free(self, p: FloatArray, use_bounds: bool, circles, polygons) -> NDArray[np.bool_]:
        """:meth:`positions_free` against the bounds (if ``use_bounds``), the circles of index
        list ``circles`` (``None``: all) and the polygons of index list ``polygons``."""
        px = p[:, 0]
        py = p[:, 1]
        r = self.body_radius_m
        # NaN fails every comparison below, so it is only tested where nothing else would.
        free = None
        if use_bounds:
            x0, x1, y0, y1 = self.bounds_m
            free = px >= x0 + r
            free &= px <= x1 - r
            free &= py >= y0 + r
            free &= py <= y1 - r
        if circles is None and self._cx.size > 1:
            cx, cy, cr2 = self._cx, self._cy, self._cr2
        elif circles is None or len(circles) <= 2:
            cx = None
            for k in range(self._cx.size) if circles is None else circles:
                dx = px - self._cx[k]
                dy = py - self._cy[k]
                dx *= dx
                dy *= dy
                dx += dy
                if free is None:
                    free = dx >= self._cr2[k]
                else:
                    free &= dx >= self._cr2[k]
        else:
            cx, cy, cr2 = self._cx[circles], self._cy[circles], self._cr2[circles]
        if cx is not None:
            dx = px[:, None] - cx
            dy = py[:, None] - cy
            dx *= dx
            dy *= dy
            dx += dy
            if free is None:
                free = (dx >= cr2).all(axis=1)
            else:
                free &= (dx >= cr2).all(axis=1)
        if free is None:
            free = np.isfinite(px) & np.isfinite(py)
        # Only positions inside a polygon's (inflated) bounding circle can touch it.
        for k in polygons:
            mx, my, mr2 = self._poly_bounds[k]
            poly = self.polygons[k]
            dx = px - mx
            dy = py - my
            dx *= dx
            dy *= dy
            dx += dy
            near = (dx <= mr2).nonzero()[0]
            if near.size == px.size:
                free &= ~poly.contains_or_near(p, r)
            elif near.size:
                free[near] &= ~poly.contains_or_near(p[near], r)
        if self.occupancy is not None:
            free &= self._grid_free(px, py)
        return free

    def compiled_world(self):
        """The world as the compiled backend checks it
        (:class:`~locopower.planning.core.kernel_spec.CompiledWorld`: this world's own arrays),
        or ``None`` for a subclass that overrides the collision check (its rule is then not
        the one the kernel repeats; such a subclass may override this method too)."""
        from locopower.planning.core.kernel_spec import CompiledWorld

        cls = type(self)
        if any(getattr(cls, m) is not getattr(PlanarWorld, m) for m in _CHECKS):
            return None
        occ = self.occupancy
        return CompiledWorld(
            bounds_m=self.bounds_m,
            body_radius_m=float(self.body_radius_m),
            circles=np.stack([self._cx, self._cy, self._cr2], axis=1),
            discs=np.asarray(self._discs, dtype=float).reshape(-1, 3),
            polygons=tuple(np.asarray(p.vertices, dtype=float) for p in self.polygons),
            polygon_bounds=np.asarray(self._poly_bounds, dtype=float).reshape(-1, 3),
            clear_tol=float(self._clear_tol),
            blocked=None if occ is None else np.asarray(self._blocked, dtype=bool),
            grid_origin_m=(0.0, 0.0) if occ is None else tuple(map(float, occ.origin_m)),
            metres_per_pixel=1.0 if occ is None else float(occ.metres_per_pixel),
            index=self._index,
        )

    def local_check(self, position: FloatArray, reach_m: float):
        """Planner hook: the collision check for positions within ``reach_m`` of ``position``.

        Returns ``None`` when every such position is free (see :meth:`clearance_m`), else a
        function ``positions (k, 2) -> (k,) bool`` equal to :meth:`positions_free` for those
        positions but testing only the bounds and obstacles that lie within reach (the others
        cannot be touched, so dropping them changes no result).
        """
        x = float(position[0])
        y = float(position[1])
        if self.occupancy is not None or not (math.isfinite(x) and math.isfinite(y)):
            return self.positions_free
        lim = reach_m + self._clear_tol * (1.0 + abs(x) + abs(y))
        use_bounds = False
        if self.bounds_m is not None:
            x0, x1, y0, y1 = self.bounds_m
            use_bounds = min(x - x0, x1 - x, y - y0, y1 - y) - self.body_radius_m <= lim
        hypot = math.hypot
        nc = len(self.circles)
        discs = self._discs
        circles, polys = [], []
        for k in self._index.candidates(x, y, lim):  # the discs near: grid buckets
            d = discs[k]
            if hypot(x - d[0], y - d[1]) - d[2] <= lim:
                if k < nc:
                    circles.append(k)
                else:
                    polys.append(k - nc)
        if not (use_bounds or circles or polys):
            return None
        free = self._free

        def check(positions: FloatArray) -> NDArray[np.bool_]:
            return free(positions, use_bounds, circles, polys)

        return check

    def clearance_m(self, position: FloatArray) -> float:
        """A lower bound [m] on how far the body centre may move from ``position`` (2,) and stay
        free: every position closer than the returned distance passes :meth:`positions_free`.

        Circles and bounds are measured exactly, polygons through their bounding circles (a
        lower bound); a small round-off allowance is subtracted. ``-inf`` with an occupancy
        image (no bound offered). Used by the planner to skip the collision check of all edges
        of an expansion when none can reach an obstacle; a planning shortcut, not a distance
        query.
        """
        if self.occupancy is not None:
            return -math.inf
        x = float(position[0])
        y = float(position[1])
        if not (math.isfinite(x) and math.isfinite(y)):
            return -math.inf
        c = math.inf
        if self.bounds_m is not None:
            x0, x1, y0, y1 = self.bounds_m
            r = self.body_radius_m
            c = min(x - x0, x1 - x, y - y0, y1 - y) - r
        hypot = math.hypot
        for cx, cy, cr in self._discs:
            d = hypot(x - cx, y - cy) - cr
            if d < c:
                c = d
        return c - self._clear_tol * (1.0 + abs(x) + abs(y))

    def _grid_free(self, px: FloatArray, py: FloatArray) -> NDArray[np.bool_]:
        occ = self.occupancy
        assert occ is not None and self._blocked is not None
        h, w = self._blocked.shape
        with np.errstate(invalid="ignore"):
            col = np.floor((px - occ.origin_m[0]) / occ.metres_per_pixel)
            row_up = np.floor((py - occ.origin_m[1]) / occ.metres_per_pixel)
        inside = (col >= 0) & (col < w) & (row_up >= 0) & (row_up < h)
        out = np.zeros(px.shape, dtype=bool)
        ci = col[inside].astype(np.int64)
        ri = (h - 1 - row_up[inside]).astype(np.int64)
        out[inside] = ~self._blocked[ri, ci]
        return out

    def plot(self, ax=None, *, inflated: bool = False):
        """Draw bounds, obstacles (grey) and, if ``inflated``, their body-radius margin."""
        import matplotlib.pyplot as plt
        from matplotlib.patches import Circle, Rectangle
        from matplotlib.patches import Polygon as MplPolygon

        if ax is None:
            _, ax = plt.subplots()
        if self.occupancy is not None:
            ax.imshow(
                self.occupancy.occupied,
                cmap="Greys",
                origin="upper",
                extent=self.occupancy.extent_m,
                vmin=0,
                vmax=1.5,
            )
        if self.bounds_m is not None:
            x0, x1, y0, y1 = self.bounds_m
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, color="k", lw=1))
        for cx, cy, cr in self.circles:
            ax.add_patch(Circle((cx, cy), cr, color="0.5"))
            if inflated and self.body_radius_m > 0:
                ax.add_patch(
                    Circle((cx, cy), cr + self.body_radius_m, fill=False, ls="--", color="0.5")
                )
        for poly in self.polygons:
            ax.add_patch(MplPolygon(np.asarray(poly.vertices), closed=True, color="0.5"))
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        return ax


@dataclass(frozen=True)
class FreeSpace(WorldBase):
    """A world without obstacles or bounds, for any position dimension (e.g. 1-D problems)."""

    def positions_free(self, positions: FloatArray) -> NDArray[np.bool_]:
        """All finite positions ``(k, d)`` are free."""
        p = np.asarray(positions, dtype=float)
        return np.isfinite(p).all(axis=1) if p.ndim == 2 else np.isfinite(p)

    def compiled_world(self):
        """No bounds, no obstacles (see :meth:`PlanarWorld.compiled_world`); ``None`` for a
        subclass that overrides :meth:`positions_free`."""
        from locopower.planning.core.kernel_spec import CompiledWorld

        if type(self).positions_free is not FreeSpace.positions_free:
            return None
        empty = np.zeros((0, 3))
        return CompiledWorld(
            bounds_m=None,
            body_radius_m=0.0,
            circles=empty,
            discs=empty,
            polygons=(),
            polygon_bounds=empty,
            clear_tol=0.0,
        )

    def clearance_m(self, position: FloatArray) -> float:
        """``inf`` at a finite position (nothing to hit), else ``-inf``; see
        :meth:`PlanarWorld.clearance_m`."""
        return math.inf if bool(np.isfinite(position).all()) else -math.inf

    def plot(self, ax=None):
        """Nothing to draw; returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        return ax
