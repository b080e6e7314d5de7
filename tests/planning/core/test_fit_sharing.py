"""The compiled backend's kernel inputs, shared between problems equal in value but for their
start (``backend._shared_fit_key``): a problem that differs in any other part gets its own, and
every plan equals the plan of the same problem with nothing shared."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from locopower.planning import plan
from locopower.planning.backends.compiled import backend as compiled
from locopower.planning.backends.compiled import shared_tables as shared
from locopower.planning.core.interfaces import GoalRegion
from locopower.planning.core.objectives import DistanceObjective
from locopower.planning.core.samplers import GridSampler
from locopower.planning.core.world import PlanarWorld
from locopower.planning.models import Unicycle
from locopower.planning.scenarios.reference import problem_b, problem_c

STORES = (shared.FITS, shared.OBJECTIVES, shared.MODELS, shared.GOALS, shared.WORLDS)


def _clear():
    for store in STORES:
        store.clear()


def _variants():
    """Problem B and problems that differ from it in one part each (new objects, equal
    values elsewhere)."""
    base, config = problem_b()
    m, fine = base.model, Unicycle(check_spacing_m=0.025)
    yield "moved start", dataclasses.replace(base, start=np.array([-3.0, -2.5, 0.3])), config
    yield "weighted", base, dataclasses.replace(config, heuristic_weight=1.5)
    objective = DistanceObjective((0, 1), length_fn=fine.edge_lengths_m)
    yield "finer checks", dataclasses.replace(base, model=fine, objective=objective), config
    yield (
        "other controls",
        dataclasses.replace(
            base, sampler=GridSampler([[0.5, 1.0], [-0.3927, 0.0, 0.3927]], durations_s=0.5)
        ),
        config,
    )
    yield (
        "other world",
        dataclasses.replace(
            base, world=PlanarWorld(circles=((0.0, 0.0, 0.8),), body_radius_m=0.125)
        ),
        config,
    )
    yield (
        "other goal",
        dataclasses.replace(base, goal=GoalRegion(center=(3.0, 2.0, 0.0), radius=0.5)),
        config,
    )
    yield (
        "other tie-break",
        dataclasses.replace(
            base, objective=DistanceObjective((0, 1), length_fn=m.edge_lengths_m, tie_break="none")
        ),
        config,
    )


def test_a_fresh_equal_problem_takes_the_shared_inputs_with_its_own_start():
    _clear()
    p1, config = problem_b()
    i1, _ = compiled.fit(p1, config)
    p2 = dataclasses.replace(problem_b()[0], start=np.array([-2.0, -3.0, 0.1]))
    i2, _ = compiled.fit(p2, config)
    assert all(a is b for a, b in zip(i1.args[1:], i2.args[1:], strict=True))
    np.testing.assert_array_equal(i2.args[0], p2.start)
    assert i2.args[0] is not p2.start and i1.args[0].tolist() == p1.start.tolist()
    car, car_config = problem_c()
    assert compiled._shared_fit_key(car, car_config) is None  # (its tables depend on the start)
    _clear()


@pytest.mark.parametrize("what", [name for name, _, _ in _variants()])
def test_a_problem_differing_in_one_part_plans_as_with_nothing_shared(what):
    base, config = problem_b()
    _, problem, cfg = next(v for v in _variants() if v[0] == what)
    _clear()
    alone = plan(problem, cfg)
    _clear()
    plan(base, config)  # (B's inputs now shared)
    inputs, why = compiled.fit(dataclasses.replace(problem), cfg)  # (a new object: no own cache)
    assert inputs is not None, why
    b_inputs = shared.FITS.get(compiled._shared_fit_key(base, config))
    if what == "moved start":
        assert inputs.args[1:] == b_inputs.args[1:]
    else:
        assert any(a is not b for a, b in zip(inputs.args[1:], b_inputs.args[1:], strict=True))
    after = plan(dataclasses.replace(problem), cfg)
    assert after.backend == "compiled"
    assert (after.status, after.cost, after.tie_break_cost, after.expansions) == (
        alone.status,
        alone.cost,
        alone.tie_break_cost,
        alone.expansions,
    )  # (the same search: exact)
    np.testing.assert_array_equal(after.states, alone.states)
    _clear()
