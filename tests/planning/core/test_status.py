"""Every planner status, with the partial results that come with it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from locopower.errors import ConfigError
from locopower.planning import GoalRegion, PlannerConfig, PlannerStatus, plan
from locopower.planning.core.samplers import StateDependentSampler
from locopower.planning.scenarios.reference import problem_a, problem_b


def test_found_with_enough_expansions():
    problem, config = problem_b()
    result = plan(problem, dataclasses.replace(config, max_expansions=50_000))
    assert result.status is PlannerStatus.FOUND and result.goal_reached and result.found
    assert result.goal_distance == 0.0


def test_iteration_limit_returns_partial_path_towards_goal():
    problem, config = problem_a(0.25)
    result = plan(problem, dataclasses.replace(config, max_expansions=200))
    assert result.status is PlannerStatus.ITERATION_LIMIT
    assert result.expansions == 200
    assert result.n_edges >= 1
    assert result.states.shape == (result.n_edges + 1, 3)
    d_start = np.hypot(*(problem.start[:2] - 5.0)) - 0.5
    assert 0 < result.goal_distance < d_start
    assert "max_expansions" in result.message


def test_generation_limit(lattice):
    problem, config = lattice(np.zeros((20, 20), dtype=bool), (0, 0), (19, 19))
    result = plan(problem, dataclasses.replace(config, max_generations=3))
    assert result.status is PlannerStatus.GENERATION_LIMIT
    assert result.generations == 3 and result.n_edges == 3
    assert np.allclose(result.states[-1], (3.5, 3.5))  # closest reachable cell to the goal


def test_time_limit():
    # A 4x finer grid than A's makes a search of ~1.3 million expansions (tens of seconds on
    # this 2-core machine); 0.25 s stops it on any machine, yet is long enough for the first
    # expansions even under heavy load (a 20 ms limit flaked when the search had not started).
    problem, config = problem_a(0.10)
    fine = dataclasses.replace(
        config,
        grid_resolution=tuple(g / 4 for g in config.grid_resolution),
        max_expansions=50_000_000,
        max_generations=10_000_000,
        max_time_s=0.25,
    )
    result = plan(problem, fine)
    assert result.status is PlannerStatus.TIME_LIMIT
    assert result.n_edges >= 1 and not result.goal_reached


def test_no_path_when_goal_is_walled_in(lattice):
    blocked = np.zeros((7, 7), dtype=bool)
    blocked[3:6, 3:6] = True
    blocked[4, 4] = False  # goal cell enclosed by a ring of blocked cells
    problem, config = lattice(blocked, (0, 0), (4, 4))
    result = plan(problem, config)
    assert result.status is PlannerStatus.NO_PATH
    assert result.n_edges >= 1 and not result.goal_reached
    # Partial path ends next to the ring, at the free cell closest to the goal.
    assert result.goal_distance == pytest.approx(2.0 - 0.1)  # e.g. cell (2, 4)


def test_invalid_start_in_obstacle_and_wrong_shape():
    problem, config = problem_a(0.25)
    r = plan(problem.with_start([0.0, 0.0, 0.0]), config)
    assert r.status is PlannerStatus.INVALID_START and r.n_edges == 0 and r.expansions == 0
    r = plan(problem.with_start([0.0, 0.0]), config)
    assert r.status is PlannerStatus.INVALID_START and "3 finite" in r.message


def test_invalid_goal_inside_obstacle_or_wrong_length():
    problem, config = problem_a(0.25)
    bad = dataclasses.replace(problem, goal=GoalRegion(center=(0.0, 0.0, 0.0), radius=0.5))
    assert plan(bad, config).status is PlannerStatus.INVALID_GOAL
    bad = dataclasses.replace(problem, goal=GoalRegion(center=(5.0, 5.0), radius=0.5))
    assert plan(bad, config).status is PlannerStatus.INVALID_GOAL


def test_invalid_parameters_are_returned_not_raised():
    problem, config = problem_a(0.25)
    r = plan(problem, dataclasses.replace(config, grid_resolution=(0.25, 0.25)))
    assert r.status is PlannerStatus.INVALID_PARAMETERS and "grid_resolution" in r.message
    r = plan(problem, dataclasses.replace(config, grid_resolution=(0.0, 0.0, 0.0)))
    assert r.status is PlannerStatus.INVALID_PARAMETERS
    wrong_width = StateDependentSampler(lambda s: (np.zeros((3, 1)), np.ones(3)))
    r = plan(dataclasses.replace(problem, sampler=wrong_width), config)
    assert r.status is PlannerStatus.INVALID_PARAMETERS and "sampler" in r.message

    # A state-dependent sampler going bad during the search is caught too.
    def sampler(state):
        u = np.array([[1.0, 0.0], [1.0, 0.3]])
        return u, (np.full(2, 0.5) if state[0] < -4.0 else np.array([0.5, -1.0]))

    r = plan(dataclasses.replace(problem, sampler=StateDependentSampler(sampler)), config)
    assert r.status is PlannerStatus.INVALID_PARAMETERS and r.n_edges >= 1

    # A model or sampler raising a LocopowerError mid-search gives a status, not an exception.
    def refusing(state):
        if state[0] > -4.0:
            raise ConfigError(f"control refused at x={state[0]:.2f}")
        return np.array([[1.0, 0.0]]), np.array([0.5])

    r = plan(dataclasses.replace(problem, sampler=StateDependentSampler(refusing)), config)
    assert r.status is PlannerStatus.INVALID_PARAMETERS and "control refused" in r.message


def test_bad_config_values_raise_config_error():
    with pytest.raises(ConfigError, match="max_expansions"):
        PlannerConfig(grid_resolution=(0.1,), max_expansions=0)
    with pytest.raises(ConfigError, match="grid_resolution"):
        PlannerConfig(grid_resolution=(-0.1, 0.1))
    with pytest.raises(ConfigError, match="max_time_s"):
        PlannerConfig(grid_resolution=(0.1,), max_time_s=0.0)


def test_start_inside_goal_is_found_with_empty_path():
    problem, config = problem_b()
    result = plan(problem.with_start([3.1, 3.0, 0.0]), config)
    assert result.status is PlannerStatus.FOUND and result.n_edges == 0
    assert result.cost == 0.0 and result.expansions == 0 and result.goal_reached
