"""Energy-aware planning: XRL energy, distance and time objectives and power limits
(:mod:`.objectives`), the least energy per metre (:mod:`.minimum`, :mod:`.bound`), the battery
budget (:mod:`.battery`) and planning through charging stations (:mod:`.recharge`).

The names of :mod:`.objectives` are re-exported here (the old ``locopower.planning.energy``
module's import path)."""

from locopower.planning.energy.minimum import EnergyPerMetreMinimum, min_energy_per_metre
from locopower.planning.energy.objectives import (
    COST_NAMES,
    PowerLimits,
    XrlDistanceObjective,
    XrlEnergyObjective,
    XrlTimeObjective,
    edge_energies_j,
    edge_lengths_m,
    goal_distance_m,
    goal_distances_m,
    make_objective,
    max_speed_under_limits,
)

__all__ = [
    "COST_NAMES",
    "EnergyPerMetreMinimum",
    "PowerLimits",
    "XrlDistanceObjective",
    "XrlEnergyObjective",
    "XrlTimeObjective",
    "edge_energies_j",
    "edge_lengths_m",
    "goal_distance_m",
    "goal_distances_m",
    "make_objective",
    "max_speed_under_limits",
    "min_energy_per_metre",
]
