"""One MuJoCo run of the crawl gait (:mod:`locopower.sim.crawl`): speed, powers, epsilons and the
measured static stability margin.

The wheels are locked (equalities ``lock_<leg>``) so they act as soles. The robot starts in the
gait's posture at ``t = 0`` moving at the commanded speed; the first period is excluded, and the
last half of the remaining whole periods (at least 2) is averaged with the same steady-state
rule as skating. Along the run the
margin is measured from the simulated state: the whole robot's centre of mass (``com`` sensor)
against the convex hull of the planned stance feet at their simulated positions.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from locopower.errors import ConfigError
from locopower.sim.contact import MU_N_VINYL
from locopower.sim.crawl import MARGIN_TOLERANCE_M, CrawlGait, support_margins_m
from locopower.sim.motor import MotorParameters, NegativePower
from locopower.sim.params import SimParams
from locopower.sim.result import RunContext, SimResult, assemble_result
from locopower.sim.robot import Robot, builtin_robot
from locopower.sim.runner import Runner, RunRecord, check_duration_s
from locopower.sim.validity import ActuatorLimits, check_run, check_window_duration

#: The body counts as fallen below this drop from the ride height [m] or beyond this tilt [rad].
FALL_DROP_M = 0.05
FALL_TILT_RAD = 0.3


def default_crawl_duration_s(speed_mps: float) -> float:
    """Default simulated time [s]: 4 gait periods (1 settling + 3 averaged)."""
    return 4.0 * CrawlGait(speed_mps).period_s


def simulate_crawl(
    speed_mps: float,
    *,
    duration_s: float | None = None,
    robot: Robot | None = None,
    params: SimParams | None = None,
    motor: MotorParameters | None = None,
    gait: CrawlGait | None = None,
    mu_n: float = MU_N_VINYL,
    substeps: int = 5,
    negative_power: NegativePower = "count",
) -> SimResult:
    """Simulate the crawl at a commanded speed.

    Parameters
    ----------
    speed_mps
        Commanded body speed [m/s] (sets the period ``S / (beta v)``).
    duration_s
        Simulated time [s] (default :func:`default_crawl_duration_s`).
    robot, params, motor
        The robot (its ride height is the crawl's; its hip positions and reach set the
        posture), simulation parameters (gear model, drive overrides, step; the wheels are
        locked so the lateral law plays no part) and motor model, as in
        :func:`locopower.sim.skating.simulate_skating`.
    gait
        Gait settings (default ``CrawlGait(speed_mps)``: duty 0.75, stroke 0.18 m, height
        0.05 m); its speed must equal ``speed_mps``.
    mu_n
        Friction of the soles on the floor (default vinyl).
    substeps, negative_power
        As in :func:`locopower.sim.skating.simulate_skating` (locked wheels have no rolling
        resistance: the wheel-level power is the friction work of foot slip).

    Returns
    -------
    SimResult
        Metrics as for skating plus ``commanded_speed_mps``, ``stability_margin_min_m``
        (measured over the averaging window), ``planned_margin_min_m``, ``fell`` and
        ``margin_lost``. A run that fell or lost its margin has NaN speed, powers and
        epsilons and ``steady_state`` False: it is never averaged.
    """
    from locopower.sim.skating import robot_metrics, sim_param_metrics

    cfg = robot or builtin_robot()
    params = params or SimParams()
    gait = gait or CrawlGait(speed_mps)
    if not math.isclose(gait.speed_mps, speed_mps):
        raise ConfigError(f"gait.speed_mps={gait.speed_mps} differs from speed_mps={speed_mps}.")
    period = gait.period_s
    if duration_s is None:
        duration_s = 4.0 * period
    duration_s = check_duration_s(duration_s)
    check_window_duration(duration_s, period, min(period, 0.4 * duration_s), need_s=period / 0.6)
    runner = Runner(
        lambda t: gait.joint_targets(t, cfg),
        period,
        cfg,
        params,
        mu_t=0.0,
        mu_n=mu_n,
        substeps=substeps,
        lock_wheels=True,
    )
    motor = motor or runner.cfg.motor(params.gear_model)
    h = 1e-4
    _, _, body = gait.plan(np.array([0.0, h]), cfg)
    runner.root_xy0 = body[0]
    runner.root_vxy0 = (body[1] - body[0]) / h - np.array([speed_mps, 0.0])
    wall0 = time.perf_counter()
    n_blocks = max(1, round(duration_s / runner.block_s))
    rec = runner.run(speed_mps, n_blocks)
    wall_s = time.perf_counter() - wall0
    ctx = RunContext(
        params={"speed_mps": float(speed_mps)},
        period_s=period,
        reference_speed_mps=float(speed_mps),
        cfg=runner.cfg,
        motor=motor,
        ix=runner.ix,
        lateral_law="rigid",
        mu_t=0.0,
        negative_power=negative_power,
        settle_s=min(period, 0.4 * duration_s),
        wall_s=wall_s,
        duration_s=duration_s,
        sim_time_s=float(rec.t_s[-1]),
        substeps=substeps,
        total_mass_kg=runner.mass_kg,
        mu_n=runner.mu_n,
        min_periods=2,
        extra_metrics={
            **sim_param_metrics(params, runner.cfg),
            **robot_metrics(cfg),
            "lateral_law": "locked wheels",
            "lateral_reach_m": gait.lateral_reach_m,
            "ride_height_m": cfg.ride_height_m,
        },
    )
    res = _with_stability(assemble_result(rec, ctx), gait, cfg, rec, runner)
    if not res.metrics["fell"]:  # a fall is reported by its own flag (NaN averages)
        # raises NonPhysicalRunError (e.g. beyond the actuators)
        check_run(res, motor, gait="crawl", limits=ActuatorLimits.of(runner.cfg))
    return res


def _with_stability(
    res: SimResult, gait: CrawlGait, cfg: Robot, rec: RunRecord, runner: Runner
) -> SimResult:
    """``res`` with the measured stability margin and the fall verdict (a new result)."""
    ix = runner.ix
    t = rec.t_s
    sens = rec.sensordata
    _, stance, _ = gait.plan(t, cfg)
    hubs = np.stack([sens[:, a : a + 2] for a in ix.hub_position_adr], axis=1)  # (n, 4, 2)
    com = sens[:, ix.com_adr : ix.com_adr + 2]
    margin = support_margins_m(hubs, stance, com)
    quat = rec.root_q[:, 3:7]
    w, x, y, z = quat.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    fell = bool(
        rec.root_q[:, 2].min() < cfg.ride_height_m - FALL_DROP_M
        or np.abs(roll).max() > FALL_TILT_RAD
        or np.abs(pitch).max() > FALL_TILT_RAD
    )
    win = res.window
    sel = (t > win.start_s) & (t <= win.end_s)
    margin_min = float(margin[sel].min()) if sel.any() else math.nan
    planned = gait.planned_margins(t[sel], cfg) if sel.any() else np.array([math.nan])
    lost = not (margin_min >= -MARGIN_TOLERANCE_M)
    mt = dict(res.metrics)
    v_cmd = gait.speed_mps
    mt.update(
        {
            "commanded_speed_mps": v_cmd,
            "speed_error_rel": (mt["speed_mps"] - v_cmd) / v_cmd,
            "stability_margin_min_m": margin_min,
            "stability_margin_mean_m": float(margin[sel].mean()) if sel.any() else math.nan,
            "planned_margin_min_m": float(planned.min()),
            "fell": fell,
            "margin_lost": bool(lost),
            "max_tilt_rad": float(max(np.abs(roll).max(), np.abs(pitch).max())),
            "period_s": gait.period_s,
        }
    )
    if fell or lost:
        for k in ("speed_mps", "power_wh_w", "power_j_w", "power_e_w", "eps_wh", "eps_j", "eps_e"):
            mt[k] = math.nan
        mt["steady_state"] = False
    for k in ("quasi_static_speed_mps", "speed_over_v_qs", "eps_wh_identity"):
        mt.pop(k, None)
    return replace(
        res,
        series={**res.series, "stability_margin_m": margin},
        metrics=mt,
        info={**res.info, "title": f"crawl at {v_cmd:.3g} m/s (period {gait.period_s:.3g} s)"},
    )
