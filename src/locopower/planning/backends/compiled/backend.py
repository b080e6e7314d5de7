"""Optional compiled SBMPO backend (numba), used when a problem fits its kernel.

The kernel (:mod:`locopower.planning.backends.compiled.kernel`) runs the very search of
:mod:`locopower.planning.backends.python` (same ordering, tolerances, gates, limits and
partial-result rule) in machine code, for problems of this shape:

- model: a registered robot whose :class:`~locopower.planning.models.registry.RobotSpec`
  declares one of the kernel's edge generators (``kernel``: the unicycle's ``"body-frame"``,
  the XRL's ``"arcs"``, the Ackermann car's ``"car-shapes"``, the ``"double-integrator"``),
  fed by the model's own public methods (``body_frame_offsets``, ``arc_terms``,
  ``edge_shapes``, ``speed_limit_mps``);
- sampler: an :class:`~locopower.planning.core.samplers.ExplicitSampler` whose ``samples`` is the
  fixed one, so everything that depends on the controls only is computed once
  (:mod:`locopower.planning.backends.compiled.tables`);
- world and objective: objects that declare what the kernel needs
  (:mod:`locopower.planning.core.kernel_spec`): a world's ``compiled_world()`` (bounds, circles,
  polygons, an occupancy image; :class:`~locopower.planning.core.world.PlanarWorld` and
  :class:`~locopower.planning.core.world.FreeSpace` provide it), an objective's
  ``compiled_costs_why(model)`` (its edge and tie-break costs depend on the control only) and
  ``compiled_heuristic(...)`` (a scaled goal gap, the speed-aware time bound or the double
  integrator's bang-bang time; the distance, time, double-integrator and XRL objectives
  provide them);
- goal: a ball on the position ``(x, y)``, or a box with one or two finite tolerances.

Anything else is solved by the Python search; :func:`fit` says why (e.g. which declaration is
missing). Two kernels run the same source (:func:`kernel`, ``LOCOPOWER_KERNEL``): the one
built ahead of time (:mod:`.aot`, a C extension loaded without numba) when it is built for the
current sources, else numba's JIT, imported only when a fitting problem is solved (never at
package import); every result says which (``PlanResult.kernel``). The first JIT call in a
fresh environment compiles the kernel (about 10 s on 2 cores; numba caches it on disk, and a
later process
loads it in a fraction of a second). That one-time cost counts neither in ``plan_time_s`` nor
against ``max_time_s``; the first result's ``backend_note`` states it (:func:`warm_up` loads the
kernel ahead of time).

Round-off: the kernel repeats the models' operations in the same order (the car's and the
double integrator's bit for bit), but the unicycle's rotation is scalar arithmetic where Python
uses one matrix product (BLAS), the XRL's sines come from the C library rather than numpy, and
the car's speed/steering pairs that drift apart in the last bits are merged (see
:mod:`~locopower.planning.backends.compiled.tables`); states can then differ in the last bits,
so a grid key on a cell boundary may flip and the two backends may return different, equally
valid paths (the tests bound the effect: same status, same cost to 1e-9).
"""

from __future__ import annotations

import functools
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.problem import Problem
from locopower.planning.core.result import PlannerStatus, SearchOutcome

_STATUS = (
    PlannerStatus.FOUND,
    PlannerStatus.ITERATION_LIMIT,
    PlannerStatus.TIME_LIMIT,
    PlannerStatus.NO_PATH,
    PlannerStatus.GENERATION_LIMIT,
)

_warm = False  # whether the kernel was compiled or loaded in this process
_import_s = 0.0  # how long the first import of numba took [s]
_preloaded = False  # whether :func:`preload` ran in this process
_preload_s = 0.0  # how long it took [s], stated (once) by the next compiled result


class CostQuantumError(ConfigError):
    """A tabulated edge cost is not a whole multiple of ``PlannerConfig.cost_quantum``."""


@dataclass(frozen=True)
class KernelInputs:
    """What :func:`fit` hands to the kernel: ``args`` is ``(start, ModelTable, ObjectiveTable,
    GoalTable, WorldTable, SearchTable)`` (:mod:`.kernel_types`)."""

    controls: np.ndarray
    durations_s: np.ndarray
    args: tuple[Any, ...]
    import_s: float = 0.0  # numba's first import during this fit [s] (not search time)
    kernel: str = "jit"  # which kernel :func:`solve` runs: "aot" or "jit" (see :func:`kernel`)
    search: Any = None  # that kernel's ``search``
    note: str = ""  # e.g. that the ahead-of-time kernel is being built
    path_shapes: Any = None  # the model's edge shapes by state, for its path_edges (the car)

    def with_start(self, start: np.ndarray) -> KernelInputs:
        """These inputs for another start state (the tables shared)."""
        return KernelInputs(self.controls, self.durations_s, (start, *self.args[1:]),
                            self.import_s, self.kernel, self.search, self.note,
                            self.path_shapes)  # fmt: skip

    def with_kernel(self, search, kernel: str, note: str, import_s: float) -> KernelInputs:
        """These inputs for the kernel ``search`` of kind ``kernel`` (``dataclasses.replace``,
        three times faster: it runs on every plan)."""
        return KernelInputs(self.controls, self.durations_s, self.args, import_s, kernel,
                            search, note, self.path_shapes)  # fmt: skip


def _kernel_types():
    from locopower.planning.backends.compiled import kernel_types

    return kernel_types


def numba_available() -> tuple[bool, str]:
    """Whether numba can be imported, and why not (the first import's time is part of the
    one-time kernel load reported by :func:`solve`)."""
    global _import_s
    from locopower.planning.backends.compiled import cache

    if "numba" in sys.modules:
        try:
            cache.install()
        except ImportError as exc:  # pragma: no cover - a numba without the locator hook
            return False, str(exc)
        return True, ""
    t = time.perf_counter()
    try:
        import numba  # noqa: F401

        cache.install()  # the kernel's cache keyed by all its sources (see .cache)
    except ImportError as exc:  # pragma: no cover - numba is a dependency
        return False, f"numba is not installed or not usable ({exc})"
    _import_s = time.perf_counter() - t
    return True, ""


#: Environment variable choosing the kernel: ``auto`` (default: the ahead-of-time kernel when
#: it is built for the current sources, else the JIT kernel, and the ahead-of-time one is built
#: in the background), ``aot`` (build it now if needed; fail rather than use the JIT) or ``jit``
#: (never the ahead-of-time kernel, no build).
ENV_KERNEL = "LOCOPOWER_KERNEL"
#: ``0``: in ``auto`` mode, do not start a background build.
ENV_BUILD = "LOCOPOWER_KERNEL_BUILD"
KERNEL_MODES = ("auto", "aot", "jit")

_build_note: str | None = None  # what starting the background build said (once per process)
_warned: set[str] = set()  # the kernel notes already warned about in this process


def kernel() -> tuple[Any, str, str]:
    """The kernel ``search`` to run, its kind (``"aot"``/``"jit"``) and a note; or
    ``(None, "", why no kernel is usable)`` (the problem is then planned by Python)."""
    global _build_note
    mode = (os.environ.get(ENV_KERNEL) or "auto").strip().lower()
    if mode not in KERNEL_MODES:
        raise ConfigError(
            f"{ENV_KERNEL}={mode!r} is not one of {', '.join(KERNEL_MODES)}; unset it for auto."
        )
    note = ""
    if mode != "jit":
        from locopower.planning.backends.compiled import aot

        search, why = aot.load()
        if search is None and mode == "aot":
            try:
                aot.build()
            except aot.BuildError as exc:
                why = f"the ahead-of-time kernel cannot be built ({exc})"
                return None, "", f"{ENV_KERNEL}=aot but {why}"
            search, why = aot.load()
            if search is None:
                return None, "", why
        if search is not None:
            return search, "aot", ""
        if aot.extension_path().exists():  # present but unverified or unloadable: say why
            note = f"the ahead-of-time kernel is not used: {why}"
        if os.environ.get(ENV_BUILD, "1").strip() != "0" and _build_note is None:
            # Once per process; the plan that started it says so in its backend_note.
            _build_note = aot.start_background_build()
            note = f"{note}; {_build_note}" if note else _build_note
        if note and note not in _warned:  # each reason once per process, on stderr
            _warned.add(note)
            import logging

            building = "being built in the background" in note
            if building or "not a writable folder" in note or "is not used" in note:
                logging.getLogger(__name__).warning(
                    "locopower: %s (%s; %s=jit skips it).",
                    note,
                    "once, about 20 s of CPU; meanwhile the JIT kernel plans"
                    if building
                    else "the JIT kernel plans",
                    ENV_KERNEL,
                )
    ok, why = numba_available()
    if not ok:
        return None, "", why
    from locopower.planning.backends.compiled import kernel as jit_kernel

    return jit_kernel.search, "jit", note


def preload() -> None:
    """Once per process, before a plan's clock starts (the planner facade calls it): import
    the modules :func:`fit` and :func:`solve` use and load the ahead-of-time kernel (its
    stamp's check and the extension's import, where ``LOCOPOWER_KERNEL`` allows it), so that no
    ``plan_time_s`` includes these one-time costs, as none includes the JIT kernel's compile
    (:func:`solve`). The next compiled result's note states the time. Never raises: what
    fails here fails again, and is reported, in :func:`fit`."""
    global _preloaded, _preload_s
    if _preloaded:
        return
    _preloaded = True
    t = time.perf_counter()
    from locopower.planning.backends.compiled import kernel_types, shared_tables  # noqa: F401
    from locopower.planning.core import goal_distance, kernel_spec, search_rules  # noqa: F401

    if (os.environ.get(ENV_KERNEL) or "auto").strip().lower() in ("auto", "aot"):
        from locopower.planning.backends.compiled import aot

        aot.load()  # (kept: the plan's own lookup finds it loaded)
    _preload_s = time.perf_counter() - t


#: Kernel inputs kept per problem (in its ``__dict__``, under this name), one per config.
_FITS_SLOT = "_kernel_fits"
_MAX_FITS = 8  # configs per problem (a sweep over weights or limits re-plans one problem)


def fit(problem: Problem, config) -> tuple[KernelInputs | None, str]:
    """Kernel inputs for ``problem`` under ``config``, or ``(None, reason it does not fit)``.

    The tables are built once per problem and config (a :class:`Problem` and its parts are
    immutable, and the kernel only reads its inputs) and kept on the problem, so re-planning
    one problem costs the search only. A problem whose parts equal an earlier problem's in
    value, its start apart, takes that problem's tables with its own start
    (:func:`_shared_fit_key`): re-planning from new starts builds nothing. The kernel itself is
    looked up on every call (the ahead-of-time one may have been built since).
    """
    fits = problem.__dict__.setdefault(_FITS_SLOT, {})
    hit = fits.get(config)
    key = None
    if hit is None:
        from locopower.planning.backends.compiled import shared_tables as shared

        key = _shared_fit_key(problem, config)
        hit = shared.FITS.get(key)
        if hit is not None:
            start = np.asarray(problem.start, dtype=float).copy()
            hit = hit.with_start(start)
            fits[config] = hit
    if hit is not None:
        global _import_s
        search, kind, note = kernel()
        if search is None:
            return None, note
        import_s, _import_s = _import_s, 0.0
        return hit.with_kernel(search, kind, note, import_s), ""
    inputs, why = _fit(problem, config)
    if inputs is not None:
        if len(fits) >= _MAX_FITS:
            fits.clear()
        fits[config] = inputs
        if key is not None:  # (then ``shared`` was imported above)
            shared.FITS.put(key, inputs)
    return inputs, why


def _shared_fit_key(problem: Problem, config):
    """The value :func:`_fit`'s tables are built from, the start apart, or ``None`` (not
    shared): the config, the model, the fixed controls and durations, the world, the goal and
    the objective's declared value (``value_key``). Only for edge generators whose tables do not
    depend on the start (:data:`.shared_tables.START_FREE`) and samplers whose controls are
    fixed (an :class:`~locopower.planning.core.samplers.ExplicitSampler`'s own ``samples``)."""
    from locopower.planning.backends.compiled import shared_tables as shared
    from locopower.planning.core.samplers import is_fixed
    from locopower.planning.models import robot_of

    model, sampler = problem.model, problem.sampler
    spec = robot_of(model)
    if spec is None or spec.kernel not in shared.START_FREE or not is_fixed(sampler):
        return None
    okey = shared.objective_key(problem.objective)
    wkey = shared.world_key(problem.world, spec.planar)
    if okey is None or wkey is None:
        return None
    u, d = sampler.controls, sampler.durations_s
    return shared.hashed((config, okey, type(model), model, u.dtype.str, u.shape,
                          u.tobytes(), d.tobytes(), wkey, problem.goal))  # fmt: skip


def _fit(problem: Problem, config) -> tuple[KernelInputs | None, str]:
    """:func:`fit` without the per-problem cache."""
    from locopower.planning.backends.compiled import shared_tables as shared
    from locopower.planning.backends.compiled import tables as ki
    from locopower.planning.core.samplers import is_fixed
    from locopower.planning.models import robot_of

    model, sampler = problem.model, problem.sampler
    spec = robot_of(model)
    if spec is None:
        return None, f"model {type(model).__name__} is not a registered robot (no kernel tables)"
    if spec.kernel not in ki.TABLE_BUILDERS:
        return None, (
            f"robot {spec.name!r} declares no compiled edge generator (RobotSpec.kernel="
            f"{spec.kernel!r}; compiled: {', '.join(ki.TABLE_BUILDERS)}): no kernel tables"
        )
    obj = problem.objective
    why = shared.by_objective(
        "why", obj, (type(model), model), lambda: ki.objective_why(problem)
    )  # fmt: skip
    if why:
        return None, why
    if not is_fixed(sampler):
        return None, f"sampler {type(sampler).__name__} is not a fixed ExplicitSampler"
    expected = (0, 1) if spec.planar else (0,)
    if tuple(model.position_dims) != expected:
        return None, f"model position_dims are not {expected}"
    limits = _search_table(config)
    if limits is None:
        return None, "more than three gridded dimensions are not compiled"
    world, why = shared.world_table(problem.world, planar=spec.planar)
    if world is None:
        return None, why
    # With a cost quantum the heuristic stays unweighted (the weight follows the rounding).
    fold = float(config.heuristic_weight) if config.cost_quantum == 0 else 1.0
    goal, why = shared.goal_table(problem.goal, tuple(model.position_dims))
    if goal is None:
        return None, why
    speed_dims = ki.SPEED_DIMS[spec.kernel]
    h_key = (problem.goal, tuple(model.position_dims), fold, speed_dims)
    heuristic, why = shared.by_objective(
        "heuristic", obj, h_key, lambda: ki.heuristic_arrays(problem, fold, speed_dims)
    )
    if heuristic is None:
        return None, why
    global _import_s
    search, kind, note = kernel()
    if search is None:
        return None, note
    import_s, _import_s = _import_s, 0.0
    u, d = sampler.samples(problem.start)
    model_table, arrays, why = shared.model_table(spec.kernel, problem, u, d)
    if model_table is None:
        return None, why
    if limits.quantum > 0:
        c = np.asarray(arrays["c_edge"], dtype=float)
        bad = _quantum_violation(c.shape, c.tobytes(), limits.quantum)
        if bad:
            raise CostQuantumError(bad)
    kt = _kernel_types()
    objective = kt.make(
        kt.ObjectiveTable, c_edge=arrays["c_edge"], c_tie=arrays["c_tie"], **heuristic
    )
    tables = [model_table, objective, goal, world]  # (kt.TABLES order; then the limits)
    args = (np.asarray(problem.start, dtype=float).copy(), *tables, limits)
    return KernelInputs(
        controls=u,
        durations_s=d,
        args=args,
        import_s=import_s,
        kernel=kind,
        search=search,
        note=note,
        path_shapes=arrays.get("path_shapes"),
    ), ""


@functools.lru_cache(maxsize=64)
def _search_table(config):
    """The kernel's :class:`~.kernel_types.SearchTable` of ``config`` (grid slots, cost
    quantum, heuristic weight, limits), or ``None`` beyond three gridded dimensions. One per
    config (a frozen dataclass), shared by its plans: the kernel only reads it."""
    res = np.asarray(config.grid_resolution, dtype=float)
    gdims = np.flatnonzero(res > 0)
    if gdims.size > 3:
        return None
    slots = np.zeros(3, dtype=np.int64)
    slots[: gdims.size] = gdims
    inv_res = np.ones(3)
    inv_res[: gdims.size] = 1.0 / res[gdims]
    gridded = np.zeros(3, dtype=bool)
    gridded[: gdims.size] = True
    return _kernel_types().make(
        _kernel_types().SearchTable,
        gdims=slots,
        inv_res=inv_res,
        gridded=gridded,
        quantum=float(config.cost_quantum),
        h_weight=float(config.heuristic_weight),
        rtol=config.cost_rel_tolerance,
        max_exp=config.max_expansions,
        max_gen=config.max_generations,
        max_time=config.max_time_s,
    )


@functools.lru_cache(maxsize=256)
def _quantum_violation(shape: tuple[int, ...], costs: bytes, quantum: float) -> str:
    """:func:`~locopower.planning.core.search_rules.quantum_violation` of the float64 edge
    costs ``costs`` (their bytes: equal tables are checked once)."""
    from locopower.planning.core.search_rules import quantum_violation

    return quantum_violation(np.frombuffer(costs, dtype=float).reshape(shape), quantum)


def warm_up() -> bool:
    """Compile (or load from numba's disk cache) the kernel now, so that no later plan's
    ``plan_time_s`` includes it (with the ahead-of-time kernel: load it); ``False`` when no
    kernel is usable. Idempotent."""
    import math

    from locopower.planning.core.config import PlannerConfig
    from locopower.planning.core.interfaces import GoalRegion
    from locopower.planning.core.objectives import DistanceObjective
    from locopower.planning.core.samplers import ExplicitSampler
    from locopower.planning.core.world import FreeSpace
    from locopower.planning.models.unicycle import Unicycle

    if _warm:
        return True
    model = Unicycle()
    problem = Problem(
        model=model,
        start=np.zeros(3),
        goal=GoalRegion(center=(5.0, 0.0, 0.0), radius=0.5),
        world=FreeSpace(),
        objective=DistanceObjective((0, 1), length_fn=model.edge_lengths_m),
        sampler=ExplicitSampler(np.array([[1.0, 0.0]]), durations_s=1.0),
    )
    config = PlannerConfig(grid_resolution=(0.5, 0.5, math.pi / 8), backend="compiled")
    inputs, _ = fit(problem, config)
    if inputs is None:
        return False
    solve(problem, config, inputs, time.perf_counter())
    return _warm or inputs.kernel == "aot"  # (the built kernel needs no warm-up)


def _kernel_cached(kernel) -> bool:
    """Whether numba's on-disk cache already holds the compiled search (index file present)."""
    import os

    folder = Path(kernel.__file__).parent / "__pycache__"
    env = os.environ.get("NUMBA_CACHE_DIR")
    places = [folder] + ([Path(env)] if env else [])
    return any(next(p.rglob("kernel.search-*.nbi"), None) for p in places if p.is_dir())


def _dense_edges(model, parents, u, d, idx, path_shapes) -> tuple[np.ndarray, ...]:
    """The path's dense edges (:attr:`PlanResult.edges`, built on first use): from the states
    ``parents`` ``(E, n)`` under controls ``idx`` ``(E,)`` of ``u, d``."""
    if model.path_edges is not None:  # all edges at once (the chosen controls only)
        extra = {} if path_shapes is None else {"shapes": path_shapes}
        return tuple(model.path_edges(parents, u, d, idx, **extra))
    return tuple(model.propagate_batch(s, u, d)[j] for s, j in zip(parents, idx, strict=True))


def solve(problem: Problem, config, inputs: KernelInputs, t0: float) -> SearchOutcome:
    """Run the kernel on ``inputs`` (from :func:`fit`): the search's :class:`SearchOutcome`."""
    t_setup0 = time.perf_counter()
    from locopower.planning.core.goal_distance import goal_distance_fn
    from locopower.planning.core.search_rules import end_vertex, reached_message, vertex_chain

    model, goal = problem.model, problem.goal
    m = problem.n_controls
    global _warm, _preload_s
    setup_s = 0.0
    pre_s, _preload_s = _preload_s, 0.0  # (before the plan's clock: not in plan_time_s)
    search = inputs.search
    from locopower.planning.backends.compiled import workspace
    from locopower.planning.backends.compiled.kernel_types import KernelOutput, Workspace

    if inputs.kernel == "jit" and not _warm:
        from locopower.planning.backends.compiled import kernel

        # First call in this process: compile (or load numba's on-disk cache) with an empty
        # run. That one-time cost counts neither in plan_time_s nor against max_time_s; the
        # result's backend_note states it.
        if not _kernel_cached(kernel):
            import logging

            logging.getLogger(__name__).warning(
                "locopower: compiling the SBMPO planner kernel (first use only, about 10 s; "
                "numba caches it on disk)."
            )
        tc = time.perf_counter()
        # (One expansion without children, and a finite time limit: the clock is read too.)
        *head, limits = inputs.args  # (start and the problem's tables; then the limits)
        ws = workspace.take(head[0].shape[0])
        ws = search(*head, limits._replace(max_exp=1, max_gen=0, max_time=1e300), tc, ws)[-1]
        workspace.give(Workspace(*ws))
        t_limit0 = time.perf_counter()  # (numba's import and the load excluded too)
        setup_s = t_limit0 - t_setup0 + inputs.import_s
        _warm = True
    else:
        t_limit0 = t0
    # The search's arrays: kept from an earlier search in this process where there is one
    # (.workspace), and kept for the next one (a search that raises never gives them back).
    # The vertex arrays below are views of it: everything the outcome keeps is a copy.
    out = KernelOutput(*search(*inputs.args, t_limit0, workspace.take(inputs.args[0].shape[0])))
    ws = Workspace(*out.workspace)
    st, found, expansions, max_depth = out.status, out.found, out.expansions, out.max_depth
    nv = int(out.nv)
    vs, vg, vtb, vpar, vctl, vce, vgoal = (
        ws.vs[:nv], ws.vg[:nv], ws.vtb[:nv], ws.vpar[:nv], ws.vctl[:nv], ws.vce[:nv],
        ws.vgoal[:nv],
    )  # fmt: skip
    gl = ws.goals[: int(out.ngl)]
    status = _STATUS[int(st)]
    if found >= 0:  # the kernel chose the goal vertex and traced its path (search_rules' rules)
        end, best_d, message, chain = int(out.end), 0.0, reached_message(int(expansions)), out.path
    else:
        end, best_d, message = end_vertex(
            status, config, int(expansions), int(found), gl.tolist(), vgoal, vg, vtb,
            lambda: goal_distance_fn(goal, model.position_dims)(vs), lambda: vg,
        )  # fmt: skip
        chain = np.asarray(vertex_chain(end, vpar), dtype=np.int64)
    u, d = inputs.controls, inputs.durations_s  # (float arrays, from the sampler)
    steps = chain[1:]
    idx = vctl[steps]  # each edge's control
    # (each step's parent is the chain's vertex before it; fancy indexing copies)
    dense = functools.partial(_dense_edges, model, vs[chain[:-1]], u, d, idx, inputs.path_shapes)
    outcome = SearchOutcome(
        status=status,
        states=vs[chain],
        controls=u[idx].reshape(len(idx), m),
        durations_s=d[idx],
        edge_costs=vce[steps],
        cost=float(vg[end]),
        tie_break_cost=float(vtb[end]),
        expansions=int(expansions),
        vertices=int(vs.shape[0]),
        generations=int(max_depth),
        plan_time_s=time.perf_counter() - t0 - setup_s,
        goal_reached=bool(vgoal[end]),
        goal_distance=best_d,
        message=message,
        edges=dense,
        backend="compiled",
        kernel=inputs.kernel,
        load_note=_load_note(setup_s + pre_s, inputs.note),
    )
    workspace.give(ws, nv)  # (after the last use of its views)
    return outcome


def _load_note(load_s: float, note: str) -> str:
    """The result's note on the backend's first load in this process (``load_s`` [s], 0:
    none) and ``note``."""
    if not (load_s or note):
        return ""
    loaded = (
        f"the compiled kernel was loaded in {load_s:.2g} s (first use in this process; not "
        "counted in plan_time_s)"
        if load_s
        else ""
    )
    return "; ".join(x for x in (loaded, note) if x)


__all__ = [
    "CostQuantumError",
    "KernelInputs",
    "fit",
    "numba_available",
    "preload",
    "solve",
    "warm_up",
]
