"""What the compiled backend builds from an objective, shared between objectives of equal value.

Oracles: the keys of objectives that must differ (another dimension, tie-break, top speed,
model value, a subclass), a counted builder, and plans of a sequence of problems whose
objectives differ against the same plans with nothing shared."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from locopower.planning import plan
from locopower.planning.backends.compiled import backend as compiled
from locopower.planning.backends.compiled import shared_tables as shared
from locopower.planning.core.objectives import DistanceObjective, TimeObjective, fn_value
from locopower.planning.models import Unicycle
from locopower.planning.scenarios.reference import problem_b


def _distance(model, **kw):
    return DistanceObjective((0, 1), length_fn=model.edge_lengths_m, **kw)


def test_equal_objectives_of_equal_models_have_equal_keys():
    a, b = Unicycle(check_spacing_m=0.05), Unicycle(check_spacing_m=0.05)
    assert a is not b
    assert a.edge_lengths_m != b.edge_lengths_m  # (bound methods compare models by identity)
    assert fn_value(a.edge_lengths_m) == fn_value(b.edge_lengths_m)
    key = _distance(a).value_key()
    assert key == _distance(b).value_key() and hash(key) == hash(_distance(b).value_key())
    others = [
        _distance(Unicycle(check_spacing_m=0.025)),
        _distance(a, tie_break="none"),
        DistanceObjective((0, 1), length_fn=a.edge_lengths_m, tie_break="distance"),
        DistanceObjective((1, 0), length_fn=a.edge_lengths_m),
        DistanceObjective((0, 1)),  # (its own polyline length: a new function)
    ]
    for o in others:
        assert o.value_key() != key
    assert DistanceObjective((0, 1)).value_key() != DistanceObjective((0, 1)).value_key()

    class Scaled(DistanceObjective):
        pass

    assert Scaled((0, 1), length_fn=a.edge_lengths_m).value_key() is None
    t = TimeObjective(max_speed_mps=1.0, length_fn=a.edge_lengths_m)
    assert t.value_key() == TimeObjective(max_speed_mps=1.0, length_fn=b.edge_lengths_m).value_key()
    assert t.value_key() != TimeObjective(max_speed_mps=2.0, length_fn=a.edge_lengths_m).value_key()
    assert t.value_key() != TimeObjective(max_speed_mps=1.0, tie_break="none").value_key()
    assert t.value_key() != TimeObjective(max_speed_mps=1.0).value_key()  # (a polyline)


def test_by_objective_builds_once_per_value_and_never_shares_unknown_values():
    shared.OBJECTIVES.clear()
    built = []

    def build(tag):
        def f():
            built.append(tag)
            return [tag]

        return f

    m = Unicycle()
    first = shared.by_objective("x", _distance(m), ("other", 1), build("a"))
    assert shared.by_objective("x", _distance(Unicycle()), ("other", 1), build("b")) is first
    assert built == ["a"]
    shared.by_objective("x", _distance(m), ("other", 2), build("c"))  # another dependency
    shared.by_objective("y", _distance(m), ("other", 1), build("d"))  # another kind
    shared.by_objective("x", _distance(m, tie_break="none"), ("other", 1), build("e"))
    shared.by_objective("x", _distance(m), None, build("f"))  # dependencies unknown
    shared.by_objective("x", _distance(m), None, build("g"))
    shared.by_objective("x", DistanceObjective((0, 1)), ("other", 1), build("h"))
    assert built == ["a", "c", "d", "e", "f", "g", "h"]
    shared.OBJECTIVES.clear()


def test_fresh_problems_share_one_objective_table():
    shared.OBJECTIVES.clear()
    p1, config = problem_b()
    p2, _ = problem_b()
    i1, _ = compiled.fit(p1, config)
    i2, _ = compiled.fit(p2, config)
    assert i1.args[2] is i2.args[2]  # (the kernel's objective table)
    timed = dataclasses.replace(p2, objective=TimeObjective(max_speed_mps=1.0, tie_break="none"))
    i3, why = compiled.fit(timed, config)
    assert i3 is not None, why
    assert i3.args[2] is not i1.args[2]
    np.testing.assert_array_equal(i3.args[2].c_edge[0], timed.sampler.samples(p2.start)[1])
    shared.OBJECTIVES.clear()


@pytest.mark.parametrize("order", [1, -1])
def test_plans_of_differing_objectives_equal_plans_with_nothing_shared(order):
    """B under its distance objective, under two time objectives and two tie-breaks, planned
    in a row (each after the others) and each with every shared store emptied first."""
    base, config = problem_b()
    m = base.model
    objectives = [
        _distance(m, tie_break="time"),
        _distance(m, tie_break="none"),
        TimeObjective(max_speed_mps=1.0, length_fn=m.edge_lengths_m),
        TimeObjective(max_speed_mps=1.5, length_fn=m.edge_lengths_m),
        TimeObjective(max_speed_mps=1.0, tie_break="none"),
    ][::order]
    problems = [dataclasses.replace(base, objective=o) for o in objectives]
    in_a_row = [plan(dataclasses.replace(p), config) for p in problems]
    for p, r in zip(problems, in_a_row, strict=True):
        for store in (shared.OBJECTIVES, shared.MODELS, shared.GOALS, shared.WORLDS):
            store.clear()
        alone = plan(dataclasses.replace(p), config)
        assert r.kernel == alone.kernel and r.backend == "compiled"
        assert (r.cost, r.tie_break_cost, r.expansions) == (
            alone.cost,
            alone.tie_break_cost,
            alone.expansions,
        )  # (the same search: exact)
        np.testing.assert_array_equal(r.states, alone.states)
    outcomes = {(round(r.cost, 9), round(r.tie_break_cost, 9), r.expansions) for r in in_a_row}
    assert len(outcomes) == len(objectives)  # (the objectives do differ)
