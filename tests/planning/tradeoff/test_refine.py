"""Refinement: closed-form optima on straight problems; never worse; valid when re-checked."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from locopower.planning import GoalRegion, PlannerConfig, Problem, plan
from locopower.planning.core.objectives import DistanceObjective
from locopower.planning.core.samplers import GridSampler
from locopower.planning.core.world import PlanarWorld
from locopower.planning.energy.minimum import min_energy_per_metre
from locopower.planning.models.unicycle import Unicycle
from locopower.planning.scenarios.loading import scenario_from_dict
from locopower.planning.scenarios.running import build_problem, plan_scenario
from locopower.planning.tradeoff.refine import control_box, refine_plan

XRL_FREE = {
    "name": "straight",
    "description": "obstacle-free straight XRL problem",
    "world": {"bounds": [-2, 12, -4, 4], "body_radius_m": 0.3},
    "robot": {"model": "xrl", "straight": "gentlest-arc", "check_spacing_m": 0.15},
    "start": [0.0, 0.0, 0.0],
    "goal": {"center": [6.3, 0.0], "radius": 0.5},
    "cost": "energy",
    "samples": {
        "frequencies_hz": [0.5, 0.8, 1.1],
        "turn_gains": [],  # straight motion only: the optimum is straight, in closed form
        "straight": True,
        "step_length_m": 1.0,
    },
    "planner": {"resolution": [0.5, 0.5, "pi/16"], "max_expansions": 20000},
}


def _check_valid(problem, refined):
    """Re-propagate control by control; every dense state valid; the end in the goal."""
    state = problem.start.copy()
    low, high = control_box(problem.model, problem.sampler.samples(problem.start)[0])
    for u, d in zip(refined.controls, refined.durations_s, strict=True):
        assert np.all(u >= low - 1e-12) and np.all(u <= high + 1e-12)
        assert d > 0
        e = problem.model.propagate(state, u, d)
        assert problem.states_valid(e).all()
        state = e[-1]
    np.testing.assert_allclose(state, refined.states[-1], atol=1e-9)
    dims = tuple(problem.model.position_dims)
    assert problem.goal.distance(state[None], dims)[0] <= 0.0


def test_unicycle_straight_distance_reaches_the_closed_form():
    # Start 10.3 m from the goal centre, radius 0.5: the shortest path is 9.8 m straight.
    problem = Problem(
        model=Unicycle(check_spacing_m=0.1),
        start=np.zeros(3),
        goal=GoalRegion(center=(10.3, 0.0, 0.0), radius=0.5, angle_dims=(2,)),
        world=PlanarWorld(bounds_m=(-2.0, 14.0, -3.0, 3.0)),
        objective=DistanceObjective((0, 1)),
        sampler=GridSampler([[0.5, 1.0], [0.0]], durations_s=1.0),
    )
    lattice = plan(problem, PlannerConfig(grid_resolution=(0.25, 0.25, np.pi / 16)))
    assert lattice.found and lattice.cost > 9.8 * 1.005  # the lattice is off by > 0.5 %
    r = refine_plan(problem, lattice, time_budget_s=10.0, cost_name="distance")
    assert r.cost <= lattice.cost
    assert r.cost == pytest.approx(9.8, rel=5e-3)
    _check_valid(problem, r.plan)


def test_xrl_straight_energy_reaches_the_closed_form():
    scen = scenario_from_dict(copy.deepcopy(XRL_FREE))
    jpm = min_energy_per_metre(scen.robot)
    lattice = plan_scenario(scen).result
    problem = build_problem(scen)
    r = refine_plan(problem, lattice, time_budget_s=10.0, cost_name="energy")
    # Straight at the cheapest straight gait, to the goal's rim.
    optimum = (6.3 - 0.5) * jpm.straight_min_j_per_m
    assert r.cost <= lattice.cost
    assert lattice.cost > optimum * 1.005
    assert r.cost == pytest.approx(optimum, rel=5e-3)
    _check_valid(problem, r.plan)


@pytest.mark.parametrize("cost", ["energy", "time", "distance"])
def test_refined_never_worse_and_valid_with_obstacles(cost):
    d = copy.deepcopy(XRL_FREE)
    d["world"]["circles"] = [[3.0, 0.1, 1.0]]
    d["samples"]["turn_gains"] = [0.04, 0.2, 0.6]
    d["robot"]["straight"] = "limit"
    scen = scenario_from_dict(d)
    lattice = plan_scenario(scen, cost).result
    problem = build_problem(scen, cost)
    r = refine_plan(problem, lattice, time_budget_s=2.0, cost_name=cost)
    assert r.cost <= lattice.cost + 1e-12
    # The reported cost is the objective re-evaluated on the re-propagated plan.
    state = problem.start.copy()
    total = 0.0
    for u, dur in zip(r.plan.controls, r.plan.durations_s, strict=True):
        e = problem.model.propagate(state, u, dur)
        total += problem.objective.edge_cost(e, u, dur)
        state = e[-1]
    assert total == pytest.approx(r.cost, rel=1e-9)
    _check_valid(problem, r.plan)


def test_batched_xrl_rollouts_equal_the_models_arcs():
    """The batched closed form used for SLSQP's values and gradients reproduces
    XrlSystemModel.propagate (end states of every segment, chained) and the objective's cost."""
    from locopower.planning.tradeoff.batched import xrl_batch

    scen = scenario_from_dict(copy.deepcopy(XRL_FREE))
    problem = build_problem(scen, "energy")
    rng = np.random.default_rng(3)
    B, n = 4, 6
    U = np.stack([rng.uniform(0.5, 1.1, (B, n)), rng.uniform(0.0, 0.6, (B, n)),
                  rng.choice([-1.0, 0.0, 1.0], (B, n))], axis=-1)  # fmt: skip
    U[..., 1] = np.where(U[..., 2] == 0, 0.0, U[..., 1])
    D = rng.uniform(2.0, 9.0, (B, n))
    X, Y, cost = xrl_batch(problem, U, D)
    for b in range(B):
        state = problem.start.copy()
        total = 0.0
        for i in range(n):
            e = problem.model.propagate(state, U[b, i], D[b, i])
            total += problem.objective.edge_cost(e, U[b, i], D[b, i])
            assert X[b, i, 0] == pytest.approx(state[0], abs=1e-9)
            assert (X[b, i, -1], Y[b, i, -1]) == pytest.approx((e[-1, 0], e[-1, 1]), abs=1e-9)
            # nodes no farther apart than the model's check spacing
            step = np.hypot(np.diff(X[b, i]), np.diff(Y[b, i]))
            assert step.max() <= problem.model.sample_spacing_m + 1e-9
            state = e[-1]
        assert cost[b] == pytest.approx(total, rel=1e-12)


def test_refined_xrl_plan_around_an_obstacle_is_valid_and_cheaper():
    cfg = copy.deepcopy(XRL_FREE)
    cfg["world"]["circles"] = [[3.0, 0.2, 0.6]]
    cfg["samples"]["turn_gains"] = [0.04, 0.2, 0.6]
    scen = scenario_from_dict(cfg)
    problem = build_problem(scen, "energy")
    out = plan_scenario(scen)
    r = refine_plan(problem, out.result, time_budget_s=2.0, cost_name="energy")
    assert r.cost <= r.lattice_cost
    if r.improved:
        _check_valid(problem, r.plan)
        for e in r.plan.edges:
            assert scen.world.positions_free(e[:, :2]).all()
