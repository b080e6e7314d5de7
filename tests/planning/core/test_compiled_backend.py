"""The compiled (numba) SBMPO backend against the Python search, which serves as the oracle.

Both implement the same search, so on every problem they must agree on the status and the cost
(the kernel rotates edge offsets with scalar arithmetic where Python uses a matrix product:
states may differ in the last bits, and a grid key exactly on a cell boundary could flip, so the
path is compared through its cost and re-checked independently, not bit for bit). Each returned
path is re-propagated control by control with the model's scalar API and re-checked against the
world, and problem A's costs are bounded below by its continuous shortest path.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from locopower.errors import ConfigError
from locopower.planning import GoalRegion, PlannerConfig, PlannerStatus, Problem, plan
from locopower.planning.core.double_integrator_time import DoubleIntegratorTimeObjective
from locopower.planning.core.objectives import DistanceObjective, TimeObjective
from locopower.planning.core.samplers import GridSampler, StateDependentSampler
from locopower.planning.core.world import FreeSpace, PlanarWorld, Polygon
from locopower.planning.models import AckermannCar, DoubleIntegrator, Unicycle
from locopower.planning.scenarios.reference import (
    PROBLEM_A_LOWER_BOUND_M,
    PROBLEM_A_RESOLUTIONS_M,
    problem_a,
    problem_b,
    problem_c,
    problem_d,
)


def _both(problem, config):
    py = plan(problem, dataclasses.replace(config, backend="python"))
    cp = plan(problem, dataclasses.replace(config, backend="compiled"))
    assert py.backend == "python" and cp.backend == "compiled"
    return py, cp


def _check_executable(problem, result):
    """Re-propagate the path's controls from the start; every dense state must be valid and
    free, and the edge costs recomputed from the re-propagated edges must sum to the cost."""
    model, obj = problem.model, problem.objective
    pos = list(model.position_dims)
    s = np.asarray(problem.start, dtype=float)
    assert np.array_equal(result.states[0], s)
    total = 0.0
    for i in range(result.n_edges):
        u, d = result.controls[i], float(result.durations_s[i])
        edge = model.propagate(s, u, d)
        assert np.allclose(edge[-1], result.states[i + 1], rtol=0, atol=1e-9)
        assert model.states_valid(edge).all()
        if len(pos) == 2:
            assert problem.world.positions_free(edge[:, pos]).all()
        total += obj.edge_cost(edge, u, d)
        s = result.states[i + 1]
    assert math.isclose(float(np.sum(result.edge_costs)), result.cost, rel_tol=1e-12)
    assert math.isclose(total, result.cost, rel_tol=1e-9)
    if result.found:
        assert problem.goal.contains(result.states[-1:], tuple(pos))[0]


def _agree(problem, config):
    py, cp = _both(problem, config)
    assert cp.status is py.status, (py.message, cp.message)
    assert math.isclose(cp.cost, py.cost, rel_tol=1e-9), (py.cost, cp.cost)
    assert cp.goal_reached == py.goal_reached
    assert math.isclose(cp.goal_distance, py.goal_distance, rel_tol=1e-9, abs_tol=1e-12)
    # Expansion counts may move by a handful where a key flips on a cell boundary.
    assert abs(cp.expansions - py.expansions) <= max(3, py.expansions // 1000)
    for r in (py, cp):
        _check_executable(problem, r)
    return py, cp


@pytest.mark.parametrize("resolution", PROBLEM_A_RESOLUTIONS_M)
def test_problem_a_both_backends_agree(resolution):
    problem, config = problem_a(resolution)
    py, cp = _agree(problem, config)
    assert cp.found and cp.cost >= PROBLEM_A_LOWER_BOUND_M
    assert cp.tie_break_cost == pytest.approx(py.tie_break_cost, rel=1e-9)


def test_problem_b_both_backends_agree():
    problem, config = problem_b()
    py, cp = _agree(problem, config)
    assert cp.expansions == py.expansions and cp.vertices == py.vertices
    assert np.array_equal(cp.controls, py.controls)


@pytest.mark.parametrize("weight", [1.0, 1.5])
def test_weighted_and_limited_searches_agree(weight):
    problem, config = problem_a(0.25)
    _agree(problem, dataclasses.replace(config, heuristic_weight=weight))
    # Partial results: the path to the generated vertex closest to the goal.
    _agree(problem, dataclasses.replace(config, max_expansions=500))
    _, cp = _agree(problem, dataclasses.replace(config, max_generations=8))
    assert cp.status is PlannerStatus.GENERATION_LIMIT and cp.generations == 8


def _random_problem(seed):
    rng = np.random.default_rng(seed)
    n_c = int(rng.integers(0, 7))
    circles = tuple(
        (float(rng.uniform(-4, 4)), float(rng.uniform(-4, 4)), float(rng.uniform(0.2, 1.0)))
        for _ in range(n_c)
    )
    body = float(rng.uniform(0.0, 0.2))
    bounds = (-6.0, 6.0, -6.0, 6.0) if rng.random() < 0.7 else None
    polygons = ()
    if rng.random() < 0.4:
        c = rng.uniform(-4, 4, 2)
        k = int(rng.integers(4, 8))  # star-shaped about c (angular gaps < pi): simple
        ang = (np.arange(k) + rng.uniform(0.0, 0.5, k)) * (2 * math.pi / k)
        rad = rng.uniform(0.3, 1.2, k)
        xy = np.stack([c[0] + rad * np.cos(ang), c[1] + rad * np.sin(ang)], axis=1)
        polygons = (Polygon(tuple(map(tuple, xy))),)
    world = PlanarWorld(bounds_m=bounds, circles=circles, polygons=polygons, body_radius_m=body)
    if n_c == 0 and bounds is None and not polygons:
        world = FreeSpace()
    model = Unicycle(check_spacing_m=float(rng.uniform(0.03, 0.2)))
    speeds = np.unique(np.round(rng.uniform(0.3, 1.2, size=int(rng.integers(1, 4))), 3))
    rates = np.linspace(-1.0, 1.0, int(rng.integers(2, 6)) * 2 + 1) * rng.uniform(0.2, 1.5)
    sampler = GridSampler([speeds, rates], durations_s=float(rng.uniform(0.3, 1.0)))
    for _ in range(100):
        start = np.array([*rng.uniform(-5, 5, 2), rng.uniform(-math.pi, math.pi)])
        goal = rng.uniform(-5, 5, 2)
        if world.positions_free(start[None, :2])[0] and np.hypot(*(goal - start[:2])) > 2:
            break
    if rng.random() < 0.5:
        objective = DistanceObjective((0, 1), length_fn=model.edge_lengths_m, tie_break="time")
    else:
        objective = TimeObjective(max_speed_mps=float(speeds.max()), tie_break="none")
    problem = Problem(
        model=model,
        start=start,
        goal=GoalRegion(center=(*goal, 0.0), radius=float(rng.uniform(0.2, 0.6))),
        world=world,
        objective=objective,
        sampler=sampler,
    )
    r = float(rng.uniform(0.1, 0.4))
    config = PlannerConfig(
        grid_resolution=(r, r, float(rng.uniform(0.05, 0.3)) if rng.random() < 0.8 else 0.0),
        max_expansions=int(rng.integers(200, 3000)),
        max_generations=int(rng.integers(5, 60)),
        heuristic_weight=float(rng.choice([1.0, 1.0, 1.3])),
    )
    return problem, config


@pytest.mark.parametrize("seed", range(24))
def test_random_unicycle_problems_agree(seed):
    problem, config = _random_problem(seed)
    if problem.validate()[0] is not None:
        pytest.skip("random draw gave an invalid start or goal")
    _agree(problem, config)


def test_auto_falls_back_and_says_why():
    pa, ca = problem_a(0.3)
    base = pa.sampler
    problem = dataclasses.replace(pa, sampler=StateDependentSampler(base.samples))
    auto = plan(problem, ca)
    assert auto.backend == "python" and "StateDependentSampler" in auto.backend_note
    forced = plan(problem, dataclasses.replace(ca, backend="compiled"))
    assert forced.status is PlannerStatus.INVALID_PARAMETERS
    assert "StateDependentSampler" in forced.message and "backend" in forced.message
    assert auto.found and math.isclose(auto.cost, plan(pa, ca).cost, rel_tol=1e-12)
    # A length that depends on the edge's states (the polyline) also falls back.
    # (without A's cost quantum: polyline lengths are not multiples of 0.125 m)
    pa, ca = problem_a(0.3)
    ca = dataclasses.replace(ca, cost_quantum=0.0)
    result = plan(dataclasses.replace(pa, objective=DistanceObjective((0, 1))), ca)
    assert result.backend == "python" and "length_fn" in result.backend_note
    assert plan(pa, ca).backend == "compiled" and plan(pa, ca).backend_note == ""


def test_polygons_agree():
    pa, ca = problem_a(0.3)
    polys = (
        Polygon(((1.0, -4.0), (4.0, -3.0), (3.0, -1.0))),
        Polygon(((-3.0, 1.0), (-1.0, 1.0), (-1.0, 3.0), (-2.0, 2.0), (-3.0, 3.0))),  # concave
    )
    problem = dataclasses.replace(pa, world=dataclasses.replace(pa.world, polygons=polys))
    _, cp = _agree(problem, ca)
    assert cp.found and cp.cost >= PROBLEM_A_LOWER_BOUND_M


@pytest.mark.parametrize("cost", ["energy", "distance", "time"])
def test_xrl_field_e_agrees(cost):
    from locopower.planning.scenarios.loading import load_scenario
    from locopower.planning.scenarios.running import build_problem, planner_config

    scenario = load_scenario("E")
    problem, config = build_problem(scenario, cost), planner_config(scenario, cost)
    assert problem.world.polygons  # the field has a polygon obstacle
    py, cp = _agree(problem, config)
    assert cp.found and cp.expansions == py.expansions
    assert np.array_equal(cp.controls, py.controls)


def test_backend_is_validated():
    with pytest.raises(ConfigError, match="backend"):
        PlannerConfig(grid_resolution=(0.1, 0.1, 0.1), backend="fortran")


def test_free_space_and_time_objective_agree():
    pb, cb = problem_b()
    model = pb.model
    problem = dataclasses.replace(
        pb, world=FreeSpace(), objective=TimeObjective(max_speed_mps=1.0, tie_break="time")
    )
    py, cp = _agree(problem, cb)
    assert cp.found and cp.cost == pytest.approx(py.cost, rel=1e-12)
    assert isinstance(model, Unicycle)


def test_numba_and_scipy_are_not_imported_with_the_package():
    """Start-up of `locopower plan` (issue 16): numba only when the JIT kernel is used, scipy
    (~0.4 s) only where a computation needs it (the energy bound, the legwheel heuristic)."""
    import subprocess
    import sys

    code = (
        "import sys, locopower.planning, locopower.planning.backends.compiled.backend, "
        "locopower.planning.scenarios.reference, locopower.planning.scenarios.loading, "
        "locopower.planning.models; print('numba' in sys.modules, 'scipy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False False"


@pytest.mark.parametrize("quantum", [True, False])
@pytest.mark.parametrize("build", [problem_c, problem_d])
def test_problems_c_and_d_agree_exactly(build, quantum):
    """The kernel repeats the car's and the double integrator's arithmetic: same search."""
    problem, config = build()
    if not quantum:
        config = dataclasses.replace(config, cost_quantum=0.0)
    py, cp = _agree(problem, config)
    assert cp.found and cp.expansions == py.expansions and cp.vertices == py.vertices
    assert np.array_equal(cp.controls, py.controls)
    assert cp.tie_break_cost == py.tie_break_cost
    # Partial results and the generation limit on the same problems.
    _agree(problem, dataclasses.replace(config, max_expansions=40))
    _agree(problem, dataclasses.replace(config, max_generations=5))


def _random_car_problem(seed):
    rng = np.random.default_rng(seed)
    model = AckermannCar(
        wheelbase_m=float(rng.uniform(0.5, 2.0)),
        speed_limits_mps=(0.0, float(rng.uniform(2.0, 6.0))),
        max_lateral_accel_mps2=float(rng.choice([4.0, 10.0, math.inf])),
        check_spacing_m=float(rng.uniform(0.1, 0.4)),
    )
    # Controls on a lattice (commensurate steps: a finite speed/steering automaton)
    acc = np.unique(rng.integers(-3, 6, int(rng.integers(2, 4))) * 0.5)
    rates = np.arange(-2, 3)[: int(rng.integers(3, 6))] * float(rng.choice([0.2, 0.25, 0.3]))
    sampler = GridSampler([acc, rates], durations_s=float(rng.choice([0.4, 0.5, 0.8])))
    circles = tuple(
        (float(rng.uniform(-6, 6)), float(rng.uniform(-6, 6)), float(rng.uniform(0.5, 2.0)))
        for _ in range(int(rng.integers(0, 5)))
    )
    world = PlanarWorld(bounds_m=(-12.0, 12.0, -12.0, 12.0), circles=circles, body_radius_m=0.4)
    start = np.array([-8.0, -8.0, float(rng.uniform(-math.pi, math.pi)), 0.0, 0.0])
    goal = GoalRegion(center=(8.0, float(rng.uniform(-8, 8)), 0.0, 0.0, 0.0), radius=0.8)
    if rng.random() < 0.5:
        objective = TimeObjective(
            model.speed_limits_mps[1], tie_break="distance", speed_dim=3,
            max_accel_mps2=float(max(acc.max(), 0.1)), length_fn=model.edge_lengths_m,
        )  # fmt: skip
    else:
        objective = DistanceObjective((0, 1), length_fn=model.edge_lengths_m, tie_break="time")
    problem = Problem(model, start, goal, world, objective, sampler)
    config = PlannerConfig(
        grid_resolution=(0.25, 0.25, 0.05, 0.0, 0.0),
        max_expansions=int(rng.integers(300, 3000)),
        max_generations=int(rng.integers(10, 60)),
        heuristic_weight=float(rng.choice([1.0, 1.0, 1.3])),
    )
    return problem, config


@pytest.mark.parametrize("seed", range(8))
def test_random_car_problems_agree(seed):
    problem, config = _random_car_problem(seed)
    if problem.validate()[0] is not None:
        pytest.skip("random draw gave an invalid start or goal")
    py, cp = _agree(problem, config)
    assert cp.expansions == py.expansions


@pytest.mark.parametrize("seed", range(8))
def test_random_double_integrator_problems_agree(seed):
    rng = np.random.default_rng(100 + seed)
    a_max = float(rng.uniform(0.5, 2.0))
    model = DoubleIntegrator(
        check_spacing_m=float(rng.uniform(0.02, 0.2)),
        speed_limit_mps=float(rng.choice([math.inf, rng.uniform(1.0, 3.0)])),
    )
    t = float(rng.choice([0.2, 0.25, 0.5]))
    sampler = GridSampler([np.linspace(-a_max, a_max, int(rng.integers(2, 5)) * 2 + 1)], t)
    tol = (float(rng.uniform(0.03, 0.3)), float(rng.uniform(0.03, 0.3)))
    problem = Problem(
        model=model,
        start=np.array([float(rng.uniform(-8, -2)), float(rng.uniform(-0.5, 0.5))]),
        goal=GoalRegion(center=(float(rng.uniform(-1, 3)), 0.0), box_tolerance=tol),
        world=FreeSpace(),
        objective=DoubleIntegratorTimeObjective(max_accel_mps2=a_max),
        sampler=sampler,
    )
    config = PlannerConfig(
        grid_resolution=(float(rng.uniform(0.01, 0.05)), float(rng.uniform(0.02, 0.06))),
        max_expansions=int(rng.integers(500, 5000)),
        max_generations=int(rng.integers(20, 100)),
        cost_quantum=float(rng.choice([0.0, t])),
    )
    py, cp = _agree(problem, config)
    assert cp.expansions == py.expansions and np.array_equal(cp.controls, py.controls)


def test_car_automaton_too_large_falls_back(monkeypatch):
    from locopower.planning.backends.compiled import tables as kernel_inputs

    monkeypatch.setattr(kernel_inputs, "MAX_SHAPES", 3)
    problem, config = problem_c()  # a new car: no table cached on it
    result = plan(problem, config)
    assert result.backend == "python" and "speed/steering lattice" in result.backend_note
    assert result.found and result.cost == 7.0


@settings(max_examples=400, deadline=None)
@given(
    x0=st.floats(-20, 20),
    v0=st.floats(-5, 5),
    xc=st.floats(-3, 3),
    vc=st.floats(-1, 1),
    tx=st.floats(0.001, 1.0),
    tv=st.floats(0.001, 1.0),
    a=st.floats(0.1, 3.0),
)
def test_kernel_bang_bang_heuristic_is_bit_identical(x0, v0, xc, vc, tx, tv, a):
    from locopower.planning.backends.compiled.kernel_parts import box_min_time
    from locopower.planning.core.double_integrator_time import min_time_to_box_scalar

    py = min_time_to_box_scalar(x0, v0, (xc - tx, xc + tx), (vc - tv, vc + tv), a)
    nb = box_min_time(x0, v0, xc - tx, xc + tx, vc - tv, vc + tv, a)
    assert py == nb


@settings(max_examples=400, deadline=None)
@given(
    x=st.floats(-30, 30),
    y=st.floats(-30, 30),
    v=st.floats(-6, 6),
    vmax=st.floats(0.5, 6),
    a=st.floats(0.1, 4),
)
def test_kernel_speed_aware_heuristic_is_bit_identical(x, y, v, vmax, a):
    from locopower.planning.backends.compiled.kernel_parts import ball_gap, speed_aware_time

    goal = GoalRegion(center=(3.0, -2.0, 0.0, 0.0, 0.0), radius=0.5)
    obj = TimeObjective(vmax, speed_dim=3, max_accel_mps2=a)
    s = [x, y, 0.1, v, 0.0]
    gap = ball_gap(x, y, 3.0, -2.0, 0.5)
    assert speed_aware_time(gap, v, vmax, a) == obj.scalar_heuristic_fn(goal)(s)
    assert speed_aware_time(gap, v, vmax, a) == obj.heuristics(np.array([s]), goal)[0]


@pytest.mark.parametrize("seed", range(4))
def test_occupancy_image_worlds_agree(seed):
    """Random blobs in an image (with bounds, a circle and the body radius) for the unicycle
    (problem A's controls) and the car (problem C's)."""
    from locopower.planning.core.world import OccupancyGrid

    rng = np.random.default_rng(seed)
    occ = np.zeros((60, 80), dtype=bool)
    yy, xx = np.mgrid[0:60, 0:80]
    for _ in range(6):
        cy, cx, r = rng.uniform(10, 50), rng.uniform(15, 65), rng.uniform(3, 8)
        occ |= (yy - cy) ** 2 + (xx - cx) ** 2 <= r * r
    grid = OccupancyGrid(occ, metres_per_pixel=0.25, origin_m=(-10.0, -7.5))
    ran = []
    for build, body, start, goal in (
        (lambda: problem_a(0.3), 0.3, (-9.0, -6.5, 0.3), (9.0, 6.5, 0.0)),
        (problem_c, 0.5, (-8.5, -6.0, 0.5, 0.0, 0.0), (8.5, 6.0, 0.0, 0.0, 0.0)),
    ):
        base, config = build()
        world = PlanarWorld(
            bounds_m=(-10.0, 10.0, -7.5, 7.5),
            circles=((0.0, 0.0, float(rng.uniform(0.3, 1.0))),),
            occupancy=grid,
            body_radius_m=body,
        )
        goal_region = GoalRegion(center=goal, radius=0.6)
        problem = dataclasses.replace(base, world=world, start=np.array(start), goal=goal_region)
        if problem.validate()[0] is not None:
            continue
        config = dataclasses.replace(config, max_expansions=20_000)
        py, cp = _agree(problem, config)
        assert cp.expansions == py.expansions
        ran.append(cp.status)
    assert ran, "every random image covered a start or goal"


def test_receding_horizon_car_reuses_its_shape_table():
    """SBMPC on problem C: each re-plan starts at a new (speed, steering) pair of the same
    automaton, so the table built by the first plan serves them all; both backends drive
    the car along the same trajectory to the goal."""
    from locopower.planning.receding import receding_horizon

    problem, config = problem_c()
    runs = {}
    for backend in ("compiled", "python"):
        cfg = dataclasses.replace(config, backend=backend)
        runs[backend] = receding_horizon(problem, cfg, max_steps=30)
    cp, py = runs["compiled"], runs["python"]
    assert cp.goal_reached and py.goal_reached
    assert all(p.backend == "compiled" for p in cp.plans)
    np.testing.assert_array_equal(cp.controls, py.controls)
    np.testing.assert_allclose(cp.states, py.states, rtol=0, atol=1e-12)
    from locopower.planning.backends.compiled.car_shapes import shape_table
    from locopower.planning.backends.compiled.tables import MAX_SHAPES

    table = shape_table(problem.model, *problem.sampler.samples(problem.start), MAX_SHAPES)
    assert len(table.rows) == len(table.pairs) and not table.failed
    starts = {(float(s[3]), float(s[4])) for s in cp.states[:-1]}
    assert len(starts) > 3  # the re-plans really started from different speeds/steering


def test_warm_up_takes_the_compile_out_of_plan_time(monkeypatch):
    from locopower.planning.backends.compiled import backend as compiled

    monkeypatch.setattr(compiled, "_warm", False)  # as in a fresh process
    assert compiled.warm_up() and compiled._warm
    assert compiled.warm_up()  # idempotent

    def no_second_load(kernel):
        raise AssertionError("the kernel was loaded again inside a plan")

    monkeypatch.setattr(compiled, "_kernel_cached", no_second_load)
    problem, config = problem_d()
    assert plan(problem, config).backend == "compiled"


def test_first_plan_excludes_and_reports_the_kernel_load(monkeypatch):
    from locopower.planning.backends.compiled import backend as compiled

    monkeypatch.setattr(compiled, "_warm", False)  # as in a fresh process
    problem, config = problem_b()
    first = plan(problem, config)
    assert first.backend == "compiled" and "kernel was loaded in" in first.backend_note
    assert "not counted in plan_time_s" in first.backend_note
    again = plan(problem, config)
    assert again.backend_note == "" and again.cost == first.cost


def test_first_plan_excludes_the_backends_one_time_load(monkeypatch):
    """The compiled backend's one-time load in a process (its modules and the ahead-of-time
    kernel's check and import, :func:`preload`) happens before the plan's clock starts: a
    load made slow on purpose is in neither ``plan_time_s`` nor the later plans' notes, and
    the first result states it; a second preload does nothing."""
    import time as _time

    from locopower.planning.backends.compiled import aot
    from locopower.planning.backends.compiled import backend as compiled

    real = aot.load
    calls = []

    def slow_load(*a, **k):
        calls.append(1)
        _time.sleep(0.3)
        return real(*a, **k)

    monkeypatch.setattr(compiled, "_preloaded", False)  # as in a fresh process
    monkeypatch.setattr(compiled, "_preload_s", 0.0)
    monkeypatch.setattr(aot, "load", slow_load)
    monkeypatch.setenv("LOCOPOWER_KERNEL", "auto")
    monkeypatch.setenv("LOCOPOWER_KERNEL_BUILD", "0")  # (no background build here)
    problem, config = problem_b()
    t = _time.perf_counter()
    first = plan(problem, config)
    wall = _time.perf_counter() - t
    assert first.found and wall >= 0.3
    assert first.plan_time_s < wall - 0.25  # the load is outside the clock
    assert re.search(r"kernel was loaded in (0\.[3-9]\d*|[1-9][.\d]*) s", first.backend_note)
    monkeypatch.setattr(aot, "load", real)
    n = len(calls)
    compiled.preload()  # (idempotent)
    again = plan(problem_b()[0], config)
    assert len(calls) == n and "loaded in" not in again.backend_note


def test_car_distance_cost_uses_the_exact_length_for_cost_and_tie_break():
    from locopower.planning.scenarios.loading import load_scenario
    from locopower.planning.scenarios.running import build_problem, planner_config

    scenario = load_scenario("C")  # tie_break: distance
    problem = build_problem(scenario, "distance")
    obj = problem.objective
    u, d = problem.sampler.samples(problem.start)
    edges = problem.model.propagate_batch(np.array([0.0, 0.0, 0.3, 2.5, 0.2615]), u, d)
    np.testing.assert_array_equal(obj.tie_break_costs(edges, u, d), obj.edge_costs(edges, u, d))
    config = dataclasses.replace(planner_config(scenario, "distance"), max_expansions=3000)
    _, cp = _agree(problem, config)
    assert "not compiled" not in cp.backend_note
