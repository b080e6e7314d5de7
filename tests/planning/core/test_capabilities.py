"""Optional capabilities are declared by base classes and read directly by the planner."""

from __future__ import annotations

import numpy as np
import pytest

from locopower.errors import ConfigError
from locopower.planning import (
    GoalRegion,
    ObjectiveBase,
    Problem,
    SystemModelBase,
    WorldBase,
    plan,
)
from locopower.planning.core.objectives import DistanceObjective
from locopower.planning.core.samplers import ExplicitSampler
from locopower.planning.models.registry import get_robot, robot_names


class _DuckMover:
    """The required SystemModel members only, without the declaring base class."""

    state_names = ("x_m", "y_m")
    control_names = ("vx_mps", "vy_mps")
    position_dims = (0, 1)

    def propagate(self, state, control, duration_s):
        return np.asarray(state) + np.linspace(0, 1, 3)[:, None] * np.asarray(control) * duration_s

    def states_valid(self, states):
        return np.ones(len(states), dtype=bool)


def test_the_base_classes_declare_every_capability_as_not_provided():
    assert SystemModelBase.always_valid is False and SystemModelBase.angle_dims == ()
    for name in (
        "propagate_batch",
        "path_edges",
        "edge_states_valid",
        "reach_m",
        "edge_lengths_m",
        "control_limits",
    ):
        assert getattr(SystemModelBase, name) is None, name
    for name in ("local_check", "clearance_m", "bounds_m", "plot"):
        assert getattr(WorldBase, name) is None, name
    for name in ("edge_costs", "tie_break_costs", "heuristics", "goal_distance_scale"):
        assert getattr(ObjectiveBase, name) is None, name
    assert ObjectiveBase.scalar_heuristic_fn is None


def test_a_problem_refuses_an_undeclared_model_and_names_the_fix():
    with pytest.raises(ConfigError, match=r"_DuckMover does not derive from .*SystemModelBase"):
        Problem(
            _DuckMover(),
            np.zeros(2),
            GoalRegion((1.0, 1.0), radius=0.1),
            None,
            DistanceObjective((0, 1)),
            ExplicitSampler(np.array([[1.0, 1.0]]), durations_s=1.0),
        )


def test_every_registered_robot_declares_its_capabilities():
    for name in robot_names():
        assert issubclass(get_robot(name).model_class, SystemModelBase), name


def test_declared_shortcuts_are_used_and_change_no_result(lattice, lattice_parts):
    """A pure speed-up: the plan with the declared reach bound (the world's local check then
    runs) equals the plan of the plain model, vertex for vertex."""
    point_mover, _ = lattice_parts

    class Reaching(point_mover):
        """``PointMover`` declaring no state limits and a reach bound [m]."""

        always_valid = True

        def __init__(self) -> None:
            super().__init__()
            self.reach_calls = 0

        def reach_m(self, state, controls, durations_s):
            self.reach_calls += 1
            return float(np.max(np.hypot(controls[:, 0], controls[:, 1]) * durations_s))

    blocked = np.zeros((8, 8), dtype=bool)
    blocked[3, 1:7] = True
    plain, config = lattice(blocked, (0, 0), (7, 7))
    model = Reaching()
    fast = Problem(model, plain.start, plain.goal, plain.world, plain.objective, plain.sampler)
    a, b = plan(plain, config), plan(fast, config)
    assert a.found and model.reach_calls > 0
    assert (a.cost, a.expansions) == (b.cost, b.expansions)
    assert np.array_equal(a.states, b.states)
