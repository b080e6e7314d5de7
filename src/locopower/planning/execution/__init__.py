"""Executing plans: the command schedule a plan becomes, a logged run compared with it, the
model corrected on the run and the rest re-planned, and synthetic executions to try it on.

- :mod:`.schedule`: :class:`CommandSchedule` (per-edge commands and predictions, files).
- :mod:`.runlog`: :class:`ExecutedRun`, :func:`read_run` (time, power, pose).
- :mod:`.align`: time offset, progress along the path, edge boundaries, cross-track error.
- :mod:`.compare`: :func:`check_plan` -> :class:`PlanCheck`, built from :mod:`.check_config`
  (:class:`CheckConfig`), :mod:`.run_alignment`, :mod:`.edge_measures`, :mod:`.verdict` and
  :mod:`.plan_check`.
- :mod:`.refit`: the two-factor model correction and :func:`replan_rest`.
- :mod:`.joint_refit`: the model's coefficients refitted on the run and its training logs.
- :mod:`.synthetic`: :class:`ExecutingRobot`, :func:`synthetic_execution` (SYNTHETIC).
"""

from locopower.planning.execution.compare import (
    CheckConfig,
    PlanCheck,
    RunAlignmentError,
    check_plan,
)
from locopower.planning.execution.runlog import ExecutedRun, read_run
from locopower.planning.execution.schedule import CommandSchedule, read_schedule, schedule_of

__all__ = [
    "CheckConfig",
    "CommandSchedule",
    "ExecutedRun",
    "PlanCheck",
    "RunAlignmentError",
    "check_plan",
    "read_run",
    "read_schedule",
    "schedule_of",
]
