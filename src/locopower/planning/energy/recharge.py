"""Planning through charging stations when the battery is too small for the direct trip.

Method: plan *legs* (start -> station, station -> station, station -> goal, start -> goal) with
the minimum-energy planner, then search the graph of legs (A* with the admissible bound
``e_min * distance to goal`` for energy, Dijkstra for time, re-opening nodes) under the battery
constraint. Each leg must fit the energy available when it starts: the starting charge for the
first leg, a full charge after a station. Legs are planned lazily, only from nodes the graph
search reaches, and skipped when their lower bound ``e_min * distance`` already exceeds the
battery.

Rules (documented choices):

- The direct trip is taken whenever it fits the battery; stations are visited only when needed.
- ``minimise="energy"``: total motor energy of all legs [J] (charging energy is not counted).
  ``minimise="time"``: driving time plus charging time, where a station charges back to full at
  ``charge_power_w`` (a station without a charge power charges instantly).
- At a station the robot docks and may leave with any heading; each leg from a station starts
  facing the straight-line direction of its target. The first leg starts at the start state.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.energy.battery import Battery

Minimise = Literal["energy", "time"]


@dataclass(frozen=True)
class Station:
    """A charging station.

    Parameters
    ----------
    name
        Label used in reports.
    xy_m
        Position [m].
    charge_power_w
        Charging power [W] (battery side); ``None`` = instant charging.
    """

    name: str
    xy_m: tuple[float, float]
    charge_power_w: float | None = None

    def __post_init__(self) -> None:
        xy = tuple(float(v) for v in self.xy_m)
        if len(xy) != 2 or not all(math.isfinite(v) for v in xy):
            raise ConfigError(f"station {self.name!r}: xy_m={self.xy_m} must be two finite [m].")
        object.__setattr__(self, "xy_m", xy)
        if self.charge_power_w is not None and not (self.charge_power_w > 0):
            raise ConfigError(
                f"station {self.name!r}: charge_power_w={self.charge_power_w!r} must be > 0 W "
                "(leave it out for instant charging)."
            )


@dataclass(frozen=True)
class LegPlan:
    """What the leg planner returns for one leg.

    Attributes
    ----------
    energy_j, duration_s, distance_m
        Leg totals (motor energy [J], time [s], arc length [m]).
    final_state
        State where the leg ended (inside the target region).
    path
        The planner's result object (kept for plotting and CSV output).
    """

    energy_j: float
    duration_s: float
    distance_m: float
    final_state: tuple[float, ...]
    path: Any = None


#: ``plan_leg(start_state, target_xy, target_is_goal) -> LegPlan | None`` (None: no path found).
LegPlanner = Callable[[np.ndarray, tuple[float, float], bool], "LegPlan | None"]


@dataclass(frozen=True)
class Leg:
    """One leg of a recharging plan (``origin``/``target`` are ``"start"``, ``"goal"`` or a
    station name); ``charge_time_s`` is the charging at ``target`` (0 at the goal)."""

    origin: str
    target: str
    plan: LegPlan
    battery_drawn_j: float
    battery_available_j: float
    charge_time_s: float

    def to_dict(self) -> dict:
        return {
            "origin": self.origin,
            "target": self.target,
            "energy_j": self.plan.energy_j,
            "duration_s": self.plan.duration_s,
            "distance_m": self.plan.distance_m,
            "battery_drawn_j": self.battery_drawn_j,
            "battery_available_j": self.battery_available_j,
            "charge_time_s": self.charge_time_s,
        }


@dataclass(frozen=True)
class RechargePlan:
    """Result of :func:`plan_with_recharging`.

    Attributes
    ----------
    status
        ``"direct"`` (fits without charging), ``"via stations"`` or ``"infeasible"``.
    minimise
        The criterion of the leg-graph search (``"energy"`` or ``"time"``).
    legs
        The legs in order (empty when infeasible).
    direct_energy_j
        Energy of the direct plan [J], ``None`` when the planner found none or it was pruned.
    legs_planned
        How many legs the search planned.
    """

    status: str
    minimise: str
    legs: tuple[Leg, ...] = field(default_factory=tuple)
    direct_energy_j: float | None = None
    legs_planned: int = 0

    @property
    def stations_visited(self) -> list[str]:
        return [leg.target for leg in self.legs[:-1]]

    @property
    def total_energy_j(self) -> float | None:
        return sum(leg.plan.energy_j for leg in self.legs) if self.legs else None

    @property
    def total_distance_m(self) -> float | None:
        return sum(leg.plan.distance_m for leg in self.legs) if self.legs else None

    @property
    def driving_time_s(self) -> float | None:
        return sum(leg.plan.duration_s for leg in self.legs) if self.legs else None

    @property
    def charging_time_s(self) -> float | None:
        return sum(leg.charge_time_s for leg in self.legs) if self.legs else None

    def to_dict(self) -> dict:
        return {
            "status": self.status,
            "minimise": self.minimise,
            "stations_visited": self.stations_visited,
            "total_energy_j": self.total_energy_j,
            "total_distance_m": self.total_distance_m,
            "driving_time_s": self.driving_time_s,
            "charging_time_s": self.charging_time_s,
            "direct_energy_j": self.direct_energy_j,
            "legs_planned": self.legs_planned,
            "legs": [leg.to_dict() for leg in self.legs],
        }

    def to_dataframe(self):
        """One row per leg."""
        import pandas as pd

        return pd.DataFrame([leg.to_dict() for leg in self.legs])


def plan_with_recharging(
    start_state: Sequence[float],
    goal_xy: Sequence[float],
    stations: Sequence[Station],
    battery: Battery,
    plan_leg: LegPlanner,
    *,
    energy_per_metre_min_j: float,
    minimise: Minimise = "energy",
    target_radius_m: float = 0.0,
) -> RechargePlan:
    """Reach ``goal_xy`` from ``start_state``, charging at ``stations`` when the battery needs it.

    Parameters
    ----------
    start_state
        Start ``(x_m, y_m, yaw_rad)``.
    goal_xy
        Goal position [m].
    stations
        Charging stations (unique names).
    battery
        The battery at its starting charge.
    plan_leg
        Leg planner: ``plan_leg(start_state, target_xy, target_is_goal) -> LegPlan | None``.
    energy_per_metre_min_j
        ``e_min`` [J/m], used to skip legs that cannot fit the battery.
    minimise
        ``"energy"`` or ``"time"`` (see the module docstring).
    target_radius_m
        Radius of the target regions, subtracted in the lower bound [m].
    """
    if minimise not in ("energy", "time"):
        raise ConfigError(f"minimise={minimise!r} must be 'energy' or 'time'.")
    names = [s.name for s in stations]
    if len(set(names)) != len(names) or {"start", "goal"} & set(names):
        raise ConfigError(
            f"station names {names} must be unique and not 'start' or 'goal'; rename them."
        )
    start = np.asarray(start_state, dtype=float)
    goal = (float(goal_xy[0]), float(goal_xy[1]))
    pos = {"start": (float(start[0]), float(start[1])), "goal": goal}
    pos.update({s.name: s.xy_m for s in stations})
    by_name = {s.name: s for s in stations}
    planned = 0
    direct_energy: list[float] = []

    def budget(origin: str) -> float:
        return battery.available_j if origin == "start" else battery.full_available_j

    def lower_bound_fits(origin: str, target: str) -> bool:
        d = math.dist(pos[origin], pos[target]) - target_radius_m
        return battery.drawn_j(max(d, 0.0) * energy_per_metre_min_j) <= budget(origin)

    def leg_start(origin: str, target: str) -> np.ndarray:
        if origin == "start":
            return start.copy()
        (x, y), (tx, ty) = pos[origin], pos[target]
        return np.array([x, y, math.atan2(ty - y, tx - x)])

    def make_leg(origin: str, target: str) -> Leg | None:
        nonlocal planned
        if not lower_bound_fits(origin, target):
            return None
        planned += 1
        lp = plan_leg(leg_start(origin, target), pos[target], target == "goal")
        if lp is None:
            return None
        if origin == "start" and target == "goal":
            direct_energy.append(lp.energy_j)
        drawn = battery.drawn_j(lp.energy_j)
        avail = budget(origin)
        if drawn > avail * (1 + 1e-12):
            return None
        charge = 0.0
        if target != "goal":
            p = by_name[target].charge_power_w
            if p is not None:
                deficit = (
                    drawn
                    if origin != "start"
                    else battery.capacity_j - (battery.capacity_j * battery.charge_fraction - drawn)
                )
                charge = deficit / p
        return Leg(origin, target, lp, drawn, avail, charge)

    direct = make_leg("start", "goal")
    if direct is not None:
        return RechargePlan("direct", minimise, (direct,), direct.plan.energy_j, planned)

    def weight(leg: Leg) -> float:
        if minimise == "energy":
            return leg.plan.energy_j
        return leg.plan.duration_s + leg.charge_time_s

    n_legs_max = len(stations) + 1

    def h(node: str) -> float:
        """Admissible lower bound for energy: every leg costs at least ``e_min`` times its
        straight line less the target radius, and a route has at most ``n_legs_max`` legs."""
        if minimise != "energy":
            return 0.0
        d = math.dist(pos[node], goal) - n_legs_max * target_radius_m
        return max(d, 0.0) * energy_per_metre_min_j

    # A* over nodes with re-opening (Dijkstra for time). A node's battery state is fixed (start
    # charge or full), so the search over legs is exact; legs are cached, never planned twice.
    cache: dict[tuple[str, str], Leg | None] = {}
    best: dict[str, float] = {"start": 0.0}
    back: dict[str, Leg] = {}
    heap: list[tuple[float, int, str, float]] = [(h("start"), 0, "start", 0.0)]
    counter = 1
    while heap:
        _, _, node, cost = heapq.heappop(heap)
        if cost > best[node]:
            continue  # stale entry
        if node == "goal":
            break
        for t, *_ in [(n,) for n in names if n != node] + [("goal",)]:
            if node == "start" and t == "goal":
                continue  # already tried
            if (node, t) not in cache:
                cache[(node, t)] = make_leg(node, t)
            leg = cache[(node, t)]
            if leg is None:
                continue
            c = cost + weight(leg)
            if c < best.get(t, math.inf):
                best[t] = c
                back[t] = leg
                heapq.heappush(heap, (c + h(t), counter, t, c))
                counter += 1
    direct_e = direct_energy[0] if direct_energy else None
    if "goal" not in back:
        return RechargePlan("infeasible", minimise, (), direct_e, planned)
    legs: list[Leg] = []
    node = "goal"
    while node != "start":
        legs.append(back[node])
        node = back[node].origin
    return RechargePlan("via stations", minimise, tuple(reversed(legs)), direct_e, planned)
