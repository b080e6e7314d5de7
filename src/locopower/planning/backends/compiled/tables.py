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
- :func:`world_arrays`, :func:`goal_arrays`: obstacles (bounds, circles, polygons, an
  occupancy image) and the goal test / heuristic.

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


def _invariant_cost_fns(model) -> tuple[Any, ...]:
    """Edge-cost functions whose value depends on the control and the edge's initial speed
    only (not on the pose), so they can be tabulated per shape."""
    from locopower.planning.core.objectives import duration_fn, zero_fn

    fns: tuple[Any, ...] = (duration_fn, zero_fn)
    length = getattr(model, "edge_lengths_m", None)
    return fns + ((length,) if length is not None else ())


def _planar_objective_fits(problem: Problem) -> str:
    """Why a unicycle/Ackermann objective cannot be tabulated ('' when it can)."""
    from locopower.planning.core.objectives import DistanceObjective, TimeObjective

    model, obj = problem.model, problem.objective
    fns = _invariant_cost_fns(model)
    if type(obj) is DistanceObjective:
        if obj._length not in fns:
            return "DistanceObjective length_fn is not the model's exact edge_lengths_m"
    elif type(obj) is not TimeObjective:
        return f"objective {type(obj).__name__} is not Distance or Time"
    if obj._tie not in fns:
        return f"tie-break {obj.tie_break_name!r} depends on edge states (not compiled)"
    if tuple(obj.position_dims) != (0, 1):
        return "objective position_dims are not (0, 1)"
    return ""


def unicycle_arrays(problem: Problem, u, d) -> tuple[Arrays | None, str]:
    """Mode 0: the unicycle's body-frame offsets (one shape)."""
    model, obj = problem.model, problem.objective
    why = _planar_objective_fits(problem)
    if why:
        return None, why
    if getattr(obj, "speed_dim", None) is not None:
        return None, "TimeObjective with the speed-aware bound needs a speed state"
    flat, shape, dmin, dmax, reach = model._body_frame(u, d)
    out = _defaults(u.shape[0], 3)
    edges0 = model.propagate_batch(problem.start, u, d)
    out.update(
        mode=0,
        body=np.asarray(flat, dtype=float).reshape((1, *shape)),
        nodes=np.array([shape[1]], dtype=np.int64),
        dyaw_min=float(dmin),
        dyaw_max=float(dmax),
        reach_m=np.array([float(reach)]),
        c_edge=np.asarray(obj.edge_costs(edges0, u, d), dtype=float)[None, :],
        c_tie=np.asarray(obj.tie_break_costs(edges0, u, d), dtype=float)[None, :],
    )
    return out, ""


def xrl_arrays(problem: Problem, u, d) -> tuple[Arrays | None, str]:
    """Mode 1: the XRL's closed-form arcs; every XRL edge cost depends on the control only."""
    from locopower.planning.energy.objectives import (
        XrlDistanceObjective,
        XrlEnergyObjective,
        XrlTimeObjective,
    )

    model, obj = problem.model, problem.objective
    if type(obj) not in (XrlEnergyObjective, XrlDistanceObjective, XrlTimeObjective):
        return None, f"objective {type(obj).__name__} is not an XRL energy/distance/time one"
    if obj.model is not model:
        return None, "the XRL objective belongs to another model"
    b = u.shape[0]
    wt, straight, r, neg_r, dist, shape = model._batch_pieces(u, d)
    body = np.zeros((1, *shape))
    body[0, ..., 0] = wt
    body[0, ..., 1] = dist
    out = _defaults(b, 3)
    edges0 = model.propagate_batch(problem.start, u, d)
    out.update(
        mode=1,
        body=body,
        nodes=np.array([shape[1]], dtype=np.int64),
        arc_r=np.concatenate([r, neg_r], axis=1).astype(float),
        straight=np.zeros(b, bool) if straight is None else np.asarray(straight).reshape(b),
        reach_m=np.array([float(model.reach_m(problem.start, u, d))]),
        c_edge=np.asarray(obj.edge_costs(edges0, u, d), dtype=float)[None, :],
        c_tie=np.asarray(obj.tie_break_costs(edges0, u, d), dtype=float)[None, :],
    )
    return out, ""


def ackermann_arrays(problem: Problem, u, d) -> tuple[Arrays | None, str]:
    """Mode 2: the car's edge shapes for every (speed, steering) pair reachable from the
    start (:class:`~locopower.planning.backends.compiled.car_shapes.ShapeTable`, cached on the
    model per controls, durations and objective, and grown as later starts need)."""
    from locopower.planning.backends.compiled.car_shapes import ShapeTable
    from locopower.planning.core.memo import memo_per_arrays

    model, obj = problem.model, problem.objective
    why = _planar_objective_fits(problem)
    if why:
        return None, why
    if getattr(obj, "speed_dim", None) not in (None, 3):
        return None, "TimeObjective speed_dim is not the car's speed (3)"
    table = memo_per_arrays(
        model, "_kernel_shapes", u, d, ShapeTable, model, obj, u, d, MAX_SHAPES,
        extra=(obj,), read_only=True, max_entries=16,
    )  # fmt: skip
    arrays, start_shape, why = table.arrays_from(float(problem.start[3]), float(problem.start[4]))
    if arrays is None:
        return None, why
    out = _defaults(u.shape[0], 5)
    out.update(arrays, mode=2, start_shape=start_shape)
    return out, ""


def double_integrator_arrays(problem: Problem, u, d) -> tuple[Arrays | None, str]:
    """Mode 3: accelerations and durations of the 1-D double integrator."""
    from locopower.planning.core.objectives import (
        DoubleIntegratorTimeObjective,
        duration_fn,
        zero_fn,
    )
    from locopower.planning.core.world import FreeSpace

    model, obj = problem.model, problem.objective
    if type(problem.world) is not FreeSpace:
        return None, f"world {type(problem.world).__name__} is not FreeSpace (1-D model)"
    if type(obj) is not DoubleIntegratorTimeObjective:
        return None, f"objective {type(obj).__name__} is not DoubleIntegratorTimeObjective"
    if (obj.position_dim, obj.velocity_dim) != (0, 1):
        return None, "objective dimensions are not (x, v) = (0, 1)"
    if obj._tie not in (duration_fn, zero_fn):
        return None, f"tie-break {obj.tie_break_name!r} depends on edge states (not compiled)"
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
        c_edge=np.asarray(obj.edge_costs(edges0, u, d), dtype=float)[None, :],
        c_tie=np.asarray(obj.tie_break_costs(edges0, u, d), dtype=float)[None, :],
    )
    return out, ""


def world_arrays(world) -> tuple[Arrays | None, str]:
    """Bounds, inflated circles and polygons of a :class:`PlanarWorld` (or free space)."""
    from locopower.planning.core.world import FreeSpace, PlanarWorld

    if type(world) is FreeSpace:
        return {
            "use_bounds": False,
            "bounds": np.zeros(4),
            "body_r": 0.0,
            "circles": np.zeros((0, 3)),
            "discs": np.zeros((0, 3)),
            "pverts": np.zeros((0, 2)),
            "poff": np.zeros(1, dtype=np.int64),
            "pbounds": np.zeros((0, 3)),
            "clear_tol": 0.0,
            **_no_grid(),
        }, ""
    if type(world) is not PlanarWorld:
        return None, f"world {type(world).__name__} is not a PlanarWorld or FreeSpace"
    grid = _no_grid()
    if world.occupancy is not None:
        occ = world.occupancy
        grid = {
            "use_grid": True,
            "grid_blocked": np.asarray(world._blocked, dtype=bool),
            "grid_origin": np.asarray(occ.origin_m, dtype=float),
            "grid_mpp": float(occ.metres_per_pixel),
        }
    pv = [np.asarray(poly.vertices, dtype=float) for poly in world.polygons]
    use_bounds = world.bounds_m is not None
    return {
        "use_bounds": use_bounds,
        "bounds": np.asarray(world.bounds_m if use_bounds else (0.0, 0.0, 0.0, 0.0), float),
        "body_r": float(world.body_radius_m),
        "circles": np.ascontiguousarray(np.stack([world._cx, world._cy, world._cr2], axis=1)),
        "discs": np.asarray(world._discs, dtype=float).reshape(-1, 3),
        "pverts": np.concatenate(pv) if pv else np.zeros((0, 2)),
        "poff": np.cumsum([0] + [len(v) for v in pv]).astype(np.int64),
        "pbounds": np.asarray(world._poly_bounds, dtype=float).reshape(-1, 3),
        "clear_tol": float(world._clear_tol),
        **grid,
    }, ""


def _no_grid() -> Arrays:
    return {
        "use_grid": False,
        "grid_blocked": np.zeros((1, 1), dtype=bool),
        "grid_origin": np.zeros(2),
        "grid_mpp": 1.0,
    }


def goal_arrays(problem: Problem, weight: float) -> tuple[Arrays | None, str]:
    """Goal test and heuristic: ball or box gap; scaled gap, speed-aware or bang-bang time."""
    from locopower.planning.core.objectives import DoubleIntegratorTimeObjective, TimeObjective

    goal, obj, model = problem.goal, problem.objective, problem.model
    out: Arrays = {
        "goal_c": np.zeros(2),
        "goal_r": 0.0,
        "bdims": np.zeros(1, dtype=np.int64),
        "bc": np.zeros(1),
        "bt": np.zeros(1),
        "speed_dim": 0,
    }
    ball = goal.box_tolerance is None and goal.radius is not None
    pos = tuple(model.position_dims)
    if ball:
        if pos != (0, 1):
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
    if type(obj) is DoubleIntegratorTimeObjective:
        xg, vg, dx, dv = obj._goal_band(goal)
        if not (math.isfinite(dx) and math.isfinite(dv)):
            return None, "the double integrator's heuristic needs finite goal tolerances"
        hpar = [float(xg - dx), float(xg + dx), float(vg - dv), float(vg + dv)]
        out.update(hmode=2, hpar=np.array([*hpar, obj.max_accel_mps2, weight]))
        return out, ""
    if type(obj) is TimeObjective and obj.speed_dim is not None:
        if not ball:
            return None, "the speed-aware time bound is compiled for ball goals only"
        out.update(
            hmode=1,
            hpar=np.array([obj.max_speed_mps, obj.max_accel_mps2, weight]),
            speed_dim=int(obj.speed_dim),
        )
        return out, ""
    scale_fn = getattr(obj, "goal_distance_scale", None)
    scale = scale_fn(goal, pos) if (scale_fn is not None and ball) else None
    if scale is None:
        return None, "the objective offers no goal-distance scale for this goal"
    h_scale = float(scale) * weight if weight != 1.0 else float(scale)
    out.update(hmode=0, hpar=np.array([h_scale, 1.0]))
    return out, ""


#: Kernel-table builders by registered robot name (:mod:`locopower.planning.models.registry`);
#: each returns ``(arrays, "")`` or ``(None, why the problem does not fit)``. A robot not listed
#: here is planned by the Python backend.
TABLE_BUILDERS = {
    "unicycle": unicycle_arrays,
    "xrl": xrl_arrays,
    "ackermann": ackermann_arrays,
    "double-integrator": double_integrator_arrays,
}
