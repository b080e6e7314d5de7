"""A polygon's cached edge arrays: not part of its value, survive pickling, read-only."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from locopower.planning.core.world import Polygon


def _brute_inside_or_near(vertices, pts, margin):
    """Even-odd rule and segment distances, one point and one edge at a time."""
    v = [tuple(map(float, p)) for p in vertices]
    out = []
    for x, y in pts:
        inside = False
        near = False
        for i in range(len(v)):
            (ax, ay), (bx, by) = v[i], v[(i + 1) % len(v)]
            if (ay > y) != (by > y) and x < ax + (y - ay) * (bx - ax) / (by - ay):
                inside = not inside
            ex, ey = bx - ax, by - ay
            t = min(max(((x - ax) * ex + (y - ay) * ey) / (ex * ex + ey * ey), 0.0), 1.0)
            if (x - ax - t * ex) ** 2 + (y - ay - t * ey) ** 2 < margin * margin:
                near = True
        out.append(inside or (margin > 0 and near))
    return np.array(out)


L_SHAPE = ((0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3))


@pytest.mark.parametrize("margin", [0.0, 0.2])
def test_containment_matches_a_point_by_point_oracle(margin):
    rng = np.random.default_rng(3)
    pts = rng.uniform(-0.5, 3.5, size=(400, 2))
    poly = Polygon(L_SHAPE)
    got = poly.contains_or_near(pts, margin)
    np.testing.assert_array_equal(got, _brute_inside_or_near(L_SHAPE, pts, margin))


def test_edges_are_not_part_of_the_value_and_survive_pickling():
    a, b = Polygon(L_SHAPE), Polygon(tuple(map(tuple, np.asarray(L_SHAPE, float))))
    assert a == b and hash(a) == hash(b) and repr(a) == repr(b)
    c = pickle.loads(pickle.dumps(a))
    pts = np.array([[0.5, 2.5], [2.0, 2.0], [2.5, 0.5]])
    np.testing.assert_array_equal(c.contains_or_near(pts, 0.0), [True, False, True])
    with pytest.raises(ValueError):
        a._edges[0][0] = 99.0  # read-only: a caller cannot move the polygon's edges
