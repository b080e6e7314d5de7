"""Energy-time trade-off of a scenario: constrained plans (deadline, energy budget) and the
energy-time Pareto front, on the planner's lattice (the label search of
:mod:`locopower.planning.tradeoff.labels`); refinement of a scenario plan
(:mod:`locopower.planning.tradeoff.refine`). The scenario glue of ``planning/tradeoff/``, which
imports nothing of this folder.

- :func:`plan_within_duration`: the minimum-cost plan (energy with a power model, else the
  scenario's cost) that arrives within ``max_duration_s``.
- :func:`plan_within_energy`: the fastest plan whose motor energy is at most ``max_energy_j``
  (or the scenario battery's available energy).
- :func:`pareto_front`: every non-dominated (duration, energy) plan, fastest first.

No plan meeting a constraint is a *status* (``infeasible``), not an exception.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.result import PlannerStatus
from locopower.planning.scenarios.bounds import (
    bound_work,
    constrained_bound,
    front_bounds,
    lower_bound,
)
from locopower.planning.scenarios.loading import Scenario
from locopower.planning.scenarios.running import (
    PlanOutcome,
    build_objective,
    build_problem,
    outcome_of,
    planner_config,
    plot_outcomes,
)
from locopower.planning.tradeoff.labels import LabelSearchConfig, LabelSearchOutput, label_search

__all__ = [
    "ConstrainedOutcome",
    "ParetoFront",
    "label_config",
    "pareto_front",
    "plan_within_duration",
    "plan_within_energy",
    "refine_outcome",
]


def label_config(scenario: Scenario, max_time_s: float = 300.0) -> LabelSearchConfig:
    """The label search derived from the scenario's planner settings (its grid and tolerance;
    40 x its expansion limit, 2 000 000 labels where it sets none)."""
    cfg = planner_config(scenario)
    if scenario.planner.max_expansions is None:
        cfg = dataclasses.replace(cfg, max_expansions=50_000)  # 40 x: 2 000 000 labels
    return LabelSearchConfig.from_planner(cfg, expansion_factor=40, max_time_s=max_time_s)


def _status_of(out: LabelSearchOutput) -> str:
    if out.plans:
        return "found"
    if out.status is PlannerStatus.NO_PATH:
        return "infeasible" if out.pruned_by_bound else "no_path"
    return out.status.value


def scenario_argument(scenario: Scenario) -> str:
    """How the user names ``scenario`` on the command line, for hints: the file it was loaded
    from (as given), or the built-in scenario's name."""
    import shlex
    from importlib import resources
    from pathlib import Path

    builtin_dir = Path(str(resources.files("locopower.planning.scenarios"))).resolve()
    src = Path(scenario.source)
    if src.is_file() and builtin_dir not in src.resolve().parents:
        return shlex.quote(scenario.source)
    return shlex.quote(scenario.name)


@dataclass(frozen=True, eq=False)
class ConstrainedOutcome:
    """A constrained plan: ``status`` is ``found``, ``infeasible`` (no plan on the lattice meets
    the constraint), ``no_path`` (no plan at all) or a search limit; ``plan`` is ``None``
    unless found."""

    scenario: Scenario
    constraint: str
    limit: float
    minimised: str
    status: str
    plan: PlanOutcome | None
    search: LabelSearchOutput
    from_planner: bool = False  # the plan is a planner plan re-timed on its route (incumbent)

    @property
    def message(self) -> str:
        unit = "s" if self.constraint == "max_duration_s" else "J"
        if self.status == "found":
            src = (
                "a planner plan re-timed on its route meets the limit and no lattice plan beats it"
                if self.from_planner
                else "exact on the lattice, its cells merging states as the planner's do"
            )
            return (
                f"minimum-{self.minimised} plan with {self.constraint} <= {self.limit:g} {unit} "
                f"({src}; {self.search.expansions} labels expanded, {self.search.backend} "
                "label search)"
            )
        if self.status == "infeasible":
            return (
                f"infeasible: no plan on this lattice meets {self.constraint} <= {self.limit:g} "
                f"{unit}; relax the limit (see `locopower plan {scenario_argument(self.scenario)} "
                "--pareto` "
                "for the achievable trade-off)."
            )
        if self.status == "no_path":
            return "no path to the goal on this control set and grid, whatever the limit."
        return f"search stopped: {self.status} before a plan was confirmed."

    def to_dataframe(self):
        """The plan's table (:meth:`PlanOutcome.to_dataframe`); empty when not found."""
        import pandas as pd

        return pd.DataFrame() if self.plan is None else self.plan.to_dataframe()

    def plot(self, ax=None):
        """The plan on the map (the map alone when not found)."""
        if self.plan is not None:
            return self.plan.plot(ax=ax, label=f"{self.constraint} <= {self.limit:g}")
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        if self.scenario.world.plot is not None:
            self.scenario.world.plot(ax)
        ax.set_title(f"scenario {self.scenario.name}: {self.status}")
        return ax

    def summary(self) -> dict[str, Any]:
        """Status, constraint, limit, and the plan's summary keys (``None`` when not found)."""
        doc: dict[str, Any] = {
            "status": self.status,
            "constraint": self.constraint,
            "limit": self.limit,
            "minimised": self.minimised,
            "labels_expanded": self.search.expansions,
            "labels": self.search.labels,
            "search_time_s": self.search.search_time_s,
            "backend": self.search.backend,
            "from_planner": self.from_planner,
            "message": self.message,
        }
        if self.plan is not None:
            s = self.plan.summary()
            for k in ("energy_j", "distance_m", "duration_s", "edges", "cost", "objective"):
                doc[k] = s[k]
            if "battery" in s:
                doc["battery"] = s["battery"]
        else:
            for k in ("energy_j", "distance_m", "duration_s", "edges", "cost"):
                doc[k] = None
        doc["bound"] = constrained_bound(
            self.scenario, self.minimised, self.constraint, self.limit, self.plan,
            work_budget=bound_work(self.search.expansions),
        )  # fmt: skip
        return doc


def _time_objective(scenario: Scenario):
    return build_objective(scenario, "time")


def _planner_plans(scenario: Scenario, *costs: str) -> tuple:
    """The planner's unconstrained minimum-``cost`` plans that reached the goal: lattice
    plans, the label search's incumbents (re-timed on their routes to meet its limit)."""
    from locopower.planning.planner import plan

    out = []
    for c in dict.fromkeys(costs):
        r = plan(build_problem(scenario, c), planner_config(scenario, c))
        if r.found and r.goal_reached:
            out.append(r)
    return tuple(out)


def plan_within_duration(
    scenario: Scenario, max_duration_s: float, cost: str | None = None, **search_kw
) -> ConstrainedOutcome:
    """Minimum-``cost`` plan (default: energy with a power model, else the scenario's cost)
    whose duration is at most ``max_duration_s`` [s]."""
    if not (max_duration_s > 0 and math.isfinite(max_duration_s)):
        raise ConfigError(
            f"max_duration_s={max_duration_s!r} must be a positive finite duration [s]."
        )
    cost = cost or ("energy" if scenario.has_power_model else scenario.cost)
    if cost == "time":
        raise ConfigError(
            "a deadline on a minimum-time plan is a plain `plan --cost time`; pick --cost energy "
            "or distance with --max-duration-s."
        )
    problem = build_problem(scenario, cost)
    _check(problem)
    out = label_search(
        problem, problem.objective, _time_objective(scenario), label_config(scenario, **search_kw),
        mode="first", bound_b=float(max_duration_s),
        incumbents=_planner_plans(scenario, cost, "time"),
    )  # fmt: skip
    return _constrained(scenario, "max_duration_s", max_duration_s, cost, out)


def plan_within_energy(
    scenario: Scenario, max_energy_j: float | None = None, **search_kw
) -> ConstrainedOutcome:
    """Fastest plan whose motor energy is at most ``max_energy_j`` [J] (``None``: the scenario
    battery's available energy, :attr:`Battery.available_j`)."""
    if not scenario.has_power_model:
        raise ConfigError(
            f"an energy budget needs a power model; scenario {scenario.name!r} uses robot model "
            f"{scenario.model_name!r}. Use a scenario with robot model xrl."
        )
    if max_energy_j is None:
        if scenario.battery is None:
            raise ConfigError(
                f"scenario {scenario.name!r} has no battery; give --max-energy-j E [J]."
            )
        max_energy_j = float(scenario.battery.available_j)
    if not (max_energy_j > 0 and math.isfinite(max_energy_j)):
        raise ConfigError(f"max_energy_j={max_energy_j!r} must be a positive finite energy [J].")
    problem = build_problem(scenario, "time")
    _check(problem)
    out = label_search(
        problem, problem.objective, build_objective(scenario, "energy"),
        label_config(scenario, **search_kw), mode="first", bound_b=float(max_energy_j),
        incumbents=_planner_plans(scenario, "time", "energy"),
    )  # fmt: skip
    return _constrained(scenario, "max_energy_j", max_energy_j, "time", out)


def _check(problem) -> None:
    status, msg = problem.validate()
    if status is not None:
        raise ConfigError(f"scenario {problem.name!r}: planner status {status.value}: {msg}")


def _constrained(scenario, constraint, limit, minimised, out):
    plan = outcome_of(scenario, out.plans[0]) if out.plans else None
    return ConstrainedOutcome(
        scenario, constraint, float(limit), minimised, _status_of(out), plan, out,
        out.from_incumbent,
    )  # fmt: skip


# --- Pareto front ------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ParetoFront:
    """Non-dominated (duration, energy) plans of a scenario, fastest first (cheapest last)."""

    scenario: Scenario
    status: str
    points: tuple[PlanOutcome, ...]
    search: LabelSearchOutput

    def to_dataframe(self):
        """One row per front point: ``point, duration_s, energy_j, distance_m, edges`` and the
        gaps [%] of its energy to the least energy within its duration, and of its duration to
        the least time within its energy (:mod:`.tradeoff_bound`)."""
        import pandas as pd

        e = np.array([p.energy_j for p in self.points], dtype=float)
        t = np.array([p.duration_s for p in self.points], dtype=float)
        e_lb, t_lb = front_bounds(self.scenario, t, e, work_budget=self.bound_work)
        return pd.DataFrame(
            {
                "point": np.arange(len(self.points)),
                "duration_s": t,
                "energy_j": e,
                "distance_m": [p.distance_m for p in self.points],
                "edges": [p.result.n_edges for p in self.points],
                "energy_gap_pct": 100.0 * (e - e_lb) / e_lb,
                "duration_gap_pct": 100.0 * (t - t_lb) / t_lb,
            }
        )

    @property
    def bound_work(self) -> float:
        """The work budget of the front's path-length bound, from the label search's
        expansions as a single plan's (:func:`bound_work`; one bound serves every point)."""
        return bound_work(self.search.expansions)

    def to_dict(self) -> dict[str, Any]:
        return {
            "status": self.status,
            "points": self.to_dataframe().to_dict(orient="records"),
            "labels_expanded": self.search.expansions,
            "labels": self.search.labels,
            "search_time_s": self.search.search_time_s,
        }

    def pick(self, k: int = 3) -> list[int]:
        """Indices of ``k`` front points spread from fastest to cheapest (ends included)."""
        n = len(self.points)
        if n == 0:
            return []
        return sorted({round(i) for i in np.linspace(0, n - 1, min(k, n))})

    def plot(self, ax=None):
        """Energy [J] against duration [s] of the front points (a staircase)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 4))
        df = self.to_dataframe()
        ax.step(df["duration_s"], df["energy_j"], where="post", color="0.6", lw=1)
        ax.plot(df["duration_s"], df["energy_j"], "o", ms=4, label="Pareto-optimal plans")
        if len(df):
            t = np.linspace(float(df["duration_s"].min()), float(df["duration_s"].max()), 200)
            e_lb, _ = front_bounds(self.scenario, t, np.full(t.shape, np.nan),
                                   work_budget=self.bound_work)  # fmt: skip
            ax.plot(t, e_lb, "--", color="C3", lw=1,
                    label="lower bound: least energy within the duration")  # fmt: skip
        for i in self.pick():
            ax.annotate(str(i), (df["duration_s"][i], df["energy_j"][i]),
                        textcoords="offset points", xytext=(4, 4), fontsize=8)  # fmt: skip
        ax.set_xlabel("duration [s]")
        ax.set_ylabel("motor energy [J]")
        ax.set_title(f"scenario {self.scenario.name}: energy-time front ({len(df)} plans)")
        ax.legend(fontsize=8)
        return ax

    def plot_map(self, ax=None, k: int = 3):
        """A map with ``k`` front plans (fastest, ..., cheapest) coloured by power."""
        idx = self.pick(k)
        if not idx:
            raise ConfigError("the front is empty: no plan to draw.")
        labels = [
            f"#{i}: {self.points[i].duration_s:.4g} s, {self.points[i].energy_j:.4g} J" for i in idx
        ]
        return plot_outcomes([self.points[i] for i in idx], ax=ax, labels=labels,
                             styles=["-", "--", ":", "-."][: len(idx)] * 2)  # fmt: skip


def pareto_front(scenario: Scenario, **search_kw) -> ParetoFront:
    """The energy-time Pareto front of ``scenario`` on its lattice (see :mod:`.labels`); with
    the compiled search, seeded with the planner's minimum-time and minimum-energy plans
    re-timed on their routes (:mod:`.compiled_front`)."""
    if not scenario.has_power_model:
        raise ConfigError(
            f"the energy-time front needs a power model; scenario {scenario.name!r} uses robot "
            f"model {scenario.model_name!r}. Use a scenario with robot model xrl."
        )
    problem = build_problem(scenario, "time")
    _check(problem)
    out = label_search(
        problem, problem.objective, build_objective(scenario, "energy"),
        label_config(scenario, **search_kw), mode="front",
        incumbents=_planner_plans(scenario, "time", "energy"),
    )  # fmt: skip
    points = tuple(outcome_of(scenario, r) for r in out.plans)
    status = "found" if out.status is PlannerStatus.FOUND else out.status.value
    if not points and out.status is PlannerStatus.NO_PATH:
        status = "no_path"
    return ParetoFront(scenario, status, points, out)


# --- refinement --------------------------------------------------------------------------------
def refine_outcome(scenario: Scenario, outcome: PlanOutcome, cost: str | None = None,
                   time_budget_s: float = 0.5):  # fmt: skip
    """Refine a scenario plan (:func:`.refine.refine_plan`); returns ``(PlanOutcome, summary)``.

    The summary holds the lattice and refined cost, the improvement [%], the lower bound and
    the gaps [%] of both plans, the evaluations and the time used.
    """
    from locopower.planning.tradeoff.refine import refine_plan

    if scenario.model_name == "legwheel":
        raise ConfigError(
            f"--refine does not apply to scenario {scenario.name!r} (robot model legwheel): its "
            "controls hold a discrete action code (0 move, 1 spin, 2 switch) that a continuous "
            "refinement would blur, and its speeds change with the floor; drop --refine to get the "
            "lattice plan."
        )
    cost = cost or scenario.cost
    problem = build_problem(scenario, cost)
    r = refine_plan(problem, outcome.result, time_budget_s=time_budget_s, cost_name=cost)
    refined = outcome_of(scenario, r.plan) if r.improved else outcome
    work = bound_work(outcome.result.expansions)  # the plan's own bound's budget
    b0 = lower_bound(scenario, cost, outcome, work_budget=work)
    b1 = lower_bound(scenario, cost, refined, work_budget=work)
    summary = {
        "cost": cost,
        "lattice_cost": r.lattice_cost,
        "refined_cost": r.cost,
        "improved": r.improved,
        "improvement_pct": r.improvement_pct,
        "bound": b1["bound"],
        "bound_method": b1["method"],
        "lattice_gap_pct": b0["gap_pct"],
        "refined_gap_pct": b1["gap_pct"],
        "evaluations": r.evaluations,
        "refine_time_s": r.time_s,
        "message": r.message,
    }
    return refined, summary
