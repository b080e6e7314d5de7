"""The verdict of a run against its plan: totals over the complete edges, the tolerance (the
power model's own held-out error, the model file's ``validation_error_pct.power.total``, an
average relative error of the total power on held-out trials; or ``tolerance_pct``), whether
the measured energy is within it and, where it is not, which edges carry the difference
(grouped by turn radius and speed, and as the two-factor correction of :mod:`.refit`); what a
truncated run leaves out, and the notes a reader needs (battery power, samples past the plan).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from locopower.planning.execution.attribution import residual_groups, turn_class
from locopower.planning.execution.check_config import SIGNIFICANT_SIGMA, CheckConfig
from locopower.planning.execution.edge_measures import EdgeMeasures
from locopower.planning.execution.run_alignment import Alignment, last_pose
from locopower.planning.execution.schedule import CommandSchedule


def summarise(
    schedule: CommandSchedule,
    al: Alignment,
    measures: EdgeMeasures,
    cfg: CheckConfig,
    use_pose: bool,
) -> tuple[dict, pd.DataFrame, list[str]]:
    """``(summary, groups, notes)`` of the measured edges (see the module docstring)."""
    run, t, tau, proj = al.run, al.t, al.tau, al.proj
    edges, dist_src = measures.edges, measures.distance_source
    e = schedule.edges
    n = len(e)
    vt = schedule.vertex_times_s()
    tp = t - tau
    ok = (edges["status"] == "complete").to_numpy()
    noise_pct = edges["noise_pct"].to_numpy(float)
    notes: list[str] = []
    c = edges[ok]
    tot_pred = float(c["predicted_energy_j"].sum()) if schedule.has_energy else None
    tot_meas = float(c["measured_energy_j"].sum())
    tot_res_pct = 100.0 * (tot_meas - tot_pred) / tot_pred if tot_pred else None
    model = schedule.model
    tol, tol_src = cfg.tolerance_pct, "--tolerance-pct"
    if tol is None and model is not None:
        held = (model.validation_error_pct or {}).get("power", {})
        if isinstance(held, dict) and held.get("total") is not None:
            tol, tol_src = float(held["total"]), "model held-out error (power, total)"
    within = None if tol is None or tot_res_pct is None else bool(abs(tot_res_pct) <= tol)
    if tol is None and schedule.has_energy:
        notes.append(
            "the plan's power model carries no held-out error (it was not fitted by `locopower "
            "fit`, e.g. the published model): no within/outside verdict; pass --tolerance-pct."
        )
    missing = edges[~ok]
    truncated = None
    if len(missing):
        first = int(missing["edge"].iloc[0])
        truncated = {
            "first_edge_not_covered": first,
            "edges_not_covered": len(missing),
            "partial_edges": missing.loc[missing["status"] == "partial", "edge"].tolist(),
            "missing_energy_j": float(missing["predicted_energy_j"].sum()) if tot_pred else None,
            "missing_duration_s": float(missing["predicted_duration_s"].sum()),
            "missing_distance_m": float(missing["predicted_distance_m"].sum()),
            "covered_fraction_distance": float(
                c["predicted_distance_m"].sum() / schedule.distance_m
            ),
        }
        notes.append(
            f"truncated run: edges {first}-{n - 1} ({len(missing)} of {n}; "
            f"{truncated['missing_distance_m']:.3g} m, {truncated['missing_duration_s']:.3g} s"
            + (f", {truncated['missing_energy_j']:.4g} J predicted" if tot_pred else "")
            + ") are not (fully) covered and left out of the totals."
        )
    if run.power_source != "power_w" and schedule.has_energy:
        notes.append(
            "power is the battery's (voltage_v * current_a): it includes what the motors do not "
            "draw (electronics, converter losses), while the XRL model predicts motor power; log "
            "power_w, or judge the residual against a model fitted on battery power."
        )
    if t[-1] - tau > 1.5 * vt[-1]:
        notes.append(
            f"the run lasts {t[-1] - tau:.3g} s after the plan's start, the plan {vt[-1]:.3g} s: "
            "samples after the last edge are ignored."
        )
    last = last_pose(run)
    goal = schedule.meta.get("goal") or {}
    reached = None
    if run.has_pose and goal.get("center") is not None:
        gc = goal["center"]
        r = goal.get("radius") or 0.0
        reached = bool(math.hypot(last[0] - gc[0], last[1] - gc[1]) <= r + cfg.end_tolerance_m)
    elif not run.has_pose:
        reached = bool(ok.all())
    ct_all = proj.cross_track_m[(tp >= 0) & (tp <= vt[-1])] if proj is not None else None
    summary = {
        "scenario": schedule.meta.get("scenario"),
        "run": run.source,
        "run_synthetic": run.synthetic,
        "run_label": run.meta.get("label", ""),
        "power_source": run.power_source,
        "distance_source": dist_src,
        "alignment": {
            "mode": "pose" if use_pose else "time",
            "time_offset_s": tau,
            "align_start": bool(cfg.align_start),
        },
        "edges": n,
        "edges_complete": int(ok.sum()),
        "predicted_energy_j": tot_pred,
        "measured_energy_j": tot_meas if schedule.has_energy else None,
        "residual_energy_pct": tot_res_pct,
        "predicted_duration_s": float(c["predicted_duration_s"].sum()),
        "measured_duration_s": float(c["measured_duration_s"].sum()),
        "predicted_distance_m": float(c["predicted_distance_m"].sum()),
        "measured_distance_m": float(c["measured_distance_m"].sum()) if dist_src else None,
        "cross_track_rms_m": float(np.sqrt(np.mean(ct_all**2)))
        if ct_all is not None and ct_all.size
        else None,
        "cross_track_max_m": float(np.max(ct_all)) if ct_all is not None and ct_all.size else None,
        "noise_pct_median": float(np.nanmedian(noise_pct[ok]))
        if np.isfinite(noise_pct[ok]).any()
        else None,
        "significant_edges": int(edges["significant"].sum()),
        "tolerance_pct": tol,
        "tolerance_source": tol_src if tol is not None else None,
        "within_tolerance": within,
        "truncated": truncated,
        "last_pose": list(last),
        "reached_goal": reached,
    }
    groups = residual_groups(c)
    if within is False and tot_pred:
        where = []
        for by in ("turn radius", "speed"):
            g = groups[groups["by"] == by]
            if len(g) > 1:
                top = g.loc[g["excess_share_pct"].abs().idxmax()]
                where.append(
                    f"by {by}: {top['excess_share_pct']:.0f} % on {top['group']} edges "
                    f"({top['residual_pct']:+.1f} % there)"
                )
        spread = "; ".join(where) if where else "spread over every edge class"
        notes.append(
            f"measured energy is {tot_res_pct:+.1f} % off the prediction, outside the "
            f"{tol:.3g} % tolerance; the difference: {spread}."
        )
    sig_edges = edges[edges["significant"]]
    if len(sig_edges) >= 2:
        cls = sig_edges["turn_radius_m"].map(lambda r: turn_class(r, c["turn_radius_m"].to_numpy()))
        counts = ", ".join(f"{g}: {k}" for g, k in cls.value_counts().items())
        sign = "above" if sig_edges["residual_pct"].mean() > 0 else "below"
        notes.append(
            f"{len(sig_edges)} edges are off by more than {SIGNIFICANT_SIGMA:g}x their noise "
            f"(mostly {sign} the prediction): {counts}."
        )
    if model is not None and schedule.has_energy and int(ok.sum()) >= 2:
        from locopower.planning.execution.refit import fit_correction

        corr = fit_correction(
            model,
            c["speed_mps"].to_numpy(),
            c["turn_radius_m"].to_numpy(),
            c["measured_duration_s"].to_numpy(),
            c["measured_energy_j"].to_numpy() * 1.0,
            source=run.source,
        )
        summary["correction"] = {k: v for k, v in corr.to_dict().items() if k != "model"}
    return summary, groups, notes
