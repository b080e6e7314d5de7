"""Arrays for the compiled SBMPO kernel, built from a problem's own objects (no numba here).

Everything that depends on the controls only is computed once, by the models' and objectives'
own (cached) routines, so the kernel repeats their arithmetic rather than re-deriving it:

- :func:`unicycle_arrays`, :func:`xrl_arrays`: the unicycle's body-frame offsets, the XRL's arc
  terms; one "shape", per-control costs;
- :func:`ackermann_arrays`: the car's speed and steering evolve independently of its pose, so
  the edges from every reachable ``(v, steer)`` pair form a finite automaton the kernel walks
  (:mod:`locopower.planning.backends.compiled.car_shapes`; refused beyond ``MAX_SHAPES`` states);
- :func:`double_integrator_arrays`: accelerations and durations (the kernel integrates
  exactly, in the model's order of operations);
- :func:`pack_world`, :func:`goal_arrays`, :func:`heuristic_arrays`: obstacles (bounds,
  circles, polygons, an occupancy image), the goal test and the heuristic.

Equal worlds, models with their control sets, and goals share these tables between problems
(:mod:`.shared_tables`).

The label search's kernel (:mod:`locopower.planning.tradeoff.compiled_labels`) takes its edges
(:func:`xrl_edges`) from here too, and its world from :func:`.shared_tables.world_table`.

Each builder returns ``(dict of kernel arguments, "")`` or ``(None, why the problem does not
fit)``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from locopower.planning.core.problem import Problem

#: Most (speed, steering) states of an Ackermann automaton the kernel accepts.
MAX_SHAPES = 1024

Arrays = dict[str, Any]


def _defaults(b: int, n: int) -> Arrays:
    """Kernel arguments of the generators a model does not use."""
    return {
        "arc_r": np.zeros((b, 2)),
        "straight": np.zeros(b, dtype=bool),
        "shape_ok": np.ones((1, b), dtype=bool),
        "shape_child": np.zeros((1, b), dtype=np.int64),
        "shape_extra": np.zeros((1, b, max(n - 3, 0))),
        "di_acc": np.zeros(b),
        "di_dur": np.zeros(b),
        "v_limit": math.inf,
        "start_shape": 0,
        "dyaw_min": 0.0,
        "dyaw_max": 0.0,
    }


def _provides(obj, *methods: str) -> bool:
    """``isinstance(obj, P)`` for the runtime-checkable protocol ``P`` of these ``methods``
    (:mod:`locopower.planning.core.kernel_spec`), as ``typing`` decides it (each an attribute
    that is not ``None``) without its scan of the protocol's members on every call (about
    20 us, twice per fresh problem)."""
    return all(getattr(obj, m, None) is not None for m in methods)


def objective_why(problem: Problem) -> str:
    """Why the objective's costs cannot be tabulated ('' when they can): it must provide
    :class:`~locopower.planning.core.kernel_spec.CompiledObjectiveProvider` and accept the
    model."""
    obj = problem.objective
    if not _provides(obj, "compiled_costs_why", "compiled_heuristic"):
        return (
            f"objective {type(obj).__name__} does not declare compiled costs "
            "(compiled_costs_why / compiled_heuristic, see planning/core/kernel_spec.py)"
        )
    return obj.compiled_costs_why(problem.model)


def costs(obj, edges0, u, d) -> Arrays:
    """The per-control cost tables ``c_edge``, ``c_tie`` ``(1, b)`` of the objective on the
    edges ``edges0`` of controls ``u`` from one state, and those edges (``edges0``, which
    :func:`.shared_tables.model_table` keeps: the costs the kernel tabulates depend on the
    control only)."""
    return {
        "c_edge": np.asarray(obj.edge_costs(edges0, u, d), dtype=float)[None, :],
        "c_tie": np.asarray(obj.tie_break_costs(edges0, u, d), dtype=float)[None, :],
        "edges0": edges0,
    }


def unicycle_arrays(problem: Problem, u, d) -> tuple[Arrays | None, str]:
    """Mode 0: the unicycle's body-frame offsets (one shape)."""
    model, obj = problem.model, problem.objective
    flat, shape, dmin, dmax, reach = model.body_frame_offsets(u, d)
    out = _defaults(u.shape[0], 3)
    edges0 = model.propagate_batch(problem.start, u, d)
    out.update(
        mode=0,
        body=np.asarray(flat, dtype=float).reshape((1, *shape)),
        nodes=np.array([shape[1]], dtype=np.int64),
        dyaw_min=float(dmin),
        dyaw_max=float(dmax),
        reach_m=np.array([float(reach)]),
        **costs(obj, edges0, u, d),
    )
    return out, ""


def xrl_edges(model, start, u, d) -> Arrays:
    """The XRL's closed-form arcs for controls ``u`` (b, m) of durations ``d`` (b,) [s]: the
    edge fields of mode 1 (``body`` (1, b, K, 3) = ``(omega t, v t, 0)``, ``nodes``, ``arc_r``,
    ``straight``, ``reach_m``), shared by the planner's and the label search's kernels."""
    b = u.shape[0]
    wt, straight, r, neg_r, dist, shape = model.arc_terms(u, d)
    body = np.zeros((1, *shape))
    body[0, ..., 0] = wt
    body[0, ..., 1] = dist
    return {
        "mode": 1,
        "body": body,
        "nodes": np.array([shape[1]], dtype=np.int64),
        "arc_r": np.concatenate([r, neg_r], axis=1).astype(float),
        "straight": np.zeros(b, bool) if straight is None else np.asarray(straight).reshape(b),
        "reach_m": np.array([float(model.reach_m(start, u, d))]),
    }


def xrl_arrays(problem: Problem, u, d) -> tuple[Arrays | None, str]:
    """Mode 1: the XRL's closed-form arcs (:func:`xrl_edges`); every XRL edge cost depends on
    the control only."""
    model, obj = problem.model, problem.objective
    out = _defaults(u.shape[0], 3)
    edges0 = model.propagate_batch(problem.start, u, d)
    out.update(
        xrl_edges(model, problem.start, u, d),
        **costs(obj, edges0, u, d),
    )
    return out, ""


def ackermann_arrays(problem: Problem, u, d) -> tuple[Arrays | None, str]:
    """Mode 2: the car's edge shapes for every (speed, steering) pair reachable from the
    start (:class:`~locopower.planning.backends.compiled.car_shapes.ShapeTable`, shared by
    every problem with an equal car and control set, grown as later starts need; its costs
    kept per objective)."""
    from locopower.planning.backends.compiled.car_shapes import shape_table

    table = shape_table(problem.model, u, d, MAX_SHAPES)
    arrays, start_shape, why = table.arrays_from(
        float(problem.start[3]), float(problem.start[4]), problem.objective
    )
    if arrays is None:
        return None, why
    out = _defaults(u.shape[0], 5)
    out.update(arrays, mode=2, start_shape=start_shape, path_shapes=table.shapes_at)
    return out, ""


def double_integrator_arrays(problem: Problem, u, d) -> tuple[Arrays | None, str]:
    """Mode 3: accelerations and durations of the 1-D double integrator."""
    model, obj = problem.model, problem.objective
    b = u.shape[0]
    edges0 = model.propagate_batch(problem.start, u, d)
    out = _defaults(b, 2)
    out.update(
        mode=3,
        body=np.zeros((1, b, 1, 3)),
        nodes=np.ones(1, dtype=np.int64),
        di_acc=np.ascontiguousarray(u[:, 0], dtype=float),
        di_dur=np.ascontiguousarray(d, dtype=float),
        v_limit=float(model.speed_limit_mps),
        reach_m=np.zeros(1),
        **costs(obj, edges0, u, d),
    )
    return out, ""


def pack_world(world, planar: bool = True) -> tuple[Arrays | None, str]:
    """Bounds, inflated circles, polygons and an occupancy image, from the world's
    :meth:`compiled_world` declaration (:mod:`locopower.planning.core.kernel_spec`); a 1-D
    model (``planar=False``) accepts worlds without obstacles only. Or ``(None, why not)``."""
    name = type(world).__name__
    if not _provides(world, "compiled_world"):
        return None, f"world {name} does not declare compiled_world() (kernel_spec.py)"
    cw = world.compiled_world()
    if cw is None:
        return None, f"world {name} cannot be described to the kernel (compiled_world: None)"
    empty = cw.bounds_m is None and not cw.circles.size and not cw.polygons
    if not planar and not (empty and cw.blocked is None):
        return None, f"world {name} has obstacles or bounds (1-D model: free space only)"
    grid = _no_grid()
    if cw.blocked is not None:
        grid = {
            "use_grid": True,
            "grid_blocked": cw.blocked,
            "grid_origin": np.asarray(cw.grid_origin_m, dtype=float),
            "grid_mpp": float(cw.metres_per_pixel),
        }
    use_bounds = cw.bounds_m is not None
    pv = list(cw.polygons)
    idx_f, idx_i = disc_index_arrays(cw)
    return {
        "use_bounds": use_bounds,
        "bounds": np.asarray(cw.bounds_m if use_bounds else (0.0, 0.0, 0.0, 0.0), float),
        "body_r": float(cw.body_radius_m),
        "circles": cw.circles,
        "discs": cw.discs,
        "pverts": np.concatenate(pv) if pv else np.zeros((0, 2)),
        "poff": np.cumsum([0] + [len(v) for v in pv]).astype(np.int64),
        "pbounds": cw.polygon_bounds,
        "clear_tol": float(cw.clear_tol),
        **grid,
        "idx_f": idx_f,
        "idx_i": idx_i,
    }, ""


def disc_index_arrays(cw) -> tuple[np.ndarray, np.ndarray]:
    """The grid buckets of ``cw.discs`` (:class:`~locopower.planning.core.spatial.DiscGrid`)
    as the kernel reads them: ``(x0, y0, 1 / cell)`` and ``(nx, ny, offsets, items, first
    columns, first rows)``."""
    from locopower.planning.core.spatial import DiscGrid

    g = cw.index if cw.index is not None else DiscGrid.build(cw.discs)
    f = np.array([g.x0, g.y0, g.inv_cell], float)
    i = np.concatenate([[g.nx, g.ny], g.start, g.items, g.cx0, g.cy0]).astype(np.int64)
    return f, i


def _no_grid() -> Arrays:
    return {
        "use_grid": False,
        "grid_blocked": np.zeros((1, 1), dtype=bool),
        "grid_origin": np.zeros(2),
        "grid_mpp": 1.0,
    }


def goal_arrays(goal, position_dims: tuple[int, ...]) -> tuple[Arrays | None, str]:
    """The kernel's goal test (the fields of a GoalTable): a ball on ``(x, y)`` or a box with
    one or two finite tolerances; or ``(None, why not)``."""
    out: Arrays = {
        "goal_c": np.zeros(2),
        "goal_r": 0.0,
        "bdims": np.zeros(1, dtype=np.int64),
        "bc": np.zeros(1),
        "bt": np.zeros(1),
    }
    if goal.box_tolerance is None and goal.radius is not None:
        if tuple(position_dims) != (0, 1):
            return None, "a ball goal on dimensions other than (x, y) is not compiled"
        out.update(gmode=0, goal_c=np.asarray(goal.center, dtype=float)[[0, 1]])
        out["goal_r"] = float(goal.radius)
    elif goal.radius is None and not goal.angle_dims:
        tol = goal.box_tolerance
        dims = [k for k, t in enumerate(tol) if math.isfinite(t)]
        if len(dims) not in (1, 2):
            return None, "a box goal needs one or two finite tolerances to be compiled"
        out.update(
            gmode=1,
            bdims=np.asarray(dims, dtype=np.int64),
            bc=np.asarray([goal.center[k] for k in dims], dtype=float),
            bt=np.asarray([tol[k] for k in dims], dtype=float),
        )
    else:
        return None, "goal is neither a ball on position nor a box (no angle dimensions)"
    return out, ""


def heuristic_arrays(
    problem: Problem, weight: float, speed_dims: tuple[int, ...] = ()
) -> tuple[Arrays | None, str]:
    """The heuristic fields of the kernel's objective table (``hmode``, ``hpar``,
    ``speed_dim``): the objective's declared heuristic
    (:class:`~locopower.planning.core.kernel_spec.CompiledHeuristic`: scaled gap, speed-aware
    or bang-bang time, or a distance field) for the problem's goal (one :func:`goal_arrays`
    accepts), weighted by ``weight``. ``speed_dims``: the model's speed states the kernel
    carries."""
    goal, obj = problem.goal, problem.objective
    ball = goal.box_tolerance is None and goal.radius is not None
    h = obj.compiled_heuristic(goal, tuple(problem.model.position_dims), ball)
    if isinstance(h, str):  # (objective_why checked the protocol)
        return None, h
    speed_dim = h.speed_dim
    if speed_dim is not None and speed_dim not in speed_dims:
        return None, (
            f"the objective's speed-aware bound reads state {speed_dim}; this model's speed "
            f"states are {list(speed_dims) or 'none'}"
        )

    def weighted(x: float) -> float:
        return float(x) * weight if weight != 1.0 else float(x)

    if h.kind == "bang-bang-box":
        return {"hmode": 2, "hpar": np.array([*map(float, h.params), weight]), "speed_dim": 0}, ""
    if h.kind == "speed-aware-time":
        hpar = np.array([*map(float, h.params), weight])
        return {"hmode": 1, "hpar": hpar, "speed_dim": speed_dim}, ""
    if h.kind == "scaled-gap":
        return {"hmode": 0, "hpar": np.array([weighted(h.params[0]), 1.0]), "speed_dim": 0}, ""
    if h.kind == "field":  # rate, weight, x0, y0, 1 / h, nx, ny, then the table's rows
        rate, x0, y0, inv, nx, ny = map(float, h.params)
        table = np.asarray(h.table, dtype=float).ravel()
        hpar = np.concatenate([[rate, weight, x0, y0, inv, nx, ny], table])
        return {"hmode": 3, "hpar": hpar, "speed_dim": 0}, ""
    return None, f"heuristic kind {h.kind!r} is not compiled"


#: Kernel-table builders by edge generator, as a robot declares it
#: (:attr:`locopower.planning.models.registry.RobotSpec.kernel`); each returns
#: ``(arrays, "")`` or ``(None, why the problem does not fit)``. A robot that declares none is
#: planned by the Python backend.
TABLE_BUILDERS = {
    "body-frame": unicycle_arrays,
    "arcs": xrl_arrays,
    "car-shapes": ackermann_arrays,
    "double-integrator": double_integrator_arrays,
}

#: The speed states each generator carries (a speed-aware heuristic must read one of them).
SPEED_DIMS = {"body-frame": (), "arcs": (), "car-shapes": (3,), "double-integrator": (1,)}
