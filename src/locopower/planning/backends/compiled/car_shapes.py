"""The Ackermann car's edge shapes per (speed, steering) state, for the compiled kernel.

Under constant controls the car's speed and steering angle evolve independently of its pose, so
from a given ``(v, steer)`` pair every control's edge is one fixed shape in the car's frame
(:meth:`AckermannCar.edge_shapes`), rotated and translated by the pose. The pairs reachable
from a start form a finite automaton when the control increments ``a T`` and
``steer_rate T`` are commensurate (controls on a lattice, as in reference problem C); this
module builds it breadth-first and tabulates, per state and control, the shape, its validity,
its edge and tie-break costs and the successor state.

Pairs equal to 11 decimals are one state, represented by the values that first reached it
(summed increments drift in the last bits: ``0.1 + 0.1 + 0.1 != 0.3``); the kernel's speeds and
steering angles may then differ from the Python search's in the last bits.

The automaton and its shapes depend on the car and the control set only: :func:`shape_table`
keeps one table per *content* (the car's parameters, the controls' and durations' values), so
a problem built afresh for the same car and controls (a new query) reuses it; the costs, which
depend on the objective too, are tabulated per objective from the stored edge templates (one
vectorised call per sub-step count).
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Any

import numpy as np

#: Tables kept by :func:`shape_table` (least recently used dropped first).
MAX_TABLES = 16
_TABLES: OrderedDict[tuple, ShapeTable] = OrderedDict()
#: Objectives whose costs a table keeps (per table; least recently used dropped first).
MAX_COSTS = 8


def shape_table(model, controls, durations_s, max_states: int) -> ShapeTable:
    """The :class:`ShapeTable` of ``model`` (a frozen dataclass, compared by value) and the
    control set, shared by every problem with equal values (a fresh problem object included)."""
    u = np.asarray(controls, dtype=float)
    d = np.asarray(durations_s, dtype=float)
    try:
        hash(model)
        who: Any = model
    except TypeError:  # (a model that is not a frozen dataclass: by identity)
        who = id(model)
    key = (type(model), who, u.shape, u.tobytes(), d.shape, d.tobytes(), int(max_states))
    table = _TABLES.get(key)
    if table is None or (table.model is not model and who is not model):
        table = ShapeTable(model, u.copy(), d.copy(), max_states)
        _TABLES[key] = table
        while len(_TABLES) > MAX_TABLES:
            _TABLES.popitem(last=False)
    else:
        _TABLES.move_to_end(key)
    return table


def lattice_key(v: float, steer: float) -> tuple[float, float]:
    """The automaton state of a (speed, steering) pair: both rounded to 11 decimals."""
    return (_rounded(v), _rounded(steer))


def _rounded(x: float) -> float:
    return round(x, 11) + 0.0  # (+ 0.0: -0.0 and 0.0 are one key)


class ShapeTable:
    """The automaton of one car and control set; grown on demand, costed per objective.

    Parameters
    ----------
    model
        The :class:`~locopower.planning.models.AckermannCar`.
    controls, durations_s
        The fixed control set ``(b, 2)`` and durations ``(b,)`` [s].
    max_states
        Most states before the table gives up (incommensurate increments).
    """

    def __init__(self, model, controls, durations_s, max_states: int) -> None:
        self.model = model
        self.u, self.d = controls, durations_s
        self.max_states = int(max_states)
        self.index: dict[tuple[float, float], int] = {}
        self.pairs: list[tuple[float, float]] = []  # each state's representative values
        self.links: list[tuple[Any, ...]] = []  # each state's successors (and validity)
        self.rows: list[tuple[Any, ...]] = []  # each state's shapes and edge template
        self.failed = ""
        self._arrays: dict[str, np.ndarray] | None = None
        # id(objective) -> (objective, its cost arrays) for the current rows
        self._costed: OrderedDict[int, tuple[Any, dict[str, np.ndarray]]] = OrderedDict()

    def arrays_from(self, v0: float, steer0: float, objective):
        """``(kernel arrays, start state index, "")`` for a start at ``(v0, steer0)`` and
        ``objective`` (its edge and tie-break cost functions must read the edges' speeds only:
        durations, zero, ``edge_lengths_m``, never the pose), or ``(None, -1, why)`` when the
        automaton grows past ``max_states``."""
        if not self.failed:
            key = lattice_key(v0, steer0)
            if key not in self.index:
                self._add(key, (v0, steer0))
                self._grow()
        if self.failed:
            return None, -1, self.failed
        if self._arrays is None:
            self._arrays = self._stack()
            self._costed.clear()
        hit = self._costed.get(id(objective))
        if hit is None or hit[0] is not objective:
            c_edge, c_tie = self._costs(objective, [r[3] for r in self.rows])
            hit = (objective, {**self._arrays, "c_edge": c_edge, "c_tie": c_tie})
            self._costed[id(objective)] = hit
            while len(self._costed) > MAX_COSTS:
                self._costed.popitem(last=False)
        else:
            self._costed.move_to_end(id(objective))
        return hit[1], self.index[lattice_key(v0, steer0)], ""

    def shapes_at(self, v0: float, steer0: float):
        """``(rx, ry, dyaw, template)`` of the edges from the pair ``(v0, steer0)`` (the
        first four arrays of :meth:`AckermannCar.edge_shapes`, bit for bit: the batch and
        the pair-by-pair shapes are equal) when it is a state's own values, else ``None``
        (for :meth:`AckermannCar.path_edges`)."""
        i = self.index.get(lattice_key(v0, steer0))
        if i is None or i >= len(self.rows) or self.pairs[i] != (v0, steer0):
            return None
        return self.rows[i][:4]

    def _add(self, key, exact) -> int:
        self.index[key] = len(self.pairs)
        self.pairs.append(exact)
        self._arrays = None
        return self.index[key]

    def _grow(self) -> None:
        """Breadth-first: tabulate every state not tabulated yet, adding its successors.

        First the automaton, from where the edges end (:meth:`AckermannCar.edge_ends_many`,
        vectorised over the states waiting, numbered one by one in the order of a
        state-by-state search); then the edge shapes and costs of all its new states at once
        (:meth:`AckermannCar.edge_shapes_many`); their costs come later, per objective
        (:meth:`_costs`)."""
        model, u, d = self.model, self.u, self.d
        b = u.shape[0]
        while len(self.links) < len(self.pairs):
            if len(self.pairs) > self.max_states:
                self.failed = (
                    f"the car's speed/steering lattice has more than {self.max_states} states "
                    "(the control increments a T and steer_rate T are not commensurate)"
                )
                return
            todo = self.pairs[len(self.links) : self.max_states + 1]
            v0s, s0s = np.array(todo).T
            v_end, s_end, ok = model.edge_ends_many(u, d, v0s, s0s)
            v_end, s_end = v_end.tolist(), s_end.tolist()
            rounded: dict[float, float] = {}  # lattice_key per value (few distinct ones)
            for q, pair in enumerate(todo):
                child = [0] * b
                extra = [pair] * b
                for j in np.flatnonzero(ok[q]).tolist():
                    exact = (v_end[q][j], s_end[q][j])
                    kv, ks = rounded.get(exact[0]), rounded.get(exact[1])
                    if kv is None:
                        kv = rounded[exact[0]] = _rounded(exact[0])
                    if ks is None:
                        ks = rounded[exact[1]] = _rounded(exact[1])
                    c = self.index.get((kv, ks))
                    if c is None:
                        c = self._add((kv, ks), exact)
                    child[j] = c
                    extra[j] = self.pairs[c]
                self.links.append((extra, ok[q], child))
        todo = self.pairs[len(self.rows) :]
        if not todo:
            return
        v0s, s0s = np.array(todo).T
        shapes = model.edge_shapes_many(u, d, v0s, s0s)
        first = len(self.rows)
        for q, (rx, ry, dyaw, template, _) in enumerate(shapes):
            extra, ok, child = self.links[first + q]
            self.rows.append(
                (rx, ry, dyaw, template, extra, ok, child,
                 float(model.reach_m(template[0, 0], u, d)))
            )  # fmt: skip

    def _costs(self, obj, templates: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """Edge and tie-break costs ``(p, b)`` of the states' edges (``templates``: ``p`` of
        ``(b, k+1, 5)``). The tabulated cost functions read the edges' speeds only, which the
        templates hold: one call per sub-step count (controls and durations repeated)."""
        u, d = self.u, self.d
        b = u.shape[0]
        c_edge = np.empty((len(templates), b))
        c_tie = np.empty((len(templates), b))
        for k in {t.shape[1] for t in templates}:
            rows = [i for i, t in enumerate(templates) if t.shape[1] == k]
            edges = np.concatenate([templates[i] for i in rows])
            uu, dd = np.tile(u, (len(rows), 1)), np.tile(d, len(rows))
            c_edge[rows] = np.asarray(obj.edge_costs(edges, uu, dd), dtype=float).reshape(-1, b)
            c_tie[rows] = np.asarray(obj.tie_break_costs(edges, uu, dd), dtype=float).reshape(-1, b)
        return c_edge, c_tie

    def _stack(self) -> dict[str, np.ndarray]:
        rows = self.rows
        b = self.u.shape[0]
        kmax = max(r[0].shape[1] for r in rows) + 1
        body = np.zeros((len(rows), b, kmax, 3))
        nodes = np.empty(len(rows), dtype=np.int64)
        if all(r[0].shape[1] == kmax - 1 for r in rows):  # one sub-step count: one copy each
            nodes[:] = kmax
            for i in range(3):
                body[:, :, 1:, i] = [r[i] for r in rows]
        for q, (rx, ry, dyaw, *_rest) in enumerate(rows if nodes[0] != kmax else ()):
            k = rx.shape[1]
            nodes[q] = k + 1
            body[q, :, 1 : k + 1, 0] = rx
            body[q, :, 1 : k + 1, 1] = ry
            body[q, :, 1 : k + 1, 2] = dyaw
        return {
            "body": body,
            "nodes": nodes,
            "shape_extra": np.array([r[4] for r in rows], dtype=float).reshape(len(rows), b, 2),
            "shape_ok": np.stack([r[5] for r in rows]),
            "shape_child": np.array([r[6] for r in rows], dtype=np.int64),
            "reach_m": np.array([r[7] for r in rows]),
        }
