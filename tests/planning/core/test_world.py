"""Worlds: bounds, circles, convex and non-convex polygons, occupancy PNG, body radius."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from locopower.errors import ConfigError
from locopower.planning.core.world import OccupancyGrid, PlanarWorld, Polygon


def test_circles_and_bounds_with_body_radius():
    w = PlanarWorld(bounds_m=(-5, 5, -5, 5), circles=((0, 0, 1.0),), body_radius_m=0.5)
    pts = np.array([[1.49, 0], [1.5, 0], [0, -1.6], [4.4, 0], [4.6, 0], [0, -4.6], [np.nan, 0]])
    assert w.positions_free(pts).tolist() == [False, True, True, True, False, False, False]


def test_many_circles_vectorised_equals_loop():
    rng = np.random.default_rng(0)
    circles = tuple(
        map(tuple, np.column_stack([rng.uniform(-3, 3, (6, 2)), rng.uniform(0.1, 1, 6)]))
    )
    w = PlanarWorld(circles=circles, body_radius_m=0.2)
    pts = rng.uniform(-4, 4, (500, 2))
    loop = [all(np.hypot(*(p - c[:2])) >= c[2] + 0.2 for c in circles) for p in pts]
    assert w.positions_free(pts).tolist() == loop


def test_non_convex_polygon_l_shape():
    # An L: the square [0,2]^2 minus its upper-right quarter [1,2]x[1,2].
    L = Polygon(((0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)))
    w = PlanarWorld(polygons=(L,))
    pts = np.array([[0.5, 0.5], [1.5, 0.5], [0.5, 1.5], [1.5, 1.5], [3, 3], [-0.1, 1]])
    assert w.positions_free(pts).tolist() == [False, False, False, True, True, True]
    wb = PlanarWorld(polygons=(L,), body_radius_m=0.3)
    # The notch point (1.5, 1.5) is 0.5 from both inner edges: free for r=0.3, blocked for 0.6.
    assert wb.positions_free(np.array([[1.5, 1.5], [-0.2, 1.0], [-0.4, 1.0]])).tolist() == [
        True,
        False,
        True,
    ]
    assert not PlanarWorld(polygons=(L,), body_radius_m=0.6).positions_free(np.array([[1.5, 1.5]]))[
        0
    ]


def test_occupancy_grid_from_png(tmp_path):
    img = np.full((10, 20), 255, dtype=np.uint8)  # 10 rows (y), 20 columns (x), white = free
    img[0:3, 15:20] = 0  # top-right block is occupied
    path = tmp_path / "map.png"
    Image.fromarray(img).save(path)
    grid = OccupancyGrid.from_png(path, metres_per_pixel=0.1, origin_m=(1.0, 2.0))
    assert grid.extent_m == pytest.approx((1.0, 3.0, 2.0, 3.0))
    w = PlanarWorld(occupancy=grid)
    # Pixel (row 0, col 15) spans x in [2.5, 2.6], y in [2.9, 3.0].
    pts = np.array([[2.55, 2.95], [2.45, 2.95], [2.55, 2.65], [2.55, 2.75], [0.5, 2.5]])
    assert w.positions_free(pts).tolist() == [False, True, True, False, False]
    inflated = PlanarWorld(occupancy=grid, body_radius_m=0.2)
    assert not inflated.positions_free(np.array([[2.35, 2.95]]))[0]  # 2 px from the block
    assert inflated.positions_free(np.array([[2.15, 2.45]]))[0]


def test_bad_world_inputs_raise():
    with pytest.raises(ConfigError, match="bounds_m"):
        PlanarWorld(bounds_m=(1, 0, 0, 1))
    with pytest.raises(ConfigError, match="body_radius_m"):
        PlanarWorld(body_radius_m=-1)
    with pytest.raises(ConfigError, match="Polygon"):
        Polygon(((0, 0), (1, 1)))


def test_world_plot_returns_axes():
    w = PlanarWorld(
        bounds_m=(-2, 2, -2, 2),
        circles=((0, 0, 0.5),),
        polygons=(Polygon(((1, 1), (1.5, 1), (1.2, 1.6))),),
        body_radius_m=0.1,
    )
    ax = w.plot(inflated=True)
    assert len(ax.patches) >= 3


@pytest.mark.parametrize(
    "world",
    [
        PlanarWorld(circles=((0.0, 0.0, 1.0), (2.0, 1.0, 0.5)), body_radius_m=0.25),
        PlanarWorld(bounds_m=(-3.0, 3.0, -2.0, 2.0), circles=((0.0, 0.0, 1.0),)),
        PlanarWorld(bounds_m=(-3.0, 3.0, -2.0, 2.0), body_radius_m=0.5),
        PlanarWorld(),
    ],
)
def test_a_few_positions_one_by_one_equal_the_array_test(world):
    """Up to four positions are tested in Python floats (``_point_free``); they must give the
    array test's verdict, on random points, points exactly on a bound or a circle's inflated
    edge, NaN and infinities (the array test of more rows is the oracle)."""
    rng = np.random.default_rng(11)
    pts = [rng.uniform(-4.0, 4.0, 2).tolist() for _ in range(400)]
    r = world.body_radius_m
    if world.bounds_m is not None:
        x0, x1, y0, y1 = world.bounds_m
        pts += [[x0 + r, 0.0], [x1 - r, 0.0], [0.5, y0 + r], [0.5, y1 - r], [x1 - r, y1 - r]]
    for cx, cy, cr in world.circles:
        pts += [[cx + cr + r, cy], [cx, cy - cr - r], [cx, cy]]
    nan, inf = float("nan"), float("inf")
    pts += [[nan, 0.0], [0.0, nan], [inf, 0.0], [-inf, 5.0], [0.0, inf], [nan, nan]]
    expected = world.positions_free(np.array(pts * 2))[: len(pts)]  # (more than four rows)
    few = [bool(world.positions_free(np.array([q]))[0]) for q in pts]
    assert few == expected.tolist()
    pairs = np.array(pts[:4])
    assert world.positions_free(pairs).tolist() == expected[:4].tolist()
    assert world.positions_free(pairs).dtype == bool
