"""One skating run of the Roller-Walker in MuJoCo: time series, steady speed, powers, epsilons.

How a run goes (:func:`simulate_skating`):

1. **Warm start** (default ``warm_start="search"``): the robot starts in the trajectory's
   posture at ``t = 0``, joints moving at the trajectory's rates, the body moving forward at a
   starting speed and each wheel spinning at ``v / r``. The starting speed is found by
   :func:`find_steady_speed`: the first guess :func:`expected_speed_mps` (the no-slip speed
   ``d0 omega / theta0`` for the rigid law, the slip estimate otherwise; capped at 4 m/s) if
   the robot sustains it (one 3-period probe, the usual case for theta0 >~ 0.12 rad), or a
   bisection on the per-period speed change between rest and that estimate. From rest the robot
   may need tens of seconds (up to minutes near the propulsion threshold) to reach its steady
   speed. ``warm_start=True`` starts at a given speed, ``False`` from rest.
2. **Integration**: MuJoCo steps (``SimParams.timestep_s``, default 1 ms) in blocks of
   ``substeps`` (default 5), each step ``mj_step1`` / contact forces / ``mj_step2`` in
   compiled code (:mod:`locopower.sim.lateral`). The joint servos (PD with rate feed-forward
   on the inverse kinematics of ``d(t), theta(t)``) get new target slopes once per block;
   their targets are actuator activations that integrate those slopes, so they move
   continuously (piecewise-linear through the trajectory). The rolling-resistance torque and
   the lateral force of the contact law are recomputed every step (wheel load of the previous
   step). Every block end is one sample of the time series; all sampled quantities are
   sensors evaluated in the same MuJoCo stage. A test shows that ``substeps=5`` gives the
   metrics of ``substeps=1`` within 0.5 %.
3. **Averaging**: the last half of the whole gait periods after ``settle_s``
   (:func:`locopower.sim.metrics.steady_window`); the speed is the body's forward displacement
   over that window divided by its length, the powers are sample means over it.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numpy.typing import NDArray

from locopower.energetics import STANDARD_GRAVITY_MPS2
from locopower.errors import ConfigError
from locopower.sim.contact import MU_N_VINYL, MU_T_VINYL
from locopower.sim.kinematics import leg_ik
from locopower.sim.metrics import steady_window
from locopower.sim.model import LEG_FRONT, LEG_JOINTS, LEG_SIDE, LEGS
from locopower.sim.motor import MotorParameters, NegativePower
from locopower.sim.params import SimParams
from locopower.sim.result import RunContext, SimResult, assemble_result
from locopower.sim.robot import Robot, builtin_robot
from locopower.sim.runner import (
    Runner,
    RunRecord,
    check_duration_s,
    concat_records,
    set_initial_state,
)
from locopower.sim.trajectory import SkatingTrajectory
from locopower.sim.validity import ActuatorLimits, check_gait_workspace, check_run

__all__ = [
    "SimResult",
    "find_steady_speed",
    "joint_targets",
    "set_initial_state",
    "simulate_skating",
]

#: Cap on the warm-start speed [m/s] (the no-slip estimate diverges as theta0 -> 0).
WARM_SPEED_CAP_MPS = 4.0
#: Early-stop rule of :func:`simulate_skating` (``stop_when_steady``): the run ends at the first
#: whole period, once the settling time and ``STOP_MIN_PERIODS`` periods are simulated, at which
#: the two halves of the averaging window differ in mean speed by at most
#: ``max(STOP_TOL_REL * v, STOP_TOL_ABS_MPS)``: 100 times stricter than the ``steady_state``
#: verdict (2 %, 3 mm/s). Runs approach their steady speed geometrically (at the hardware point
#: the per-period change shrinks by ~0.7 each period), so the window mean then lies within about
#: the drift of the asymptote: 0.02 % here, what a 20 s run gave before at that point (0.014 %).
STOP_MIN_PERIODS = 4
STOP_TOL_REL = 0.0002
STOP_TOL_ABS_MPS = 0.0001
#: Warm-start probes last this many gait periods (:func:`find_steady_speed`).
PROBE_PERIODS = 3


def joint_targets(
    traj: SkatingTrajectory, cfg: Robot, t_s: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Joint angle targets and rates of the 12 actuated joints at times ``t_s``.

    Returns
    -------
    q, qd
        Shape (n, 12), order ``LEGS`` x ``LEG_JOINTS`` [rad], [rad/s]. Rates are the exact
        chain rule of the analytic IK, evaluated by central differences of 1e-5 s.
    """
    t = np.asarray(t_s, dtype=float)
    h = 1e-5
    q = np.empty((t.size, 12))
    qd = np.empty((t.size, 12))
    lengths = {
        "coxa_m": cfg.coxa_length_m,
        "thigh_m": cfg.thigh_length_m,
        "shank_m": cfg.shank_length_m,
    }
    for front in (True, False):
        # left and right legs of a pair move alike: the same hip and knee, mirrored yaw
        out = []
        for tt in (t, t + h, t - h):
            d, _ = traj.reach(tt, front)
            th, _ = traj.steering(tt, front)
            out.append(leg_ik(d, cfg.foot_drop_m, th, side=1, **lengths))
        for i, leg in enumerate(LEGS):
            if LEG_FRONT[leg] != front:
                continue
            for k in range(len(LEG_JOINTS)):
                mirror = LEG_SIDE[leg] if k == 0 else 1  # yaw = -side * theta
                q[:, 3 * i + k] = mirror * out[0][k]
                qd[:, 3 * i + k] = mirror * ((out[1][k] - out[2][k]) / (2 * h))
    return q, qd


def expected_speed_mps(
    traj: SkatingTrajectory, params: SimParams, mass_kg: float, mu_t: float
) -> float:
    """First guess of the steady speed [m/s] for the warm start.

    The no-slip speed ``v_qs = d0 omega / theta0`` for the ``rigid`` law; with lateral slip the
    thrust balance of small steering angles gives ``v / v_qs ~ 1 / (1 + 2 mu_t / (theta0^2
    c_a))`` (``notes/wheel-lateral-slip.md``), with ``c_a = v_qs / (k m g / 4)`` for ``fds``
    (``mass_kg``: the simulated model's total mass).
    """
    v_qs = traj.quasi_static_speed_mps
    if params.lateral_law == "rigid" or traj.theta0_rad <= 0 or not (v_qs > 0):
        return v_qs
    if params.lateral_law == "slip-angle":
        c_a = params.cornering_stiffness_per_rad
    else:
        c_a = v_qs / (params.fds_k_mps_per_n * mass_kg * STANDARD_GRAVITY_MPS2 / 4)
    return v_qs / (1.0 + 2.0 * mu_t / (traj.theta0_rad**2 * c_a))


def find_steady_speed(
    runner: Runner,
    quasi_static_speed_mps: float,
    *,
    cap_mps: float,
    probe_periods: int = 3,
    max_probes: int = 10,
    tol_rel: float = 0.003,
    tol_abs: float = 0.002,
) -> tuple[float, int]:
    """Estimate the steady forward speed by bisection on the per-period speed change.

    Each probe starts the robot at a trial speed and measures how its period-mean speed
    changes over the last of ``probe_periods`` periods. The first trial is the no-slip estimate
    ``d0 omega / theta0`` (capped at ``cap_mps``); if the robot keeps it, that is the answer.
    If it slows down, the bracket ``(0, estimate)`` is bisected keeping "speeds up" below and
    "slows down" above, which converges on a stable equilibrium speed (where the gait's mean
    thrust balances the resistance). Returns (speed [m/s], number of probes).

    The speed is never negative (the gaits are forward gaits; a robot that cannot propel
    itself has steady speed 0): every comparison with zero uses the drift tolerance
    ``max(tol_rel * |v|, tol_abs)``, never exact float equality, because a from-rest probe
    drifts by float noise (e.g. +4e-4 m/s) on some CPUs.
    """
    v_hi = min(quasi_static_speed_mps, cap_mps)
    if not (v_hi > 0):
        return 0.0, 0
    v_end, dv = runner.speed_drift(v_hi, probe_periods)
    probes = 1
    if dv >= -max(tol_rel * abs(v_end), tol_abs):
        return max(v_end, 0.0), probes
    lo, hi = 0.0, v_hi
    v_lo_end, dv_lo = runner.speed_drift(0.0, probe_periods)
    probes += 1
    if dv_lo <= tol_abs and v_lo_end <= tol_abs:
        # no propulsion: from rest it does not speed up beyond a numerical creep of a fraction
        # of a mm/s per period (the same tolerance as the convergence test)
        return 0.0, probes
    lo = max(lo, v_lo_end)
    while probes < max_probes and hi - lo > max(tol_rel * hi, tol_abs):
        mid = 0.5 * (lo + hi)
        v_end, dv = runner.speed_drift(mid, probe_periods)
        probes += 1
        if abs(dv) <= max(tol_rel * abs(v_end), tol_abs):
            return max(v_end, 0.0), probes
        if dv > 0:
            lo = max(mid, min(v_end, hi))
        else:
            hi = min(mid, max(v_end, lo)) if v_end > lo else mid
    return max(0.5 * (lo + hi), 0.0), probes


def default_settle_s(period_s: float, run_s: float) -> float:
    """Time excluded before averaging [s]: 2 periods, at least 2 s, at most 40 % of the run."""
    return min(max(2.0 * period_s, 2.0), 0.4 * run_s)


def integrate_until_steady(
    runner: Runner,
    head: RunRecord | None,
    n_max_blocks: int,
    *,
    stop_when_steady: bool = True,
    settle_s: float | None = None,
) -> RunRecord:
    """Integrate from the runner's current state (``head``: the record that led to it, kept
    as the start of the run) up to ``n_max_blocks`` samples in all, stopping at the first whole
    gait period that meets the early-stop rule (:data:`STOP_TOL_REL`) when
    ``stop_when_steady``."""
    period, block = runner.period_s, runner.block_s
    rec = head if head is not None else runner.resume(0)
    done = rec.t_s.size
    if not stop_when_steady:
        if done >= n_max_blocks:
            return rec
        return concat_records(rec, runner.resume(n_max_blocks - done))
    t0 = float(rec.t_s[0]) - block if done else 0.0  # start of the run's clock
    while done < n_max_blocks:
        t_now = t0 + done * block
        settle = default_settle_s(period, t_now) if settle_s is None else settle_s
        # first check once the settling time and STOP_MIN_PERIODS periods are in, then every
        # period (the check lands on whole periods counted from the start of the run)
        want_s = max(settle + STOP_MIN_PERIODS * period, t_now + period)
        want_s = period * math.ceil((want_s - t0) / period - 1e-9) + t0
        n = min(max(1, round((want_s - t_now) / block)), n_max_blocks - done)
        rec = concat_records(rec, runner.resume(n))
        done += n
        t = rec.t_s
        settle = default_settle_s(period, float(t[-1]) - t0) if settle_s is None else settle_s
        win = steady_window(
            t,
            rec.root_q[:, 0],
            period,
            settle_s=t0 + settle,
            min_periods=STOP_MIN_PERIODS,
            tol_rel=STOP_TOL_REL,
            tol_abs=STOP_TOL_ABS_MPS,
        )
        if win.steady:
            break
    return rec


def simulate_skating(
    d0_m: float,
    theta0_rad: float,
    omega_radps: float,
    phi_rad: float = math.pi / 2,
    *,
    duration_s: float = 30.0,
    robot: Robot | None = None,
    params: SimParams | None = None,
    motor: MotorParameters | None = None,
    mu_t: float = MU_T_VINYL,
    mu_n: float = MU_N_VINYL,
    warm_start: bool | str = "search",
    warm_speed_mps: float | None = None,
    settle_s: float | None = None,
    substeps: int = 5,
    negative_power: NegativePower = "count",
    stop_when_steady: bool | None = None,
) -> SimResult:
    """Simulate straight skating and measure speed, powers and specific resistances.

    Parameters
    ----------
    d0_m, theta0_rad, omega_radps, phi_rad
        Skating trajectory parameters (:class:`~locopower.sim.trajectory.SkatingTrajectory`).
    duration_s
        Simulated time of the measured run [s] (its settling time included), at most when
        ``stop_when_steady``. When the warm-start search accepts a probe, the run continues
        from that probe's end (the probe is the start of the run); other probes come on top
        and are counted in ``sim_time_s``.
    robot
        The robot (default: the built-in Roller-Walker, :func:`locopower.sim.robot.
        builtin_robot`); ``params`` may override its drive values.
    params
        Lateral contact law, gear model, drive overrides, time step and integrator (default:
        the calibrated defaults, :class:`~locopower.sim.params.SimParams`).
    motor
        Electrical motor model (default: the robot's, with the gear model of ``params``).
    mu_t, mu_n
        Rolling-resistance coefficient of the wheels and their friction along the axle (the
        floor's; default vinyl).
    warm_start
        ``"search"`` (default): start at the speed found by :func:`find_steady_speed` from the
        first guess :func:`expected_speed_mps`;
        ``True``: start at ``warm_speed_mps`` (default the no-slip estimate, capped);
        ``False``: start from rest.
    warm_speed_mps
        Starting speed for ``warm_start=True`` [m/s].
    settle_s
        Time excluded before averaging [s] (default: 2 periods, at least 2 s, at most 40 % of
        the run).
    substeps
        MuJoCo steps per control/rolling-resistance update and per sample (1 = every step).
    negative_power
        Regenerated electrical power: ``"count"`` or ``"clip"``.
    stop_when_steady
        End the run at the first whole period after the settling time plus
        :data:`STOP_MIN_PERIODS` periods at which the averaging window's two halves agree in
        mean speed within :data:`STOP_TOL_REL`; ``False`` always runs ``duration_s``. Default
        (``None``): stop when warm-started, run the whole ``duration_s`` from rest (a run from
        rest is the velocity-versus-time trace of study 1).

    Returns
    -------
    SimResult

    Raises
    ------
    ConfigError
        For parameters outside the robot's workspace or a run too short to average
        (:func:`locopower.sim.validity.check_gait_workspace`), whatever the validity ranges.
    NonPhysicalRunError
        If the run did not skate (:func:`locopower.sim.validity.check_run`).
    """
    params = params or SimParams()
    robot = robot or builtin_robot()
    if not (isinstance(substeps, int) and substeps >= 1):
        raise ConfigError(f"substeps={substeps!r} must be an integer >= 1.")
    duration_s = check_duration_s(duration_s)
    if warm_start not in (True, False, "search"):
        raise ConfigError(f"warm_start={warm_start!r} must be 'search', True or False.")
    traj = SkatingTrajectory(d0_m, theta0_rad, omega_radps, phi_rad, d_offset_m=robot.d_offset_m)
    check_gait_workspace(
        d0_m, theta0_rad, omega_radps, phi_rad, duration_s, robot, settle_s=settle_s
    )
    runner = Runner(
        lambda t: joint_targets(traj, robot, t),
        traj.period_s,
        robot,
        params,
        mu_t=mu_t,
        mu_n=mu_n,
        substeps=substeps,
    )
    motor = motor or runner.cfg.motor(params.gear_model)
    wall0 = time.perf_counter()
    probes = 0
    probe_time = 0.0
    guess = expected_speed_mps(traj, params, runner.mass_kg, mu_t)
    head = None
    if warm_start == "search":
        v0, probes = find_steady_speed(
            runner, guess, cap_mps=WARM_SPEED_CAP_MPS, probe_periods=PROBE_PERIODS
        )
        probe_blocks = max(2, round(PROBE_PERIODS * traj.period_s / runner.block_s))
        probe_time = probes * probe_blocks * runner.block_s
        last = runner.last_probe
        if last is not None and v0 > 0 and v0 == max(last[2], 0.0):
            # the accepted probe ended near the steady state (at v0): the run goes on from there
            head = last[1]
            probe_time -= probe_blocks * runner.block_s
    elif warm_start:
        v0 = warm_speed_mps
        if v0 is None:
            v0 = min(guess, WARM_SPEED_CAP_MPS)
    else:
        v0 = 0.0
    n_blocks = max(1, round(duration_s / runner.block_s))
    if stop_when_steady is None:
        stop_when_steady = warm_start is not False
    if head is None:
        head = runner.run(float(v0), 0)
    rec = integrate_until_steady(
        runner, head, n_blocks, stop_when_steady=stop_when_steady, settle_s=settle_s
    )
    wall_s = time.perf_counter() - wall0
    gait = {
        "d0_m": traj.d0_m,
        "theta0_rad": traj.theta0_rad,
        "omega_radps": traj.omega_radps,
        "phi_rad": traj.phi_rad,
    }
    ctx = RunContext(
        params=gait,
        period_s=traj.period_s,
        reference_speed_mps=traj.quasi_static_speed_mps,
        cfg=runner.cfg,
        motor=motor,
        ix=runner.ix,
        lateral_law=runner.law,
        mu_t=mu_t,
        negative_power=negative_power,
        settle_s=settle_s,
        wall_s=wall_s,
        duration_s=duration_s if rec.t_s.size >= n_blocks else rec.t_s.size * runner.block_s,
        sim_time_s=float(rec.t_s[-1]) + probe_time,
        substeps=substeps,
        total_mass_kg=runner.mass_kg,
        mu_n=runner.mu_n,
        extra_metrics={
            "start_speed_mps": float(v0),
            "expected_speed_mps": float(guess),
            "warm_start_probes": probes,
            "max_duration_s": duration_s,
            **sim_param_metrics(params, runner.cfg),
            **robot_metrics(robot),
        },
    )
    res = assemble_result(rec, ctx)
    limits = ActuatorLimits.of(runner.cfg)
    check_run(res, motor, root_quat_wxyz=rec.root_q[:, 3:7], limits=limits)  # raises if void
    return res


def sim_param_metrics(params: SimParams, robot: Robot) -> dict[str, float | str]:
    """The simulation parameters as flat result metrics, with the drive values as simulated
    (``robot`` after :func:`~locopower.sim.params.resolve_drive`)."""
    out: dict[str, float | str] = {k: v for k, v in params.to_dict().items() if v is not None}
    out["rotor_inertia_kgm2"] = robot.rotor_inertia_kgm2
    out["eta_forward"] = robot.gear_eta_forward
    out["eta_back"] = robot.motor(params.gear_model).eta_back_effective
    return out


def robot_metrics(robot: Robot) -> dict[str, str]:
    """The robot's identity as result metrics (the robot as given, before drive overrides)."""
    return {"robot_name": robot.name, "robot_hash": robot.hash}
