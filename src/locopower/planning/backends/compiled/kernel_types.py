"""The compiled kernel's typed input tables and its output (no numba here).

``kernel.search(start, model, objective, goal, world, limits, t0, workspace)`` takes a problem's
five named tuples, each with fixed field types, so that every problem gives the kernel one and
the same argument type (one compiled specialisation for the JIT, one exported signature for the
ahead-of-time build, :mod:`.aot`):

- :class:`ModelTable` the edge generator (``mode``) and its tables (:mod:`.tables`);
- :class:`ObjectiveTable` per-shape edge and tie-break costs and the heuristic;
- :class:`GoalTable` the goal test (ball or box);
- :class:`WorldTable` bounds, circles, polygons and an occupancy image;
- :class:`SearchTable` the grid, cost quantum, heuristic weight, tolerance and limits;

and the search's own arrays, a :class:`Workspace` (:data:`WORKSPACE_TYPES`, kept between searches
by :mod:`.workspace`).

Each field's type is declared in :data:`FIELD_TYPES` (``"f8"``, ``"i8"``, ``"b1"`` scalars or
``"f8[2]"``-style C-contiguous arrays of that many dimensions); :func:`make` converts values to
exactly those types (writeable C-contiguous copies: numba types read-only and non-contiguous
arrays apart). The kernel returns the fields of :class:`KernelOutput`, in order.

This file is one of the kernel's sources (:data:`.cache.KERNEL_SOURCES`): a change here
invalidates the JIT cache and the ahead-of-time build.
"""

from __future__ import annotations

import functools
from collections import namedtuple
from typing import Any

import numpy as np

__all__ = [
    "FIELD_TYPES",
    "OUTPUT_TYPES",
    "TABLES",
    "WORKSPACE_TYPES",
    "GoalTable",
    "KernelOutput",
    "ModelTable",
    "ObjectiveTable",
    "SearchTable",
    "Workspace",
    "WorldTable",
    "make",
]

#: Field name -> type, per table, in the kernel's order.
FIELD_TYPES: dict[str, dict[str, str]] = {
    "ModelTable": {
        "mode": "i8",  # edge generator: 0 unicycle, 1 XRL arcs, 2 car shapes, 3 double integrator
        "body": "f8[4]",  # (S, b, K, 3) per shape: offsets / (omega t, v t, 0) / shapes
        "nodes": "i8[1]",  # (S,) nodes per edge
        "arc_r": "f8[2]",  # (b, 2) mode 1: (v / omega, -v / omega)
        "straight": "b1[1]",  # (b,) mode 1: straight controls
        "shape_ok": "b1[2]",  # (S, b) every node of the edge satisfies the model's limits
        "shape_child": "i8[2]",  # (S, b) the child's shape (mode 2)
        "shape_extra": "f8[3]",  # (S, b, n - 3) the child's state beyond (x, y, yaw) (mode 2)
        "di_acc": "f8[1]",  # (b,) mode 3: accelerations [m/s^2]
        "di_dur": "f8[1]",  # (b,) mode 3: durations [s]
        "v_limit": "f8",  # mode 3: |v| limit [m/s] (inf: none)
        "start_shape": "i8",  # mode 2: the start's shape
        "dyaw_min": "f8",  # smallest / largest heading change along an edge [rad] (mode 0)
        "dyaw_max": "f8",
        "reach_m": "f8[1]",  # (S,) max distance of an edge state from its parent's position
    },
    "ObjectiveTable": {
        "c_edge": "f8[2]",  # (S, b) primary edge cost
        "c_tie": "f8[2]",  # (S, b) tie-break edge cost
        "hmode": "i8",  # 0 scaled goal gap, 1 speed-aware time bound, 2 bang-bang time to a box
        "hpar": "f8[1]",  # heuristic parameters (see kernel._heuristic)
        "speed_dim": "i8",  # hmode 1: the speed's state index
    },
    "GoalTable": {
        "gmode": "i8",  # 0 ball on (x, y), 1 box on bdims
        "goal_c": "f8[1]",  # (2,) ball centre [m]
        "goal_r": "f8",  # ball radius [m]
        "bdims": "i8[1]",  # (1 or 2,) box dimensions with a finite tolerance
        "bc": "f8[1]",  # box centre on bdims
        "bt": "f8[1]",  # box tolerance on bdims
    },
    "WorldTable": {
        "use_bounds": "b1",
        "bounds": "f8[1]",  # (4,) x_min, x_max, y_min, y_max [m]
        "body_r": "f8",  # body radius [m]
        "circles": "f8[2]",  # (nc, 3) cx, cy, (cr + body_r)^2
        "discs": "f8[2]",  # (nc + np, 3) cx, cy, cr + body_r (reach filter; polygons: bounding)
        "pverts": "f8[2]",  # (total, 2) polygon vertices; polygon k = pverts[poff[k]:poff[k+1]]
        "poff": "i8[1]",  # (np + 1,)
        "pbounds": "f8[2]",  # (np, 3) bounding circle (x, y, squared radius with margin)
        "clear_tol": "f8",
        "use_grid": "b1",  # an occupancy image: every node is tested against it
        "grid_blocked": "b1[2]",  # (H, W) pixels blocked for the body, row 0 at the top
        "grid_origin": "f8[1]",  # (2,) world position of the image's lower-left corner [m]
        "grid_mpp": "f8",  # metres per pixel
        "idx_f": "f8[1]",  # (3,) the disc index's corner x0, y0 [m] and 1 / cell [1/m]
        "idx_i": "i8[1]",  # nx, ny, CSR offsets (nx ny + 1), items, first column, first row
    },
    "SearchTable": {
        "gdims": "i8[1]",  # (3,) state index of each grid slot (any index where not gridded)
        "inv_res": "f8[1]",  # (3,) 1 / r per grid slot
        "gridded": "b1[1]",  # (3,)
        "quantum": "f8",  # cost quantum (0: none); the heuristic in hpar is then unweighted
        "h_weight": "f8",  # heuristic weight applied after rounding (quantum > 0 only)
        "rtol": "f8",  # relative cost tolerance
        "max_exp": "i8",  # expansion limit
        "max_gen": "i8",  # generation limit
        "max_time": "f8",  # time limit [s] (inf: none)
    },
}

ModelTable = namedtuple("ModelTable", tuple(FIELD_TYPES["ModelTable"]))
ObjectiveTable = namedtuple("ObjectiveTable", tuple(FIELD_TYPES["ObjectiveTable"]))
GoalTable = namedtuple("GoalTable", tuple(FIELD_TYPES["GoalTable"]))
WorldTable = namedtuple("WorldTable", tuple(FIELD_TYPES["WorldTable"]))
SearchTable = namedtuple("SearchTable", tuple(FIELD_TYPES["SearchTable"]))

#: The tables in the kernel's argument order (after the start state).
TABLES = (ModelTable, ObjectiveTable, GoalTable, WorldTable, SearchTable)

#: The search's arrays (:mod:`.kernel_store`), given to ``kernel.search`` and returned by it
#: (grown where the search needed more): ``V`` vertex rows, ``H`` heap rows, ``G`` goal entries,
#: ``T`` cell-table slots (a power of two). Only the table carries a state between searches:
#: every slot empty (id -1), as the kernel leaves it; the other arrays are written before read.
WORKSPACE_TYPES: dict[str, str] = {
    "vs": "f8[2]",  # (V, n) state
    "vg": "f8[1]",  # (V,) cost-to-come
    "vtb": "f8[1]",  # (V,) tie-break cost-to-come
    "vpar": "i8[1]",  # (V,) parent
    "vctl": "i8[1]",  # (V,) control of the edge from the parent
    "vce": "f8[1]",  # (V,) that edge's cost
    "vdep": "i8[1]",  # (V,) generation
    "vsh": "i8[1]",  # (V,) shape (mode 2)
    "vclosed": "b1[1]",  # (V,) closed
    "vgoal": "b1[1]",  # (V,) in the goal
    "vcnt": "i8[1]",  # (V,) counter of its live heap entry
    "vgate": "f8[1]",  # (V,) a child is merged only below it
    "heap": "f8[2]",  # (H, 4) rows (f, h, counter, id)
    "goals": "i8[1]",  # (G,) goal vertices
    "table": "i8[2]",  # (T, 4) cell-table rows (kx, ky, kw, id), id -1: empty
}
Workspace = namedtuple("Workspace", tuple(WORKSPACE_TYPES))

#: What ``kernel.search`` returns, in order (``KernelOutput(*kernel.search(...))``).
OUTPUT_TYPES: dict[str, str] = {
    "status": "i8",  # index into backend._STATUS
    "found": "i8",  # the goal vertex (-1: none)
    "expansions": "i8",
    "max_depth": "i8",
    "nv": "i8",  # vertices: the first nv rows of the workspace's vertex arrays (parent -1: start)
    "ngl": "i8",  # goal vertices: workspace.goals[:ngl], in the order they were generated
    "end": "i8",  # with a goal vertex found: the one the path ends at (-1: none found)
    "path": "i8[1]",  # its vertices from the start (empty: none found)
    "workspace": "Workspace",  # the workspace's arrays after the search (a plain tuple)
}
KernelOutput = namedtuple("KernelOutput", tuple(OUTPUT_TYPES))

_DTYPES = {"f8": np.float64, "i8": np.int64, "b1": np.bool_}
_SCALARS = {"f8": float, "i8": int, "b1": bool}


def parse_type(kind: str) -> tuple[str, int]:
    """``("f8", 2)`` for ``"f8[2]"``, ``("i8", 0)`` for the scalar ``"i8"``."""
    if "[" in kind:
        base, nd = kind[:-1].split("[")
        return base, int(nd)
    return kind, 0


@functools.cache
def _parsed(table_name: str) -> tuple[tuple[str, tuple[str, int]], ...]:
    """Each field of a table with its parsed type (:func:`parse_type`), in order."""
    return tuple((name, parse_type(kind)) for name, kind in FIELD_TYPES[table_name].items())


def make(table: type, **values: Any):
    """``table(**values)`` with every field converted to its declared type.

    Raises ``ValueError`` naming the field when an array has another number of dimensions or a
    field is missing or unknown (a programming error of a table builder, never user input).
    """
    kinds = FIELD_TYPES[table.__name__]
    if values.keys() != kinds.keys():
        raise ValueError(
            f"{table.__name__}: missing {sorted(set(kinds) - set(values))}, "
            f"unknown {sorted(set(values) - set(kinds))}"
        )
    out = {}
    for name, (base, nd) in _parsed(table.__name__):
        v = values[name]
        if nd == 0:
            out[name] = _SCALARS[base](v)
            continue
        a = np.array(v, dtype=_DTYPES[base], order="C", copy=True)
        if a.ndim != nd:
            raise ValueError(f"{table.__name__}.{name}: {a.ndim} dimensions, expected {nd}")
        out[name] = a
    return table(**out)


def clock_is_monotonic_gettime() -> bool:
    """Whether ``time.perf_counter`` reads ``clock_gettime(CLOCK_MONOTONIC)`` (Linux): then the
    kernel reads the same clock directly (a C call, which an ahead-of-time build can link);
    elsewhere it calls back into Python (numba's ``objmode``, JIT only)."""
    import time

    return time.get_clock_info("perf_counter").implementation == "clock_gettime(CLOCK_MONOTONIC)"
