"""Result table and plot; the receding-horizon loop."""

from __future__ import annotations

import math

import numpy as np

from locopower.planning import (
    RecedingHorizonController,
    plan,
    receding_horizon,
)
from locopower.planning.scenarios.reference import problem_b


def test_dataframe_and_plot(lattice):
    blocked = np.zeros((6, 6), dtype=bool)
    blocked[2, 1:5] = True
    problem, config = lattice(blocked, (0, 2), (5, 2))
    result = plan(problem, config)
    df = result.to_dataframe()
    assert len(df) == result.n_edges + 1
    assert list(df.columns[:4]) == ["step", "time_s", "x_m", "y_m"]
    assert df["time_s"].iloc[-1] == result.times_s[-1] == result.n_edges * 1.0
    assert df["cost_to_here"].iloc[-1] == result.cost
    assert np.isnan(df["vx_mps"].iloc[-1])
    ax = result.plot(world=problem.world)
    assert len(ax.lines) >= 3
    s = result.summary()
    assert s["status"] == "found" and s["objective"] == "distance" and s["tie_break"] == "time"


def test_failed_result_has_empty_table():
    problem, config = problem_b()
    result = plan(problem.with_start([0.0, 0.0, 0.0]), config)
    assert len(result.to_dataframe()) == 0
    assert result.plot() is not None


def test_receding_horizon_reaches_goal_at_optimal_cost(lattice, dijkstra):
    blocked = np.zeros((8, 8), dtype=bool)
    blocked[3, 0:6] = True
    problem, config = lattice(blocked, (0, 0), (7, 0))
    calls = []

    def plant(state, control, duration):
        calls.append(1)
        return state + control * duration

    run = receding_horizon(problem, config, plant=plant, max_steps=50)
    assert run.goal_reached and run.message == "goal reached"
    travelled = np.hypot(*np.diff(run.states, axis=0).T).sum()
    assert math.isclose(travelled, dijkstra(blocked, (0, 0), (7, 0)))
    assert len(calls) == len(run.controls) == len(run.plans)
    assert len(run.to_dataframe()) == len(run.states)
    assert run.plot(world=problem.world) is not None


def test_controller_step_returns_first_control(lattice):
    problem, config = lattice(np.zeros((5, 5), dtype=bool), (0, 0), (4, 4))
    u, duration, p = RecedingHorizonController(problem, config).step(problem.start)
    assert np.allclose(u, p.controls[0]) and duration == 1.0
    assert np.allclose(u, (1.0, 1.0))
