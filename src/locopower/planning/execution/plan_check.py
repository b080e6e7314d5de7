"""The result of :func:`~locopower.planning.execution.compare.check_plan`: :class:`PlanCheck`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from locopower.planning.execution.runlog import ExecutedRun
from locopower.planning.execution.schedule import CommandSchedule


@dataclass(frozen=True, eq=False)
class PlanCheck:
    """A run compared with its plan (see the module docstring).

    Attributes
    ----------
    schedule, run
        The inputs.
    edges
        One row per planned edge: ``edge, status`` (complete/partial/missing),
        ``turn_dir, turn_radius_m, speed_mps`` and predicted vs measured ``energy_j``,
        ``duration_s``, ``distance_m``, ``residual_j, residual_pct, noise_pct, significant``,
        ``cross_track_rms_m, cross_track_max_m``.
    groups
        Residuals of the complete edges grouped by turn radius class and speed.
    summary
        Totals, alignment, verdict (see :meth:`to_dict`).
    trace
        Per run sample: ``plan_time_s, x_m, y_m, progress_m, cross_track_m,
        measured_energy_j`` for the figure.
    """

    schedule: CommandSchedule
    run: ExecutedRun
    edges: pd.DataFrame
    groups: pd.DataFrame
    summary: dict[str, Any]
    trace: pd.DataFrame
    notes: tuple[str, ...] = field(default_factory=tuple)

    def to_dataframe(self) -> pd.DataFrame:
        return self.edges.copy()

    def to_dict(self) -> dict[str, Any]:
        return {
            **self.summary,
            "groups": self.groups.to_dict("records"),
            "edges": self.edges.to_dict("records"),
            "notes": list(self.notes),
        }

    @property
    def complete(self) -> pd.DataFrame:
        return self.edges[self.edges["status"] == "complete"]

    def plot(self, axes=None, world_plot=None):
        """Three panels: planned and executed paths on the map, cumulative energy predicted vs
        measured along the path, residual per edge. ``axes``: three Matplotlib axes or None."""
        from locopower.planning.execution.plots import plot_check

        return plot_check(self, axes=axes, world_plot=world_plot)
