"""Kernel tables shared between equal values (no numba here).

A problem built afresh around an equal world, robot and control set, or goal, reuses the
tables of the first one: the parts are frozen dataclasses compared by value (their fields are
all the tables are built from; arrays by their bytes), and the kernel only reads its inputs.
Each store (:class:`ValueStore`) holds at most 64 entries and is emptied when full:

- :data:`WORLDS`: :func:`world_arrays` and :func:`world_table` of equal worlds (exact
  :class:`~locopower.planning.core.world.PlanarWorld` / ``FreeSpace`` instances; about 0.1 ms
  for problem B), used by the planner's and the label search's kernels;
- :data:`MODELS`: :func:`model_table` of equal models and control sets, for the edge
  generators whose table does not depend on the start (:data:`START_FREE`; about 0.06 ms for
  problem B), with each problem's own objective's costs;
- :data:`GOALS`: :func:`goal_table` of equal goals (re-planning to one goal from new starts);
- :data:`FITS`: all of them at once, for problems equal but for their start (re-planning
  from new starts);
- :data:`OBJECTIVES`: what is built from an objective that declares its value
  (``value_key``, :class:`~locopower.planning.core.interfaces.ObjectiveBase`): whether the
  kernel can tabulate it, its heuristic fields and its cost tables (:func:`by_objective`),
  for problems that :data:`FITS` does not share (another world, goal or config).

Read the shared tables, never write them. The arrays themselves are built by
:mod:`locopower.planning.backends.compiled.tables`.
"""

from __future__ import annotations

from typing import Any

from locopower.planning.backends.compiled import tables
from locopower.planning.core.problem import Problem

__all__ = [
    "FITS",
    "GOALS",
    "MODELS",
    "OBJECTIVES",
    "START_FREE",
    "WORLDS",
    "HashedKey",
    "ValueStore",
    "by_objective",
    "goal_table",
    "hashable",
    "hashed",
    "model_key",
    "model_table",
    "objective_key",
    "world_arrays",
    "world_key",
    "world_table",
]


class ValueStore:
    """A dict of at most ``size`` entries, emptied when full; a ``None`` key is never stored
    (the value is not shared) and never found."""

    def __init__(self, size: int = 64) -> None:
        self.size = size
        self._items: dict[Any, Any] = {}

    def get(self, key):
        """The entry of ``key``, or ``None``."""
        return None if key is None else self._items.get(key)

    def put(self, key, value) -> None:
        """Keep ``value`` under ``key`` (nothing for a ``None`` key)."""
        if key is None:
            return
        if len(self._items) >= self.size:
            self._items.clear()
        self._items[key] = value

    def clear(self) -> None:
        """Forget every entry."""
        self._items.clear()

    def __len__(self) -> int:
        return len(self._items)


def hashable(key):
    """``key``, or ``None`` when a part of it cannot be hashed (then it is not shared)."""
    try:
        hash(key)
    except TypeError:
        return None
    return key


class HashedKey:
    """A key whose hash is computed once (a tuple's is computed on every look-up: for a key
    holding dataclasses, a few microseconds each)."""

    __slots__ = ("_hash", "key")

    def __init__(self, key) -> None:
        self.key = key
        self._hash = hash(key)

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other) -> bool:
        return isinstance(other, HashedKey) and self._hash == other._hash and self.key == other.key


def hashed(key) -> HashedKey | None:
    """``HashedKey(key)``, or ``None`` when a part of ``key`` cannot be hashed."""
    try:
        return HashedKey(key)
    except TypeError:
        return None


#: World arrays and tables by world value: ``[arrays, WorldTable or None]``.
WORLDS = ValueStore()
#: Model tables by model and control values: ``(ModelTable, the edges its costs came from)``.
MODELS = ValueStore()
#: Goal tables by goal value and position dimensions.
GOALS = ValueStore()

#: The compiled backend's whole kernel inputs, between problems equal in value but for their
#: start (``backend._shared_fit_key``).
FITS = ValueStore()
#: What is built from objectives of equal value, by what it is and the value of what else it
#: depends on (:func:`by_objective`).
OBJECTIVES = ValueStore(256)

#: The edge generators (:data:`.tables.TABLE_BUILDERS`) whose model table does not depend on
#: the start state (the car's does: its automaton starts at the start's speed and steering).
START_FREE = frozenset({"body-frame", "arcs", "double-integrator"})


def objective_key(objective):
    """The objective's declared value (``value_key()``), or ``None`` (not shared)."""
    fn = getattr(objective, "value_key", None)
    return hashable(fn()) if fn is not None else None


def by_objective(what: str, objective, others, build):
    """``build()``, shared between objectives of equal value (:func:`objective_key`) with equal
    ``others`` (the values of everything else ``build`` reads); built every time for an
    objective that declares no value, or with ``others`` ``None`` (not known by value).
    ``what`` names the kind of thing built."""
    okey = None if others is None else objective_key(objective)
    key = None if okey is None else hashable((what, okey, others))
    hit = OBJECTIVES.get(key)
    if hit is not None:
        return hit
    value = build()
    OBJECTIVES.put(key, value)
    return value


def model_key(generator: str, problem: Problem, u, d):
    """The value a model table is built from (:func:`model_table`), or ``None``."""
    if generator not in START_FREE:
        return None
    return hashable((generator, type(problem.model), problem.model, u.dtype.str, u.shape,
                      u.tobytes(), d.dtype.str, d.shape, d.tobytes()))  # fmt: skip


def world_key(world, planar: bool):
    from locopower.planning.core.world import FreeSpace, PlanarWorld

    if type(world) not in (PlanarWorld, FreeSpace):
        return None  # (another class: its fields need not be all it is built from)
    return hashable((type(world), world, planar))


def world_arrays(world, planar: bool = True):
    """:func:`.tables.pack_world` of ``world``, shared between equal worlds (:data:`WORLDS`):
    ``(arrays, "")`` (a new dict of the shared arrays) or ``(None, why not)``."""
    key = world_key(world, planar)
    hit = WORLDS.get(key)
    if hit is not None:
        return dict(hit[0]), ""
    arrays, why = tables.pack_world(world, planar)
    if arrays is not None and key is not None:
        WORLDS.put(key, [arrays, None])
        arrays = dict(arrays)
    return arrays, why


def world_table(world, planar: bool = True):
    """The world's :class:`~.kernel_types.WorldTable` (:func:`world_arrays`), or ``(None,
    why not)``; used as is by the planner's and the label kernel."""
    from locopower.planning.backends.compiled import kernel_types as kt

    key = world_key(world, planar)
    hit = WORLDS.get(key)
    if hit is not None and hit[1] is not None:
        return hit[1], ""
    arrays, why = world_arrays(world, planar)
    if arrays is None:
        return None, why
    table = kt.make(kt.WorldTable, **arrays)
    entry = WORLDS.get(key)
    if entry is not None:
        entry[1] = table
    return table, ""


def model_table(generator: str, problem: Problem, u, d):
    """``(ModelTable, arrays, "")``: the kernel's model table for the edge generator
    ``generator`` and the controls ``u`` (b, m), ``d`` (b,) [s], with the objective's
    per-control costs ``arrays["c_edge"]``, ``arrays["c_tie"]`` (and the builder's other
    arrays, e.g. ``path_shapes``, when it ran); or ``(None, None, why not)``.

    Shared between equal models and control sets (:data:`MODELS`, keyed by the model's value
    and the arrays' bytes): the costs of a later problem's objective are taken on the edges
    the table's first problem was built from, which gives its costs exactly, since the
    kernel tabulates only costs that depend on the control alone (the objective's
    ``compiled_costs_why``)."""
    from locopower.planning.backends.compiled import kernel_types as kt

    key = model_key(generator, problem, u, d)
    hit = MODELS.get(key)
    if hit is not None:
        table, edges0 = hit
        obj = problem.objective
        return table, by_objective("costs", obj, key, lambda: tables.costs(obj, edges0, u, d)), ""
    arrays, why = tables.TABLE_BUILDERS[generator](problem, u, d)
    if arrays is None:
        return None, None, why
    table = kt.make(kt.ModelTable, **{k: arrays[k] for k in kt.FIELD_TYPES["ModelTable"]})
    if key is not None:
        MODELS.put(key, (table, arrays["edges0"]))
    return table, arrays, ""


def goal_table(goal, position_dims: tuple[int, ...]):
    """The kernel's goal test, ``(GoalTable, "")`` (:func:`.tables.goal_arrays`), or ``(None,
    why not)``; shared between equal goals on equal position dimensions (:data:`GOALS`)."""
    from locopower.planning.backends.compiled import kernel_types as kt

    key = hashable((goal, tuple(position_dims)))
    hit = GOALS.get(key)
    if hit is not None:
        return hit, ""
    arrays, why = tables.goal_arrays(goal, position_dims)
    if arrays is None:
        return None, why
    table = kt.make(kt.GoalTable, **arrays)
    GOALS.put(key, table)
    return table, ""
