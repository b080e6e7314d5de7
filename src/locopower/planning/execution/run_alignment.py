"""A logged run aligned with its command schedule: the time offset, the run's projection on the
planned path, the run time of every vertex, and each edge's status (complete, partial,
missing).

:func:`align_run` moves the run onto the plan's start when asked (``align_start``), refuses a
run in another frame (first position too far from the start) or off the path (median
cross-track error too large); :func:`edge_status` refuses a run covering no complete edge, or
one whose pace is not this plan's (see :data:`~.check_config.MAX_PACE_RATIO`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from locopower.planning.execution.align import (
    crossing_times_s,
    estimate_time_offset_s,
    polyline_arc,
    project_on_path,
)
from locopower.planning.execution.check_config import (
    MAX_PACE_RATIO,
    CheckConfig,
    RunAlignmentError,
)
from locopower.planning.execution.runlog import ExecutedRun
from locopower.planning.execution.schedule import CommandSchedule


@dataclass(frozen=True, eq=False)
class Alignment:
    """A run aligned with a schedule.

    Attributes
    ----------
    run
        The run (moved onto the plan's start with ``align_start``).
    t
        (s,) run time since its first sample [s].
    tau
        Plan time 0 in run time [s].
    proj
        The run's :class:`~.align.PathProjection` on the planned path, or None (time alignment).
    bounds, bound_err
        (N+1,) run time [s] of every vertex (NaN: not reached) and its uncertainty [s].
    vertex_s
        (N+1,) arc length [m] of every vertex along the planned path.
    """

    run: ExecutedRun
    t: np.ndarray
    tau: float
    proj: object
    bounds: np.ndarray
    bound_err: np.ndarray
    vertex_s: np.ndarray


def align_run(
    schedule: CommandSchedule, run: ExecutedRun, cfg: CheckConfig, use_pose: bool
) -> Alignment:
    """Time offset, projection on the path and the time of every vertex [s] in run time."""
    e = schedule.edges
    n = len(e)
    vt = schedule.vertex_times_s()
    vpose = schedule.vertex_poses()
    path_xy = schedule.path[["x_m", "y_m"]].to_numpy(float)
    path_t = schedule.path["time_s"].to_numpy(float)
    vertex_s = np.interp(vt, path_t, polyline_arc(path_xy))
    if run.has_pose and cfg.align_start:
        run = align_start(run, vpose[0])
    t = run.time_s - run.time_s[0]
    if run.has_pose:
        d0 = float(np.hypot(run.x_m[0] - vpose[0, 0], run.y_m[0] - vpose[0, 1]))
        if d0 > cfg.start_tolerance_m and use_pose:
            raise RunAlignmentError(
                f"{run.source}: the run starts at ({run.x_m[0]:.3g}, {run.y_m[0]:.3g}) m, "
                f"{d0:.3g} m from the plan's start ({vpose[0, 0]:.3g}, {vpose[0, 1]:.3g}) m "
                f"(limit {cfg.start_tolerance_m:g} m): is it logged in another frame? Pass "
                "--align-start to move the run's first pose onto the plan's start, or --align "
                "time to ignore the pose."
            )
    if cfg.time_offset_s is not None:
        tau = float(cfg.time_offset_s)
    elif use_pose:
        tau = estimate_time_offset_s(t, run.xy(), path_t, path_xy)
    else:
        tau = 0.0
    if tau >= t[-1]:
        raise RunAlignmentError(
            f"{run.source}: time offset {tau:g} s is beyond the run's end ({t[-1]:g} s)."
        )
    tp = t - tau
    proj = None
    if use_pose:
        v_max = float(np.nanmax(e["speed_mps"])) if np.isfinite(e["speed_mps"]).any() else 1.0
        dt = float(np.median(np.diff(t)))
        proj = project_on_path(path_xy, run.xy(), ahead_m=max(1.0, 5 * v_max * dt))
        inside = (tp >= 0) & (tp <= vt[-1])
        med = float(np.median(proj.cross_track_m[inside])) if inside.any() else math.inf
        if med > cfg.max_cross_track_m:
            raise RunAlignmentError(
                f"{run.source}: the run does not follow the plan: median cross-track error "
                f"{med:.3g} m while the plan runs (limit {cfg.max_cross_track_m:g} m). Check "
                "that run and plan share a frame (--align-start), or raise --max-cross-track-m."
            )
        b, b_err = crossing_times_s(t, proj.progress_m, vertex_s[1:], cfg.end_tolerance_m)
        bounds = np.concatenate([[tau], b])
        bound_err = np.concatenate([[0.0], b_err])
        # a vertex passed after the next one was (noise at a sharp corner) keeps the order
        for j in range(1, n + 1):
            if np.isfinite(bounds[j]) and np.isfinite(bounds[j - 1]) and bounds[j] < bounds[j - 1]:
                bounds[j] = bounds[j - 1]
    else:
        bounds = tau + vt
        bound_err = np.zeros(n + 1)
        bounds = np.where(bounds <= t[-1] + 1e-9, bounds, np.nan)
    return Alignment(run, t, tau, proj, bounds, bound_err, vertex_s)


def edge_status(al: Alignment, schedule: CommandSchedule) -> np.ndarray:
    """(N,) ``"complete"``, ``"partial"`` or ``"missing"`` per edge; once an edge is not
    complete, none after it is.

    Raises
    ------
    RunAlignmentError
        No complete edge, or a pace outside ``1/MAX_PACE_RATIO - MAX_PACE_RATIO`` x the plan's.
    """
    e = schedule.edges
    n = len(e)
    run, t, tau, proj, bounds, vertex_s = al.run, al.t, al.tau, al.proj, al.bounds, al.vertex_s
    status = []
    for j in range(n):
        a, b2 = bounds[j], bounds[j + 1]
        if np.isfinite(a) and np.isfinite(b2) and b2 > a:
            status.append("complete")
        elif np.isfinite(a) and a < t[-1]:
            status.append("partial")
        else:
            status.append("missing")
    status = np.array(status)
    for j in range(n):  # once an edge is not complete, none after it is
        if status[j] != "complete":
            status[j + 1 :] = np.where(status[j + 1 :] == "complete", "missing", status[j + 1 :])
            break
    ok = status == "complete"
    if not ok.any():
        raise RunAlignmentError(
            f"{run.source}: the run covers no complete edge of the plan (run {t[-1]:.3g} s "
            f"after offset {tau:.3g} s; first edge {e['duration_s'].iloc[0]:.3g} s"
            + (
                f", progress {float(np.max(proj.progress_m)):.3g} m of {vertex_s[-1]:.3g} m"
                if proj is not None
                else ""
            )
            + "); is it the run of this plan?"
        )
    lo = np.where(ok, bounds[:-1], np.nan)
    hi = np.where(ok, bounds[1:], np.nan)
    pace = float(np.median((hi - lo)[ok] / e["duration_s"].to_numpy(float)[ok]))
    if not (1.0 / MAX_PACE_RATIO <= pace <= MAX_PACE_RATIO):
        raise RunAlignmentError(
            f"{run.source}: the run takes {pace:.3g} x the planned time per edge (median over "
            f"{int(ok.sum())} edges; accepted 1/{MAX_PACE_RATIO:g}-{MAX_PACE_RATIO:g} x): it "
            "does not execute this plan's commands (another plan's run, or a time axis not in "
            "seconds?)."
        )
    return status


def last_pose(run: ExecutedRun) -> tuple[float, float, float]:
    """``(x_m, y_m, yaw_rad)`` of the run's last sample (NaN without a pose); the yaw from the
    track's last 0.3 m where none is logged."""
    if not run.has_pose:
        return (math.nan, math.nan, math.nan)
    x, y = float(run.x_m[-1]), float(run.y_m[-1])
    if run.yaw_rad is not None:
        yaw = float(run.yaw_rad[-1])
    else:
        xy = run.xy()[::-1]
        yaw = _heading(xy) + math.pi
    yaw = (yaw + math.pi) % (2 * math.pi) - math.pi
    return (x, y, yaw)


def align_start(run: ExecutedRun, start_pose: np.ndarray) -> ExecutedRun:
    x, y = run.x_m, run.y_m
    yaw0 = float(run.yaw_rad[0]) if run.yaw_rad is not None else _heading(run.xy())
    rot = float(start_pose[2]) - yaw0 if np.isfinite(start_pose[2]) else 0.0
    c, s = math.cos(rot), math.sin(rot)
    dx, dy = x - x[0], y - y[0]
    nx = start_pose[0] + c * dx - s * dy
    ny = start_pose[1] + s * dx + c * dy
    yaw = None if run.yaw_rad is None else run.yaw_rad + rot
    return replace(run, x_m=nx, y_m=ny, yaw_rad=yaw)


def _heading(xy: np.ndarray, dist_m: float = 0.3) -> float:
    """Heading [rad] of the first ``dist_m`` of a track (0 if it never moves that far)."""
    d = np.hypot(*(xy - xy[0]).T)
    k = np.flatnonzero(d >= dist_m)
    if not k.size:
        return 0.0
    v = xy[k[0]] - xy[0]
    return float(math.atan2(v[1], v[0]))
