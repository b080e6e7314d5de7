"""ModelMemo: once per model value and argument set, identity first, never stale."""

from __future__ import annotations

from dataclasses import dataclass

from locopower.planning.core.memo import ModelMemo
from locopower.planning.energy.bound import xrl_energy_per_metre_bound
from locopower.xrl.model import published_model


@dataclass(frozen=True)
class _Model:
    a: float


def _counting():
    calls = []

    def compute(model, k):
        calls.append((model.a, k))
        return model.a * k

    return calls, compute


def test_computed_once_per_value_and_argument():
    calls, compute = _counting()
    memo = ModelMemo(compute, lambda m: m.a)
    m1, m2 = _Model(2.0), _Model(2.0)  # equal values, distinct objects
    assert memo(m1, 3) == 6.0
    assert memo(m1, 3) == 6.0  # identity hit
    assert memo(m2, 3) == 6.0  # value hit
    assert memo(m1, 4) == 8.0  # another argument
    assert memo(_Model(5.0), 3) == 15.0
    assert calls == [(2.0, 3), (2.0, 4), (5.0, 3)]


def test_a_recycled_id_never_returns_a_stale_value():
    calls, compute = _counting()
    memo = ModelMemo(compute, lambda m: m.a)
    values = {memo(_Model(float(a)), 1) for a in range(200)}  # freed objects, ids reused
    assert values == {float(a) for a in range(200)}
    assert len(calls) == 200


def test_bounded_and_clearable():
    calls, compute = _counting()
    memo = ModelMemo(compute, lambda m: m.a, max_entries=4)
    keep = [_Model(float(a)) for a in range(10)]
    for m in keep:
        memo(m, 1)
    assert len(memo._by_value) <= 4 and len(memo._by_id) <= 4
    memo.clear()
    memo(keep[0], 1)
    assert len(calls) == 11


def test_the_xrl_bound_is_shared_by_equal_models():
    robot = published_model()
    twin = published_model()
    assert twin is not robot
    assert xrl_energy_per_metre_bound(twin) is xrl_energy_per_metre_bound(robot)
