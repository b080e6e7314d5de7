"""Visibility-graph lower bound on the path length: closed forms, the former polygon
implementation (``polygon_visibility_oracle.py``, inscribed and circumscribed 24-gons) as
brackets, the lazily grown graph against the full one, the time budget, and the planner's
plans."""

from __future__ import annotations

import math

import numpy as np
import polygon_visibility_oracle as oracle  # the former implementation (same folder)
import pytest

from locopower.planning.core.world import PlanarWorld, Polygon
from locopower.planning.scenarios.bounds import lower_bound
from locopower.planning.scenarios.loading import load_scenario
from locopower.planning.tradeoff.bound import path_length_bound, straight_line_m
from locopower.planning.tradeoff.visibility import (
    relaxed_obstacles,
    shortest_length_m,
    shortest_path_bound,
)
from locopower.planning.tradeoff.visibility_graph import graph_shortest_path as _shortest


def test_obstacle_free_field_equals_the_straight_line():
    assert shortest_length_m(PlanarWorld(), (0.0, 0.0), (10.0, 3.0), 0.5) == pytest.approx(
        math.hypot(10.0, 3.0) - 0.5, rel=1e-12
    )
    # An obstacle off the line changes nothing.
    w = PlanarWorld(circles=((5.0, 6.0, 1.0),), body_radius_m=0.3)
    assert shortest_length_m(w, (0.0, 0.0), (10.0, 0.0), 0.5) == pytest.approx(9.5, rel=1e-12)


def _wall_with_gap(r: float) -> PlanarWorld:
    lower = Polygon(((4.9, -10.0), (5.1, -10.0), (5.1, 1.0), (4.9, 1.0)))
    upper = Polygon(((4.9, 3.0), (5.1, 3.0), (5.1, 10.0), (4.9, 10.0)))
    return PlanarWorld(polygons=(lower, upper), body_radius_m=r)


@pytest.mark.parametrize("r", [0.3, 0.1])
def test_wall_with_a_gap_equals_the_closed_form_detour(r):
    """Start (0, 0), goal (10, 0) radius 0.5, a 0.2 m wall at x = 5 open for 1 < y < 3. The
    shortest path wraps the two rounded corners (radius r) of the wall's top: two tangents
    from the start and the goal, two arcs, 0.2 m along the top; minus the goal radius."""
    c1 = np.array([4.9, 1.0])
    dist = float(np.linalg.norm(c1))
    tangent = math.sqrt(dist * dist - r * r)
    alpha = math.atan2(-c1[1], -c1[0]) % (2 * math.pi)  # direction centre -> start
    theta = alpha - math.acos(r / dist)  # tangent point, upper left of the corner
    exact = 2.0 * (tangent + r * (theta - math.pi / 2)) + 0.2 - 0.5
    got = shortest_length_m(_wall_with_gap(r), (0.0, 0.0), (10.0, 0.0), 0.5)
    # Exact tangents and arcs of the corner circles (round-off only).
    assert got == pytest.approx(exact, abs=1e-9)
    # The former inscribed 24-gons: shorter, by < 1e-3 m here.
    old = oracle.shortest_length_m(_wall_with_gap(r), (0.0, 0.0), (10.0, 0.0), 0.5)
    assert exact - 1e-3 < old <= got
    assert got > 9.5 + 0.2  # a real detour over the straight line (9.5 m)


def test_check_spacing_shrinks_the_inflation():
    w = _wall_with_gap(0.3)
    full = shortest_length_m(w, (0.0, 0.0), (10.0, 0.0), 0.5, check_spacing_m=0.0)
    half = shortest_length_m(w, (0.0, 0.0), (10.0, 0.0), 0.5, check_spacing_m=0.2)  # r 0.2
    assert half < full
    assert half == pytest.approx(shortest_length_m(_wall_with_gap(0.2), (0, 0), (10, 0), 0.5))


def test_reference_problem_a_bound_below_the_sheet_and_every_plan():
    # The sheet: 14.628 m is the shortest path with the 0.125 m body; this bound uses
    # 0.125 - 0.05 / 2 = 0.1 m (check spacing 0.05 m), so it is a little below.
    scen = load_scenario("A")
    length, how = path_length_bound(scen)
    assert "visibility-graph" in how
    assert 14.55 < length <= 14.628
    assert length > straight_line_m(scen)


@pytest.mark.parametrize("name,cost", [("A", "distance"), ("B", "distance"), ("E", "energy"),
                                       ("E", "distance"), ("E", "time")])  # fmt: skip
def test_no_plan_beats_the_bound(name, cost):
    from locopower.planning.scenarios.running import plan_scenario

    scen = load_scenario(name)
    out = plan_scenario(scen, cost)
    b = lower_bound(scen, cost, out)
    assert b["gap_pct"] is not None and b["gap_pct"] >= 0.0
    assert "visibility-graph" in b["method"]


def _circle_world(seed: int, n: int, body: float) -> PlanarWorld:
    rng = np.random.default_rng(seed)
    c = zip(rng.uniform(1, 9, n), rng.uniform(-3, 3, n), rng.uniform(0.2, 1.2, n), strict=True)
    return PlanarWorld(circles=tuple(c), body_radius_m=body)


@pytest.mark.parametrize("seed", range(12))
def test_circles_bracketed_by_inscribed_and_circumscribed_polygons(seed):
    """Exact circles: at least the shortest path around inscribed 24-gons (subsets of the
    discs), at most the one around circumscribed 24-gons (supersets), the former code's."""
    n = 1 + seed % 11
    w = _circle_world(seed, n, body=0.25)
    s, g, gr, sp = (0.0, 0.0), (10.0, 0.5), 0.5, 0.1
    got = shortest_length_m(w, s, g, gr, sp)
    inner = oracle.shortest_length_m(w, s, g, gr, sp, n_arc=24)
    rho = 0.25 - 0.05
    grow = 1.0 / math.cos(math.pi / 24)  # a 24-gon inscribed in R' holds the disc of R
    outer_w = PlanarWorld(circles=tuple((x, y, (r + rho) * grow - rho) for x, y, r in w.circles),
                          body_radius_m=0.25)  # fmt: skip
    outer = oracle.shortest_length_m(outer_w, s, g, gr, sp, n_arc=24)
    assert inner - 1e-9 <= got <= outer + 1e-9
    assert outer - inner < 0.02 * got + 1e-9  # the brackets are tight: the test has teeth


@pytest.mark.parametrize("seed", range(6))
def test_convex_polygons_equal_the_former_code_without_inflation(seed):
    """Body radius 0: convex polygons are taken as they are by both implementations."""
    rng = np.random.default_rng(100 + seed)
    polys = []
    for _ in range(4):
        cx, cy, rr = rng.uniform(2, 8), rng.uniform(-2, 2), rng.uniform(0.4, 1.0)
        ang = np.sort(rng.uniform(0, 2 * np.pi, 5))
        polys.append(Polygon(tuple((cx + rr * np.cos(a), cy + rr * np.sin(a)) for a in ang)))
    w = PlanarWorld(polygons=tuple(polys))
    got = shortest_length_m(w, (0.0, 0.0), (10.0, 0.3), 0.5)
    old = oracle.shortest_length_m(w, (0.0, 0.0), (10.0, 0.3), 0.5)
    assert got == pytest.approx(old, abs=1e-9)


def test_concave_polygon_blocks_its_interior():
    """A U-shaped wall across the line: the path goes round it (its corners), not through
    its arms along a diagonal of the triangulation."""
    u = Polygon(((4, -1), (6, -1), (6, 2), (5.5, 2), (5.5, 0), (4.5, 0), (4.5, 2), (4, 2)))
    w = PlanarWorld(polygons=(u,))
    got = shortest_length_m(w, (0.0, 0.0), (10.0, 0.5), 0.5)
    below = math.hypot(4, 1) + 2.0 + math.hypot(4, 1.5) - 0.5  # along the bottom edge
    assert got == pytest.approx(below, abs=1e-9)


@pytest.mark.parametrize("seed", range(5))
def test_lazy_graph_equals_the_graph_of_every_obstacle(seed):
    w = _circle_world(50 + seed, 10, body=0.3)
    s, g = np.array([0.0, 0.0]), np.array([10.0, 0.5])
    lazy = shortest_path_bound(w, s, g, 0.5, 0.1)
    obs = relaxed_obstacles(w, 0.1)
    keep = np.ones(obs.n_units, dtype=bool)
    c, r = obs.circles[:, :2], obs.circles[:, 2]
    keep &= (np.hypot(*(c - g).T) - r > 0.5) & (np.hypot(*(c - s).T) - r > 0)
    full, _, _ = _shortest(*obs.gather(keep)[:3], s, g, 1e-8)
    assert lazy.exact
    assert lazy.length_m == pytest.approx(full - 0.5, abs=1e-9)


def test_time_budget_gives_a_weaker_valid_bound_named_as_such():
    w = _circle_world(7, 40, body=0.3)
    exact = shortest_path_bound(w, (0, 0), (10, 0.5), 0.5, 0.1)
    cut = shortest_path_bound(w, (0, 0), (10, 0.5), 0.5, 0.1, time_budget_s=0.0)
    assert exact.exact and not cut.exact and cut.rounds == 1
    assert math.hypot(10, 0.5) - 0.5 <= cut.length_m + 1e-12 <= exact.length_m + 1e-12


def test_small_graph_dijkstra_equals_scipys():
    """The bound's SciPy-free Dijkstra (small graphs) against SciPy's on random undirected
    graphs with parallel edges (the shorter of a pair counts in both): a second method. Both
    add the same edge lengths along a shortest path, so the distances agree to rounding."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    from locopower.planning.tradeoff.visibility_graph import _dijkstra_small

    rng = np.random.default_rng(0)
    for _ in range(60):
        n = int(rng.integers(2, 300))
        m = int(rng.integers(1, 4 * n))
        r, c, w = rng.integers(0, n, m), rng.integers(0, n, m), rng.random(m) + 1e-3
        keep = r != c
        r, c, w = r[keep], c[keep], w[keep]
        got, pred = _dijkstra_small(n, r, c, w, 0)
        best: dict[tuple[int, int], float] = {}
        for a, b, x in zip(r.tolist(), c.tolist(), w.tolist(), strict=True):
            best[(a, b)] = min(best.get((a, b), np.inf), x)  # COO would sum duplicates
        rr = np.array([k[0] for k in best], dtype=int)
        cc = np.array([k[1] for k in best], dtype=int)
        g = coo_matrix((np.array(list(best.values())), (rr, cc)), shape=(n, n)).tocsr()
        want, pred_s = dijkstra(g, directed=False, indices=0, return_predecessors=True)
        assert np.array_equal(np.isfinite(got), np.isfinite(want))
        fin = np.isfinite(want)
        np.testing.assert_allclose(got[fin], want[fin], rtol=1e-12, atol=0)
        assert np.array_equal(pred < 0, pred_s < 0)


def _polygon_world(seed: int, n: int, body: float) -> PlanarWorld:
    rng = np.random.default_rng(seed)
    polys = []
    while len(polys) < n:
        cx, cy, rr = rng.uniform(1.5, 8.5), rng.uniform(-2.5, 2.5), rng.uniform(0.3, 1.0)
        ang = np.sort(rng.uniform(0, 2 * np.pi, int(rng.integers(3, 7))))
        if np.max(np.diff(np.r_[ang, ang[0] + 2 * np.pi])) > 0.9 * np.pi:
            continue
        polys.append(Polygon(tuple((cx + rr * np.cos(a), cy + rr * np.sin(a)) for a in ang)))
    return PlanarWorld(polygons=tuple(polys), body_radius_m=body)


@pytest.mark.parametrize("seed", range(8))
def test_inflated_convex_polygons_bracketed_by_the_former_code(seed):
    """Convex polygons inflated by rho (rounded corners): at least the former code's path
    around the hulls of 24 points on the circles of radius rho round the vertices (inscribed
    in the rounded polygon), at most its path with circles of radius rho / cos(pi / 24)
    (circumscribed); overlapping polygons included."""
    body, sp = 0.3, 0.1
    w = _polygon_world(200 + seed, 3 + seed % 5, body)
    s, g, gr = (0.0, 0.0), (10.0, 0.3), 0.5
    got = shortest_length_m(w, s, g, gr, sp)
    inner = oracle.shortest_length_m(w, s, g, gr, sp, n_arc=24)
    rho = body - sp / 2
    big = rho / math.cos(math.pi / 24) + sp / 2
    outer = oracle.shortest_length_m(PlanarWorld(polygons=w.polygons, body_radius_m=big), s, g,
                                     gr, sp, n_arc=24)  # fmt: skip
    assert inner - 1e-9 <= got <= outer + 1e-9
    assert outer - inner < 0.01 * got  # tight brackets: the test has teeth
    assert got > math.hypot(10.0, 0.3) - gr + 1e-3 or outer - inner < 1e-9


@pytest.mark.parametrize("seed", range(10))
def test_supporting_line_rule_keeps_the_shortest_path(seed):
    """The tangents that fail the supporting-line rule (the reduced visibility graph) are
    dropped before the blocking tests: the shortest path through the graph without the rule
    (every tangent tested) is the same; polygons with and without inflation, and circles."""
    rng = np.random.default_rng(300 + seed)
    body = [0.0, 0.3][seed % 2]
    pw = _polygon_world(300 + seed, 2 + seed % 6, body)
    cw = _circle_world(400 + seed, seed % 4, body)
    w = PlanarWorld(polygons=pw.polygons, circles=cw.circles, body_radius_m=body)
    s, g = np.array([0.0, rng.uniform(-1, 1)]), np.array([10.0, rng.uniform(-1, 1)])
    obs = relaxed_obstacles(w, 0.1)
    keep = np.ones(obs.n_units, dtype=bool)
    discs, blockers, concave, groups = obs.gather(keep)
    assert (groups >= 0).sum() == sum(len(p.vertices) for p in w.polygons)
    far = np.hypot(*(discs[:, :2] - g).T) - discs[:, 2] > 0.5
    far &= np.hypot(*(discs[:, :2] - s).T) - discs[:, 2] > 0
    if not far.all():  # (the bound drops such obstacles; here the test just skips them)
        pytest.skip("an obstacle meets the start or the goal")
    with_rule, _, _ = _shortest(discs, blockers, concave, s, g, 1e-9, groups=groups)
    every, _, _ = _shortest(discs, blockers, concave, s, g, 1e-9)
    assert with_rule == pytest.approx(every, abs=1e-9)


def test_work_budget_is_deterministic_and_named():
    """The plans' bounds stop on work (the module's cost model), not on the clock: the same
    budget gives the same rounds and length on every run; zero stops after the straight line;
    every budget gives a valid bound, never more work than it allows, never shorter with
    more budget; a budget that covers the exact search's work (and the one round it
    reserves) gives the exact bound; the method names the budget."""
    from locopower.planning.tradeoff.visibility import round_work

    w = _circle_world(7, 40, body=0.3)
    args = (w, (0, 0), (10, 0.5), 0.5, 0.1)
    exact = shortest_path_bound(*args)
    assert exact.exact and exact.rounds >= 3  # (the cuts below have rounds to cut)
    cut = shortest_path_bound(*args, work_budget=0.0)
    assert not cut.exact and cut.rounds == 1 and cut.work == 0.0
    assert cut.length_m == pytest.approx(math.hypot(10, 0.5) - 0.5, abs=1e-12)
    prev = cut
    for frac in (0.3, 0.5, 0.7, 0.9, 1.0):
        budget = frac * exact.work
        runs = {shortest_path_bound(*args, work_budget=budget) for _ in range(2)}
        assert len(runs) == 1  # deterministic
        (got,) = runs
        assert got.work <= budget
        assert cut.length_m - 1e-12 <= got.length_m <= exact.length_m + 1e-12
        assert got.length_m >= prev.length_m - 1e-12 and got.rounds >= prev.rounds
        prev = got
    assert prev.rounds > 1  # (some budget above grew the graph)
    k = 2 + exact.used  # the final graph's discs (circles only)
    big = shortest_path_bound(*args, work_budget=exact.work + round_work(k + 1))
    assert big == exact
    scen = load_scenario("E")
    _, how = path_length_bound(scen, work_budget=0.0)
    assert "work budget of 0 expansion-equivalents reached" in how


def test_straight_line_only_budget_computes_nothing_else(monkeypatch):
    """A budget that allows no round beyond the straight line returns it without building
    the relaxed obstacles or testing the line (a valid bound needs neither), named not
    exact; one that allows a round starts by building them."""
    import locopower.planning.tradeoff.visibility as vis

    w = _circle_world(7, 40, body=0.3)
    need = vis.setup_work(40, 0) + vis.check_work(1, 40) + vis.round_work(3)

    def refuse(*_a, **_k):
        raise AssertionError("the obstacles were built")

    monkeypatch.setattr(vis, "relaxed_obstacles", refuse)
    got = vis.shortest_path_bound(w, (0, 0), (10, 0.5), 0.5, 0.1, work_budget=need - 1e-9)
    assert not got.exact and got.rounds == 1 and got.used == 0 and got.total == 40
    assert got.length_m == pytest.approx(math.hypot(10, 0.5) - 0.5, abs=1e-12)
    with pytest.raises(AssertionError, match="were built"):
        vis.shortest_path_bound(w, (0, 0), (10, 0.5), 0.5, 0.1, work_budget=need)


def test_a_test_without_room_for_a_round_is_not_started():
    """Between rounds, a blocking test runs only when it and the smallest next round fit:
    a budget one unit short of that after the second round stops there, not exact, having
    charged no test of the second path."""
    from locopower.planning.tradeoff.visibility import check_work, round_work, setup_work

    w = _circle_world(7, 40, body=0.3)
    args = (w, (0, 0), (10, 0.5), 0.5, 0.1)
    exact = shortest_path_bound(*args)
    two = None
    for budget in np.linspace(0.0, exact.work, 400):
        two = shortest_path_bound(*args, work_budget=float(budget))
        if two.rounds == 2:
            break
    assert two is not None and two.rounds == 2 and not two.exact
    # the second round's path was not tested: the work is the set-up, the straight line's
    # test and the round
    first = setup_work(40, 0) + check_work(1, two.total) + round_work(2 + two.used)
    assert two.work == pytest.approx(first, rel=1e-12)
    # room for the second path's test (its samples are fewer than 50) but not for a round:
    # still not started
    room = check_work(50, two.total)
    assert room < round_work(2 + two.used + 1)
    same = shortest_path_bound(*args, work_budget=two.work + room)
    assert same.rounds == 2 and same.work == two.work
    nxt = shortest_path_bound(*args, work_budget=two.work + room
                              + round_work(2 + two.used + 1))  # fmt: skip
    assert nxt.work > two.work  # with room for a test and a round, the test runs


def test_last_round_counts_polygons_near_the_path_as_entered():
    """When no further round fits the work budget, polygons are not tested exactly: those whose
    bounding disc the path meets count as entered (a superset of the exact test's), so the
    bound is the same length, named not exact where a polygon may block it."""
    from locopower.planning.tradeoff.visibility_blocking import units_hit

    w = _polygon_world(21, 6, 0.3)
    obs = relaxed_obstacles(w, 0.1)
    pts = np.array([[0.0, 0.0], [10.0, 0.3]])
    skip = np.zeros(obs.n_units, dtype=bool)
    exact = units_hit(pts, np.zeros((0, 2)), obs, skip, 1e-9)
    loose = units_hit(pts, np.zeros((0, 2)), obs, skip, 1e-9, exact_polygons=False)
    assert exact.any() and np.all(loose >= exact)
    cut = shortest_path_bound(w, (0.0, 0.0), (10.0, 0.3), 0.5, 0.1, work_budget=0.0)
    assert not cut.exact and cut.length_m == pytest.approx(math.hypot(10, 0.3) - 0.5)


def test_straight_line_only_budget_skips_the_graph_for_scenarios(monkeypatch):
    """The scenario-level bound asks the same question first (:func:`straight_line_only`):
    with a budget that allows nothing beyond the straight line it answers without calling
    the graph search at all, with the same length and method as the search's own shortcut;
    a budget that allows a round calls it."""
    import dataclasses

    import locopower.planning.tradeoff.bound as tb
    import locopower.planning.tradeoff.visibility as vis

    w = _circle_world(7, 40, body=0.3)
    scen = dataclasses.replace(load_scenario("E"), world=w)
    need = vis.setup_work(40, 0) + vis.check_work(1, 40) + vis.round_work(3)
    tb._VISIBILITY_CACHE.clear()
    searched = tb.path_length_bound(scen, work_budget=need)  # (one round fits: the search)
    assert vis.straight_line_only(40, 0, need - 1e-9) and not vis.straight_line_only(40, 0, need)
    assert not vis.straight_line_only(40, 0, None)
    ends = (tuple(scen.start[:2]), tuple(scen.goal.center[:2]), float(scen.goal.radius))
    slow = vis.shortest_path_bound(w, *ends, 0.0, work_budget=need - 1e-9)
    calls = []
    real = vis.shortest_path_bound

    def counted(*a, **k):
        calls.append(a)
        return real(*a, **k)

    monkeypatch.setattr(vis, "shortest_path_bound", counted)
    tb._VISIBILITY_CACHE.clear()
    length, how = tb.path_length_bound(scen, work_budget=need - 1e-9)
    assert calls == []
    assert length == pytest.approx(slow.length_m, abs=1e-12) == tb.straight_line_m(scen)
    assert f"only 0 of the {slow.total} obstacles" in how and "straight-line" in how
    tb._VISIBILITY_CACHE.clear()
    assert tb.path_length_bound(scen, work_budget=need) == searched and len(calls) == 1
