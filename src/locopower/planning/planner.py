"""The planner facade: :func:`plan` validates a problem, picks the backend and runs it.

Data flows one way: a :class:`~locopower.planning.core.problem.Problem` and a
:class:`~locopower.planning.core.config.PlannerConfig` come in; the compiled backend
(:mod:`locopower.planning.backends.compiled`, numba, imported on first use) runs the search
when the problem fits its kernel (``backend="auto"`` or ``"compiled"``), else the Python search
(:mod:`locopower.planning.backends.python`); a
:class:`~locopower.planning.core.result.PlanResult` goes out. Neither backend imports this
module. The search rules are in the docstring of :mod:`locopower.planning.backends.python` and
in ``shared/spec/sbmpo.md``.
"""

from __future__ import annotations

import gc
import time

from locopower.errors import LocopowerError
from locopower.planning.backends.python import search as python_search
from locopower.planning.core.config import BACKENDS, PlannerConfig, grid_resolution_why
from locopower.planning.core.problem import Problem
from locopower.planning.core.result import PlannerStatus, PlanResult, SearchOutcome

__all__ = ["BACKENDS", "PlannerConfig", "PlannerStatus", "SBMPOPlanner", "plan"]


class SBMPOPlanner:
    """SBMPO search with a fixed :class:`PlannerConfig`; :meth:`solve` a :class:`Problem`."""

    def __init__(self, config: PlannerConfig) -> None:
        self.config = config

    def solve(self, problem: Problem) -> PlanResult:
        """Search; always returns a :class:`PlanResult` (never raises for bad problems).

        ``plan_time_s`` starts here, after the compiled backend's one-time load in this
        process (its modules and the ahead-of-time kernel, :func:`.compiled.backend.preload`;
        the first compiled result's note states it)."""
        cfg = self.config
        if cfg.backend != "python":
            from locopower.planning.backends.compiled import backend as compiled

            compiled.preload()
        t0 = time.perf_counter()
        model = problem.model
        n, m = problem.n_states, problem.n_controls
        names = (tuple(model.state_names), tuple(model.control_names))

        def fail(status, msg, start=None):
            return PlanResult.failed(
                status,
                msg,
                n,
                m,
                start=start,
                plan_time_s=time.perf_counter() - t0,
                state_names=names[0],
                control_names=names[1],
            )

        why = grid_resolution_why(cfg.grid_resolution, n, names[0])
        if why:
            return fail(PlannerStatus.INVALID_PARAMETERS, why)
        try:
            status, msg = problem.validate()
        except LocopowerError as exc:
            return fail(PlannerStatus.INVALID_PARAMETERS, f"problem check failed: {exc}")
        if status is not None:
            ok_start = problem.start.shape == (n,) and status is not PlannerStatus.INVALID_START
            return fail(status, msg, problem.start if ok_start else None)
        note = ""
        if cfg.backend != "python":
            from locopower.planning.backends.compiled import backend as compiled

            try:
                inputs, note = compiled.fit(problem, cfg)
            except compiled.CostQuantumError as exc:  # tabulated costs off the quantum
                return fail(PlannerStatus.INVALID_PARAMETERS, str(exc), problem.start)
            except LocopowerError as exc:  # e.g. the model refuses a control: Python reports it
                inputs, note = None, f"the kernel inputs could not be built ({exc})"
            if inputs is not None:
                return plan_result(problem, compiled.solve(problem, cfg, inputs, t0))
            if cfg.backend == "compiled":
                return fail(
                    PlannerStatus.INVALID_PARAMETERS,
                    f"backend='compiled' cannot solve this problem: {note}; use "
                    "backend='auto' or 'python'.",
                    problem.start,
                )
            note = f"compiled backend not used: {note}"
        # The search allocates many small containers and creates no reference cycles, so the
        # cyclic garbage collector would only rescan the growing vertex table (about 6 % of the
        # time on large searches); it is paused for the search and restored afterwards.
        gc_was_enabled = gc.isenabled()
        gc.disable()
        try:
            return plan_result(problem, python_search(problem, cfg, t0), note)
        except LocopowerError as exc:  # e.g. a model refusing a control or state mid-search
            return fail(
                PlannerStatus.INVALID_PARAMETERS,
                f"the search stopped on an input error: {exc}",
                problem.start,
            )
        finally:
            if gc_was_enabled:
                gc.enable()


def plan_result(problem: Problem, outcome: SearchOutcome, note: str = "") -> PlanResult:
    """The :class:`PlanResult` of a backend's search (the one place either backend's result is
    built): the outcome wrapped with the problem's names and ``note`` (why Python ran), else
    the outcome's own load note."""
    obj = problem.objective
    return PlanResult.of(
        outcome, problem.model, obj.name, obj.tie_break_name, note or outcome.load_note
    )


def plan(problem: Problem, config: PlannerConfig) -> PlanResult:
    """Solve ``problem`` with SBMPO under ``config``; see :class:`SBMPOPlanner`."""
    return SBMPOPlanner(config).solve(problem)
