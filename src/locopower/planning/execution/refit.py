"""Correcting an XRL power model on an executed run, and re-planning the rest of the mission.

Every XRL power curve is ``A exp(-B rho) + C``: the ``C`` terms are the straight-line part of
the power (what remains as ``rho -> inf``) and the ``A exp(-B rho)`` terms the extra power of
turning. Per edge the predicted power splits accordingly, ``P = P_base + P_turn``; a run
measures each edge's energy ``E_k``, and the correction ::

    E_k ~ s_base * P_base,k * d_k + s_turn * P_turn,k * d_k

is fitted by linear least squares (two numbers: how much hungrier the robot is on the straight
part and on the turning part). The corrected model scales every ``C`` by ``s_base`` and every
``A`` by ``s_turn``: it stays in the model family, so both planner backends plan with it and it
saves as a model file. Its error is the leave-one-edge-out mean relative error of the edge
energies (the run's own held-out error). A run with no turning edges cannot tell ``s_turn``:
then ``s_turn = s_base`` (said in the note). With the training logs the model came from, every
coefficient is refitted instead (:mod:`.joint_refit`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from locopower.errors import DataError
from locopower.xrl.curves import ExpCurve
from locopower.xrl.model import XrlModel


def _split_curve(c: ExpCurve, rho: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(base, turn) parts of a curve at radii ``rho`` (inf allowed)."""
    if c.is_constant:
        value = c.A + c.C if c.B == 0 else c.C
        return np.full(rho.shape, value), np.zeros(rho.shape)
    with np.errstate(over="ignore"):
        return np.full(rho.shape, c.C), c.A * np.exp(-c.B * rho)


def _scale_curve(c: ExpCurve, s_base: float, s_turn: float) -> ExpCurve:
    if c.is_constant:
        return ExpCurve.constant((c.A + c.C if c.B == 0 else c.C) * s_base)
    return ExpCurve(c.A * s_turn, c.B, c.C * s_base)


def power_parts_w(
    model: XrlModel, speed_mps: np.ndarray, turn_radius_m: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Straight-line and turning parts [W] of the total power at ``(v, rho)``, each (b,).

    Their sum is :meth:`PowerModel.total_power_w` (straight ``rho = inf`` costed as the
    model's ``straight`` mode says).
    """
    pw = model.power
    v = np.asarray(speed_mps, float)
    rho = np.asarray(turn_radius_m, float)
    if pw.straight == "gentlest-arc":
        rho = np.where(np.isinf(rho), pw.radius_range_m[1], rho)
    base = np.zeros(v.shape)
    turn = np.zeros(v.shape)
    for side in (pw.inner, pw.outer):
        for curve, mult in ((side.a, v), (side.b, 1.0)):
            b_part, t_part = _split_curve(curve, rho)
            base = base + b_part * mult
            turn = turn + t_part * mult
    return base, turn


def corrected_model(model: XrlModel, s_base: float, s_turn: float, note: str = "") -> XrlModel:
    """``model`` with every ``C`` scaled by ``s_base`` and every ``A`` by ``s_turn``."""
    pw = model.power

    def side(s):
        return replace(s, a=_scale_curve(s.a, s_base, s_turn), b=_scale_curve(s.b, s_base, s_turn))

    power = replace(pw, inner=side(pw.inner), outer=side(pw.outer))
    return replace(
        model,
        power=power,
        name=f"{model.name} corrected (base x{s_base:.4g}, turning x{s_turn:.4g})",
        source=note or model.source,
        meta={
            **model.meta,
            "correction": {"s_base": s_base, "s_turn": s_turn, "base_model": model.name},
        },
    )


@dataclass(frozen=True)
class Correction:
    """A fitted correction (see the module docstring).

    Attributes
    ----------
    s_base, s_turn
        Factors on the straight-line and turning parts of the power.
    edges
        Edges fitted.
    turn_identified
        False when no edge turns (``s_turn`` copied from ``s_base``).
    fit_error_pct, held_out_error_pct
        Mean relative error [%] of the edge energies, in-sample and leave-one-edge-out.
    model
        The corrected model.
    """

    s_base: float
    s_turn: float
    edges: int
    turn_identified: bool
    fit_error_pct: float
    held_out_error_pct: float
    model: XrlModel

    def to_dict(self) -> dict:
        return {
            "s_base": self.s_base,
            "s_turn": self.s_turn,
            "edges": self.edges,
            "turn_identified": self.turn_identified,
            "fit_error_pct": self.fit_error_pct,
            "held_out_error_pct": self.held_out_error_pct,
            "model": self.model.name,
        }


def fit_correction(
    model: XrlModel,
    speed_mps: np.ndarray,
    turn_radius_m: np.ndarray,
    duration_s: np.ndarray,
    measured_energy_j: np.ndarray,
    *,
    source: str = "",
) -> Correction:
    """Least-squares ``s_base``, ``s_turn`` from per-edge measured energies (arrays (k,)).

    Raises
    ------
    DataError
        With fewer than 2 edges, or non-finite energies.
    """
    e = np.asarray(measured_energy_j, float)
    d = np.asarray(duration_s, float)
    if e.size < 2 or not np.isfinite(e).all():
        raise DataError(
            f"a model correction needs >= 2 complete edges with finite energy; got {e.size}."
        )
    base, turn = power_parts_w(model, speed_mps, turn_radius_m)
    X = np.column_stack([base * d, turn * d])
    turning = np.abs(X[:, 1]) > 1e-6 * np.abs(X[:, 0]).max()
    identified = int(turning.sum()) >= 1 and int((~turning).sum() + turning.sum()) >= 2

    def solve(Xs, es):
        if identified:
            coef, *_ = np.linalg.lstsq(Xs, es, rcond=None)
            return float(coef[0]), float(coef[1])
        s = float(np.dot(Xs.sum(axis=1), es) / np.dot(Xs.sum(axis=1), Xs.sum(axis=1)))
        return s, s

    s_base, s_turn = solve(X, e)
    pred = X @ np.array([s_base, s_turn])
    fit_err = float(np.mean(np.abs(pred - e) / np.abs(e)) * 100.0)
    loo = []
    for k in range(e.size):
        m = np.ones(e.size, bool)
        m[k] = False
        if identified and not (turning[m].any() and (X[m, 0] != 0).any()):
            continue
        sb, st = solve(X[m], e[m])
        loo.append(abs(X[k] @ np.array([sb, st]) - e[k]) / abs(e[k]))
    held = float(np.mean(loo) * 100.0) if loo else float("nan")
    new = corrected_model(model, s_base, s_turn, note=f"corrected on run {source}".strip())
    new = replace(
        new,
        validation_error_pct={
            "power": {"total": held},
            "method": "leave-one-edge-out on the run's edge energies",
            "base_model": model.validation_error_pct,
        },
    )
    return Correction(s_base, s_turn, int(e.size), bool(identified), fit_err, held, new)


@dataclass(frozen=True, eq=False)
class Replan:
    """The rest of the mission re-planned with the corrected model.

    Attributes
    ----------
    start
        ``(x_m, y_m, yaw_rad)`` the re-plan starts from.
    from_start
        True when the run reached the goal, so the whole mission was re-planned from the
        plan's start (for the next run).
    old_rest
        ``energy_j`` (the old model's prediction), ``energy_corrected_j`` (the corrected
        model's), ``distance_m``, ``duration_s``, ``edges`` of the old plan's remaining edges.
    outcome
        The new :class:`~locopower.planning.scenarios.running.PlanOutcome`.
    new_energy_old_model_j
        The re-plan's energy [J] predicted by the old model (its own energy is the corrected
        model's): the re-plan's predicted energy before and after the correction.
    """

    start: tuple[float, float, float]
    from_start: bool
    old_rest: dict
    outcome: object
    new_energy_old_model_j: float | None = None

    def to_dict(self) -> dict:
        o = self.outcome
        s = o.summary()
        new = {k: s[k] for k in ("status", "energy_j", "distance_m", "duration_s", "edges")}
        ctrl = o.result.controls
        new["turning_edges"] = int(np.sum(ctrl[:, 2] != 0)) if len(ctrl) else 0
        new["energy_old_model_j"] = self.new_energy_old_model_j
        old = self.old_rest
        change = None
        if new["energy_j"] is not None and old.get("energy_corrected_j"):
            change = (
                100.0 * (new["energy_j"] - old["energy_corrected_j"]) / old["energy_corrected_j"]
            )
        return {
            "start": list(self.start),
            "from_start": self.from_start,
            "old_rest": old,
            "new": new,
            "energy_change_vs_old_rest_pct": change,
        }


def replan_rest(
    schedule, correction, last_pose, reached_goal: bool, first_missing_edge: int
) -> Replan:
    """Re-plan from ``last_pose`` (or from the start when the goal was reached) with the
    corrected model (``correction.model``: a :class:`Correction` or a
    :class:`~.joint_refit.JointRefit`) on the schedule's scenario; compare with the old plan's
    rest, and price the re-plan with the old model (the schedule's) too."""
    from locopower.planning.planner import plan
    from locopower.planning.scenarios.loading import load_scenario
    from locopower.planning.scenarios.running import build_problem, outcome_of, planner_config

    src = schedule.meta.get("scenario_source") or schedule.meta.get("scenario")
    scen = load_scenario(src).with_robot(correction.model, straight=schedule.meta.get("straight"))
    e = schedule.edges
    if reached_goal:
        start = np.asarray(schedule.vertex_poses()[0], float)
        rest = e
    else:
        start = np.asarray(last_pose, float)
        rest = e.iloc[first_missing_edge:]
    res = plan(build_problem(scen, "energy", start=start), planner_config(scen, "energy"))
    outcome = outcome_of(scen, res)
    m = scen.model
    if len(rest):
        u = rest[list(schedule.control_names)].to_numpy(float)
        e_corr = float(np.sum(m.total_power_w(u) * rest["duration_s"].to_numpy(float)))
    else:
        e_corr = 0.0
    old = {
        "edges": len(rest),
        "energy_j": float(rest["energy_j"].sum()),
        "energy_corrected_j": e_corr,
        "distance_m": float(rest["distance_m"].sum()),
        "duration_s": float(rest["duration_s"].sum()),
        "turning_edges": int(np.sum(rest["turn_dir"].to_numpy() != 0))
        if "turn_dir" in rest
        else None,
    }
    e_new_old = None
    base = schedule.model
    if base is not None and len(outcome.result.controls):
        old_m = load_scenario(src).with_robot(base, straight=schedule.meta.get("straight")).model
        p_old = old_m.total_power_w(outcome.result.controls)
        e_new_old = float(np.sum(p_old * outcome.result.durations_s))
    return Replan(tuple(float(s) for s in start), bool(reached_goal), old, outcome, e_new_old)
