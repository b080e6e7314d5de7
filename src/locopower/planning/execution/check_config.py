"""How a run is aligned with its plan and judged: :class:`CheckConfig`, the thresholds of the
verdict, and :class:`RunAlignmentError` (a run that cannot be aligned)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from locopower.errors import ConfigError, DataError

ALIGN_MODES = ("auto", "time", "pose")
#: smallest per-edge residual [%] called significant, whatever the noise estimate says
MIN_SIGNIFICANT_PCT = 1.0
#: a run whose edges take more than this factor longer (or shorter) than planned is refused
MAX_PACE_RATIO = 2.0
#: an edge is significant when its residual exceeds this many times its noise estimate
SIGNIFICANT_SIGMA = 4.0


class RunAlignmentError(DataError):
    """The run cannot be aligned with the plan (another frame, another path, too short)."""


@dataclass(frozen=True)
class CheckConfig:
    """How a run is aligned and judged.

    Parameters
    ----------
    align
        ``"auto"`` (by pose where logged, else by time), ``"time"`` or ``"pose"``.
    time_offset_s
        Plan time 0 in run time after the run's first sample [s]; ``None``: estimated from
        the pose (0 without one).
    align_start
        Move and rotate the logged pose so its first sample is the plan's start pose (a run
        logged in an odometry frame).
    start_tolerance_m
        Largest distance [m] of the run's first position from the plan's start.
    max_cross_track_m
        Largest median cross-track error [m] of a run that follows the plan.
    end_tolerance_m
        A run ending this close [m] (along the path) to a vertex still completes its edge.
    tolerance_pct
        Allowed total energy error [%]; ``None``: the model's held-out error.
    """

    align: str = "auto"
    time_offset_s: float | None = None
    align_start: bool = False
    start_tolerance_m: float = 1.0
    max_cross_track_m: float = 1.5
    end_tolerance_m: float = 0.3
    tolerance_pct: float | None = None

    def __post_init__(self) -> None:
        if self.align not in ALIGN_MODES:
            raise ConfigError(f"align={self.align!r}; expected one of {', '.join(ALIGN_MODES)}.")
        checks = (
            ("time_offset_s", self.time_offset_s, 0.0, True),
            ("start_tolerance_m", self.start_tolerance_m, 0.0, False),
            ("max_cross_track_m", self.max_cross_track_m, 0.0, False),
            ("end_tolerance_m", self.end_tolerance_m, 0.0, True),
            ("tolerance_pct", self.tolerance_pct, 0.0, False),
        )
        for name, v, low, closed in checks:
            if v is None:
                continue
            ok = (
                isinstance(v, int | float)
                and math.isfinite(v)
                and (v >= low if closed else v > low)
            )
            if not ok:
                raise ConfigError(
                    f"{name}={v!r} must be a finite number {'>=' if closed else '>'} {low:g} "
                    f"(CLI: --{name.replace('_', '-')})."
                )
