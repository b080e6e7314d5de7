"""Optional compiled SBMPO backend (numba), used when a problem fits its kernel.

The kernel (:mod:`locopower.planning._sbmpo_kernel`) runs the very search of
:mod:`locopower.planning.sbmpo` (same ordering, tolerances, gates, limits and partial-result
rule) in machine code, for problems of this shape:

- model: :class:`~locopower.planning.models.Unicycle` or
  :class:`~locopower.planning.models.xrl.XrlSystemModel` (exact classes);
- sampler: an :class:`~locopower.planning.samplers.ExplicitSampler` whose ``samples`` is the
  fixed one, so everything that depends on the controls only is computed once by the model's
  own cached routines: the unicycle's body-frame offsets (rotated and translated per expansion
  inside the kernel), the XRL's arc terms ``omega t``, ``v t`` and ``v / omega``;
- world: :class:`~locopower.planning.world.PlanarWorld` of bounds, circles and polygons (no
  occupancy image), or :class:`~locopower.planning.world.FreeSpace`;
- goal: a ball on the position ``(x, y)`` (no box);
- objective, unicycle: :class:`~locopower.planning.objectives.DistanceObjective` with the exact
  arc length ``Unicycle.edge_lengths_m``, or :class:`~locopower.planning.objectives.TimeObjective`
  without the speed-aware bound, tie-break ``"time"`` or ``"none"``; XRL: the energy, distance
  or time objectives of :mod:`locopower.planning.energy` (every edge and tie-break cost is
  constant per control), with their goal-distance-scaled heuristics.

Anything else is solved by the Python search; :func:`fit` says why. numba is imported only when
a fitting problem is solved (never at package import). The first call in a fresh environment
compiles the kernel (about 10 s on 2 cores; numba caches it on disk, and a later process
loads it in a fraction of a second). That one-time cost is included in the first result's
``plan_time_s`` but does not count against ``max_time_s``.

Round-off: the kernel repeats the models' operations in the same order, but the unicycle's
rotation is scalar arithmetic where Python uses one matrix product (BLAS), and the XRL's sines
come from the C library rather than numpy; states can differ in the last bits, so a grid key on
a cell boundary may flip and the two backends may then return different, equally valid paths
(the tests bound the effect: same status, same cost to 1e-9).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from locopower.planning.problem import Problem
from locopower.planning.result import PlannerStatus, PlanResult

_STATUS = (
    PlannerStatus.FOUND,
    PlannerStatus.ITERATION_LIMIT,
    PlannerStatus.TIME_LIMIT,
    PlannerStatus.NO_PATH,
    PlannerStatus.GENERATION_LIMIT,
)

_warm = False  # whether the kernel was compiled or loaded in this process


@dataclass(frozen=True)
class KernelInputs:
    """Arrays and scalars handed to the kernel (built by :func:`fit`)."""

    controls: np.ndarray
    durations_s: np.ndarray
    args: tuple[Any, ...]


def numba_available() -> tuple[bool, str]:
    """Whether numba can be imported, and why not."""
    try:
        import numba  # noqa: F401
    except ImportError as exc:  # pragma: no cover - numba is a dependency
        return False, f"numba is not installed ({exc})"
    return True, ""


def fit(problem: Problem, config) -> tuple[KernelInputs | None, str]:
    """Kernel inputs for ``problem`` under ``config``, or ``(None, reason it does not fit)``."""
    from locopower.planning.energy import (
        XrlDistanceObjective,
        XrlEnergyObjective,
        XrlTimeObjective,
    )
    from locopower.planning.models.unicycle import Unicycle
    from locopower.planning.models.xrl import XrlSystemModel
    from locopower.planning.objectives import (
        DistanceObjective,
        TimeObjective,
        duration_fn,
        zero_fn,
    )
    from locopower.planning.samplers import ExplicitSampler
    from locopower.planning.world import FreeSpace, PlanarWorld

    model, goal, world, sampler, obj = (
        problem.model,
        problem.goal,
        problem.world,
        problem.sampler,
        problem.objective,
    )
    if type(model) not in (Unicycle, XrlSystemModel):
        return None, f"model {type(model).__name__} is not the Unicycle or XrlSystemModel"
    if not isinstance(sampler, ExplicitSampler) or type(sampler).samples is not (
        ExplicitSampler.samples
    ):
        return None, f"sampler {type(sampler).__name__} is not a fixed ExplicitSampler"
    if type(world) is PlanarWorld:
        if world.occupancy is not None:
            return None, "world has an occupancy image"
    elif type(world) is not FreeSpace:
        return None, f"world {type(world).__name__} is not a PlanarWorld or FreeSpace"
    if goal.radius is None or goal.box_tolerance is not None:
        return None, "goal is not a ball on position (box tolerances are not compiled)"
    if tuple(model.position_dims) != (0, 1):
        return None, "model position_dims are not (0, 1)"
    if type(model) is Unicycle:
        if type(obj) is DistanceObjective:
            if obj._length != model.edge_lengths_m:
                return None, "DistanceObjective length_fn is not the model's exact edge_lengths_m"
        elif type(obj) is TimeObjective:
            if obj.speed_dim is not None:
                return None, "TimeObjective with the speed-aware bound is not compiled"
        else:
            return None, f"objective {type(obj).__name__} is not Distance or Time"
        if obj._tie not in (duration_fn, zero_fn):
            return None, f"tie-break {obj.tie_break_name!r} depends on edge states (not compiled)"
        if tuple(obj.position_dims) != (0, 1):
            return None, "objective position_dims are not (0, 1)"
    elif type(obj) not in (XrlEnergyObjective, XrlDistanceObjective, XrlTimeObjective):
        return None, f"objective {type(obj).__name__} is not an XRL energy/distance/time one"
    elif obj.model is not model:
        return None, "the XRL objective belongs to another model"
    scale = obj.goal_distance_scale(goal, (0, 1))
    if scale is None:
        return None, "the objective offers no goal-distance scale for this goal"
    ok, why = numba_available()
    if not ok:
        return None, why

    u, d = sampler.samples(problem.start)
    b = u.shape[0]
    if type(model) is Unicycle:
        mode = 0
        flat, shape, dmin, dmax, reach = model._body_frame(u, d)
        body = np.asarray(flat, dtype=float).reshape(shape)
        arc_r, straight = np.zeros((b, 2)), np.zeros(b, dtype=bool)
    else:  # XRL arcs; every per-control cost of the XRL objectives depends on the control only
        mode, dmin, dmax = 1, 0.0, 0.0
        wt, straight, r, neg_r, dist, shape = model._batch_pieces(u, d)
        body = np.zeros(shape)
        body[..., 0] = wt
        body[..., 1] = dist
        arc_r = np.concatenate([r, neg_r], axis=1)
        straight = np.zeros(b, bool) if straight is None else np.asarray(straight).reshape(b)
        reach = float(model.reach_m(problem.start, u, d))
    edges0 = model.propagate_batch(problem.start, u, d)
    c_edge = np.ascontiguousarray(obj.edge_costs(edges0, u, d), dtype=float)
    c_tie = np.ascontiguousarray(obj.tie_break_costs(edges0, u, d), dtype=float)
    res = np.asarray(config.grid_resolution, dtype=float)
    gridded = res > 0
    inv_res = np.where(gridded, 1.0 / np.where(gridded, res, 1.0), 1.0)
    polys = world.polygons if type(world) is PlanarWorld else ()
    pv = [np.asarray(poly.vertices, dtype=float) for poly in polys]
    pverts = np.concatenate(pv) if pv else np.zeros((0, 2))
    poff = np.cumsum([0] + [len(v) for v in pv]).astype(np.int64)
    if type(world) is PlanarWorld:
        use_bounds = world.bounds_m is not None
        bounds = np.asarray(world.bounds_m if use_bounds else (0.0, 0.0, 0.0, 0.0), float)
        body_r = float(world.body_radius_m)
        circles = np.ascontiguousarray(np.stack([world._cx, world._cy, world._cr2], axis=1))
        discs = np.asarray(world._discs, dtype=float).reshape(-1, 3)
        pbounds = np.asarray(world._poly_bounds, dtype=float).reshape(-1, 3)
        clear_tol = float(world._clear_tol)
    else:
        use_bounds, bounds, body_r = False, np.zeros(4), 0.0
        circles, discs, clear_tol = np.zeros((0, 3)), np.zeros((0, 3)), 0.0
        pbounds = np.zeros((0, 3))
    w_h = float(config.heuristic_weight)
    h_scale = float(scale) * w_h if w_h != 1.0 else float(scale)
    goal_c = np.asarray(goal.center, dtype=float)[[0, 1]]
    args = (
        np.asarray(problem.start, dtype=float).copy(),
        mode,
        np.ascontiguousarray(body),
        np.ascontiguousarray(arc_r, dtype=float),
        np.ascontiguousarray(straight, dtype=bool),
        float(dmin),
        float(dmax),
        float(reach),
        c_edge,
        c_tie,
        inv_res,
        gridded,
        use_bounds,
        bounds,
        body_r,
        circles,
        np.ascontiguousarray(discs),
        np.ascontiguousarray(pverts),
        poff,
        np.ascontiguousarray(pbounds),
        clear_tol,
        goal_c,
        float(goal.radius),
        h_scale,
        float(config.cost_rel_tolerance),
        int(config.max_expansions),
        int(config.max_generations),
        float(config.max_time_s),
    )
    return KernelInputs(controls=u, durations_s=d, args=args), ""


def _kernel_cached(kernel) -> bool:
    """Whether numba's on-disk cache already holds the compiled search (index file present)."""
    import os

    folder = Path(kernel.__file__).parent / "__pycache__"
    env = os.environ.get("NUMBA_CACHE_DIR")
    places = [folder] + ([Path(env)] if env else [])
    return any(next(p.rglob("_sbmpo_kernel.search-*.nbi"), None) for p in places if p.is_dir())


def solve(problem: Problem, config, inputs: KernelInputs, t0: float) -> PlanResult:
    """Run the kernel on ``inputs`` (from :func:`fit`) and build the :class:`PlanResult`."""
    from locopower.planning import _sbmpo_kernel as kernel
    from locopower.planning.fastpaths import goal_distance_fn
    from locopower.planning.sbmpo import (
        best_goal_vertex,
        closest_vertex,
        limit_message,
        vertex_chain,
    )

    model, goal = problem.model, problem.goal
    n, m = problem.n_states, problem.n_controls
    global _warm
    if not _warm:
        # First call in this process: compile (or load numba's on-disk cache) with an empty
        # run. That one-time cost counts in plan_time_s but not against max_time_s.
        if not _kernel_cached(kernel):
            logging.getLogger(__name__).warning(
                "locopower: compiling the SBMPO planner kernel (first use only, about 10 s; "
                "numba caches it on disk)."
            )
        tc = time.perf_counter()
        # (One expansion without children, and a finite time limit: the clock is read too.)
        kernel.search(*inputs.args[:-3], 1, 0, 1e300, tc)
        t_limit0 = time.perf_counter()  # (numba's import and the load excluded too)
        _warm = True
    else:
        t_limit0 = t0
    st, found, expansions, max_depth, vs, vg, vtb, vpar, vctl, vce, vgoal, gl = kernel.search(
        *inputs.args, t_limit0
    )
    status = _STATUS[int(st)]
    rtol = config.cost_rel_tolerance
    best_d = 0.0
    if found >= 0:
        end = best_goal_vertex(gl.tolist(), vgoal, vg, vtb, int(found), rtol)
        message = f"goal reached after {expansions} expansions"
    else:
        dist = goal_distance_fn(goal, model.position_dims)(vs)
        end = closest_vertex(dist, vg)
        best_d = float(dist[end])
        message = limit_message(status, config, best_d)
    chain = vertex_chain(end, vpar)
    u, d = inputs.controls, inputs.durations_s
    idx = np.asarray([int(vctl[w]) for w in chain[1:]], dtype=np.int64)
    dense = tuple(model.propagate_batch(vs[int(vpar[w])], u, d)[int(vctl[w])] for w in chain[1:])
    return PlanResult(
        status=status,
        states=vs[chain].reshape(len(chain), n),
        controls=np.asarray(u, dtype=float)[idx].reshape(len(idx), m),
        durations_s=np.asarray(d, dtype=float)[idx],
        edge_costs=vce[chain[1:]].astype(float),
        cost=float(vg[end]),
        tie_break_cost=float(vtb[end]),
        expansions=int(expansions),
        vertices=int(vs.shape[0]),
        generations=int(max_depth),
        plan_time_s=time.perf_counter() - t0,
        goal_reached=bool(vgoal[end]),
        goal_distance=float(best_d if found < 0 else 0.0),
        message=message,
        state_names=tuple(model.state_names),
        control_names=tuple(model.control_names),
        objective_name=getattr(problem.objective, "name", ""),
        tie_break_name=getattr(problem.objective, "tie_break_name", ""),
        edges=dense,
        backend="compiled",
    )


__all__ = ["KernelInputs", "fit", "numba_available", "solve"]
