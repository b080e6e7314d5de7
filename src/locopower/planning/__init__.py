"""Sampling-Based Model Predictive Optimization (SBMPO) and energy-aware planning.

Separation (as in OMPL): a *system model* (propagation and state validity), a *problem* (start,
goal region, world, objective, control samples) and the *planner* (implicit grid, limits). This
package never imports :mod:`locopower.sim`.
"""

from locopower.planning.interfaces import GoalRegion
from locopower.planning.problem import Problem
from locopower.planning.receding import (
    RecedingHorizonController,
    RecedingHorizonResult,
    receding_horizon,
)
from locopower.planning.result import PlannerStatus, PlanResult
from locopower.planning.sbmpo import PlannerConfig, SBMPOPlanner, plan

__all__ = [
    "GoalRegion",
    "PlanResult",
    "PlannerConfig",
    "PlannerStatus",
    "Problem",
    "RecedingHorizonController",
    "RecedingHorizonResult",
    "SBMPOPlanner",
    "plan",
    "receding_horizon",
]
