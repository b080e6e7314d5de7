"""The cost quantum: the heuristic rounded up to the next multiple of the edge-cost step.

Oracles: a brute-force Dijkstra on a merge-free 4-connected lattice (unit costs, so the quantum
is 1 and the search must stay exact), the same reference problems solved without the quantum
(same optimum), the rounding rule's own algebra (admissible, consistent, within one step), and
both backends against each other.
"""

from __future__ import annotations

import dataclasses
import heapq
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from locopower.errors import ConfigError
from locopower.planning import GoalRegion, PlannerConfig, PlannerStatus, Problem, plan
from locopower.planning.core.objectives import DistanceObjective
from locopower.planning.core.samplers import ExplicitSampler
from locopower.planning.core.search_rules import quantized
from locopower.planning.core.world import PlanarWorld
from locopower.planning.scenarios.reference import problem_a, problem_b, problem_c, problem_d

ROOK_MOVES = np.array([(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)])


def _rook_problem(blocked, start, goal, parts):
    point_mover, blocked_cell_polygons = parts
    nx, ny = blocked.shape
    world = PlanarWorld(
        bounds_m=(0.0, float(nx), 0.0, float(ny)), polygons=blocked_cell_polygons(blocked)
    )
    return Problem(
        model=point_mover(),
        start=np.array(start, dtype=float) + 0.5,
        goal=GoalRegion(center=tuple(np.array(goal, dtype=float) + 0.5), radius=0.1),
        world=world,
        objective=DistanceObjective((0, 1)),
        sampler=ExplicitSampler(ROOK_MOVES, durations_s=1.0),
    )


def _rook_dijkstra(blocked, start, goal) -> float:
    nx, ny = blocked.shape
    dist = {start: 0}
    heap = [(0, start)]
    while heap:
        d, (i, j) = heapq.heappop(heap)
        if (i, j) == goal:
            return float(d)
        if d > dist[(i, j)]:
            continue
        for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            a, b = i + di, j + dj
            if 0 <= a < nx and 0 <= b < ny and not blocked[a, b] and d + 1 < dist.get((a, b), 1e9):
                dist[(a, b)] = d + 1
                heapq.heappush(heap, (d + 1, (a, b)))
    return math.inf


@pytest.mark.parametrize("seed", range(6))
def test_quantum_search_is_exact_on_a_merge_free_lattice(seed, lattice_parts):
    rng = np.random.default_rng(seed)
    blocked = rng.random((10, 9)) < 0.3
    start, goal = (0, 0), (9, 8)
    blocked[start] = blocked[goal] = False
    problem = _rook_problem(blocked, start, goal, lattice_parts)
    plain = PlannerConfig(grid_resolution=(1.0, 1.0), max_expansions=100_000)
    quant = dataclasses.replace(plain, cost_quantum=1.0)
    expected = _rook_dijkstra(blocked, start, goal)
    a, b = plan(problem, plain), plan(problem, quant)
    if math.isinf(expected):
        assert a.status is b.status is PlannerStatus.NO_PATH
        return
    assert a.found and b.found
    assert b.cost == pytest.approx(expected, abs=1e-9) == a.cost
    assert b.expansions <= a.expansions


@pytest.mark.parametrize("build", [problem_a, problem_b, problem_c, problem_d])
def test_reference_problems_same_optimum_with_and_without_quantum(build):
    problem, config = build() if build is not problem_a else build(0.3)
    assert config.cost_quantum > 0
    with_q = plan(problem, config)
    without = plan(problem, dataclasses.replace(config, cost_quantum=0.0, max_expansions=200_000))
    assert with_q.found and without.found
    assert with_q.cost == pytest.approx(without.cost, rel=1e-12)
    assert with_q.expansions < without.expansions


@pytest.mark.parametrize("backend", ["python", "compiled"])
def test_cost_off_the_quantum_is_refused(backend):
    problem, config = problem_b()
    bad = dataclasses.replace(config, cost_quantum=0.3, backend=backend)
    result = plan(problem, bad)
    assert result.status is PlannerStatus.INVALID_PARAMETERS
    assert "edge cost 0.25 " in result.message and "cost_quantum=0.3" in result.message


@pytest.mark.parametrize("bad", [-0.1, math.inf, math.nan])
def test_config_rejects_bad_quantum(bad):
    with pytest.raises(ConfigError, match="cost_quantum"):
        PlannerConfig(grid_resolution=(0.1, 0.1, 0.1), cost_quantum=bad)


@settings(max_examples=300, deadline=None)
@given(
    q=st.sampled_from([0.1, 0.125, 0.25, 0.5, 1.0, 3.0]),
    h2=st.floats(0.0, 100.0),
    steps=st.integers(1, 20),
    slack=st.floats(0.0, 1.0),
)
def test_rounding_is_admissible_and_consistent(q, h2, steps, slack):
    c = steps * q  # an edge cost: a whole number of quanta
    h1 = max(0.0, c + h2 - slack * q)  # any h1 <= c + h2 (h consistent)
    r1, r2 = quantized(h1, q), quantized(h2, q)
    assert r1 >= h1 - 1e-9 * q and r1 < h1 + q * (1 + 1e-6)  # at most one step above h
    assert abs(r1 / q - round(r1 / q)) < 1e-6  # a whole number of steps
    assert r1 <= c + r2 + 1e-9 * (1 + c + r2)  # still consistent
    # A completion cost of m quanta >= h is never below the rounded h.
    m = math.ceil(h1 / q - 1e-12)
    assert quantized(h1, q) <= m * q + 1e-9 * (1 + m * q)
    assert math.isinf(quantized(math.inf, q))


def test_scenario_quanta_are_per_cost():
    from locopower.planning.scenarios.loading import load_scenario
    from locopower.planning.scenarios.running import planner_config

    b = load_scenario("B")
    assert planner_config(b).cost_quantum == 0.25  # B's own cost: distance
    assert planner_config(b, "time").cost_quantum == 0.5
    e = load_scenario("E")
    assert planner_config(e, "energy").cost_quantum == 0.0


def test_scenario_rejects_unknown_quantum_cost(tmp_path):
    from importlib import resources

    from locopower.planning.scenarios.loading import load_scenario

    text = (resources.files("locopower") / "planning" / "scenarios" / "B.yaml").read_text()
    f = tmp_path / "b.yaml"
    f.write_text(text.replace("{distance: 0.25, time: 0.5}", "{distanse: 0.25}"))
    with pytest.raises(ConfigError, match=r"distanse.*did you mean 'distance'"):
        load_scenario(f)
    f.write_text(text.replace("{distance: 0.25, time: 0.5}", "{distance: -1}"))
    with pytest.raises(ConfigError, match=r"cost_quantum\.distance"):
        load_scenario(f)
