"""Leg-wheel mode planning: the minimum-energy mixed-mode plan versus walking only and versus
skating wherever possible (``locopower plan SCENARIO --compare-modes``).

Three plans of one scenario (robot model ``legwheel``), same map, start, goal and grid:

- ``mixed``: minimum energy, walking and skating allowed, switching where it pays;
- ``walk-only``: minimum energy, walking only (the robot's ``modes: [walk]``);
- ``skate-first``: skating wherever possible with the fewest switches, the ``skate-first``
  cost of :mod:`locopower.planning.models.legwheel_costs` (a metre walked weighs
  ``walk_weight`` metres skated, a switch ``switch_weight_m``; ties broken by energy).

Each reports energy [J] (the integral of table power + basal over time, switches included),
time [s], distance [m] (metres walked and skated), the number of switches and the battery check.
The comparison's :meth:`ModeComparison.plot` draws each plan on the floor map with every stretch
coloured by mode; :meth:`ModeComparison.to_dataframe` gives one row per edge.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.problem import Problem
from locopower.planning.core.result import PlanResult
from locopower.planning.energy.battery import BatteryCheck
from locopower.planning.models.legwheel_costs import LegwheelObjective, LegwheelSampler
from locopower.planning.models.legwheel_model import ACTION_NAMES, LegwheelModel
from locopower.planning.models.mode_table import MODES
from locopower.planning.planner import plan
from locopower.planning.scenarios.loading import Scenario
from locopower.planning.scenarios.running import planner_config

__all__ = ["PLAN_NAMES", "ModeComparison", "ModePlan", "compare_modes", "mode_plan"]

PLAN_NAMES: tuple[str, ...] = ("mixed", "walk-only", "skate-first")
MODE_COLOURS = {"walk": "tab:orange", "skate": "tab:blue"}


@dataclass(frozen=True, eq=False)
class ModePlan:
    """One plan of a mode comparison with its per-edge metrics.

    Attributes
    ----------
    name
        ``"mixed"``, ``"walk-only"`` or ``"skate-first"``.
    result
        The planner's result.
    metrics
        Per edge (N,): ``energy_j``, ``duration_s``, ``distance_m``, ``walked_m``,
        ``skated_m``, ``switches``, ``mode`` (:meth:`LegwheelModel.edge_metrics`).
    battery
        Battery check of the plan's energy (``None`` without a battery).
    """

    name: str
    result: PlanResult
    metrics: dict[str, np.ndarray]
    battery: BatteryCheck | None

    def _total(self, key: str) -> float:
        return float(np.sum(self.metrics[key])) if self.result.n_edges else 0.0

    @property
    def energy_j(self) -> float:
        """Energy [J] of the plan (locomotion + basal + switches)."""
        return self._total("energy_j")

    @property
    def duration_s(self) -> float:
        """Duration [s]."""
        return self._total("duration_s")

    @property
    def distance_m(self) -> float:
        """Path length [m]."""
        return self._total("distance_m")

    @property
    def switches(self) -> int:
        """Number of mode switches."""
        return round(self._total("switches"))

    def summary(self) -> dict[str, Any]:
        """Status, energy_j, duration_s, distance_m, walked_m, skated_m, switches, battery."""
        r = self.result
        out: dict[str, Any] = {
            "plan": self.name,
            "status": r.status.value,
            "goal_reached": r.goal_reached,
            "energy_j": self.energy_j,
            "duration_s": self.duration_s,
            "distance_m": self.distance_m,
            "walked_m": self._total("walked_m"),
            "skated_m": self._total("skated_m"),
            "switches": self.switches,
            "objective": r.objective_name,
            "tie_break": r.tie_break_name,
            "expansions": r.expansions,
            "plan_time_s": r.plan_time_s,
            "message": r.message,
            "backend": r.backend,
        }
        if self.battery is not None:
            out["battery"] = self.battery.to_dict()
        return out

    def to_dataframe(self):
        """One row per edge: plan, edge, action, mode, start and end position and yaw [m, rad],
        duration_s, distance_m, energy_j, mean power_w and the cumulative energy_j."""
        import pandas as pd

        r = self.result
        n = r.n_edges
        m = self.metrics
        s = r.states
        e = m["energy_j"] if n else np.zeros(0)
        d = m["duration_s"] if n else np.zeros(0)
        return pd.DataFrame(
            {
                "plan": [self.name] * n,
                "edge": np.arange(n),
                "action": [ACTION_NAMES[int(a)] for a in r.controls[:, 0]] if n else [],
                "mode": [MODES[int(k)] for k in m["mode"]] if n else [],
                "x0_m": s[:-1, 0],
                "y0_m": s[:-1, 1],
                "yaw0_rad": s[:-1, 2],
                "x1_m": s[1:, 0],
                "y1_m": s[1:, 1],
                "duration_s": d,
                "distance_m": m["distance_m"] if n else np.zeros(0),
                "energy_j": e,
                "power_w": np.divide(e, d, out=np.zeros_like(e), where=d > 0),
                "energy_to_here_j": np.cumsum(e),
            }
        )


def _checked(scenario: Scenario) -> LegwheelModel:
    if not isinstance(scenario.model, LegwheelModel):
        raise ConfigError(
            f"--compare-modes needs robot model legwheel (locomotion modes); scenario "
            f"{scenario.name!r} uses {scenario.model_name!r} (try `locopower plan F "
            "--compare-modes`)."
        )
    return scenario.model


def mode_plan(
    scenario: Scenario, name: str, *, walk_weight: float = 10.0, switch_weight_m: float = 2.0
) -> ModePlan:
    """Plan ``scenario`` as ``name`` (one of :data:`PLAN_NAMES`, see the module docstring)."""
    model = _checked(scenario)
    if name not in PLAN_NAMES:
        raise ConfigError(f"mode plan {name!r} must be one of {PLAN_NAMES}.")
    sampler = scenario.sampler
    if name == "walk-only":
        model = model.with_options(modes=("walk",))
        sampler = sampler.for_model(model)
    if name == "skate-first":
        obj = LegwheelObjective(
            model, "skate-first", walk_weight=walk_weight, switch_weight_m=switch_weight_m
        )
    else:
        obj = LegwheelObjective(model, "energy")
    problem = Problem(model, scenario.start, scenario.goal, scenario.world, obj, sampler,
                      name=f"{scenario.name} {name}")  # fmt: skip
    result = plan(problem, planner_config(scenario, "energy"))
    metrics = _metrics(model, result)
    battery = None
    if scenario.battery is not None:
        energy = float(np.sum(metrics["energy_j"])) if result.n_edges else 0.0
        battery = scenario.battery.check(energy if result.found else None)
    return ModePlan(name, result, metrics, battery)


def _metrics(model: LegwheelModel, r: PlanResult) -> dict[str, np.ndarray]:
    if not r.n_edges:
        keys = ("energy_j", "duration_s", "distance_m", "walked_m", "skated_m", "switches",
                "spin_walk_m", "mode")  # fmt: skip
        return {k: np.zeros(0) for k in keys}
    rows = [
        model.edge_metrics(np.asarray(e)[None], u[None], np.asarray([d]))
        for e, u, d in zip(r.edges, r.controls, r.durations_s, strict=True)
    ]
    return {k: np.concatenate([row[k] for row in rows]) for k in rows[0]}


@dataclass(frozen=True, eq=False)
class ModeComparison:
    """The three plans of :func:`compare_modes` on one scenario."""

    scenario: Scenario
    plans: tuple[ModePlan, ...]

    def plan(self, name: str) -> ModePlan:
        """The plan called ``name``."""
        for p in self.plans:
            if p.name == name:
                return p
        raise KeyError(name)

    @property
    def mixed_saving_pct(self) -> dict[str, float | None]:
        """``100 (E_other - E_mixed) / E_other`` per other plan (``None`` unless both found)."""
        mixed = self.plan("mixed")
        out: dict[str, float | None] = {}
        for p in self.plans:
            if p.name == "mixed":
                continue
            ok = mixed.result.found and p.result.found and p.energy_j > 0
            out[p.name] = 100.0 * (p.energy_j - mixed.energy_j) / p.energy_j if ok else None
        return out

    @property
    def cheapest(self) -> str | None:
        """The plan (of those that reached the goal) with the least energy."""
        found = [p for p in self.plans if p.result.found]
        return min(found, key=lambda p: p.energy_j).name if found else None

    @property
    def notes(self) -> list[str]:
        """Caveats of this comparison (e.g. another plan cheaper than the minimum-energy one)."""
        out = []
        mixed = self.plan("mixed")
        best = self.cheapest
        if best not in (None, "mixed") and mixed.result.found:
            other = self.plan(best)
            pct = 100.0 * (mixed.energy_j - other.energy_j) / mixed.energy_j
            out.append(
                f"the {best} plan needs {pct:.1f} % less energy than the minimum-energy search's "
                "plan: it is a mixed-mode plan too, which the grid search missed (it keeps one "
                "state per cell and never reopens a closed cell, so it is not exactly optimal); "
                "a finer planner.resolution narrows the gap"
            )
        if self.scenario.model.table.provisional:
            out.append("the mode table is provisional (hand numbers, not simulated)")
        return out

    def to_dict(self) -> dict[str, Any]:
        """Scenario, the robot's mode settings and table provenance, and each plan's summary."""
        m = self.scenario.model
        t = m.table
        return {
            "scenario": self.scenario.name,
            "model": self.scenario.model_name,
            "mode_table": {
                "file": t.source,
                "provisional": t.provisional,
                "note": t.note,
                "basal_power_w": t.basal_power_w,
            },
            "switch": {"duration_s": m.switch_duration_s, "energy_j": m.switch_energy_j},
            "skate_min_turn_radius_m": m.skate_min_turn_radius_m,
            "plans": [p.summary() for p in self.plans],
            "mixed_saving_pct": self.mixed_saving_pct,
            "cheapest": self.cheapest,
            "notes": self.notes,
        }

    def summary_dataframe(self):
        """One row per plan: energy_j, duration_s, distance_m, walked_m, skated_m, switches,
        battery_feasible, battery_margin_j (for reports)."""
        import pandas as pd

        rows = []
        for p in self.plans:
            s = p.summary()
            b = s.get("battery") or {}
            rows.append({k: s[k] for k in ("plan", "status", "energy_j", "duration_s",
                                           "distance_m", "walked_m", "skated_m", "switches")}
                        | {"battery_feasible": b.get("feasible"),
                           "battery_margin_j": b.get("margin_j")})  # fmt: skip
        return pd.DataFrame(rows)

    def to_dataframe(self):
        """Every plan's edges (:meth:`ModePlan.to_dataframe`), one table."""
        import pandas as pd

        return pd.concat([p.to_dataframe() for p in self.plans], ignore_index=True)

    def plot(self, ax=None):
        """The floor map (surfaces, obstacles) once per plan, each stretch coloured by mode
        (walk orange, skate blue), switches as black dots. ``ax``: one axes per plan (a
        sequence), or ``None`` for a new figure with a row of panels; returns the axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(1, len(self.plans), figsize=(5.0 * len(self.plans), 4.2))
        axes = list(np.atleast_1d(ax))
        if len(axes) != len(self.plans):
            raise ConfigError(f"plot needs {len(self.plans)} axes (one per plan); got {len(axes)}.")
        for a, p in zip(axes, self.plans, strict=True):
            _plot_plan(self.scenario, p, a)
        return np.asarray(axes)


def _plot_plan(scen: Scenario, p: ModePlan, ax) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Rectangle

    world = scen.world
    bounds = world.bounds_m
    terrain = scen.model.terrain
    if bounds is not None:  # the default surface under everything
        x0, x1, y0, y1 = bounds
        _, handles = terrain.plot(ax)
        colour = handles[0].get_facecolor() if handles else "0.9"
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color=colour, zorder=-1, lw=0))
    else:
        _, handles = terrain.plot(ax)
    if world.plot is not None:
        world.plot(ax)
    r = p.result
    for e, mode, u in zip(r.edges, p.metrics["mode"], r.controls, strict=False):
        e = np.asarray(e)
        if int(u[0]) == 2:  # above the start marker: a switch at the start stays visible
            ax.plot(e[0, 0], e[0, 1], "o", color="k", mec="w", mew=0.8, ms=5, zorder=7)
            continue
        ax.plot(e[:, 0], e[:, 1], "-", color=MODE_COLOURS[MODES[int(mode)]], lw=2.5, zorder=4)
    if r.n_edges:
        ax.plot(*r.states[0, :2], "s", color="tab:green", zorder=6)
    g = scen.goal
    if g.radius:
        ax.add_patch(Circle(g.center[:2], g.radius, fill=False, color="tab:red", zorder=6))
    handles = [
        *handles,
        Line2D([], [], color=MODE_COLOURS["walk"], lw=2.5, label="walk"),
        Line2D([], [], color=MODE_COLOURS["skate"], lw=2.5, label="skate"),
        Line2D([], [], marker="o", color="k", ls="", ms=4, label="switch"),
    ]
    ax.legend(handles=handles, loc="upper left", fontsize=7, framealpha=0.8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.set_title(
        f"{scen.name} {p.name}: {p.energy_j / 1e3:.3g} kJ, {p.duration_s:.0f} s, "
        f"{p.switches} switches",
        fontsize=9,
    )


def compare_modes(
    scenario: Scenario,
    *,
    walk_weight: float = 10.0,
    switch_weight_m: float = 2.0,
    progress: bool = False,
    executor: Any = None,
) -> ModeComparison:
    """The mixed-mode, walk-only and skate-first plans of ``scenario`` (module docstring).

    ``progress``: a tqdm bar on stderr over the three searches. ``executor``: an object with
    ``submit(fn, *args) -> Future`` (a ``concurrent.futures`` executor) to run the three
    independent searches on, e.g. a process pool (``None``: one after the other in this
    process); the plans are the same either way.
    """
    import sys

    from tqdm import tqdm

    _checked(scenario)
    if not isinstance(scenario.sampler, LegwheelSampler):
        raise ConfigError(f"scenario {scenario.name!r}: the legwheel robot needs its own samples.")
    kw = {"walk_weight": walk_weight, "switch_weight_m": switch_weight_m}
    bar = tqdm(total=len(PLAN_NAMES), desc="mode plans", unit="plan", file=sys.stderr,
               disable=not progress)  # fmt: skip
    with bar:
        if executor is None:
            plans = []
            for n in PLAN_NAMES:
                plans.append(mode_plan(scenario, n, **kw))
                bar.update(1)
        else:
            import concurrent.futures as cf

            # the longest searches first, so that the short one fills the gap at the end
            order = ("mixed", "skate-first", "walk-only")
            futures = {n: executor.submit(_mode_plan_star, scenario, n, kw) for n in order}
            for _ in cf.as_completed(futures.values()):
                bar.update(1)
            plans = [futures[n].result() for n in PLAN_NAMES]
    return ModeComparison(scenario, tuple(plans))


def _mode_plan_star(scenario: Scenario, name: str, kw: dict[str, float]) -> ModePlan:
    """:func:`mode_plan` with its keywords as one positional argument (executors such as Dask's
    read keywords of ``submit`` as their own options)."""
    return mode_plan(scenario, name, **kw)
