"""The per-plan set-up done once, and its vectorised parts, change nothing.

Oracles: the plain calls they replace (``propagate_batch`` row by row, ``edge_shapes`` pair by
pair, a state-by-state breadth-first build of the car's shape table written here), bit for
bit; a second plan of one problem against the first and against a fresh problem.
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from locopower.planning import PlannerStatus, plan
from locopower.planning.backends.compiled import backend as compiled
from locopower.planning.backends.compiled.car_shapes import ShapeTable, lattice_key
from locopower.planning.core.objectives import DistanceObjective, TimeObjective
from locopower.planning.core.problem import Problem
from locopower.planning.models import AckermannCar, DoubleIntegrator, Unicycle
from locopower.planning.scenarios.reference import problem_a, problem_b, problem_c, problem_d

RNG = np.random.default_rng(25)


def _bits_equal(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return (
        a.shape == b.shape and np.array_equal(a, b) and np.array_equal(np.signbit(a), np.signbit(b))
    )


def _read_only(*arrays):
    for a in arrays:
        a.setflags(write=False)
    return arrays


def _car_controls(grid, duration_s):
    u = np.array(list(itertools.product(*grid)), dtype=float)
    return _read_only(u, np.full(len(u), duration_s))


def test_a_problem_is_validated_once(monkeypatch):
    problem, config = problem_b()
    calls = []
    check = Problem._check
    monkeypatch.setattr(Problem, "_check", lambda self: calls.append(1) or check(self))
    first = plan(problem, config)
    second = plan(problem, config)
    assert len(calls) == 1
    assert problem.validate() == (None, "")
    plan(problem.with_start(problem.start + 0.1), config)  # another problem: checked again
    assert len(calls) == 2
    assert first.cost == second.cost and first.expansions == second.expansions


def test_an_invalid_problem_stays_invalid_on_every_plan():
    problem, config = problem_b()
    bad = problem.with_start(np.array([0.0, 0.0, 0.0]))  # inside the centre obstacle
    for _ in range(2):
        result = plan(bad, config)
        assert result.status is PlannerStatus.INVALID_START


@pytest.mark.parametrize("build", [lambda: problem_a(0.3), problem_b, problem_c, problem_d])
def test_kernel_tables_are_built_once_per_problem_and_config(build):
    problem, config = build()
    first = plan(problem, config)
    if first.backend != "compiled":
        pytest.skip("no compiled kernel here")
    inputs, _ = compiled.fit(problem, config)
    again, _ = compiled.fit(problem, config)
    assert all(a is b for a, b in zip(inputs.args, again.args, strict=True))  # the same tables
    other = dataclasses.replace(config, heuristic_weight=1.5)
    assert compiled.fit(problem, other)[0].args[-1].h_weight == 1.5  # a config of its own
    second, fresh = plan(problem, config), plan(build()[0], config)
    for r in (second, fresh):
        assert (r.status, r.cost, r.expansions, r.vertices) == (
            first.status,
            first.cost,
            first.expansions,
            first.vertices,
        )
        assert _bits_equal(r.states, first.states)
    assert plan(problem, other).cost <= 1.5 * first.cost + 1e-9


def _random_states(n, speeds=(0.0,), steers=(0.0,)):
    cols = [RNG.uniform(-5, 5, n), RNG.uniform(-5, 5, n), RNG.uniform(-3.3, 3.3, n)]
    if len(speeds) > 1 or speeds != (0.0,):
        cols += [RNG.choice(speeds, n), RNG.choice(steers, n)]
    return np.column_stack(cols)


@pytest.mark.parametrize("turning", [True, False])
def test_unicycle_path_edges_are_propagate_batch_rows(turning):
    model = Unicycle(check_spacing_m=0.05)
    b = 12
    u = np.column_stack([RNG.uniform(-1.5, 1.5, b), RNG.uniform(-1, 1, b) * turning])
    u, d = _read_only(u, RNG.uniform(0.1, 1.0, b))
    states = _random_states(40)
    states[:5, 2] = [math.pi - 1e-3, -math.pi, -math.pi + 1e-3, 3.0, -3.0]  # wrapped or not
    which = RNG.integers(0, b, 40)
    edges = model.path_edges(states, u, d, which)
    assert len(edges) == 40
    for s, j, e in zip(states, which, edges, strict=True):
        assert _bits_equal(e, model.propagate_batch(s, u, d)[j])
    assert model.path_edges(states[:0], u, d, which[:0]) == ()


@pytest.mark.parametrize("limits", [(0.0, 5.0), (-2.0, math.inf)])
def test_car_path_edges_are_propagate_batch_rows(limits):
    model = AckermannCar(speed_limits_mps=limits)
    u, d = _car_controls([[1.0, 0.0, -1.0], [0.3, 0.0, -0.3]], 0.5)
    states = _random_states(30, speeds=(0.0, 0.5, 1.0, 3.0, 7.5), steers=(0.0, 0.15, -0.3))
    which = RNG.integers(0, len(u), 30)
    edges = model.path_edges(states, u, d, which)
    if not math.isfinite(limits[1]):
        assert len({e.shape for e in edges}) > 1  # sub-step counts differ by speed
    for s, j, e in zip(states, which, edges, strict=True):
        assert _bits_equal(e, model.propagate_batch(s, u, d)[j])


def test_car_shapes_many_are_edge_shapes_pair_by_pair():
    u, d = _car_controls([[2.5, 0.0, -1.25], [0.523, 0.0, -0.523]], 0.5)
    v0s = np.array([0.0, 1.25, 2.5, 5.0, 0.625])
    s0s = np.array([0.0, 0.2615, -0.523, 0.0, -0.2615])
    many = AckermannCar().edge_shapes_many(u, d, v0s, s0s)
    ends = AckermannCar().edge_ends_many(u, d, v0s, s0s)
    one = AckermannCar()  # cold caches: computed pair by pair
    for i, (v0, s0) in enumerate(zip(v0s, s0s, strict=True)):
        ref = one.edge_shapes(u, d, v0, s0)
        for k, (a, b) in enumerate(zip(many[i], ref, strict=True)):
            if k == 3:  # the template: only speed and steering are set
                a, b = a[..., 3:], b[..., 3:]
            assert _bits_equal(a, b), k
        template, valid = ref[3], ref[4]
        assert _bits_equal(ends[0][i], template[:, -1, 3]) and _bits_equal(
            ends[1][i], template[:, -1, 4]
        )
        assert np.array_equal(ends[2][i], valid.reshape(len(u), -1).all(axis=1))


def _reference_table(model, obj, u, d, v0, s0, max_states):
    """The car's automaton state by state, from ``edge_shapes`` (the oracle)."""
    index, pairs, rows = {lattice_key(v0, s0): 0}, [(v0, s0)], []
    while len(rows) < len(pairs):
        if len(pairs) > max_states:
            return None
        p0 = pairs[len(rows)]
        rx, ry, dyaw, template, valid = model.edge_shapes(u, d, *p0)
        ok = np.asarray(valid).reshape(len(u), -1).all(axis=1)
        child = np.zeros(len(u), dtype=np.int64)
        extra = np.tile(p0, (len(u), 1))
        for j in np.flatnonzero(ok):
            exact = (float(template[j, -1, 3]), float(template[j, -1, 4]))
            c = index.setdefault(lattice_key(*exact), len(pairs))
            if c == len(pairs):
                pairs.append(exact)
            child[j], extra[j] = c, pairs[c]
        costs = (obj.edge_costs(template, u, d), obj.tie_break_costs(template, u, d))
        rows.append((rx, ry, dyaw, extra, ok, child, *costs, model.reach_m(template[0, 0], u, d)))
    k = max(r[0].shape[1] for r in rows)
    body = np.zeros((len(rows), len(u), k + 1, 3))
    for q, r in enumerate(rows):
        body[q, :, 1 : r[0].shape[1] + 1] = np.stack(r[:3], axis=-1)
    return {
        "body": body,
        "nodes": np.array([r[0].shape[1] + 1 for r in rows]),
        "shape_extra": np.stack([r[3] for r in rows]),
        "shape_ok": np.stack([r[4] for r in rows]),
        "shape_child": np.stack([r[5] for r in rows]),
        "c_edge": np.stack([r[6] for r in rows]),
        "c_tie": np.stack([r[7] for r in rows]),
        "reach_m": np.array([r[8] for r in rows]),
    }


@pytest.mark.parametrize(
    "model, grid, duration_s, start",
    [
        (AckermannCar(), [[2.5, 0.0, -1.25], [0.523, 0.0, -0.523]], 0.5, (0.0, 0.0)),
        (AckermannCar(wheelbase_m=2.0, check_spacing_m=0.1, max_lateral_accel_mps2=4.0),
         [[1.0, 0.0, -1.0], [0.3, 0.0, -0.3]], 0.4, (0.4, 0.12)),
        (AckermannCar(speed_limits_mps=(-2.0, math.inf)), [[1.0, -1.0], [0.2, -0.2]], 0.5,
         (0.0, 0.0)),
    ],
)  # fmt: skip
@pytest.mark.parametrize("cost", ["time", "distance"])
def test_car_shape_table_equals_a_state_by_state_build(model, grid, duration_s, start, cost):
    u, d = _car_controls(grid, duration_s)
    if cost == "time":
        obj = TimeObjective(5.0, tie_break="distance", speed_dim=3, max_accel_mps2=2.5,
                            length_fn=model.edge_lengths_m)  # fmt: skip
    else:
        obj = DistanceObjective((0, 1), length_fn=model.edge_lengths_m, tie_break="time")
    want = _reference_table(AckermannCar(**_fields(model)), obj, u, d, *start, 300)
    got, start_index, why = ShapeTable(model, u, d, 300).arrays_from(*start, obj)
    assert why == "" and start_index == 0
    assert sorted(got) == sorted(want)
    for key in want:
        assert _bits_equal(got[key], want[key]), key
        assert got[key].dtype == np.asarray(want[key]).dtype, key


def _fields(model):
    return {f.name: getattr(model, f.name) for f in dataclasses.fields(model) if f.init}


def test_car_shape_table_refuses_incommensurate_increments():
    u, d = _car_controls([[1.0, -math.pi / 3], [0.2, -0.2]], 0.5)
    obj = DistanceObjective((0, 1), length_fn=AckermannCar().edge_lengths_m, tie_break="time")
    arrays, index, why = ShapeTable(AckermannCar(), u, d, 300).arrays_from(0.0, 0.0, obj)
    assert arrays is None and index == -1 and "more than 300 states" in why
    assert _reference_table(AckermannCar(), obj, u, d, 0.0, 0.0, 300) is None


def test_double_integrator_keeps_the_row_by_row_edges():
    # No path_edges: the result's edges come from propagate_batch, as before.
    assert DoubleIntegrator.path_edges is None
    problem, config = problem_d()
    result = plan(problem, config)
    u, d = problem.sampler.samples(problem.start)
    for i, e in enumerate(result.edges):
        j = int(np.flatnonzero((u == result.controls[i]).all(axis=1))[0])
        assert _bits_equal(e, problem.model.propagate_batch(result.states[i], u, d)[j])


def test_car_shape_table_is_shared_by_content_and_costed_per_objective():
    """A problem built afresh for an equal car and control set (new objects, equal values)
    reuses the automaton; each objective gets its own costs, equal to a state-by-state build
    with that objective; another car (other parameters) gets another table."""
    from locopower.planning.backends.compiled.car_shapes import shape_table

    grid = [[2.5, 0.0, -1.25], [0.523, 0.0, -0.523]]
    u, d = _car_controls(grid, 0.5)
    first = shape_table(AckermannCar(), u, d, 300)
    u2, d2 = _car_controls(grid, 0.5)  # new arrays, equal values
    assert shape_table(AckermannCar(), u2.copy(), d2.copy(), 300) is first
    assert shape_table(AckermannCar(wheelbase_m=2.0), u, d, 300) is not first
    assert shape_table(AckermannCar(), u * 0.5, d, 300) is not first
    model = AckermannCar()
    objs = [
        TimeObjective(5.0, tie_break="distance", speed_dim=3, max_accel_mps2=2.5,
                      length_fn=model.edge_lengths_m),
        DistanceObjective((0, 1), length_fn=model.edge_lengths_m, tie_break="time"),
    ]  # fmt: skip
    for _ in range(2):  # (the second round: the costs kept per objective)
        for obj in objs:
            got, index, why = first.arrays_from(0.0, 0.0, obj)
            want = _reference_table(model, obj, u, d, 0.0, 0.0, 300)
            assert why == "" and index == 0 and sorted(got) == sorted(want)
            for key in want:
                assert _bits_equal(got[key], want[key]), key


def test_fresh_car_problems_plan_as_the_first():
    """Problem C built three times: every plan (the later ones on the shared table) returns
    the first one's path bit for bit."""
    results = [plan(*problem_c()) for _ in range(3)]
    assert all(r.backend == "compiled" and r.status is PlannerStatus.FOUND for r in results)
    for r in results[1:]:
        assert r.expansions == results[0].expansions
        assert _bits_equal(r.states, results[0].states)
        assert r.cost == results[0].cost
    # The dense path (its shapes from the shared table) is the model's own propagation, bit
    # for bit, on a car that has computed nothing yet.
    problem, _ = problem_c()
    u, d = problem.sampler.samples(problem.start)
    for r in results:
        for s, c, e in zip(r.states, r.controls, r.edges, strict=False):
            j = int(np.flatnonzero((u == c).all(axis=1))[0])
            assert _bits_equal(e, AckermannCar(wheelbase_m=1.0).propagate_batch(s, u, d)[j])


def test_goal_check_with_a_blocked_centre_still_reads_the_ring():
    """The goal check asks about the centre first; a centre inside the inflated obstacle
    (radius 2.625 m) with free points on its ring is still a valid goal, a goal whose ring is
    all inside is not."""
    from locopower.planning.core.interfaces import GoalRegion

    problem, _ = problem_a(0.25)
    edge = dataclasses.replace(problem, goal=GoalRegion(center=(2.6, 0.0, 0.0), radius=0.5))
    assert not bool(edge.world.positions_free(np.array([[2.6, 0.0]]))[0])
    assert edge.validate() == (None, "")
    inside = dataclasses.replace(problem, goal=GoalRegion(center=(1.0, 0.0, 0.0), radius=0.5))
    assert inside.validate()[0] is PlannerStatus.INVALID_GOAL


def test_fresh_unicycles_share_their_body_frame_offsets():
    """Equal unicycles and control values (problems built afresh) share one table of
    body-frame offsets, read-only; another check spacing gets its own."""
    a, _ = problem_b()
    b, _ = problem_b()
    ua, da = a.sampler.samples(a.start)
    ub, db = b.sampler.samples(b.start)
    fa = a.model.body_frame_offsets(ua, da)
    fb = b.model.body_frame_offsets(ub, db)
    assert a.model is not b.model and fa[0] is fb[0] and not fa[0].flags.writeable
    other = Unicycle(check_spacing_m=0.02).body_frame_offsets(ua, da)
    assert other[0].shape[0] > fa[0].shape[0]
    assert plan(a, problem_b()[1]).cost == plan(b, problem_b()[1]).cost


@pytest.mark.parametrize("build", [problem_b, problem_c, problem_d])
def test_dense_edges_are_built_on_first_use_as_before(build):
    """The compiled result's dense path is built when first read (not in plan_time_s): then
    each edge is the model's own propagation of its state under its control, bit for bit, it
    is built once, and a pickled result carries it."""
    import pickle

    problem, config = build()
    result = plan(problem, config)
    assert result.backend == "compiled" and callable(result.outcome.edges)
    edges = result.edges
    assert isinstance(edges, tuple) and len(edges) == result.n_edges > 0
    assert result.edges is edges and not callable(result.outcome.edges)
    u, d = problem.sampler.samples(problem.start)
    for s, c, e in zip(result.states, result.controls, edges, strict=False):
        j = int(np.flatnonzero((u == c).all(axis=1))[0])
        assert _bits_equal(e, problem.model.propagate_batch(s, u, d)[j])
    fresh = plan(build()[0], config)
    back = pickle.loads(pickle.dumps(fresh))  # (built for the pickle)
    assert len(back.edges) == len(edges)
    assert all(_bits_equal(a, b) for a, b in zip(back.edges, edges, strict=True))


def test_world_arrays_are_shared_by_value_only():
    """Equal worlds (new objects) share their kernel arrays; a world with one circle moved, or
    another body radius, gets its own; a world with an occupancy image (an array, compared by
    identity) is packed as before; the shared arrays plan as a fresh pack does."""
    from locopower.planning.backends.compiled import shared_tables as shared
    from locopower.planning.core.world import OccupancyGrid, PlanarWorld

    circles = ((0.0, 0.0, 0.5), (1.5, 1.5, 0.4))
    first, _ = shared.world_arrays(PlanarWorld(circles=circles, body_radius_m=0.125))
    again, _ = shared.world_arrays(PlanarWorld(circles=circles, body_radius_m=0.125))
    assert again["circles"] is first["circles"] and again is not first
    moved, _ = shared.world_arrays(
        PlanarWorld(circles=((0.0, 0.0, 0.5), (1.5, 1.6, 0.4)), body_radius_m=0.125)
    )
    assert moved["circles"] is not first["circles"]
    assert moved["circles"][1, 1] == 1.6 and first["circles"][1, 1] == 1.5
    wider, _ = shared.world_arrays(PlanarWorld(circles=circles, body_radius_m=0.25))
    assert wider["body_r"] == 0.25 and first["body_r"] == 0.125
    grid = OccupancyGrid(np.zeros((20, 20), bool), metres_per_pixel=0.5, origin_m=(-5.0, -5.0))
    packed, why = shared.world_arrays(PlanarWorld(occupancy=grid))
    assert why == "" and packed["use_grid"]
    problem, config = problem_b()
    shared.WORLDS.clear()
    r1 = plan(problem_b()[0], config)  # packs the world
    r2 = plan(problem, config)  # equal world: shared arrays
    assert r1.expansions == r2.expansions and _bits_equal(r1.states, r2.states)


def test_protocol_check_of_the_tables_matches_isinstance():
    """The tables' cheap protocol test answers as ``isinstance`` with the runtime protocols of
    kernel_spec, for worlds and objectives that provide them, lack them or set them to None."""
    from locopower.planning.backends.compiled.tables import _provides
    from locopower.planning.core.kernel_spec import (
        CompiledObjectiveProvider,
        CompiledWorldProvider,
    )

    class NoWorld:
        compiled_world = None

    class HalfObjective:
        def compiled_costs_why(self, model):
            return ""

    problem, _ = problem_b()
    for obj in (problem.world, problem.objective, NoWorld(), HalfObjective(), object()):
        assert _provides(obj, "compiled_world") == isinstance(obj, CompiledWorldProvider)
        assert _provides(obj, "compiled_costs_why", "compiled_heuristic") == isinstance(
            obj, CompiledObjectiveProvider
        )


def test_model_tables_are_shared_by_value_only(monkeypatch):
    """Equal models and control sets (new objects) share one kernel model table; another
    check spacing or another control set gets its own; the costs come from each problem's own
    objective (a time objective on the shared unicycle table tabulates durations, the
    distance objective lengths); plans of the shared table equal those of a fresh build."""
    from locopower.planning.backends.compiled import shared_tables as shared

    built = []
    builder = shared.tables.TABLE_BUILDERS["body-frame"]

    def counted(problem, u, d):
        built.append(problem)
        return builder(problem, u, d)

    monkeypatch.setitem(shared.tables.TABLE_BUILDERS, "body-frame", counted)

    def table(problem):
        u, d = problem.sampler.samples(problem.start)
        return shared.model_table("body-frame", problem, u, d)

    shared.MODELS.clear()
    p1, config = problem_b()
    t1, a1, why = table(p1)
    assert why == "" and built == [p1]
    p2, _ = problem_b()
    t2, a2, _ = table(p2)
    assert t2 is t1 and built == [p1]  # (shared: not built again)
    assert _bits_equal(a2["c_edge"], a1["c_edge"]) and _bits_equal(a2["c_tie"], a1["c_tie"])
    finer = dataclasses.replace(p2, model=Unicycle(check_spacing_m=0.025))
    assert table(finer)[0] is not t1
    u, d = p2.sampler.samples(p2.start)
    assert shared.model_table("body-frame", p2, u[:4], d[:4])[0] is not t1
    timed = dataclasses.replace(p2, objective=TimeObjective(max_speed_mps=1.0))
    t3, a3, _ = table(timed)
    assert t3 is t1
    assert _bits_equal(a3["c_edge"][0], d)  # every edge lasts its duration
    assert _bits_equal(a1["c_edge"][0], np.abs(u[:, 0]) * d)  # |v| T
    shared.MODELS.clear()
    fresh = plan(problem_b()[0], config)  # builds the table
    again = plan(problem_b()[0], config)  # an equal model: the shared table
    assert fresh.expansions == again.expansions and _bits_equal(fresh.states, again.states)


def test_start_heuristic_check_is_the_planners_heuristic():
    """Validation evaluates the start's heuristic as the planners do: the objective's declared
    multiple of the ball goal's distance (so a bad declared scale is refused), else its scalar
    twin or batch heuristic (a NaN from a custom objective is refused)."""

    class BadScale(DistanceObjective):
        def goal_distance_scale(self, goal, position_dims):
            return float("nan")

    class NanHeuristic(DistanceObjective):
        goal_distance_scale = None

        def heuristics(self, states, goal):
            return np.full(np.atleast_2d(states).shape[0], np.nan)

    problem, config = problem_b()
    assert problem._start_heuristic(problem.start.tolist()) == pytest.approx(
        math.hypot(6.0, 6.0) - 0.5, rel=1e-12
    )
    for objective in (BadScale(), NanHeuristic()):
        bad = dataclasses.replace(problem, objective=objective)
        result = plan(bad, dataclasses.replace(config, backend="python"))
        assert result.status is PlannerStatus.INVALID_PARAMETERS, result.message
        assert "heuristic at the start is nan" in result.message


def test_goal_tables_are_shared_by_value_only():
    """Equal goals (new objects) share one kernel goal table; another radius or centre gets its
    own; box goals are packed on their finite dimensions; a goal the kernel cannot test is
    refused with the reason; re-planning to an equal goal plans as before."""
    from locopower.planning.backends.compiled import shared_tables as shared
    from locopower.planning.core.interfaces import GoalRegion

    shared.GOALS.clear()
    ball = GoalRegion(center=(3.0, 3.0, 0.0), radius=0.5)
    t1, why = shared.goal_table(ball, (0, 1))
    assert why == "" and t1.gmode == 0 and t1.goal_c.tolist() == [3.0, 3.0] and t1.goal_r == 0.5
    assert shared.goal_table(GoalRegion(center=(3.0, 3.0, 0.0), radius=0.5), (0, 1))[0] is t1
    assert shared.goal_table(GoalRegion(center=(3.0, 3.0, 0.0), radius=0.4), (0, 1))[0] is not t1
    assert shared.goal_table(GoalRegion(center=(3.0, 3.1, 0.0), radius=0.5), (0, 1))[0] is not t1
    box = GoalRegion(center=(0.0, 1.0), box_tolerance=(0.05, math.inf))
    tb, _ = shared.goal_table(box, (0,))
    assert tb.gmode == 1 and tb.bdims.tolist() == [0] and tb.bc.tolist() == [0.0]
    assert tb.bt.tolist() == [0.05]
    none, why = shared.goal_table(ball, (1, 2))
    assert none is None and "other than (x, y)" in why
    problem, config = problem_b()
    r1 = plan(problem, config)
    r2 = plan(problem_b()[0], config)  # an equal goal: the shared table
    assert r1.expansions == r2.expansions and _bits_equal(r1.states, r2.states)
