"""The crawl's vectorised support margin (all samples of a run at once) against two independent
methods: SciPy's convex hull (Qhull) with a brute-force distance to its edges, and the
per-sample monotone-chain hull of :func:`support_margin_m`."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError

from locopower.sim.crawl import support_margin_m, support_margins_m


def _segment_distance(c, p, q):
    d = q - p
    t = np.clip(np.dot(c - p, d) / np.dot(d, d), 0.0, 1.0) if np.dot(d, d) > 0 else 0.0
    return float(np.hypot(*(c - (p + t * d))))


def _qhull_margin(points, c):
    """Oracle: Qhull's facets (unit outward normals ``n``, offsets ``b``, ``n.x + b <= 0``
    inside); inside the margin is ``min(-(n.c + b))``, outside minus the distance to the nearest
    hull edge (brute force over the hull's edges); a set without interior: minus the distance
    to the nearest point or segment."""
    pts = np.unique(points, axis=0)
    if len(pts) == 0:
        return -math.inf
    try:
        hull = ConvexHull(pts)
    except (QhullError, ValueError):
        hull = None
    if hull is None:
        d = [float(np.hypot(*(c - p))) for p in pts]
        d += [_segment_distance(c, p, q) for p in pts for q in pts]
        return -min(d)
    inward = -(hull.equations[:, :2] @ c + hull.equations[:, 2])
    if inward.min() >= 0:
        return float(inward.min())
    return -min(_segment_distance(c, pts[i], pts[j]) for i, j in hull.simplices)


def test_margins_of_random_feet_match_qhull_and_the_monotone_chain():
    rng = np.random.default_rng(7)
    n = 3000
    feet = rng.normal(size=(n, 4, 2))
    stance = rng.random((n, 4)) < 0.75
    com = rng.normal(scale=0.5, size=(n, 2))
    got = support_margins_m(feet, stance, com)
    qhull = np.array([_qhull_margin(feet[k, stance[k]], com[k]) for k in range(n)])
    chain = np.array([support_margin_m(feet[k, stance[k]], com[k]) for k in range(n)])
    np.testing.assert_allclose(got, qhull, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(np.isinf(got), stance.sum(axis=1) == 0)
    np.testing.assert_allclose(got, chain, rtol=0, atol=1e-12)
    # both signs occur, so a flipped inside/outside test would fail
    assert (got > 0.05).sum() > 200 and (got < -0.05).sum() > 200


def test_margins_of_degenerate_supports():
    """Duplicated feet, three collinear feet, feet on a grid of ties, one or two feet."""
    rng = np.random.default_rng(3)
    n = 2000
    feet = np.round(rng.normal(size=(n, 4, 2)), 1)  # many exact ties and collinear triples
    feet[:300, 1] = feet[:300, 0]  # a duplicated foot
    feet[300:600, 2] = 0.25 * feet[300:600, 0] + 0.75 * feet[300:600, 1]  # on a segment
    feet[600:900, :, 1] = 0.5  # every foot on one line: no interior
    stance = rng.random((n, 4)) < 0.7
    com = np.round(rng.normal(size=(n, 2)), 1)  # on edges and vertices too
    got = support_margins_m(feet, stance, com)
    want = np.array([_qhull_margin(feet[k, stance[k]], com[k]) for k in range(n)])
    finite = np.isfinite(want)
    np.testing.assert_array_equal(np.isfinite(got), finite)
    np.testing.assert_allclose(got[finite], want[finite], rtol=0, atol=1e-12)


def test_margins_by_hand():
    square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], dtype=float)
    coms = np.array([[1.0, 1.0], [0.5, 1.2], [3.0, 1.0], [3.0, 3.0], [2.0, 1.0]])
    got = support_margins_m(np.repeat(square[None], 5, axis=0), np.ones((5, 4), bool), coms)
    np.testing.assert_allclose(got, [1.0, 0.5, -1.0, -math.sqrt(2), 0.0], atol=1e-12)
    two = np.array([[True, True, False, False]])
    assert support_margins_m(square[None], two, np.array([[1.0, 0.5]]))[0] == pytest.approx(-0.5)
    with pytest.raises(ValueError, match="shapes"):
        support_margins_m(square[None], two, np.array([1.0, 0.5]))
