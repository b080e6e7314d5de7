"""Per-edge measurements of an aligned run: measured energy [J], duration [s] and distance [m]
of every complete edge, its residual against the prediction, a noise estimate, whether the
residual is significant, and the cross-track error of the executed path.

The noise of an edge is the sample-to-sample scatter of its power as a relative error of the
edge mean (white noise: scatter / sqrt(samples)), combined with the uncertainty of the edge's
boundary times (pose alignment) relative to its duration. A residual is significant beyond
:data:`~.check_config.SIGNIFICANT_SIGMA` times the noise and at least
:data:`~.check_config.MIN_SIGNIFICANT_PCT`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from locopower.planning.execution.align import cumulative, decimated_length
from locopower.planning.execution.check_config import MIN_SIGNIFICANT_PCT, SIGNIFICANT_SIGMA
from locopower.planning.execution.run_alignment import Alignment
from locopower.planning.execution.schedule import CommandSchedule


@dataclass(frozen=True, eq=False)
class EdgeMeasures:
    """The per-edge table and what it was measured from.

    Attributes
    ----------
    edges
        One row per planned edge (see :class:`~.plan_check.PlanCheck`).
    energy_cum_j
        (s,) cumulative measured energy [J] at every run sample.
    distance_source
        ``"speed_mps"``, ``"pose"``, ``"distance_m"`` or None (no distance logged).
    """

    edges: pd.DataFrame
    energy_cum_j: np.ndarray
    distance_source: str | None


def measure_edges(schedule: CommandSchedule, al: Alignment, status: np.ndarray) -> EdgeMeasures:
    """Measure every complete edge of ``schedule`` on the aligned run ``al``."""
    e = schedule.edges
    n = len(e)
    run, t, tau, proj, bounds, bound_err = al.run, al.t, al.tau, al.proj, al.bounds, al.bound_err
    energy_cum = cumulative(t, run.power_w)
    ok = status == "complete"
    lo = np.where(ok, bounds[:-1], np.nan)
    hi = np.where(ok, bounds[1:], np.nan)

    def at(curve, x):
        return np.interp(x, t, curve)

    meas_e = np.where(
        ok, at(energy_cum, np.nan_to_num(hi)) - at(energy_cum, np.nan_to_num(lo)), np.nan
    )
    meas_d = hi - lo
    if run.speed_mps is not None:
        dist_curve, dist_src = cumulative(t, run.speed_mps), "speed_mps"
    elif run.has_pose:
        dist_curve, dist_src = decimated_length(t, run.xy()), "pose"
    elif run.distance_m is not None:
        dist_curve, dist_src = run.distance_m - run.distance_m[0], "distance_m"
    else:
        dist_curve, dist_src = None, None
    meas_l = (
        np.where(ok, at(dist_curve, np.nan_to_num(hi)) - at(dist_curve, np.nan_to_num(lo)), np.nan)
        if dist_curve is not None
        else np.full(n, np.nan)
    )
    pred_e = e["energy_j"].to_numpy(float)
    # noise: the sample-to-sample scatter of power within each edge, as a relative error of
    # the edge mean (white noise: scatter / sqrt(samples)), combined with the uncertainty of
    # the edge's boundary times (pose alignment), relative to its duration
    noise_pct = np.full(n, np.nan)
    rms_ct = np.full(n, np.nan)
    max_ct = np.full(n, np.nan)
    for j in np.flatnonzero(ok):
        m = (t >= lo[j]) & (t <= hi[j])
        p = run.power_w[m]
        if p.size >= 3 and np.mean(p) > 0:
            scatter = float(np.std(np.diff(p)) / math.sqrt(2.0))
            power_pct = 100.0 * scatter / float(np.mean(p)) / math.sqrt(p.size)
            bound_pct = 100.0 * math.hypot(bound_err[j], bound_err[j + 1]) / (hi[j] - lo[j])
            noise_pct[j] = math.hypot(power_pct, bound_pct)
        if proj is not None and m.any():
            ct = proj.cross_track_m[m]
            rms_ct[j] = float(np.sqrt(np.mean(ct * ct)))
            max_ct[j] = float(np.max(ct))
    res_j = meas_e - pred_e
    with np.errstate(invalid="ignore", divide="ignore"):
        res_pct = 100.0 * res_j / pred_e
    sig = np.abs(res_pct) > np.maximum(
        SIGNIFICANT_SIGMA * np.nan_to_num(noise_pct), MIN_SIGNIFICANT_PCT
    )
    names = schedule.control_names
    edges = pd.DataFrame({"edge": e["edge"].to_numpy(int), "status": status})
    for c in names:
        edges[c] = e[c].to_numpy(float)
    edges["turn_radius_m"] = e["turn_radius_m"].to_numpy(float)
    edges["speed_mps"] = e["speed_mps"].to_numpy(float)
    edges["start_time_s"] = e["start_time_s"].to_numpy(float)
    edges["measured_start_time_s"] = lo - tau
    edges["predicted_energy_j"] = pred_e
    edges["measured_energy_j"] = meas_e
    edges["residual_j"] = res_j
    edges["residual_pct"] = res_pct
    edges["noise_pct"] = noise_pct
    edges["significant"] = np.where(ok, sig, False)
    edges["predicted_duration_s"] = e["duration_s"].to_numpy(float)
    edges["measured_duration_s"] = meas_d
    edges["predicted_distance_m"] = e["distance_m"].to_numpy(float)
    edges["measured_distance_m"] = meas_l
    edges["cross_track_rms_m"] = rms_ct
    edges["cross_track_max_m"] = max_ct
    return EdgeMeasures(edges, energy_cum, dist_src)
