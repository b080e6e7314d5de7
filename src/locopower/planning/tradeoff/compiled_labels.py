"""Compiled label search (numba: :mod:`locopower.planning.backends.compiled.label_kernel`)
with admissible pruning on both axes.

Used by :func:`locopower.planning.tradeoff.labels.label_search` when the problem fits: a robot
whose registry entry declares the closed-form arcs (``RobotSpec.kernel == "arcs"``: the XRL)
with objectives that declare their edge costs tabulable per control (``compiled_costs_why``), a
fixed control set, a :class:`~locopower.planning.core.world.PlanarWorld` of bounds, circles
and polygons (no occupancy image) and a ball goal on the position. Anything else runs the
Python label search.

Bounds (why pruning keeps the search exact on the lattice)
----------------------------------------------------------
Every edge ``j`` of the lattice is an arc of length ``L_j > 0`` with costs ``a_j, b_j``: rates
``x_j = b_j / L_j``, ``y_j = a_j / L_j`` per metre. A remaining path from a label to the goal
has length ``Lam >= d`` (``d``: the goal gap, or the visibility-graph distance; arcs are no
shorter than their chords). Then

- ``a_rem >= d min_j y_j`` and ``b_rem >= d min_j x_j`` (the per-axis bounds);
- with a remaining budget ``tau`` of ``b``: ``a_rem >= Lam psi(tau / Lam) >= d psi(tau / d)``,
  ``psi`` the lower convex envelope of the points ``(x_j, y_j)`` made non-increasing (``inf``
  below ``min x_j``). The first inequality is Jensen's (``psi`` convex, below every point,
  non-increasing); the second holds because ``Lam psi(tau / Lam)`` grows with ``Lam`` (its
  derivative is the envelope tangent's intercept, ``psi - s psi' >= psi >= 0``).

A label whose bound cannot meet the limit, or cannot beat the incumbent (a plan known to meet
the limit), has no completion that could be returned, so dropping it changes no answer on a
lattice whose cells hold one state (tested against the dynamic programme). With merging
(several states per cell) a dropped label also no longer dominates its cell's other labels,
so those are kept and searched: the answer is still a valid lattice plan that meets the limit,
and never worse than the incumbent. Merging also makes the answer depend on the order labels
meet in a cell, so pruning may change it: on problem E the planner's minimum-time route,
re-timed as the incumbent (:mod:`.incumbents`), beats the plan the search found without
incumbents at every deadline tried (e.g. 300 s: 3282.5 J against 3289.0 J), and the search with
it finds plans at least as cheap.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from locopower.planning.core.result import PlannerStatus, PlanResult, SearchOutcome

__all__ = ["KernelProblem", "envelope", "fit_xrl", "run_kernel", "world_table"]

_warm = False  # whether the kernel was compiled or loaded in this process

_STATUS = (
    PlannerStatus.FOUND,
    PlannerStatus.ITERATION_LIMIT,
    PlannerStatus.TIME_LIMIT,
    PlannerStatus.NO_PATH,
)


def envelope(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower convex envelope of the points ``(x, y)``, non-increasing part: vertices from the
    point of least ``x`` (least ``y`` among ties) to the point of least ``y`` (least ``x``
    among ties); ``x`` ascending, ``y`` descending. Beyond the last vertex the envelope is flat,
    before the first it is infinite."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    order = np.lexsort((y, x))
    pts = [(float(x[i]), float(y[i])) for i in order]
    hull: list[tuple[float, float]] = []
    for p in pts:
        if hull and p[0] == hull[-1][0]:
            continue  # same x, larger y (lexsort): never on the lower envelope
        while len(hull) >= 2:
            (x1, y1), (x2, y2) = hull[-2], hull[-1]
            if (x2 - x1) * (p[1] - y1) - (y2 - y1) * (p[0] - x1) <= 0:
                hull.pop()  # hull[-1] on or above the chord from hull[-2] to p
            else:
                break
        hull.append(p)
    k = int(np.argmin([q[1] for q in hull]))  # first vertex of least y: the envelope ends there
    hx = np.array([q[0] for q in hull[: k + 1]])
    hy = np.array([q[1] for q in hull[: k + 1]])
    return hx, hy


@dataclass(frozen=True, eq=False)
class KernelProblem:
    """Arrays for :func:`run_kernel` (built by :func:`fit_xrl`, or by hand in tests).

    ``body`` (b, K, 3): mode 0 body-frame offsets ``(dx, dy, dyaw)`` of every node (rotated by
    the parent's heading), mode 1 the XRL's ``(omega t, v t, 0)``; ``lengths_m`` (b,) each
    edge's path length [m] (> 0 for the rate bounds); ``ca``, ``cb`` (b,) edge costs.
    """

    start: np.ndarray
    mode: int
    body: np.ndarray
    arc_r: np.ndarray
    straight: np.ndarray
    lengths_m: np.ndarray
    ca: np.ndarray
    cb: np.ndarray
    inv_res: np.ndarray
    gridded: np.ndarray
    world: tuple  # a WorldTable (backends/compiled/kernel_types.py), see world_table
    goal_c: np.ndarray
    goal_r: float
    reach_m: float


def world_table(world):
    """The kernel's world (:func:`locopower.planning.backends.compiled.shared_tables.world_table`:
    bounds, inflated circles and polygons); ``None`` when the world declares none or has an
    occupancy image."""
    from locopower.planning.backends.compiled.shared_tables import world_table as table_of

    table, _ = table_of(world)
    return None if table is None or table.use_grid else table


def fit_xrl(problem, objective_a, objective_b, grid_resolution) -> KernelProblem | None:
    """Kernel arrays for an XRL problem, or ``None`` when it does not fit (see the module)."""
    from locopower.planning.core.config import grid_resolution_why
    from locopower.planning.core.kernel_spec import CompiledObjectiveProvider
    from locopower.planning.core.samplers import is_fixed
    from locopower.planning.models import robot_of

    model, sampler, goal = problem.model, problem.sampler, problem.goal
    spec = robot_of(model)
    if spec is None or spec.kernel != "arcs":  # the XRL's closed-form arcs (RobotSpec.kernel)
        return None
    for obj in (objective_a, objective_b):
        if not isinstance(obj, CompiledObjectiveProvider) or obj.edge_costs is None:
            return None
        if obj.compiled_costs_why(model):  # another model's, or costs beyond the control
            return None
    if not is_fixed(sampler):
        return None
    if not (goal.box_tolerance is None and goal.radius is not None):
        return None
    if tuple(model.position_dims) != (0, 1) or problem.n_states != 3:
        return None
    if grid_resolution_why(grid_resolution, 3):  # the kernel grids (x, y, yaw)
        return None
    world = world_table(problem.world)
    if world is None:
        return None
    from locopower.planning.backends.compiled.tables import xrl_edges

    u, d = sampler.samples(problem.start)
    u = np.asarray(u, float)
    d = np.asarray(d, float)
    edges = xrl_edges(model, problem.start, u, d)
    body = edges["body"][0]  # (b, K, 3): (omega t, v t, 0)
    edges0 = model.propagate_batch(problem.start, u, d)
    ca = np.asarray(objective_a.edge_costs(edges0, u, d), float)
    cb = np.asarray(objective_b.edge_costs(edges0, u, d), float)
    res = np.asarray(grid_resolution, float)
    inv = np.ones(3)
    inv[res > 0] = 1.0 / res[res > 0]
    return KernelProblem(
        start=np.asarray(problem.start, float).copy(),
        mode=1,
        body=np.ascontiguousarray(body),
        arc_r=np.ascontiguousarray(edges["arc_r"]),
        straight=np.array(edges["straight"], dtype=bool),
        lengths_m=body[:, -1, 1].copy(),
        ca=ca,
        cb=cb,
        inv_res=inv,
        gridded=res > 0,
        world=world,
        goal_c=np.asarray(goal.center, float)[[0, 1]].copy(),
        goal_r=float(goal.radius),
        reach_m=float(edges["reach_m"][0]),
    )


@dataclass(frozen=True, eq=False)
class KernelOutput:
    """Raw kernel output: status, goal label ids, statistics and the label table."""

    status: PlannerStatus
    goals: np.ndarray
    expansions: int
    labels: int
    pruned_by_bound: bool
    pruned_by_incumbent: bool
    states: np.ndarray
    a: np.ndarray
    b: np.ndarray
    parent: np.ndarray
    control: np.ndarray
    time_s: float


def run_kernel(
    kp: KernelProblem,
    *,
    first: bool,
    bound_b: float = math.inf,
    incumbent_a: float = math.inf,
    staircase: tuple[np.ndarray, np.ndarray] | None = None,
    rel_tolerance: float = 1e-9,
    max_expansions: int = 2_000_000,
    max_time_s: float = 120.0,
    use_bounds: bool = True,
    initial_capacity: int = 1 << 16,
) -> KernelOutput:
    """Run the kernel. ``first``: minimum ``a`` with ``b <= bound_b`` (prune against
    ``incumbent_a``); else the front with ``a`` = time (prune against ``staircase`` = known
    plans' ``(a, b)``, ``a`` ascending).
    ``use_bounds=False`` switches the envelope and incumbent pruning off (for tests);
    ``initial_capacity``: labels the kernel's arrays first hold (they grow on demand)."""
    from locopower.planning.backends.compiled import label_kernel as lk

    global _warm
    if not _warm:
        # First call in this process: numba compiles the kernel or loads it from its disk
        # cache; a run of one expansion does it here, outside the timed search.
        _warm = True
        run_kernel(kp, first=first, bound_b=bound_b, max_expansions=1, max_time_s=1e9)
    t0 = time.perf_counter()
    L = kp.lengths_m
    ok_rates = bool(np.all(L > 0) and np.all(np.isfinite(L)))
    if ok_rates:
        ya, yb = kp.ca / L, kp.cb / L
        rate_a, rate_b = float(ya.min()), float(yb.min())
        hx, hy = envelope(yb, ya) if first else envelope(ya, yb)
    else:
        rate_a = rate_b = 0.0
        hx = hy = np.zeros(1)
    joint = ok_rates and use_bounds
    l_min = float(L.min()) if (ok_rates and use_bounds) else 0.0
    l_max = float(L.max()) if (ok_rates and use_bounds) else 1.0
    if not use_bounds:
        incumbent_a = math.inf
    st_a, st_b = (np.zeros(0), np.zeros(0)) if staircase is None else staircase
    st_a, st_b = _staircase(np.asarray(st_a, float), np.asarray(st_b, float))
    out = lk.label_kernel(
        kp.start, int(kp.mode), kp.body[None], kp.arc_r, kp.straight, kp.ca, kp.cb, rate_a,
        rate_b, np.ascontiguousarray(hx), np.ascontiguousarray(hy), joint, kp.inv_res,
        kp.gridded, kp.world, kp.reach_m, kp.goal_c, kp.goal_r, l_min, l_max, bool(first),
        float(bound_b), float(incumbent_a), st_a, st_b, float(rel_tolerance),
        int(max_expansions), float(max_time_s), t0, int(initial_capacity),
    )  # fmt: skip
    st, goals, exp, nl, pb, pi, ls, la, lb, lpar, lctl = out
    return KernelOutput(
        _STATUS[int(st)],
        goals,
        int(exp),
        int(nl),
        bool(pb),
        bool(pi),
        ls,
        la,
        lb,
        lpar,
        lctl,
        time.perf_counter() - t0,
    )


def _staircase(ta: np.ndarray, tb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Non-dominated points of ``(ta, tb)``, ``ta`` ascending, ``tb`` descending."""
    if ta.size == 0:
        return np.zeros(0), np.zeros(0)
    order = np.lexsort((tb, ta))
    xs, ys = [], []
    for i in order:
        if not ys or tb[i] < ys[-1]:
            xs.append(float(ta[i]))
            ys.append(float(tb[i]))
    return np.array(xs), np.array(ys)


def plan_of(problem, kp: KernelProblem, ko: KernelOutput, end: int, obj_a, obj_b) -> PlanResult:
    """The :class:`PlanResult` of goal label ``end`` (re-propagated edge by edge)."""
    chain = []
    w = int(end)
    while w >= 0:
        chain.append(w)
        w = int(ko.parent[w])
    chain.reverse()
    idx = np.array([int(ko.control[w]) for w in chain[1:]], dtype=np.int64)
    return _plan(
        problem, kp, idx, ko.states[chain], float(ko.a[end]), float(ko.b[end]), ko.expansions,
        ko.labels, ko.time_s,
        f"goal reached; labels expanded: {ko.expansions} (compiled label search)", obj_a, obj_b,
    )  # fmt: skip


def plan_of_route(problem, kp: KernelProblem, idx: np.ndarray, obj_a, obj_b, message: str):
    """The :class:`PlanResult` of the route ``idx`` (control indices (n,) from the start),
    propagated edge by edge (for an incumbent the search did not beat)."""
    states = [np.asarray(problem.start, float)]
    dense = []
    for e in _edges(problem, states, idx):
        dense.append(e)
        states.append(e[-1])
    return _plan(
        problem, kp, np.asarray(idx, np.int64), np.array(states), float(kp.ca[idx].sum()),
        float(kp.cb[idx].sum()), 0, 0, 0.0, message, obj_a, obj_b, tuple(dense),
    )  # fmt: skip


def _edges(problem, states, idx):
    """Dense edge ``k`` (nodes, n) from ``states[k]`` with control ``idx[k]``, one at a time
    (``states`` may grow while this runs: :func:`plan_of_route` appends each edge's end).
    The whole control set is propagated (the model caches its per-set terms)."""
    u, d = problem.sampler.samples(problem.start)
    for k, j in enumerate(idx):
        yield problem.model.propagate_batch(states[k], u, d)[int(j)]


def _plan(problem, kp, idx, states, cost, tie, expansions, labels, time_s, message, obj_a, obj_b,
          dense=None):  # fmt: skip
    u, d = problem.sampler.samples(problem.start)
    u = np.asarray(u, float)
    d = np.asarray(d, float)
    if dense is None:
        dense = tuple(_edges(problem, states, idx))
    n, m = problem.n_states, problem.n_controls
    outcome = SearchOutcome(
        status=PlannerStatus.FOUND,
        states=np.asarray(states, float).reshape(len(idx) + 1, n),
        controls=u[idx].reshape(len(idx), m),
        durations_s=d[idx],
        edge_costs=kp.ca[idx].astype(float),
        cost=cost,
        tie_break_cost=tie,
        expansions=expansions,
        vertices=labels,
        generations=len(idx),
        plan_time_s=time_s,
        goal_reached=True,
        goal_distance=0.0,
        message=message,
        edges=dense,
        backend="compiled",
    )
    return PlanResult.of(outcome, problem.model, obj_a.name, obj_b.name)
