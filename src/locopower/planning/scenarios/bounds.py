"""Lower bounds on a scenario's plan cost, and the gap of a plan to them (the scenario glue
of :mod:`locopower.planning.tradeoff.bound` and :mod:`locopower.planning.tradeoff.tradeoff_bound`,
whose module docstrings say why they are bounds).

- :func:`lower_bound`: distance ``L`` [m] (the path-length bound), energy ``L e_min`` [J],
  time: the time objective's heuristic at the start or ``L / v_max``;
- :func:`constrained_bound`: the same for a plan within a deadline or an energy budget (the
  energy-time chord of the control box);
- :func:`front_bounds`: per point of a Pareto front.

``gap_pct = 100 (cost - bound) / bound``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from locopower.planning.scenarios.running import build_objective
from locopower.planning.tradeoff.bound import path_length_bound
from locopower.planning.tradeoff.tradeoff_bound import chord, energy_within, time_within

__all__ = [
    "BOUND_SHARE",
    "bound_budget_s",
    "bound_work",
    "constrained_bound",
    "front_bounds",
    "lower_bound",
]


#: The share of a search's work its reported bound may take (:func:`bound_work`).
BOUND_SHARE = 0.1


def bound_work(expansions: int) -> float:
    """The work budget of a reported bound: :data:`BOUND_SHARE` of the search's
    ``expansions``, in the expansion-equivalents of
    :func:`~locopower.planning.tradeoff.visibility.shortest_path_bound` (one expansion of the
    compiled planner; each step of the bound charged from its measured cost with a margin,
    and not started when it does not fit). Counted in work, not seconds, so a plan reports
    the same bound on every run and machine; its first round, the straight line, always
    completes (microseconds when the budget allows nothing more)."""
    return BOUND_SHARE * float(expansions)


def bound_budget_s(outcome) -> float:
    """A time budget [s] of :data:`BOUND_SHARE` of ``outcome``'s search time (the plans'
    bounds use :func:`bound_work`; this one is for callers that want seconds)."""
    return BOUND_SHARE * float(outcome.result.plan_time_s)


def lower_bound(scenario, cost: str, outcome=None, time_budget_s: float | None = None,
                work_budget: float | None = None) -> dict[str, Any]:  # fmt: skip
    """``{"cost", "bound", "method", "value", "gap_pct"}`` for ``cost`` (energy, distance or
    time); ``value`` and ``gap_pct`` come from ``outcome`` (a
    :class:`~locopower.planning.scenarios.running.PlanOutcome`) when given and found.
    ``time_budget_s``, ``work_budget``: the path-length bound's budgets (``None``: exact; see
    :func:`~locopower.planning.tradeoff.bound.path_length_bound`)."""
    length, how = path_length_bound(scenario, time_budget_s, work_budget)
    if cost == "energy":
        if scenario.has_power_model:
            from locopower.planning.energy.bound import xrl_energy_per_metre_bound

            # the e_min of the energy objective's heuristic (XrlEnergyObjective's default)
            e_bound = xrl_energy_per_metre_bound(scenario.model.robot)
            e_min = e_bound.lower_j_per_m
            where = {
                "certified": "certified minimum over the control box",
                "grid": "minimum over the control box on a fine grid less a slope margin "
                "(physics model: not a proof)",
            }[e_bound.method]
        else:  # a robot whose own objective offers energy (e.g. legwheel)
            e_min = build_objective(scenario, "energy").energy_per_metre_min_j
            where = "cheapest energy per metre of the robot's modes"
        bound = length * e_min
        method = f"{how} x e_min {e_min:.4g} J/m ({where})"
    elif cost == "distance":
        bound = length
        method = how
    else:
        obj = build_objective(scenario, "time")
        bound = float(obj.heuristic(np.asarray(scenario.start, float), scenario.goal))
        method = "time heuristic at the start (straight line / top speed)"
        scale_fn = obj.goal_distance_scale
        scale = None if scale_fn is None else scale_fn(scenario.goal, scenario.model.position_dims)
        if scale is not None and length * float(scale) > bound:
            bound = length * float(scale)
            method = f"{how} / top speed {1.0 / float(scale):.4g} m/s"
    value = None
    if outcome is not None and outcome.result.found:
        value = {
            "energy": outcome.energy_j,
            "distance": outcome.distance_m,
            "time": outcome.duration_s,
        }[cost]
    gap = None
    if value is not None and bound > 0 and math.isfinite(bound):
        gap = 100.0 * (value - bound) / bound
    return {"cost": cost, "bound": bound, "method": method, "value": value, "gap_pct": gap}


def constrained_bound(scenario, minimised: str, constraint: str, limit: float, outcome=None,
                      time_budget_s: float | None = None,
                      work_budget: float | None = None) -> dict[str, Any]:  # fmt: skip
    """:func:`lower_bound`'s document for a constrained plan: ``minimised`` (energy or
    time) under ``constraint`` (``max_duration_s`` or ``max_energy_j``) ``<= limit``. With an
    XRL power model the bound is the trade-off chord's (the larger of it and the unconstrained
    bound; ``method`` says which); otherwise the unconstrained bound. ``time_budget_s``: the
    path-length bound's budget, as in :func:`lower_bound`."""
    doc = lower_bound(scenario, minimised, outcome, time_budget_s, work_budget)
    doc["constraint"], doc["limit"] = constraint, float(limit)
    pair = (minimised, constraint) in (("energy", "max_duration_s"), ("time", "max_energy_j"))
    if not (scenario.has_power_model and pair):
        return doc
    robot = scenario.model.robot  # the XRL model (the robots with a power model)
    length, how = path_length_bound(scenario, time_budget_s, work_budget)
    ends = chord(robot)
    t0, m0, t1, m1 = ends
    if minimised == "energy":
        bound = length * energy_within(limit / length, ends) if length > 0 else 0.0
        unit = f"x psi({limit:g} s / L) J/m"
    else:
        bound = length * time_within(limit / length, ends) if length > 0 else 0.0
        unit = f"x tau({limit:g} J / L) s/m"
    if not bound > doc["bound"]:
        return doc
    doc["bound"] = bound
    doc["method"] = (
        f"{how} {unit}: the energy-time chord of the control box from {m0:.4g} J/m at "
        f"{t0:.4g} s/m (top speed) to {m1:.4g} J/m at {t1:.4g} s/m (slowest), certified minima"
    )
    if math.isinf(bound):
        need = (f"at least L x {t0:.4g} s/m = {length * t0:.4g} s at top speed"
                if minimised == "energy" else
                f"at least L x {min(m0, m1):.4g} J/m = {length * min(m0, m1):.4g} J")  # fmt: skip
        doc["method"] = (
            f"{how}: no plan of any controls of the box meets {constraint} <= {limit:g} "
            f"(it needs {need}; certified)"
        )
    value = doc["value"]
    doc["gap_pct"] = (
        100.0 * (value - bound) / bound
        if value is not None and bound > 0 and math.isfinite(bound)
        else None
    )
    return doc


def front_bounds(scenario, durations_s, energies_j, time_budget_s: float | None = None,
                 work_budget: float | None = None):  # fmt: skip
    """Arrays ``(e_lb, t_lb)``: per point the least energy [J] within its duration and the
    least time [s] within its energy (the chord bounds, at least the unconstrained ones), for
    a front's points; ``nan`` where no bound applies. ``time_budget_s``: the path-length
    bound's budget, as in :func:`lower_bound` (one bound serves all the points)."""
    t = np.asarray(durations_s, float)
    e = np.asarray(energies_j, float)
    e0 = lower_bound(scenario, "energy", None, time_budget_s, work_budget)["bound"]
    t0 = lower_bound(scenario, "time", None, time_budget_s, work_budget)["bound"]
    e_lb = np.full(t.shape, e0, float)
    t_lb = np.full(e.shape, t0, float)
    if scenario.has_power_model:
        length, _ = path_length_bound(scenario, time_budget_s, work_budget)
        ends = chord(scenario.model.robot)
        if length > 0:
            e_lb = np.maximum(e_lb, [length * energy_within(x / length, ends) for x in t])
            t_lb = np.maximum(t_lb, [length * time_within(x / length, ends) for x in e])
    return np.where(e_lb > 0, e_lb, np.nan), np.where(t_lb > 0, t_lb, np.nan)
