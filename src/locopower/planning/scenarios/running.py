"""Run a scenario: plan with a cost, compare minimum energy with minimum distance, battery and
recharging. This is what ``locopower plan`` calls; results have ``to_dict``, ``to_dataframe``
and ``plot(ax=None)``.

Summary keys of a plan: ``status, energy_j, distance_m, duration_s, expansions, vertices,
plan_time_s`` (plus ``cost``, ``objective``, ``tie_break``, ``goal_reached``, ``edges``,
``message``). ``energy_j`` is ``None`` for robots without a power model.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import GoalRegion
from locopower.planning.core.problem import Problem
from locopower.planning.core.result import PlanResult
from locopower.planning.energy.battery import BatteryCheck
from locopower.planning.energy.objectives import XrlEnergyObjective, make_objective
from locopower.planning.energy.recharge import LegPlan, RechargePlan, plan_with_recharging
from locopower.planning.models import get_robot
from locopower.planning.planner import PlannerConfig, plan
from locopower.planning.scenarios.loading import Scenario

SUMMARY_KEYS: tuple[str, ...] = (
    "status",
    "energy_j",
    "distance_m",
    "duration_s",
    "expansions",
    "vertices",
    "plan_time_s",
)


def build_objective(scenario: Scenario, cost: str | None = None, tie_break: str | None = None):
    """The objective for ``cost`` (default: the scenario's) with the scenario's tie-break rule:
    the energy objectives for a robot with a power model, else the registered robot's own."""
    cost = cost or scenario.cost
    tb = tie_break or scenario.tie_break
    model = scenario.model
    spec = get_robot(scenario.model_name)
    if spec.power_model:
        if tb == "none":
            raise ConfigError(
                f"tie_break 'none' is not offered for {scenario.model_name}; use time or energy."
            )
        return make_objective(cost, model, tb, scenario.power_limits)
    if cost == "energy" and not spec.energy_cost:
        raise ConfigError(
            f"cost 'energy' needs a power model; scenario {scenario.name!r} uses robot model "
            f"{scenario.model_name!r}. Use --cost distance or --cost time."
        )
    controls, _ = scenario.sampler.samples(scenario.start)
    return spec.objective(model, cost, tb, controls)


def build_problem(
    scenario: Scenario,
    cost: str | None = None,
    tie_break: str | None = None,
    *,
    start: np.ndarray | None = None,
    goal: GoalRegion | None = None,
) -> Problem:
    """The planning problem of ``scenario`` (optionally from another start or to another goal),
    with the scenario's heuristic (``planner.heuristic``)."""
    from locopower.planning.core.field_objective import with_heuristic

    goal = scenario.goal if goal is None else goal
    objective = with_heuristic(build_objective(scenario, cost, tie_break),
                               scenario.planner.heuristic, scenario.world, goal,
                               scenario.model)  # fmt: skip
    return Problem(
        model=scenario.model,
        start=scenario.start if start is None else start,
        goal=goal,
        world=scenario.world,
        objective=objective,
        sampler=scenario.sampler,
        name=scenario.name,
    )


def planner_config(scenario: Scenario, cost: str | None = None) -> PlannerConfig:
    """The scenario's planner settings as a :class:`PlannerConfig`, for plans with ``cost``
    (default: the scenario's; it selects the cost quantum)."""
    p = scenario.planner
    kw: dict[str, Any] = {
        "grid_resolution": p.resolution,
        "cost_quantum": p.quantum_for(cost or scenario.cost),
    }
    if p.max_expansions is not None:
        kw["max_expansions"] = p.max_expansions
    if p.max_generations is not None:
        kw["max_generations"] = p.max_generations
    if p.max_time_s is not None:
        kw["max_time_s"] = p.max_time_s
    return PlannerConfig(**kw)


# --- one plan ----------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PlanOutcome:
    """A plan of a scenario with its energy, distance, power profile and battery check.

    Attributes
    ----------
    scenario
        The scenario planned.
    result
        The planner's :class:`~locopower.planning.core.result.PlanResult`.
    energy_j
        Motor energy of the path [J] (``None`` without a power model).
    distance_m
        Path length [m].
    duration_s
        Path duration [s].
    edge_power_w
        Total power of each edge (N,) [W] (``None`` without a power model).
    battery
        Battery check of the path (``None`` without a battery in the scenario).
    """

    scenario: Scenario
    result: PlanResult
    energy_j: float | None
    distance_m: float
    duration_s: float
    edge_power_w: np.ndarray | None
    edge_left_w: np.ndarray | None
    edge_right_w: np.ndarray | None
    battery: BatteryCheck | None

    def summary(self) -> dict[str, Any]:
        """``status, energy_j, distance_m, duration_s, expansions, vertices, plan_time_s`` and
        ``cost, objective, tie_break, goal_reached, edges, message, backend, backend_note,
        kernel`` (the search implementation that ran, and why Python or how long the kernel
        load took; which compiled kernel: ``"aot"``, ``"jit"``, ``""`` for Python)."""
        r = self.result
        out = {
            "status": r.status.value,
            "energy_j": self.energy_j,
            "distance_m": self.distance_m,
            "duration_s": self.duration_s,
            "expansions": r.expansions,
            "vertices": r.vertices,
            "plan_time_s": r.plan_time_s,
            "cost": r.cost,
            "objective": r.objective_name,
            "tie_break": r.tie_break_name,
            "goal_reached": r.goal_reached,
            "edges": r.n_edges,
            "message": r.message,
            "backend": r.backend,
            "backend_note": r.backend_note,
            "kernel": r.kernel,
        }
        if self.battery is not None:
            out["battery"] = self.battery.to_dict()
            out["battery"]["max_range_m"] = max_range_m(self.scenario)
        return out

    def to_dataframe(self):
        """One row per vertex: time, state, the control leaving it, its duration, powers and
        energy, and the cumulative distance and energy."""
        df = self.result.to_dataframe()
        n_rows = len(df)
        pad = n_rows - self.result.n_edges

        def padded(a):
            return np.concatenate([np.asarray(a, float), np.full(pad, np.nan)])[:n_rows]

        lengths = _edge_lengths(self.scenario, self.result)
        df["edge_distance_m"] = padded(lengths)
        df["distance_to_here_m"] = np.concatenate([[0.0], np.cumsum(lengths)])[:n_rows]
        if self.edge_power_w is not None:
            e = self.edge_power_w * self.result.durations_s
            if self.edge_left_w is not None:
                df["left_power_w"] = padded(self.edge_left_w)
                df["right_power_w"] = padded(self.edge_right_w)
            df["total_power_w"] = padded(self.edge_power_w)
            df["edge_energy_j"] = padded(e)
            df["energy_to_here_j"] = np.concatenate([[0.0], np.cumsum(e)])[:n_rows]
        return df

    def plot(self, ax=None, *, colorbar: bool = True, label: str | None = None, cmap="viridis",
             norm=None):  # fmt: skip
        """Map with the path coloured by total power [W] (plain line without a power model)."""
        return plot_outcomes([self], ax=ax, colorbar=colorbar, labels=[label], cmap=cmap, norm=norm)


def _edge_lengths(scenario: Scenario, r: PlanResult) -> np.ndarray:
    if scenario.has_power_model:
        return scenario.model.speed_mps(r.controls) * r.durations_s if r.n_edges else np.zeros(0)
    dims = list(scenario.model.position_dims)
    out = []
    for e in r.edges:
        d = np.diff(np.asarray(e)[:, dims], axis=0)
        out.append(float(np.sqrt((d * d).sum(axis=1)).sum()))
    return np.asarray(out, dtype=float)


def outcome_of(scenario: Scenario, result: PlanResult) -> PlanOutcome:
    """Energy, distance, powers and battery check of a planner result on ``scenario``."""
    lengths = _edge_lengths(scenario, result)
    distance = float(lengths.sum())
    duration = float(np.sum(result.durations_s))
    power = left = right = None
    energy = None
    if scenario.has_power_model:
        if result.n_edges:
            power = scenario.model.total_power_w(result.controls)
            left, right = scenario.model.side_powers_w(result.controls)
        else:
            power = left = right = np.zeros(0)
        energy = float(np.sum(power * result.durations_s))
    elif get_robot(scenario.model_name).energy_cost:  # the model's own energy (e.g. legwheel)
        e = np.zeros(0)
        if result.n_edges:
            e = np.array([
                float(scenario.model.edge_energies_j(edge, u, d)[0])
                for edge, u, d in zip(result.edges, result.controls, result.durations_s,
                                      strict=True)
            ])  # fmt: skip
        power = np.divide(e, result.durations_s, out=np.zeros_like(e),
                          where=result.durations_s > 0)  # fmt: skip
        energy = float(e.sum())
    battery = None
    if scenario.battery is not None and energy is not None:
        battery = scenario.battery.check(energy if result.found else None)
    return PlanOutcome(scenario, result, energy, distance, duration, power, left, right, battery)


def plan_scenario(
    scenario: Scenario, cost: str | None = None, tie_break: str | None = None
) -> PlanOutcome:
    """Plan ``scenario`` with ``cost`` (default: the scenario's)."""
    result = plan(build_problem(scenario, cost, tie_break), planner_config(scenario, cost))
    return outcome_of(scenario, result)


# --- energy vs distance ------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Comparison:
    """Minimum-energy versus minimum-distance plan on the same map.

    ``energy_saving_pct = 100 (E_dist - E_energy) / E_dist`` and
    ``extra_distance_pct = 100 (D_energy - D_dist) / D_dist``.
    """

    energy: PlanOutcome
    distance: PlanOutcome

    @property
    def both_found(self) -> bool:
        return self.energy.result.found and self.distance.result.found

    @property
    def energy_saving_pct(self) -> float | None:
        """``None`` unless both plans reached the goal."""
        if not self.both_found:
            return None
        e, d = self.energy.energy_j, self.distance.energy_j
        if e is None or d is None or not (d > 0):
            return None
        return 100.0 * (d - e) / d

    @property
    def extra_distance_pct(self) -> float | None:
        """``None`` unless both plans reached the goal."""
        if not self.both_found:
            return None
        d = self.distance.distance_m
        if not (d > 0):
            return None
        return 100.0 * (self.energy.distance_m - d) / d

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": self.energy.scenario.name,
            "energy": self.energy.summary(),
            "distance": self.distance.summary(),
            "energy_saving_pct": self.energy_saving_pct,
            "extra_distance_pct": self.extra_distance_pct,
        }

    def to_dataframe(self):
        """Both paths, one row per vertex, with a ``plan`` column (``energy`` / ``distance``)."""
        import pandas as pd

        a = self.energy.to_dataframe().assign(plan="energy")
        b = self.distance.to_dataframe().assign(plan="distance")
        return pd.concat([a, b], ignore_index=True)

    def plot(self, ax=None):
        """Both paths on the map, coloured by power on one colour scale."""
        return plot_outcomes(
            [self.energy, self.distance],
            ax=ax,
            labels=["minimum energy", "minimum distance"],
            styles=["-", "--"],
        )


def compare_scenario(scenario: Scenario, tie_break: str | None = None) -> Comparison:
    """Plan minimum energy and minimum distance (``tie_break``, default fastest) on one map."""
    if not scenario.has_power_model:
        raise ConfigError(
            f"--compare needs a power model; scenario {scenario.name!r} uses robot model "
            f"{scenario.model_name!r} (use a scenario with robot model xrl; for robot model "
            "legwheel, --compare-modes)."
        )
    return Comparison(
        energy=plan_scenario(scenario, "energy"),
        distance=plan_scenario(scenario, "distance", tie_break),
    )


# --- battery range -----------------------------------------------------------------------------
def max_range_m(scenario: Scenario) -> float | None:
    """Upper bound [m] on the distance the starting charge covers: ``E_avail * eff / e_min``
    (open ground at the cheapest gait); ``None`` without a battery."""
    if scenario.battery is None or not scenario.has_power_model:
        return None
    e_min = XrlEnergyObjective(scenario.model).energy_per_metre_min_j
    return scenario.battery.range_m(e_min)


def reachable_goals_for(scenario: Scenario, goals_xy, goal_radius_m: float | None = None):
    """Which of ``goals_xy`` (g, 2) [m] the scenario's battery reaches from its start.

    Goals whose lower bound ``e_min * distance`` already exceeds the battery are not planned;
    the rest are planned with minimum energy. Returns one
    :class:`~locopower.planning.energy.battery.Reachability` per goal.
    """
    from locopower.planning.energy.battery import reachable_goals

    if scenario.battery is None or not scenario.has_power_model:
        raise ConfigError(
            f"scenario {scenario.name!r} needs robot model xrl and a 'battery:' section for a "
            "range query."
        )
    r = scenario.goal.radius if goal_radius_m is None else float(goal_radius_m)
    cfg = planner_config(scenario, "energy")

    def plan_energy(gxy):
        goal = GoalRegion(center=(gxy[0], gxy[1], 0.0), radius=r, angle_dims=(2,))
        res = plan(build_problem(scenario, "energy", goal=goal), cfg)
        return (outcome_of(scenario, res).energy_j if res.found else None), res.status.value

    e_min = XrlEnergyObjective(scenario.model).energy_per_metre_min_j
    start_xy = scenario.start[list(scenario.model.position_dims)]
    bounds = scenario.world.bounds_m
    return reachable_goals(
        scenario.battery, start_xy, goals_xy, r, e_min, plan_energy, bounds_m=bounds
    )


# --- recharging --------------------------------------------------------------------------------
def recharge_scenario(scenario: Scenario, backend: str = "auto") -> RechargePlan:
    """Plan from start to goal through the scenario's stations under its battery (min energy).

    ``backend`` is :attr:`PlannerConfig.backend` of every leg's plan (default ``"auto"``).
    """
    if scenario.battery is None or not scenario.stations:
        raise ConfigError(
            f"scenario {scenario.name!r} has no battery and stations; add 'battery:' and "
            "'stations:' sections to plan with recharging."
        )
    radius = scenario.goal.radius if scenario.goal.radius is not None else 0.0
    goal_xy = tuple(scenario.goal.center[d] for d in scenario.model.position_dims)
    cfg = dataclasses.replace(planner_config(scenario, "energy"), backend=backend)

    def plan_leg(state, target_xy, is_goal):
        goal = scenario.goal
        if not is_goal:
            goal = GoalRegion(
                center=(float(target_xy[0]), float(target_xy[1]), 0.0),
                radius=radius,
                angle_dims=(2,),
            )
        res = plan(build_problem(scenario, "energy", start=state, goal=goal), cfg)
        if not res.found:
            return None
        out = outcome_of(scenario, res)
        return LegPlan(
            out.energy_j, out.duration_s, out.distance_m, tuple(res.states[-1].tolist()), out
        )

    e_min = XrlEnergyObjective(scenario.model).energy_per_metre_min_j
    return plan_with_recharging(
        scenario.start,
        goal_xy,
        scenario.stations,
        scenario.battery,
        plan_leg,
        energy_per_metre_min_j=e_min,
        minimise=scenario.recharge_minimise,
        target_radius_m=radius,
    )


# --- plotting ----------------------------------------------------------------------------------
def plot_outcomes(
    outcomes, ax=None, *, colorbar=True, labels=None, styles=None, cmap="viridis", norm=None
):
    """Draw the world once and each outcome's path, coloured by total power on one scale."""
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    from matplotlib.colors import Normalize

    if ax is None:
        _, ax = plt.subplots(figsize=(6.5, 5.5))
    scen = outcomes[0].scenario
    if scen.world.plot is not None:
        scen.world.plot(ax)
    powers = [
        o.edge_power_w for o in outcomes if o.edge_power_w is not None and o.edge_power_w.size
    ]
    if powers and norm is None:
        allp = np.concatenate(powers)
        norm = Normalize(float(allp.min()), float(max(allp.max(), allp.min() + 1e-9)))
    labels = labels or [None] * len(outcomes)
    styles = styles or ["-"] * len(outcomes)
    i, j = list(scen.model.position_dims)[:2] if len(scen.model.position_dims) > 1 else (0, 0)
    lc = None
    for o, lab, ls in zip(outcomes, labels, styles, strict=False):
        r = o.result
        if not r.edges:
            continue
        lab = lab or f"{r.objective_name} ({r.status.value})"
        if o.edge_power_w is not None and norm is not None:
            segs, cols = [], []
            for e, p in zip(r.edges, o.edge_power_w, strict=True):
                e = np.asarray(e)
                pts = e[:, [i, j]]
                segs.extend(np.stack([pts[:-1], pts[1:]], axis=1))
                cols.extend([p] * (len(pts) - 1))
            lc = LineCollection(segs, cmap=cmap, norm=norm, linewidths=4.0)
            lc.set_array(np.asarray(cols))
            ax.add_collection(lc)
            # A thin black line in the path's own style on top tells the paths apart (a dashed
            # LineCollection of many short segments draws as solid).
            dense = np.vstack([np.asarray(e)[:, [i, j]] for e in r.edges])
            ax.plot(dense[:, 0], dense[:, 1], ls, color="k", lw=0.9, label=lab)
        else:
            dense = np.vstack([np.asarray(e) for e in r.edges])
            ax.plot(dense[:, i], dense[:, j], ls, lw=1.8, label=lab)
        ax.plot(*r.states[0, [i, j]], "o", color="tab:green")
        ax.plot(*r.states[-1, [i, j]], "*", color="tab:red", ms=10)
    g = scen.goal
    if g.radius and len(scen.model.position_dims) == 2:
        from matplotlib.patches import Circle

        ax.add_patch(Circle((g.center[i], g.center[j]), g.radius, fill=False, color="tab:red"))
    for st in scen.stations:
        ax.plot(*st.xy_m, "s", color="tab:orange", ms=7)
        ax.annotate(st.name, st.xy_m, textcoords="offset points", xytext=(4, 4), fontsize=8)
    if lc is not None and colorbar:
        ax.figure.colorbar(lc, ax=ax, label="total power P_i + P_o [W]", shrink=0.8)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"scenario {scen.name}")
    ax.legend(loc="best", fontsize=8)
    return ax


def plot_recharge(rc: RechargePlan, ax=None):
    """Draw the legs of a recharging plan (from :func:`recharge_scenario`) on one power scale."""
    outcomes = [leg.plan.path for leg in rc.legs if leg.plan.path is not None]
    if not outcomes:
        raise ConfigError(f"recharging plan is {rc.status!r}: it has no legs to plot.")
    labels = [f"{leg.origin} -> {leg.target}" for leg in rc.legs]
    # one line style per leg: the legend must tell the legs apart (colour is the power)
    cycle = ("-", "--", ":", "-.")
    styles = [cycle[k % len(cycle)] for k in range(len(outcomes))]
    return plot_outcomes(outcomes, ax=ax, labels=labels, styles=styles)
