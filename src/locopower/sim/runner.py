"""Integration of the Roller-Walker model for any joint-target function (shared by the gaits)."""

from __future__ import annotations

import math
from collections.abc import Callable

import mujoco
import numpy as np
from numpy.typing import NDArray

from locopower.errors import ConfigError, LocopowerError
from locopower.sim.contact import OMEGA_SMOOTH_RADPS
from locopower.sim.model import ModelIndex, RollerWalkerConfig, load_model

#: ``targets(t) -> (q, qd)``: joint targets [rad] and rates [rad/s], shape (n, 12).
TargetFunction = Callable[[NDArray[np.float64]], tuple[NDArray[np.float64], NDArray[np.float64]]]


class SimulationDivergedError(LocopowerError):
    """MuJoCo's integration blew up (NaN/Inf/huge accelerations): the run's numbers are void.

    MuJoCo resets the state and carries on after such a step, so the averages of a diverged run
    would be silently wrong; :meth:`Runner.run` raises this instead.
    """


_BADQACC = int(mujoco.mjtWarning.mjWARN_BADQACC)

#: Longest run one call simulates [s]: the per-block records take about 0.2 MB per simulated
#: second, so an hour is about 0.7 GB; longer studies should be split into several runs.
MAX_DURATION_S = 3600.0


def check_duration_s(duration_s: float) -> float:
    """Return ``duration_s`` [s] as a float if it is finite and in ``(0, MAX_DURATION_S]``."""
    d = float(duration_s)
    if not (math.isfinite(d) and 0 < d <= MAX_DURATION_S):
        raise ConfigError(
            f"duration_s={d:g} s must be a finite number of seconds in (0, {MAX_DURATION_S:g}] "
            "(CLI: --duration-s); split longer studies into several runs."
        )
    return d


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


class Runner:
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
        targets: TargetFunction,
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
        previous_handler = mujoco.get_mju_user_warning()
        mujoco.set_mju_user_warning(lambda msg: None)  # reported below as one error instead
        try:
            self._integrate(n, t_rec, root_q, root_v, sens, tau_roll)
        finally:
            mujoco.set_mju_user_warning(previous_handler)
        bad = d.warning[_BADQACC]
        if bad.number > 0:
            raise SimulationDivergedError(
                f"the MuJoCo simulation diverged (NaN/Inf or huge accelerations at DOF "
                f"{bad.lastinfo}, {bad.number} time(s)), so its averages would be "
                "meaningless; use gait parameters inside their validity ranges (drop "
                "--extrapolate) or lower the frequency omega_radps."
            )
        return {"t": t_rec, "root_q": root_q, "root_v": root_v, "sens": sens, "tau": tau_roll}

    def _integrate(
        self,
        n: int,
        t_rec: NDArray[np.float64],
        root_q: NDArray[np.float64],
        root_v: NDArray[np.float64],
        sens: NDArray[np.float64],
        tau_roll: NDArray[np.float64],
    ) -> None:
        """Step ``n`` blocks from the current state, filling the record buffers in place."""
        m, d, ix = self.m, self.d, self.ix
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
