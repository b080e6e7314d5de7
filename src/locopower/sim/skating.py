"""One skating run of the Roller-Walker in MuJoCo: time series, steady speed, powers, epsilons.

How a run goes (:func:`simulate_skating`):

1. **Warm start** (default ``warm_start="search"``): the robot starts in the trajectory's
   posture at ``t = 0``, joints moving at the trajectory's rates, the body moving forward at a
   starting speed and each wheel spinning at ``v / r``. The starting speed is found by
   :func:`find_steady_speed`: the no-slip speed ``d0 omega / theta0`` (capped at 4 m/s) if the
   robot sustains it (one 3-period probe, the usual case for theta0 >~ 0.12 rad), otherwise a
   bisection on the per-period speed change between rest and that estimate. From rest the robot
   may need tens of seconds (up to minutes near the propulsion threshold) to reach its steady
   speed. ``warm_start=True`` starts at a given speed, ``False`` from rest.
2. **Integration**: 1 ms MuJoCo steps in blocks of ``substeps`` (``mj_step(m, d, nstep=k)``);
   the joint targets (inverse kinematics of ``d(t), theta(t)``, PD with velocity feed-forward)
   and the rolling-resistance torques (from the wheel loads) are updated once per block and held
   within it. Every block end is one sample of the time series.
3. **Averaging**: the last half of the whole gait periods after ``settle_s``
   (:func:`locopower.sim.metrics.steady_window`); the speed is the body's forward displacement
   over that window divided by its length, the powers are sample means over it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from locopower.errors import ConfigError
from locopower.sim.contact import MU_T_VINYL, OMEGA_SMOOTH_RADPS
from locopower.sim.kinematics import leg_ik
from locopower.sim.metrics import (
    SteadyWindow,
    positive_joint_power_w,
    specific_resistances,
    steady_window,
)
from locopower.sim.model import (
    LEG_FRONT,
    LEG_JOINTS,
    LEG_SIDE,
    LEGS,
    ModelIndex,
    RollerWalkerConfig,
    load_model,
)
from locopower.sim.motor import MotorParameters, NegativePower, electrical_power_w
from locopower.sim.trajectory import SkatingTrajectory

#: Cap on the warm-start speed [m/s] (the no-slip estimate diverges as theta0 -> 0).
WARM_SPEED_CAP_MPS = 4.0


def joint_targets(
    traj: SkatingTrajectory, cfg: RollerWalkerConfig, t_s: NDArray[np.float64]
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
    for i, leg in enumerate(LEGS):
        front = LEG_FRONT[leg]
        out = []
        for tt in (t, t + h, t - h):
            d, _ = traj.reach(tt, front)
            th, _ = traj.steering(tt, front)
            out.append(leg_ik(d, cfg.foot_drop_m, th, side=LEG_SIDE[leg], **lengths))
        for k in range(len(LEG_JOINTS)):
            q[:, 3 * i + k] = out[0][k]
            qd[:, 3 * i + k] = (out[1][k] - out[2][k]) / (2 * h)
    return q, qd


def set_initial_state(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    ix: ModelIndex,
    cfg: RollerWalkerConfig,
    q0: NDArray[np.float64],
    qd0: NDArray[np.float64],
    speed_mps: float,
    *,
    spin_wheels: bool = True,
    root_xy: NDArray[np.float64] | None = None,
    root_vxy: NDArray[np.float64] | None = None,
) -> None:
    """Put the robot in posture ``q0`` (rates ``qd0``), wheels on the floor, moving at ``speed``.

    The body is level at the ride height (horizontal offset ``root_xy``), moving forward at
    ``speed`` (plus ``root_vxy``); with ``spin_wheels`` every wheel spins at ``speed / r`` in
    the direction that rolls it forward; the ankles are level (belt constraint satisfied).
    """
    mujoco.mj_resetData(m, d)
    xy = np.zeros(2) if root_xy is None else np.asarray(root_xy, dtype=float)
    vxy = np.zeros(2) if root_vxy is None else np.asarray(root_vxy, dtype=float)
    d.qpos[ix.root_qpos : ix.root_qpos + 3] = [xy[0], xy[1], cfg.ride_height_m]
    d.qpos[ix.root_qpos + 3 : ix.root_qpos + 7] = [1.0, 0.0, 0.0, 0.0]
    d.qpos[ix.joint_qpos] = q0
    d.qvel[ix.joint_dof] = qd0
    hip, knee = q0[1::3], q0[2::3]
    d.qpos[ix.ankle_qpos] = -(hip + knee)
    d.qvel[ix.ankle_dof] = -(qd0[1::3] + qd0[2::3])
    d.qvel[ix.root_dof] = speed_mps + vxy[0]
    d.qvel[ix.root_dof + 1] = vxy[1]
    mujoco.mj_forward(m, d)
    axle = d.xaxis[ix.wheel_joint]  # (4, 3) world axle directions a
    # spin w moves the contact point at r * w * (z x a); rolling without slip needs
    # v * x + r * w * (z x a) = 0, and (z x a)_x = -a_y
    t_x = -axle[:, 1]
    ok = (np.abs(t_x) > 0.3) & spin_wheels
    d.qvel[ix.wheel_dof] = np.where(
        ok, -speed_mps / (cfg.wheel_radius_m * np.where(ok, t_x, 1.0)), 0.0
    )
    d.act[ix.pos_act_adr] = q0
    d.act[ix.vel_act_adr] = qd0
    mujoco.mj_forward(m, d)


@dataclass
class SimResult:
    """One simulated run: sampled time series, the averaging window and the metrics.

    Attributes
    ----------
    params
        Gait parameters (skating: ``d0_m, theta0_rad, omega_radps, phi_rad``; crawl:
        ``speed_mps``).
    t_s
        Sample times [s], shape (n,).
    series
        Time series keyed by name, each shape (n,) or (n, k): ``x_m, y_m, yaw_rad, vx_mps,
        vy_mps`` (body), ``joint_torque_nm, joint_speed_radps`` (n, 12), ``wheel_load_n,
        wheel_speed_radps, rolling_torque_nm, slip_speed_mps, rolling_speed_mps`` (n, 4),
        ``power_wh_w, power_j_w, power_e_w, power_contact_normal_w`` (n,).
    window
        Averaging window and steady-state verdict.
    metrics
        ``speed_mps, power_wh_w, power_j_w, power_e_w, eps_wh, eps_j, eps_e, steady_state``
        plus extras (``power_roll_w, power_slip_w, power_contact_normal_w, power_j_net_w,
        lateral_drift_m, yaw_drift_rad, quasi_static_speed_mps, duration_s, sim_time_s,
        wall_time_s, real_time_factor``).
    info
        ``period_s`` (gait period [s]) and ``title`` (for plots).
    """

    params: dict[str, float]
    t_s: NDArray[np.float64]
    series: dict[str, NDArray[np.float64]]
    window: SteadyWindow
    metrics: dict[str, Any]
    info: dict[str, Any] = field(default_factory=dict)

    def to_dataframe(self):
        """Time series as a :class:`pandas.DataFrame` (one column per scalar, ``name_<leg>`` /
        ``name_<joint>_<leg>`` for per-wheel and per-joint series)."""
        import pandas as pd

        cols: dict[str, NDArray] = {"t_s": self.t_s}
        joint_names = [f"{j}_{leg}" for leg in LEGS for j in LEG_JOINTS]
        for name, arr in self.series.items():
            if arr.ndim == 1:
                cols[name] = arr
            else:
                labels = joint_names if arr.shape[1] == 12 else list(LEGS)
                for k, lab in enumerate(labels):
                    cols[f"{name}_{lab}"] = arr[:, k]
        return pd.DataFrame(cols)

    def plot(self, ax=None):
        """Forward velocity versus time with per-period means and the averaging window."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 3.5))
        ax.plot(self.t_s, self.series["vx_mps"], lw=0.6, color="0.6", label="body $v_x$")
        cyc = self.window.cycle_speeds_mps
        if cyc.size:
            period = self.info["period_s"]
            t_end = self.t_s[-1]
            t_mid = t_end - period * (np.arange(cyc.size, 0, -1) - 0.5)
            ax.plot(t_mid, cyc, "o-", ms=3, color="C0", label="mean per period")
        ax.axvspan(
            self.window.start_s, self.window.end_s, color="C2", alpha=0.12, label="averaging window"
        )
        ax.axhline(self.metrics["speed_mps"], color="C2", lw=1)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("forward velocity [m/s]")
        ax.set_title(self.info.get("title", ""), fontsize=9)
        ax.legend(loc="lower right", fontsize=8)
        return ax


class _Runner:
    """One compiled model plus the servo-target table of a gait; integrates runs.

    Parameters
    ----------
    targets
        ``targets(t) -> (q, qd)``: joint targets and rates at times ``t`` (shape (n, 12)).
    period_s
        Gait period [s].
    cfg, mu_t, substeps
        Robot configuration, rolling-resistance coefficient, steps per update.
    lock_wheels
        Lock every wheel hinge (wheels used as soles).
    """

    def __init__(
        self,
        targets,
        period_s: float,
        cfg: RollerWalkerConfig,
        mu_t: float,
        substeps: int,
        *,
        lock_wheels: bool = False,
    ) -> None:
        self.targets, self.period_s, self.cfg, self.substeps = targets, period_s, cfg, substeps
        self.m = load_model(cfg)
        self.ix = ModelIndex.from_model(self.m)
        self.lock_wheels = lock_wheels
        if lock_wheels:
            self.m.eq_active0[self.ix.wheel_lock_eq] = 1
        self.d = mujoco.MjData(self.m)
        self.block_s = self.m.opt.timestep * substeps
        self.coef = mu_t * cfg.wheel_radius_m
        self.ctrl = np.zeros((0, self.m.nu))
        q0, qd0 = targets(np.zeros(1))
        self.q0, self.qd0 = q0[0], qd0[0]
        self.root_xy0 = np.zeros(2)
        self.root_vxy0 = np.zeros(2)

    def _extend_ctrl(self, n_blocks: int) -> None:
        # piecewise-linear joint angle and rate targets through the trajectory's values at
        # block boundaries: each servo target integrates its slope, so it moves continuously
        if self.ctrl.shape[0] >= n_blocks:
            return
        t_knots = np.arange(n_blocks + 1) * self.block_s
        q_knots, qd_knots = self.targets(t_knots)
        ctrl = np.zeros((n_blocks, self.m.nu))
        ctrl[:, self.ix.pos_actuator] = np.diff(q_knots, axis=0) / self.block_s
        ctrl[:, self.ix.vel_actuator] = np.diff(qd_knots, axis=0) / self.block_s
        self.ctrl = ctrl

    def run(self, speed_mps: float, n_blocks: int) -> dict[str, NDArray[np.float64]]:
        """Start at ``speed_mps`` and integrate ``n_blocks`` blocks; one sample per block."""
        self._extend_ctrl(n_blocks)
        m, d, ix = self.m, self.d, self.ix
        set_initial_state(
            m,
            d,
            ix,
            self.cfg,
            self.q0,
            self.qd0,
            speed_mps,
            spin_wheels=not self.lock_wheels,
            root_xy=self.root_xy0,
            root_vxy=self.root_vxy0,
        )
        n = n_blocks
        # preallocated buffers: everything a metric needs is a sensor, so one copy per block
        t_rec = np.empty(n)
        root_q = np.empty((n, 7))
        root_v = np.empty((n, 6))
        sens = np.empty((n, m.nsensordata))
        tau_roll = np.empty((n, 4))
        load_z = ix.load_sensor_adr + 2
        wheel_w = ix.wheel_speed_adr
        wheel_dof = ix.wheel_dof
        coef, substeps, ctrl = self.coef, self.substeps, self.ctrl
        inv_smooth = 1.0 / OMEGA_SMOOTH_RADPS
        step = mujoco.mj_step
        tanh, maximum = np.tanh, np.maximum
        qvel, qpos, sdata, qfrc, dctrl = d.qvel, d.qpos, d.sensordata, d.qfrc_applied, d.ctrl
        for i in range(n):
            dctrl[:] = ctrl[i]
            # rolling resistance (contact.rolling_resistance_torque_nm, inlined for speed) from
            # the last sample of wheel load and speed, held for the block
            tau = -tanh(sdata[wheel_w] * inv_smooth) * coef * maximum(sdata[load_z], 0.0)
            qfrc[wheel_dof] = tau
            step(m, d, substeps)
            t_rec[i] = d.time
            root_q[i] = qpos[:7]
            root_v[i] = qvel[:6]
            sens[i] = sdata
            tau_roll[i] = tau
        return {"t": t_rec, "root_q": root_q, "root_v": root_v, "sens": sens, "tau": tau_roll}

    def speed_drift(self, speed_mps: float, n_periods: int) -> tuple[float, float]:
        """Start at ``speed_mps``; return (last-period mean speed, its change over the last
        period) [m/s] after ``n_periods`` periods (the first absorbs the start transient)."""
        period = self.period_s
        n = max(2, round(n_periods * period / self.block_s))
        out = self.run(speed_mps, n)
        t, x = out["t"], out["root_q"][:, 0]
        ends = t[-1] - period * np.array([2.0, 1.0, 0.0])
        xb = np.interp(ends, t, x)
        v = np.diff(xb) / period
        return float(v[1]), float(v[1] - v[0])


def find_steady_speed(
    runner: _Runner,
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
    if dv_lo <= 0 and v_lo_end <= tol_abs:
        return 0.0, probes  # no propulsion: even from rest it does not speed up
    lo = max(lo, v_lo_end)
    while probes < max_probes and hi - lo > max(tol_rel * hi, tol_abs):
        mid = 0.5 * (lo + hi)
        v_end, dv = runner.speed_drift(mid, probe_periods)
        probes += 1
        if abs(dv) <= max(tol_rel * abs(v_end), tol_abs):
            return v_end, probes
        if dv > 0:
            lo = max(mid, min(v_end, hi))
        else:
            hi = min(mid, max(v_end, lo)) if v_end > lo else mid
    return 0.5 * (lo + hi), probes


def simulate_skating(
    d0_m: float,
    theta0_rad: float,
    omega_radps: float,
    phi_rad: float = math.pi / 2,
    *,
    duration_s: float = 30.0,
    config: RollerWalkerConfig | None = None,
    motor: MotorParameters | None = None,
    mu_t: float = MU_T_VINYL,
    warm_start: bool | str = "search",
    warm_speed_mps: float | None = None,
    settle_s: float | None = None,
    substeps: int = 5,
    negative_power: NegativePower = "count",
) -> SimResult:
    """Simulate straight skating and measure speed, powers and specific resistances.

    Parameters
    ----------
    d0_m, theta0_rad, omega_radps, phi_rad
        Skating trajectory parameters (:class:`~locopower.sim.trajectory.SkatingTrajectory`).
    duration_s
        Simulated time of the measured run [s] (its settling time included; the probes of the
        warm-start search come on top and are counted in ``sim_time_s``).
    config, motor
        Robot and motor models (defaults: spec values).
    mu_t
        Rolling-resistance coefficient of the wheels.
    warm_start
        ``"search"`` (default): start at the speed found by :func:`find_steady_speed`;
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

    Returns
    -------
    SimResult
    """
    cfg = config or RollerWalkerConfig()
    motor = motor or MotorParameters(gear_ratios=cfg.gear_ratios)
    if not (isinstance(substeps, int) and substeps >= 1):
        raise ConfigError(f"substeps={substeps!r} must be an integer >= 1.")
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ConfigError(f"duration_s={duration_s!r} must be a finite number of seconds > 0.")
    if warm_start not in (True, False, "search"):
        raise ConfigError(f"warm_start={warm_start!r} must be 'search', True or False.")
    traj = SkatingTrajectory(d0_m, theta0_rad, omega_radps, phi_rad, d_offset_m=cfg.d_offset_m)
    runner = _Runner(lambda t: joint_targets(traj, cfg, t), traj.period_s, cfg, mu_t, substeps)
    wall0 = time.perf_counter()
    probes = 0
    probe_time = 0.0
    if warm_start == "search":
        v0, probes = find_steady_speed(
            runner, traj.quasi_static_speed_mps, cap_mps=WARM_SPEED_CAP_MPS
        )
        probe_time = probes * max(2, round(3 * traj.period_s / runner.block_s)) * runner.block_s
    elif warm_start:
        v0 = warm_speed_mps
        if v0 is None:
            v0 = min(traj.quasi_static_speed_mps, WARM_SPEED_CAP_MPS)
    else:
        v0 = 0.0
    n_blocks = max(1, round(duration_s / runner.block_s))
    out = runner.run(float(v0), n_blocks)
    wall_s = time.perf_counter() - wall0
    params = {
        "d0_m": traj.d0_m,
        "theta0_rad": traj.theta0_rad,
        "omega_radps": traj.omega_radps,
        "phi_rad": traj.phi_rad,
    }
    res = assemble_result(
        params,
        traj.period_s,
        traj.quasi_static_speed_mps,
        cfg,
        motor,
        out["t"],
        out["root_q"],
        out["root_v"],
        out["sens"],
        out["tau"],
        runner.ix,
        negative_power=negative_power,
        settle_s=settle_s,
        wall_s=wall_s,
        duration_s=duration_s,
        substeps=substeps,
        total_mass_kg=float(np.sum(runner.m.body_mass)),
    )
    res.metrics["start_speed_mps"] = float(v0)
    res.metrics["warm_start_probes"] = probes
    res.metrics["sim_time_s"] += probe_time
    res.metrics["real_time_factor"] = res.metrics["sim_time_s"] / wall_s
    return res


def _mean(x: NDArray[np.float64], sel: NDArray[np.bool_]) -> float:
    return float(x[sel].mean()) if sel.any() else math.nan


def _yaw(quat: NDArray[np.float64]) -> NDArray[np.float64]:
    w, x, y, z = quat.T
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def assemble_result(
    params: dict[str, float],
    period_s: float,
    reference_speed_mps: float,
    cfg,
    motor,
    t,
    root_q,
    root_v,
    sens,
    tau_roll,
    ix,
    *,
    negative_power,
    settle_s,
    wall_s,
    duration_s,
    substeps,
    total_mass_kg,
) -> SimResult:
    """Series, averaging window and metrics of one run from its per-block samples (internal to
    :mod:`locopower.sim`; ``reference_speed_mps`` is reported as ``quasi_static_speed_mps``)."""
    period = period_s
    if settle_s is None:
        settle_s = min(max(2.0 * period, 2.0), 0.4 * float(t[-1]))
    r = cfg.wheel_radius_m

    def per_wheel(adr: NDArray[np.int_]) -> NDArray[np.float64]:
        return np.stack([sens[:, a : a + 3] for a in adr], axis=1)  # (n, 4, 3)

    force = per_wheel(ix.load_sensor_adr)  # force of the floor on each tyre, world frame
    hub_v = per_wheel(ix.hub_velocity_adr)
    axle = per_wheel(ix.axle_adr)
    wheel_w = sens[:, ix.wheel_speed_adr]
    act_f = sens[:, ix.joint_torque_adr]
    act_v = sens[:, ix.joint_speed_adr]
    loads = force[..., 2]
    # contact-point velocity: hub velocity plus the spin's r * w * (z x a)
    z_x_a = np.stack([-axle[..., 1], axle[..., 0], np.zeros_like(loads)], axis=-1)
    v_contact = hub_v + r * wheel_w[..., None] * z_x_a
    p_slip_wheel = -(force[..., :2] * v_contact[..., :2]).sum(axis=-1)  # (n, 4)
    p_normal = -(force[..., 2] * v_contact[..., 2]).sum(axis=-1)
    slip = np.einsum("nwk,nwk->nw", hub_v, axle)
    roll_dir = z_x_a / np.linalg.norm(z_x_a, axis=-1, keepdims=True)
    v_roll = -np.einsum("nwk,nwk->nw", hub_v, roll_dir)
    p_roll = np.abs(tau_roll * wheel_w).sum(axis=1)
    p_slip = p_slip_wheel.sum(axis=1)
    p_wh = p_roll + p_slip
    p_j = positive_joint_power_w(act_f, act_v)
    gears = motor.joint_gears()
    p_e_joint = electrical_power_w(act_f, act_v, gears, motor, negative="count")
    p_e_count = p_e_joint.sum(axis=1)
    p_e_clip = np.maximum(p_e_joint, 0.0).sum(axis=1)
    p_e = p_e_clip if negative_power == "clip" else p_e_count
    series = {
        "x_m": root_q[:, 0],
        "y_m": root_q[:, 1],
        "z_m": root_q[:, 2],
        "yaw_rad": _yaw(root_q[:, 3:7]),
        "vx_mps": root_v[:, 0],
        "vy_mps": root_v[:, 1],
        "joint_torque_nm": act_f,
        "joint_speed_radps": act_v,
        "wheel_load_n": loads,
        "wheel_speed_radps": wheel_w,
        "rolling_torque_nm": tau_roll,
        "slip_speed_mps": slip,
        "rolling_speed_mps": v_roll,
        "power_wh_w": p_wh,
        "power_j_w": p_j,
        "power_e_w": p_e,
        "power_contact_normal_w": p_normal,
    }
    win = steady_window(t, root_q[:, 0], period, settle_s=settle_s)
    sel = (t > win.start_s) & (t <= win.end_s)
    if win.n_periods >= 1:
        x_a, x_b = np.interp([win.start_s, win.end_s], t, root_q[:, 0])
        speed = float((x_b - x_a) / (win.end_s - win.start_s))
    else:
        speed = math.nan
    powers = {
        "wh": _mean(p_wh, sel),
        "j": _mean(p_j, sel),
        "e": _mean(p_e, sel),
    }
    eps = specific_resistances(powers, total_mass_kg, speed)
    sim_time = float(t[-1])
    metrics: dict[str, Any] = {
        "speed_mps": speed,
        "power_wh_w": powers["wh"],
        "power_j_w": powers["j"],
        "power_e_w": powers["e"],
        **eps,
        "steady_state": bool(win.steady and speed > 0),
        "power_e_count_w": _mean(p_e_count, sel),
        "power_e_clip_w": _mean(p_e_clip, sel),
        "power_roll_w": _mean(p_roll, sel),
        "power_slip_w": _mean(p_slip, sel),
        "power_contact_normal_w": _mean(p_normal, sel),
        "power_j_net_w": _mean((act_f * act_v).sum(axis=1), sel),
        "speed_drift_mps": win.drift_mps,
        "lateral_drift_m": float(root_q[-1, 1] - root_q[0, 1]),
        "yaw_drift_rad": float(_yaw(root_q[-1:, 3:7])[0] - _yaw(root_q[:1, 3:7])[0]),
        "min_body_height_m": float(root_q[:, 2].min()),
        "quasi_static_speed_mps": reference_speed_mps,
        "window_start_s": win.start_s,
        "window_periods": win.n_periods,
        "duration_s": duration_s,
        "sim_time_s": sim_time,
        "wall_time_s": wall_s,
        "real_time_factor": sim_time / wall_s if wall_s > 0 else math.inf,
        "substeps": substeps,
        "mass_kg": total_mass_kg,
        "negative_power": negative_power,
    }
    title = ", ".join(f"{k}={v:.3g}" for k, v in params.items())
    return SimResult(
        params=dict(params),
        t_s=t,
        series=series,
        window=win,
        metrics=metrics,
        info={"period_s": period, "title": title},
    )
