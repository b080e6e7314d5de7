"""Did the plan cost what it promised? A logged run compared with its command schedule.

:func:`check_plan` aligns the run with the plan (:mod:`.align`: by time, and by position where a
pose is logged) and reports per edge and in total the predicted and measured energy, duration
and distance, the cross-track error of the executed path, whether the measured energy is within
the power model's own held-out error (the model file's ``validation_error_pct.power.total``,
an average relative error of the total power on held-out trials) and, where it is not, which
edges carry the difference (grouped by turn radius and speed, and as the two-factor correction
of :mod:`.refit`).

Refusals (:class:`RunAlignmentError`): a run whose first position is far from the plan's start
(another frame: ``align_start=True`` moves it there), a run that does not follow the path
(median cross-track error above ``max_cross_track_m``), a run covering no complete edge.
A truncated run is reported: the edges it does not cover are listed as ``partial`` or
``missing`` and left out of the totals, which compare the covered edges only.

The work is split by job: :mod:`.check_config` (configuration, thresholds, the error),
:mod:`.run_alignment` (time offset, projection, vertex times, edge status), :mod:`.edge_measures`
(per-edge measurements and noise), :mod:`.verdict` (totals, tolerance, notes) and
:mod:`.plan_check` (the result). Their public names are importable from here as before.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from locopower.errors import ConfigError
from locopower.planning.execution.check_config import (
    ALIGN_MODES,
    MAX_PACE_RATIO,
    MIN_SIGNIFICANT_PCT,
    SIGNIFICANT_SIGMA,
    CheckConfig,
    RunAlignmentError,
)
from locopower.planning.execution.edge_measures import measure_edges
from locopower.planning.execution.plan_check import PlanCheck
from locopower.planning.execution.run_alignment import align_run, edge_status
from locopower.planning.execution.runlog import ExecutedRun
from locopower.planning.execution.schedule import CommandSchedule
from locopower.planning.execution.verdict import summarise

__all__ = [
    "ALIGN_MODES",
    "MAX_PACE_RATIO",
    "MIN_SIGNIFICANT_PCT",
    "SIGNIFICANT_SIGMA",
    "CheckConfig",
    "PlanCheck",
    "RunAlignmentError",
    "check_plan",
]


def check_plan(
    schedule: CommandSchedule, run: ExecutedRun, config: CheckConfig | None = None
) -> PlanCheck:
    """Compare ``run`` with ``schedule`` (see the module docstring).

    Raises
    ------
    RunAlignmentError
        See the module docstring.
    ConfigError
        ``align="pose"`` for a run without a pose.
    """
    cfg = config or CheckConfig()
    use_pose = run.has_pose and cfg.align != "time"
    if cfg.align == "pose" and not run.has_pose:
        raise ConfigError(
            f"--align pose needs a logged pose (x_m, y_m); {run.source} has none. Use --align "
            "time (or auto)."
        )
    if cfg.align_start and not run.has_pose:
        raise ConfigError("--align-start needs a logged pose (x_m, y_m); drop it.")
    al = align_run(schedule, run, cfg, use_pose)
    status = edge_status(al, schedule)
    measures = measure_edges(schedule, al, status)
    summary, groups, notes = summarise(schedule, al, measures, cfg, use_pose)
    run, t, tau, proj = al.run, al.t, al.tau, al.proj
    energy_cum = measures.energy_cum_j
    trace = pd.DataFrame(
        {
            "plan_time_s": t - tau,
            "x_m": run.x_m if run.has_pose else np.nan,
            "y_m": run.y_m if run.has_pose else np.nan,
            "progress_m": proj.progress_m if proj is not None else np.nan,
            "cross_track_m": proj.cross_track_m if proj is not None else np.nan,
            "measured_energy_j": energy_cum - np.interp(tau, t, energy_cum),
        }
    )
    return PlanCheck(schedule, run, measures.edges, groups, summary, trace, tuple(notes))
