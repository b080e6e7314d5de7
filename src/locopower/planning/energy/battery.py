"""Battery budget: can a plan be completed with the energy on board, and how far can it go.

Energies from the power model are at the motors (mechanical plus copper loss). The battery
delivers them through an ``efficiency`` (drive electronics; 1 by default) and may be discharged
only down to ``1 - usable_fraction`` of its capacity (depth of discharge). Energy available at
the start::

    E_avail = capacity_wh * 3600 * max(0, charge_fraction - (1 - usable_fraction))   [J]

A plan needing motor energy ``E`` draws ``E / efficiency`` from the battery; it is feasible when
that is ``<= E_avail``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from locopower.errors import ConfigError

J_PER_WH = 3600.0


@dataclass(frozen=True)
class Battery:
    """A battery and how much of it a mission may use.

    Parameters
    ----------
    capacity_wh
        Nominal capacity [Wh], > 0.
    usable_fraction
        Fraction of the capacity that may be drawn from full (depth of discharge), in (0, 1].
    charge_fraction
        State of charge at the start, as a fraction of capacity, in [0, 1].
    efficiency
        Battery-to-motor efficiency in (0, 1]; motor energy ``E`` draws ``E / efficiency``.
    """

    capacity_wh: float
    usable_fraction: float = 1.0
    charge_fraction: float = 1.0
    efficiency: float = 1.0

    def __post_init__(self) -> None:
        if not (self.capacity_wh > 0 and math.isfinite(self.capacity_wh)):
            raise ConfigError(
                f"battery capacity_wh={self.capacity_wh!r} must be a finite number > 0 Wh."
            )
        if not (0 < self.usable_fraction <= 1):
            raise ConfigError(
                f"battery usable_fraction={self.usable_fraction!r} must be in (0, 1] "
                "(e.g. 0.8 to keep 20 % in reserve)."
            )
        if not (0 <= self.charge_fraction <= 1):
            raise ConfigError(
                f"battery charge_fraction={self.charge_fraction!r} must be in [0, 1] (1 = full)."
            )
        if not (0 < self.efficiency <= 1):
            raise ConfigError(f"battery efficiency={self.efficiency!r} must be in (0, 1].")

    @property
    def capacity_j(self) -> float:
        """Nominal capacity [J]."""
        return self.capacity_wh * J_PER_WH

    @property
    def reserve_j(self) -> float:
        """Energy that must stay in the battery [J]."""
        return self.capacity_j * (1.0 - self.usable_fraction)

    @property
    def available_j(self) -> float:
        """Battery energy [J] the mission may draw from the starting charge."""
        return max(0.0, self.capacity_j * self.charge_fraction - self.reserve_j)

    @property
    def full_available_j(self) -> float:
        """Battery energy [J] that may be drawn after a full recharge."""
        return self.capacity_j * self.usable_fraction

    def drawn_j(self, motor_energy_j: float) -> float:
        """Battery energy [J] drawn to deliver ``motor_energy_j`` [J] at the motors."""
        return float(motor_energy_j) / self.efficiency

    def check(self, motor_energy_j: float | None, *, full: bool = False) -> BatteryCheck:
        """Whether a plan needing ``motor_energy_j`` [J] fits, and what would be left.

        Parameters
        ----------
        motor_energy_j
            Plan energy at the motors [J], or ``None`` when unknown (no power model).
        full
            Start from a full charge instead of :attr:`charge_fraction` (e.g. after a station).
        """
        avail = self.full_available_j if full else self.available_j
        start_j = self.capacity_j if full else self.capacity_j * self.charge_fraction
        if motor_energy_j is None or not math.isfinite(motor_energy_j):
            return BatteryCheck(None, None, avail, None, None, None, None)
        drawn = self.drawn_j(motor_energy_j)
        left = start_j - drawn
        return BatteryCheck(
            feasible=drawn <= avail * (1 + 1e-12),
            drawn_j=drawn,
            available_j=avail,
            remaining_j=left,
            remaining_wh=left / J_PER_WH,
            remaining_charge_fraction=left / self.capacity_j,
            margin_j=avail - drawn,
        )

    def range_m(self, energy_per_metre_j: float, *, full: bool = False) -> float:
        """Distance [m] the available energy covers at ``energy_per_metre_j`` [J/m] (motor side)."""
        if not (energy_per_metre_j > 0):
            raise ConfigError(f"energy_per_metre_j={energy_per_metre_j!r} must be > 0 J/m.")
        avail = self.full_available_j if full else self.available_j
        return avail * self.efficiency / energy_per_metre_j

    def to_dict(self) -> dict:
        return {
            "capacity_wh": self.capacity_wh,
            "usable_fraction": self.usable_fraction,
            "charge_fraction": self.charge_fraction,
            "efficiency": self.efficiency,
            "available_j": self.available_j,
        }


@dataclass(frozen=True)
class BatteryCheck:
    """Outcome of :meth:`Battery.check` (``None`` fields: plan energy unknown).

    Attributes
    ----------
    feasible
        Whether the drawn energy fits in the available energy.
    drawn_j
        Battery energy the plan draws [J].
    available_j
        Battery energy the plan may draw [J].
    remaining_j, remaining_wh
        Energy left in the battery at the goal [J], [Wh] (negative when infeasible).
    remaining_charge_fraction
        State of charge at the goal (fraction of capacity).
    margin_j
        ``available_j - drawn_j`` [J].
    """

    feasible: bool | None
    drawn_j: float | None
    available_j: float
    remaining_j: float | None
    remaining_wh: float | None
    remaining_charge_fraction: float | None
    margin_j: float | None

    def to_dict(self) -> dict:
        return {
            "feasible": self.feasible,
            "drawn_j": self.drawn_j,
            "available_j": self.available_j,
            "remaining_j": self.remaining_j,
            "remaining_wh": self.remaining_wh,
            "remaining_charge_fraction": self.remaining_charge_fraction,
            "margin_j": self.margin_j,
        }


@dataclass(frozen=True)
class Reachability:
    """One candidate goal of a range query.

    Attributes
    ----------
    goal_xy
        Goal position [m].
    lower_bound_j
        ``e_min * (straight-line distance - goal radius)`` [J], a bound no path can beat.
    energy_j
        Energy of the minimum-energy plan [J] (``None`` if not planned or no path found).
    reachable
        Whether the plan fits the battery (``False`` already when the lower bound does not).
    status
        ``"planned"``, ``"outside the map"``, ``"pruned by lower bound"`` or the planner's
        failure status.
    """

    goal_xy: tuple[float, float]
    lower_bound_j: float
    energy_j: float | None
    reachable: bool
    status: str

    def to_dict(self) -> dict:
        return {
            "goal_xy": list(self.goal_xy),
            "lower_bound_j": self.lower_bound_j,
            "energy_j": self.energy_j,
            "reachable": self.reachable,
            "status": self.status,
        }


def reachable_goals(
    battery: Battery,
    start_xy: Sequence[float],
    goals_xy: Sequence[Sequence[float]],
    goal_radius_m: float,
    energy_per_metre_min_j: float,
    plan_energy: Callable[[tuple[float, float]], tuple[float | None, str]],
    bounds_m: Sequence[float] | None = None,
) -> list[Reachability]:
    """Which goals the battery reaches, planning only where the lower bound leaves it open.

    Parameters
    ----------
    battery
        The battery, at its starting charge.
    start_xy
        Start position [m].
    goals_xy
        Candidate goal positions (g, 2) [m].
    goal_radius_m
        Goal radius used for each candidate [m].
    energy_per_metre_min_j
        ``e_min`` [J/m] of the robot (see
        :func:`locopower.planning.energy.objectives.min_energy_per_metre`).
    plan_energy
        ``plan_energy(goal_xy) -> (energy_j or None, status)``: runs the minimum-energy planner.
    bounds_m
        ``(x_min, x_max, y_min, y_max)`` of the map [m]; a goal outside it is reported as
        ``"outside the map"`` (not reachable, not planned). ``None``: no bounds.

    Returns
    -------
    list of Reachability
        One per goal, in order.
    """
    out: list[Reachability] = []
    s = np.asarray(start_xy, dtype=float)
    for g in goals_xy:
        gxy = (float(g[0]), float(g[1]))
        d = max(0.0, float(np.hypot(gxy[0] - s[0], gxy[1] - s[1])) - goal_radius_m)
        lb = d * energy_per_metre_min_j
        if bounds_m is not None and not (
            bounds_m[0] <= gxy[0] <= bounds_m[1] and bounds_m[2] <= gxy[1] <= bounds_m[3]
        ):
            out.append(Reachability(gxy, lb, None, False, "outside the map"))
            continue
        if battery.drawn_j(lb) > battery.available_j:
            out.append(Reachability(gxy, lb, None, False, "pruned by lower bound"))
            continue
        e, status = plan_energy(gxy)
        ok = e is not None and bool(battery.check(e).feasible)
        out.append(Reachability(gxy, lb, e, ok, "planned" if e is not None else status))
    return out
