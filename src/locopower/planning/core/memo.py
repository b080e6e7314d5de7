"""Memoisation for models and objectives: per control set on the planner's hot path, and per
model value for what a robot model fixes once (its least energy per metre).

Samplers hand out the same ``controls`` and ``durations_s`` array objects on every expansion, so
anything that depends only on them (body-frame arc offsets, reach bounds, sub-step grids) is
computed once per array pair. Entries are keyed on the arrays' identity and keep a reference to
them, so a freed array's recycled ``id`` can never return a stale value.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Any, TypeVar

import numpy as np

T = TypeVar("T")


def _writeable(x: Any) -> bool:
    return isinstance(x, np.ndarray) and x.flags.writeable


def memo_per_arrays(
    owner: Any,
    slot: str,
    controls: Any,
    durations_s: Any,
    compute: Callable[..., T],
    *args: Any,
    extra: tuple[Hashable, ...] = (),
    read_only: bool = False,
    max_entries: int = 256,
) -> T:
    """``compute(*args)``, cached on ``owner`` under ``slot`` per (controls, durations_s, *extra).

    Parameters
    ----------
    owner
        Object holding the cache (in its ``__dict__``, so frozen dataclasses work too).
    slot
        Attribute name of this cache.
    controls, durations_s
        The array pair the value depends on (by identity).
    compute, args
        Function and positional arguments computing the value on a miss (no closure is built
        per call: this runs on every expansion).
    extra
        Further hashable key parts (e.g. an initial speed).
    read_only
        Cache only when neither array is writeable (values derived from arrays a caller might
        mutate in place are then recomputed each call).
    max_entries
        The cache is cleared when it grows past this many entries.
    """
    cache = owner.__dict__.setdefault(slot, {})
    key = (id(controls), id(durations_s), *extra)
    hit = cache.get(key)
    if hit is not None and hit[0] is controls and hit[1] is durations_s:
        return hit[2]
    value = compute(*args)
    if not (read_only and (_writeable(controls) or _writeable(durations_s))):
        if len(cache) > max_entries:
            cache.clear()
        cache[key] = (controls, durations_s, value)
    return value


class ModelMemo:
    """``compute(model, *args)`` computed once per model *value* and argument set.

    A model's value key (``value_key(model)``, e.g. the reprs of its parameter dictionaries)
    may cost tens of microseconds, so a second cache by the model object's identity answers
    first; its entries keep a reference to the model, so a freed object's recycled ``id`` can
    never return a stale value (the models are frozen). Each cache is cleared when it grows past
    ``max_entries``.
    """

    def __init__(self, compute: Callable[..., T], value_key: Callable[[Any], Hashable],
                 max_entries: int = 64) -> None:  # fmt: skip
        self._compute, self._value_key, self._max = compute, value_key, int(max_entries)
        self._by_value: dict[Hashable, Any] = {}
        self._by_id: dict[Hashable, tuple[Any, Any]] = {}

    def __call__(self, model: Any, *args: Hashable) -> Any:
        same = self._by_id.get((id(model), *args))
        if same is not None and same[0] is model:
            return same[1]
        key = (self._value_key(model), *args)
        hit = self._by_value.get(key)
        if hit is None:
            if len(self._by_value) >= self._max:
                self._by_value.clear()
            hit = self._by_value[key] = self._compute(model, *args)
        if len(self._by_id) >= self._max:
            self._by_id.clear()
        self._by_id[(id(model), *args)] = (model, hit)
        return hit

    def clear(self) -> None:
        """Forget every value (tests, or after a model class changed its meaning)."""
        self._by_value.clear()
        self._by_id.clear()
