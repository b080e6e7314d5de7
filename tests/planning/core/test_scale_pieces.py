"""Issue 29's pieces: the disc index of the collision checks (against the full scan), the
distance-field heuristic (against the exact visibility-graph distance and exhaustive search;
both backends the same), and the scenario option that selects it."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from locopower.errors import ConfigError
from locopower.planning import plan
from locopower.planning.core.distance_field import LAMBDA_16, DistanceField
from locopower.planning.core.spatial import DiscGrid
from locopower.planning.core.world import PlanarWorld, Polygon
from locopower.planning.tradeoff.visibility import shortest_length_m


def _discs(seed: int, n: int, span: float = 40.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(0, span, n), rng.uniform(0, span, n),
                            rng.uniform(0.0, 2.0, n)])  # fmt: skip


@pytest.mark.parametrize("n", [1, 5, 200, 2000])
def test_disc_index_returns_every_disc_within_reach_once(n):
    d = _discs(n, n)
    grid = DiscGrid.build(d)
    rng = np.random.default_rng(1)
    for x, y, lim in zip(rng.uniform(-5, 45, 300), rng.uniform(-5, 45, 300),
                         rng.uniform(0.0, 4.0, 300), strict=True):  # fmt: skip
        cand = grid.candidates(x, y, lim)
        assert cand == sorted(set(cand))  # once each, in index order
        near = np.flatnonzero(np.hypot(d[:, 0] - x, d[:, 1] - y) - d[:, 2] <= lim)
        assert set(near.tolist()) <= set(cand)
        # and not the whole map: only the box's cells
        assert len(cand) <= max(10, n // 4) or n <= 5


def _many_circles_world(seed: int, n: int, span: float) -> PlanarWorld:
    d = _discs(seed, n, span)
    d[:, 2] = 0.2 + 0.5 * d[:, 2] / 2.0
    keep = (np.hypot(d[:, 0] - 1, d[:, 1] - 1) > d[:, 2] + 1.5) & (
        np.hypot(d[:, 0] - span + 1, d[:, 1] - span + 1) > d[:, 2] + 1.5
    )
    poly = Polygon(((span / 2, span / 2), (span / 2 + 1, span / 2), (span / 2, span / 2 + 1.5)))
    return PlanarWorld(bounds_m=(0, span, 0, span), circles=tuple(map(tuple, d[keep])),
                       polygons=(poly,), body_radius_m=0.3)  # fmt: skip


def test_local_check_equals_the_full_check():
    w = _many_circles_world(3, 400, 30.0)
    rng = np.random.default_rng(4)
    for x, y in zip(rng.uniform(0, 30, 200), rng.uniform(0, 30, 200), strict=True):
        pts = np.column_stack([x + rng.uniform(-1, 1, 40), y + rng.uniform(-1, 1, 40)])
        check = w.local_check(np.array([x, y]), 1.5)
        full = w.positions_free(pts)
        got = np.ones(40, bool) if check is None else check(pts)
        assert np.array_equal(got, full)


def _scenario(world_yaml: dict, heuristic: str = "straight", span: float = 20.0):
    from locopower.planning.scenarios.loading import scenario_from_dict

    return scenario_from_dict({
        "world": {"bounds": [0, span, 0, span], "body_radius_m": 0.3, **world_yaml},
        "robot": {"model": "xrl", "straight": "limit", "check_spacing_m": 0.15},
        "start": [1.0, 1.0, 0.0],
        "goal": {"center": [span - 1.0, span - 1.0], "radius": 1.0},
        "cost": "energy",
        "samples": {"frequencies_hz": [0.5, 1.1], "turn_gains": [0.0, 0.2, 0.6],
                    "straight": True, "step_length_m": 1.0},
        "planner": {"resolution": [0.5, 0.5, "pi/8"], "max_expansions": 200000,
                    "heuristic": heuristic},
    })  # fmt: skip


WALLS = {"polygons": [[[6, 0], [6.4, 0], [6.4, 14], [6, 14]],
                      [[12, 6], [12.4, 6], [12.4, 20], [12, 20]]],
         "circles": [[3, 8, 1.0], [16, 4, 1.2], [9, 17, 0.8]]}  # fmt: skip


def test_backends_agree_with_many_circles_and_the_field():
    """The index changes no result: both backends give the same plan among many circles, and
    with the field heuristic too (60 circles in 20 m)."""
    from locopower.planning.scenarios.running import build_problem, planner_config

    w = _many_circles_world(9, 60, 20.0)
    circles = [list(c) for c in w.circles]
    for heuristic in ("straight", "field"):
        scen = _scenario({"circles": circles}, heuristic)
        prob, cfg = build_problem(scen), planner_config(scen)
        py = plan(prob, dataclasses.replace(cfg, backend="python"))
        cp = plan(prob, dataclasses.replace(cfg, backend="compiled"))
        assert py.found and cp.found and cp.backend == "compiled"
        assert cp.expansions == py.expansions
        assert math.isclose(cp.cost, py.cost, rel_tol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_field_bound_below_the_visibility_distance_everywhere(seed):
    """At random free positions of small worlds (circles, a wall, a U) the field's estimate
    never exceeds the exact shortest path among the same inflated obstacles (none meeting
    the goal disc, bounds out of the way: the cases where the visibility bound relaxes)."""
    rng = np.random.default_rng(seed)
    circles = tuple((float(x), float(y), float(r)) for x, y, r in
                    zip(rng.uniform(2, 18, 12), rng.uniform(2, 18, 12), rng.uniform(0.3, 1.5, 12),
                        strict=True))  # fmt: skip
    goal, gr, sp = np.array([18.0, 2.0]), 1.0, 0.15
    # none meets the goal disc (the visibility bound drops those: a weaker oracle there)
    circles = tuple(c for c in circles if math.hypot(c[0] - 18, c[1] - 2) > c[2] + gr + 0.5)
    wall = Polygon(((9.0, 1.0), (9.4, 1.0), (9.4, 15.0), (9.0, 15.0)))
    u = Polygon(((13, 12), (17, 12), (17, 16), (16.5, 16), (16.5, 12.5), (13.5, 12.5),
                 (13.5, 16), (13, 16)))  # fmt: skip
    # bounds far from the obstacles (the visibility bound ignores them)
    w = PlanarWorld(bounds_m=(-6, 26, -6, 26), circles=circles, polygons=(wall, u),
                    body_radius_m=0.3)  # fmt: skip
    f = DistanceField.build(w, goal, gr, sp)
    pts = rng.uniform(0.5, 19.5, (80, 2))
    pts = pts[w.positions_free(pts)]
    est = f.lower_bound_m(pts)
    worst = 0.0
    for p, e in zip(pts, est, strict=True):
        exact = shortest_length_m(w, p, goal, gr, sp)
        assert e <= exact + 1e-9, (p, e, exact)
        worst = max(worst, e / exact if exact > 0 else 0.0)
    assert worst > 0.9  # tight where it matters: the test has teeth


def test_field_lambda_and_allowance():
    assert LAMBDA_16 == pytest.approx(1.0275, abs=1e-4)
    f = DistanceField.build(PlanarWorld(bounds_m=(0, 10, 0, 10)), (9.0, 9.0), 0.5, cell_m=0.25)
    assert f.allowance_m == pytest.approx(math.sqrt(2) * 0.25)
    # free space: at most the straight-line gap
    p = np.array([[1.0, 1.0], [5.0, 2.0], [0.2, 9.8]])
    gap = np.hypot(*(p - 9.0).T) - 0.5
    assert np.all(f.lower_bound_m(p) <= gap + 1e-12)
    assert np.all(f.lower_bound_m(p) >= 0.9 * gap - 0.5)


def test_field_heuristic_admissible_against_exhaustive_search():
    """Dijkstra (a zero heuristic: every state in cost order) from the start gives the
    lattice's cost; the field heuristic at the start never exceeds it, is well above the
    straight line behind two walls, and its plan costs the same within the grid's merging
    noise with fewer expansions."""
    from locopower.planning.core.field_objective import FieldHeuristicObjective
    from locopower.planning.scenarios.running import build_problem, planner_config

    scen = _scenario(WALLS, "field")
    prob, cfg = build_problem(scen), planner_config(scen)
    zero = FieldHeuristicObjective(prob.objective.objective, prob.objective.field, 0.0)
    exhaustive = dataclasses.replace(prob, objective=zero)
    dijkstra = plan(exhaustive, dataclasses.replace(cfg, backend="compiled"))
    straight = build_problem(_scenario(WALLS, "straight"))
    h_field = prob.objective.heuristic(prob.start, prob.goal)
    h_line = straight.objective.heuristic(prob.start, prob.goal)
    assert dijkstra.found and h_field <= dijkstra.cost
    assert h_field > 1.3 * h_line
    a = plan(prob, dataclasses.replace(cfg, backend="compiled"))
    b = plan(straight, dataclasses.replace(cfg, backend="compiled"))
    assert a.expansions < 0.8 * b.expansions
    # cell merging makes neither search exact: each within 3 % of the exhaustive one here
    # (measured: field +1.0 %, straight -1.3 %, at the finer grid 0.25 m, pi/16: +0.4 %, 0 %)
    for r in (a, b):
        assert r.cost == pytest.approx(dijkstra.cost, rel=0.03)


def test_heuristic_option_is_validated():
    with pytest.raises(ConfigError, match="heuristic"):
        _scenario(WALLS, "fast")


def test_compiled_grid_dijkstra_equals_scipys_on_a_random_grid():
    """The compiled Dijkstra (used above 100k cells) against SciPy's on the same 16-move graph:
    a second method. 18 000 cells with two seeds make the heap grow past its first 1 024 slots;
    the distances are sums of the same few move lengths, equal to rounding (1e-9 m)."""
    pytest.importorskip("numba")
    from locopower.planning.core import distance_field as df
    from locopower.planning.core.distance_field_kernel import grid_dijkstra

    rng = np.random.default_rng(1)
    open_ = rng.random((120, 150)) > 0.25
    seed = np.full(open_.shape, np.inf)
    seed[60, 75], seed[5, 5] = 0.0, 0.3
    open_[60, 75] = open_[5, 5] = True
    h = 0.05
    w = h * np.hypot(df._MOVES[:, 0], df._MOVES[:, 1]).astype(float)
    got = grid_dijkstra(open_, seed, df._MOVES, w)
    want = df._dijkstra_scipy(open_, seed, h)
    assert np.array_equal(np.isfinite(got), np.isfinite(want))
    fin = np.isfinite(want)
    assert fin.sum() > 10_000
    np.testing.assert_allclose(got[fin], want[fin], rtol=0, atol=1e-9)
