"""The planner's speed-ups change nothing: clearance/reach shortcut, scalar twins, caches.

Oracles: brute-force sampling of the clearance disc, the displacement of propagated edges,
the vectorised functions (bit-identical equality), fresh (cold-cache) models, and the same
search run without the shortcut hooks.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from locopower.planning import GoalRegion, ObjectiveBase, WorldBase, plan
from locopower.planning.core.double_integrator_time import DoubleIntegratorTimeObjective
from locopower.planning.core.goal_distance import goal_distance_fn, scalar_goal_distance_fn
from locopower.planning.core.objectives import TimeObjective
from locopower.planning.core.world import FreeSpace, OccupancyGrid, PlanarWorld, Polygon
from locopower.planning.models import AckermannCar, DoubleIntegrator, Unicycle
from locopower.planning.models.xrl import XrlSystemModel, control_grid
from locopower.planning.scenarios.reference import problem_a, problem_b, problem_c, problem_d

RNG = np.random.default_rng(7)


def _world():
    return PlanarWorld(
        bounds_m=(-5.0, 5.0, -4.0, 4.0),
        circles=((0.0, 0.0, 1.0), (2.5, 1.5, 0.5)),
        polygons=(Polygon(((-3.0, 1.0), (-1.5, 1.2), (-2.0, 3.0))),),
        body_radius_m=0.2,
    )


def test_positions_within_clearance_are_free():
    world = _world()
    n_checked = 0
    for p in RNG.uniform((-5, -4), (5, 4), size=(400, 2)):
        c = world.clearance_m(p)
        if c <= 0:
            continue
        n_checked += 1
        ang = RNG.uniform(0, 2 * np.pi, 64)
        rad = c * np.sqrt(RNG.uniform(0, 1, 64))
        rad[:8] = c * (1 - 1e-12)  # right at the edge of the disc
        q = p + np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
        assert world.positions_free(q).all()
    assert n_checked > 50  # the bound is useful, not always <= 0


def test_clearance_is_tight_for_circles_and_bounds():
    world = PlanarWorld(bounds_m=(-5, 5, -5, 5), circles=((0.0, 0.0, 1.0),), body_radius_m=0.25)
    # 2 m from the centre: 0.75 m to the inflated circle; bounds are 2.75 m away.
    assert world.clearance_m(np.array([2.0, 0.0])) == pytest.approx(0.75, abs=1e-6)
    assert world.clearance_m(np.array([4.5, 0.0])) == pytest.approx(0.25, abs=1e-6)
    assert world.clearance_m(np.array([0.5, 0.0])) < 0  # in collision
    grid = PlanarWorld(occupancy=OccupancyGrid(np.zeros((4, 4), bool), 1.0))
    assert grid.clearance_m(np.array([2.0, 2.0])) == -math.inf  # no bound offered
    assert FreeSpace().clearance_m(np.array([1.0])) == math.inf
    assert FreeSpace().clearance_m(np.array([np.nan])) == -math.inf


def _displacement(edges, pos):
    p = edges[:, :, pos]
    return float(np.sqrt(((p - p[:, :1]) ** 2).sum(axis=2)).max())


@pytest.mark.parametrize("name", ["unicycle", "ackermann", "double_integrator", "xrl"])
def test_reach_bounds_every_edge_state(name):
    if name == "unicycle":
        model = Unicycle(check_spacing_m=0.05)
        u = np.array([[v, w] for v in (-0.5, 0.5, 1.0) for w in (-1.0, 0.0, 0.7)])
        d = RNG.uniform(0.2, 0.8, len(u))
        states = RNG.uniform((-5, -5, -np.pi), (5, 5, np.pi), size=(50, 3))
    elif name == "ackermann":
        model = AckermannCar()
        u = np.array([[a, r] for a in (2.5, 0.0, -1.25) for r in (0.523, 0.0, -0.523)])
        d = np.full(len(u), 0.5)
        states = np.column_stack(
            [
                RNG.uniform(-5, 5, (50, 2)),
                RNG.uniform(-np.pi, np.pi, 50),
                RNG.uniform(0, 5, 50),
                RNG.uniform(-0.5, 0.5, 50),
            ]
        )
    elif name == "double_integrator":
        model = DoubleIntegrator()
        u = np.linspace(-1, 1, 7)[:, None]
        d = np.full(7, 0.25)
        states = RNG.uniform((-10, -3), (10, 3), size=(50, 2))
    else:
        model = XrlSystemModel()
        u = control_grid(model.robot, [0.5, 1.1], [0.0, 0.3])
        d = 1.0 / model.speed_mps(u)
        states = RNG.uniform((-5, -5, -np.pi), (5, 5, np.pi), size=(50, 3))
    pos = list(model.position_dims)
    for s in states:
        edges = model.propagate_batch(s, u, d)
        assert _displacement(edges, pos) <= model.reach_m(s, u, d) * (1 + 1e-12) + 1e-12


def _goals():
    return [
        (GoalRegion(center=(1.0, -2.0, 0.0), radius=0.5), (0, 1)),
        (GoalRegion(center=(1.0, -2.0), radius=0.3), (0,)),
        (GoalRegion(center=(0.0, 0.0), box_tolerance=(0.05, 0.05)), (0,)),
        (GoalRegion(center=(0.5, 0.0), box_tolerance=(0.2, math.inf)), (0,)),
    ]


@pytest.mark.parametrize("case", range(4))
def test_scalar_goal_distance_is_bit_identical(case):
    goal, dims = _goals()[case]
    n = len(goal.center)
    states = RNG.normal(scale=2.0, size=(500, n))
    states[:50] = np.asarray(goal.center) + RNG.uniform(-0.04, 0.04, (50, n))  # inside
    states[50:100] = np.asarray(goal.center) + RNG.uniform(-0.6, 0.6, (50, n))  # near
    vec = goal_distance_fn(goal, dims)(states)
    fn = scalar_goal_distance_fn(goal, dims)
    assert fn is not None
    assert [fn(s) for s in states.tolist()] == vec.tolist()
    assert (vec == 0).any()


def test_scalar_heuristics_are_bit_identical():
    goal = GoalRegion(center=(10.0, 10.0, 0.0, 0.0, 0.0), radius=0.5)
    obj = TimeObjective(5.0, speed_dim=3, max_accel_mps2=2.5)
    states = np.column_stack([RNG.uniform(-12, 12, (800, 2)), RNG.uniform(-7, 7, (800, 3))])
    states[:40, :2] = (10.0, 10.0)
    assert [obj.scalar_heuristic_fn(goal)(s) for s in states.tolist()] == (
        obj.heuristics(states, goal).tolist()
    )
    goal_d = GoalRegion(center=(0.0, 0.0), box_tolerance=(0.05, 0.05))
    obj_d = DoubleIntegratorTimeObjective(1.0)
    s = np.column_stack([RNG.uniform(-12, 12, 2000), RNG.uniform(-4, 4, 2000)])
    s[:100] = RNG.uniform(-0.06, 0.06, (100, 2))  # around and inside the box
    assert [obj_d.scalar_heuristic_fn(goal_d)(r) for r in s.tolist()] == (
        obj_d.heuristics(s, goal_d).tolist()
    )
    assert TimeObjective(5.0).scalar_heuristic_fn(goal) is None  # h_scale path instead


def test_ackermann_cache_does_not_leak_between_states():
    u = np.array([[a, r] for a in (2.5, 0.0, -1.25) for r in (0.523, 0.0, -0.523)])
    d = np.full(9, 0.5)
    warm = AckermannCar()
    for _ in range(3):  # same (v0, steer0), other positions and headings: cache hits
        s = np.array([*RNG.uniform(-5, 5, 2), RNG.uniform(-3, 3), 1.25, 0.2615])
        assert np.array_equal(
            warm.propagate_batch(s, u, d), AckermannCar().propagate_batch(s, u, d)
        )


class _PlainWorld(WorldBase):
    """Only ``positions_free``: no clearance hook, so every edge is collision-checked."""

    def __init__(self, world):
        self.positions_free = world.positions_free


class _PlainObjective(ObjectiveBase):
    """Only the batched objective methods: no scalar twins, no goal-distance scale."""

    def __init__(self, obj):
        self.name = obj.name
        self.tie_break_name = obj.tie_break_name
        for attr in ("edge_costs", "tie_break_costs", "heuristics", "heuristic"):
            setattr(self, attr, getattr(obj, attr))


@pytest.mark.parametrize("builder", [problem_b, problem_c, problem_d, lambda: problem_a(0.3)])
def test_shortcuts_leave_the_search_unchanged(builder):
    problem, config = builder()
    config = dataclasses.replace(config, max_expansions=min(config.max_expansions, 1500))
    fast = plan(problem, config)
    plain_problem = dataclasses.replace(
        problem, world=_PlainWorld(problem.world), objective=_PlainObjective(problem.objective)
    )
    slow = plan(plain_problem, config)
    assert fast.status is slow.status
    assert fast.expansions == slow.expansions and fast.vertices == slow.vertices
    assert fast.cost == slow.cost and fast.tie_break_cost == slow.tie_break_cost
    assert np.array_equal(fast.states, slow.states)
    assert np.array_equal(fast.controls, slow.controls)


def test_local_check_equals_positions_free_within_reach():
    world = _world()
    n_local = 0
    for centre in RNG.uniform((-5, -4), (5, 4), size=(300, 2)):
        reach = float(RNG.uniform(0.05, 1.5))
        check = world.local_check(centre, reach)
        ang = RNG.uniform(0, 2 * np.pi, 40)
        rad = reach * np.sqrt(RNG.uniform(0, 1, 40))
        q = centre + np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
        full = world.positions_free(q)
        if check is None:
            assert full.all()
        else:
            n_local += check is not world.positions_free
            assert np.array_equal(check(q), full)
    assert n_local > 50


def test_polygon_prefilter_matches_brute_force():
    world = _world()
    p = RNG.uniform((-5, -4), (5, 4), size=(3000, 2))
    brute = world.positions_free(p[:0].reshape(0, 2))  # empty input is fine
    assert brute.shape == (0,)
    no_poly = dataclasses.replace(world, polygons=())
    brute = no_poly.positions_free(p)
    for poly in world.polygons:
        brute &= ~poly.contains_or_near(p, world.body_radius_m)
    assert np.array_equal(world.positions_free(p), brute)


def test_xrl_batch_pieces_cached_only_for_read_only_arrays():
    model = XrlSystemModel()
    u = control_grid(model.robot, [0.5, 1.1], [0.0, 0.3])
    d = 1.0 / model.speed_mps(u)
    s = np.array([1.0, -2.0, 0.4])
    first = model.propagate_batch(s, u, d)  # writeable arrays: not cached
    d *= 2.0  # mutate in place: a stale cache would ignore this
    second = model.propagate_batch(s, u, d)
    assert not np.array_equal(first, second)
    for j in range(len(u)):  # each edge equals the scalar closed form
        ref = model.propagate(s, u[j], d[j])
        assert np.allclose(second[j, -1], ref[-1], atol=1e-12)


def test_double_integrator_cached_edges_equal_closed_form():
    model = DoubleIntegrator(check_spacing_m=0.05)
    a = np.linspace(-1.0, 1.0, 7)[:, None]
    a.setflags(write=False)
    for dur in (np.full(7, 0.25), np.linspace(0.1, 0.7, 7)):
        dur.setflags(write=False)
        for s in RNG.uniform((-10, -3), (10, 3), size=(30, 2)):
            edges = model.propagate_batch(s, a, dur)
            k = edges.shape[1] - 1
            reach = float(np.max((abs(s[1]) + np.abs(a[:, 0]) * dur) * dur))
            assert k == max(1, math.ceil(reach / 0.05 - 1e-12))
            t = dur[:, None] * (np.arange(k + 1) / k)
            assert np.array_equal(edges[:, :, 0], s[0] + s[1] * t + 0.5 * a * t * t)
            assert np.array_equal(edges[:, :, 1], s[1] + a * t)


def test_planner_restores_the_garbage_collector_state():
    import gc

    problem, config = problem_d()
    config = dataclasses.replace(config, max_expansions=50)
    assert gc.isenabled()
    plan(problem, config)
    assert gc.isenabled()
    gc.disable()
    try:
        plan(problem, config)
        assert not gc.isenabled()
    finally:
        gc.enable()
