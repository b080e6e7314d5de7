"""Integration of the Roller-Walker model for any joint-target function (shared by the gaits).

Every physics step runs ``mj_step1``, the rolling resistance and the lateral contact law
(:mod:`locopower.sim.lateral`), then ``mj_step2``, inside compiled code; the joint servo targets
change slope once per block of ``substeps`` steps, and each block end is one sample.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from locopower.errors import ConfigError, LocopowerError
from locopower.sim.contact import MU_N_VINYL, MU_T_VINYL, OMEGA_SMOOTH_RADPS
from locopower.sim.lateral import LAW_CODES, ContactInputs, block_kernel
from locopower.sim.model import ModelIndex, ModelSettings, load_indexed_model
from locopower.sim.params import SimParams, resolve_drive
from locopower.sim.robot import Robot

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
    cfg: Robot,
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
    ``speed`` (plus ``root_vxy``); with ``spin_wheels`` every wheel that has a hinge spins at
    ``speed / r`` in the direction that rolls it forward; the ankles are level (belt
    constraint satisfied).
    """
    mujoco.mj_resetData(m, d)
    xy = np.zeros(2) if root_xy is None else np.asarray(root_xy, dtype=float)
    vxy = np.zeros(2) if root_vxy is None else np.asarray(root_vxy, dtype=float)
    d.qpos[ix.root_qpos : ix.root_qpos + 3] = [xy[0], xy[1], cfg.ride_height_m]
    d.qpos[ix.root_qpos + 3 : ix.root_qpos + 7] = [1.0, 0.0, 0.0, 0.0]
    d.qpos[ix.joint_qpos] = q0
    d.qvel[ix.joint_dof] = qd0
    if ix.ankle_belts:  # otherwise levelled by kinematics
        d.qpos[ix.ankle_qpos] = -(q0[1::3] + q0[2::3])
        d.qvel[ix.ankle_dof] = -(qd0[1::3] + qd0[2::3])
    d.qvel[ix.root_dof] = speed_mps + vxy[0]
    d.qvel[ix.root_dof + 1] = vxy[1]
    if ix.wheel_hinges:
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


@dataclass(frozen=True)
class RunRecord:
    """Per-block samples of one integration (:meth:`Runner.run`), each row one block end.

    Attributes
    ----------
    t_s
        Sample times [s], shape (n,).
    root_q, root_v
        Free-joint position (x, y, z, quaternion) and velocity (linear, angular), (n, 7), (n, 6).
    sensordata
        Every sensor at the block end, shape (n, nsensordata).
    rolling_torque_nm
        Block-mean rolling-resistance torque of each wheel [N m], (n, 4).
    roll_power_w
        Block-mean rolling-resistance dissipation ``-tau omega`` of each wheel [W], (n, 4).
    slip_power_w
        Block-mean work rate of the explicit lateral law, ``-F v_axle >= 0`` [W], (n, 4) (zero
        for the ``rigid`` law, whose slip is measured from the contact forces instead).
    abs_slip_speed_mps
        Block-mean ``|v_axle|`` over the steps the wheel is loaded [m/s] (NaN if never), (n, 4).
    at_limit_fraction
        Share of the block's loaded steps the lateral force is at ``mu_n F_z``, (n, 4).
    loaded_fraction
        Share of the block's steps the wheel carries load, (n, 4).
    """

    t_s: NDArray[np.float64]
    root_q: NDArray[np.float64]
    root_v: NDArray[np.float64]
    sensordata: NDArray[np.float64]
    rolling_torque_nm: NDArray[np.float64]
    roll_power_w: NDArray[np.float64]
    slip_power_w: NDArray[np.float64]
    abs_slip_speed_mps: NDArray[np.float64]
    at_limit_fraction: NDArray[np.float64]
    loaded_fraction: NDArray[np.float64]


class Runner:
    """One compiled model plus the servo-target table of a gait; integrates runs.

    Parameters
    ----------
    targets
        ``targets(t) -> (q, qd)``: joint targets and rates at times ``t`` (shape (n, 12)).
    period_s
        Gait period [s].
    robot
        The robot (its drive values overridden where ``params`` says so:
        :func:`locopower.sim.params.resolve_drive`; the result is :attr:`cfg`).
    params
        Contact law, drive overrides and integration settings (default: the calibrated
        defaults).
    mu_t
        Rolling-resistance coefficient of the wheels.
    mu_n
        Wheel-floor friction along the axle (the floor's; default vinyl).
    substeps
        Physics steps per control update and per sample.
    lock_wheels
        Lock every wheel hinge (wheels used as soles).
    """

    def __init__(
        self,
        targets: TargetFunction,
        period_s: float,
        robot: Robot,
        params: SimParams | None = None,
        *,
        mu_t: float = MU_T_VINYL,
        mu_n: float = MU_N_VINYL,
        substeps: int = 5,
        lock_wheels: bool = False,
    ) -> None:
        self.params = params = params or SimParams()
        #: The simulated robot: ``robot`` with the drive overrides of ``params``.
        self.cfg = cfg = resolve_drive(robot, params)
        self.targets, self.period_s, self.substeps = targets, period_s, substeps
        self.law = "rigid" if lock_wheels else params.lateral_law
        self.mu_n = mu_n
        self.m, self.ix = load_indexed_model(
            cfg,
            ModelSettings.of(params, mu_n),
            explicit_lateral=self.law != "rigid",
            lock_wheels=lock_wheels,
        )
        #: Total mass of the compiled model [kg] (read back from MuJoCo once).
        self.mass_kg = self.ix.total_mass_kg
        self.lock_wheels = lock_wheels
        self.d = mujoco.MjData(self.m)
        self.block_s = self.m.opt.timestep * substeps
        self.mu_t = 0.0 if lock_wheels else mu_t
        self.ctrl = np.zeros((0, self.m.nu))
        self._blocks_done = 0
        #: The last :meth:`speed_drift` probe: (start speed, its record, end speed, drift).
        self.last_probe: tuple[float, RunRecord, float, float] | None = None
        q0, qd0 = targets(np.zeros(1))
        self.q0, self.qd0 = q0[0], qd0[0]
        self.root_xy0 = np.zeros(2)
        self.root_vxy0 = np.zeros(2)
        ix = self.ix
        #: The compiled loop's contact constants, by name.
        self.contact_inputs = ContactInputs(
            rolling_torque_per_load_m=self.mu_t * cfg.wheel_radius_m,
            inv_omega_smooth_s=1.0 / OMEGA_SMOOTH_RADPS,
            mu_n=float(mu_n),
            cornering_stiffness_per_rad=float(params.cornering_stiffness_per_rad),
            fds_k_mps_per_n=float(params.fds_k_mps_per_n),
            slip_v_min_mps=float(params.slip_v_min_mps),
            wheel_radius_m=float(cfg.wheel_radius_m),
        )
        self._idx = np.stack(
            [
                ix.load_sensor_adr + 2,
                ix.wheel_speed_adr,
                ix.hub_velocity_adr,
                ix.axle_adr,
                ix.hub_angvel_adr,
                ix.hub_position_adr,
                ix.wheel_dof,
                ix.wheel_body,
                ix.coxa_body,
            ]
        ).astype(np.int64)

    def _extend_ctrl(self, n_blocks: int) -> None:
        # piecewise-linear joint angle and rate targets through the trajectory's values at
        # block boundaries: each servo target integrates its slope, so it moves continuously
        if self.ctrl.shape[0] >= n_blocks:
            return
        n_blocks = max(n_blocks, 2 * self.ctrl.shape[0])  # grow geometrically when resumed
        t_knots = np.arange(n_blocks + 1) * self.block_s
        q_knots, qd_knots = self.targets(t_knots)
        ctrl = np.zeros((n_blocks, self.m.nu))
        ctrl[:, self.ix.pos_actuator] = np.diff(q_knots, axis=0) / self.block_s
        ctrl[:, self.ix.vel_actuator] = np.diff(qd_knots, axis=0) / self.block_s
        self.ctrl = ctrl

    def run(self, speed_mps: float, n_blocks: int) -> RunRecord:
        """Start at ``speed_mps`` and integrate ``n_blocks`` blocks; one sample per block."""
        self._extend_ctrl(n_blocks)
        m, d, ix = self.m, self.d, self.ix
        self._blocks_done = 0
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
        d.xfrc_applied[:] = 0.0
        d.qfrc_applied[:] = 0.0
        return self.resume(n_blocks)

    def resume(self, n_blocks: int) -> RunRecord:
        """Integrate ``n_blocks`` more blocks from the current state (after :meth:`run` or
        :meth:`resume`); sample times and servo targets continue where the last call ended."""
        d = self.d
        self._extend_ctrl(self._blocks_done + n_blocks)
        previous_handler = mujoco.get_mju_user_warning()
        mujoco.set_mju_user_warning(lambda msg: None)  # reported below as one error instead
        try:
            rec = self._integrate(n_blocks, self._blocks_done)
        finally:
            mujoco.set_mju_user_warning(previous_handler)
        self._blocks_done += n_blocks
        bad = d.warning[_BADQACC]
        if bad.number > 0:
            raise SimulationDivergedError(
                f"the MuJoCo simulation diverged (NaN/Inf or huge accelerations at DOF "
                f"{bad.lastinfo}, {bad.number} time(s)), so its averages would be "
                "meaningless; use gait parameters inside their validity ranges (drop "
                "--extrapolate), lower the frequency omega_radps, or use a smaller time step."
            )
        return rec

    def _integrate(self, n: int, first_block: int = 0) -> RunRecord:
        """Step ``n`` blocks from the current state (servo-target slopes from block
        ``first_block`` on) and return their samples."""
        m, d = self.m, self.d
        law = LAW_CODES[self.law]
        substeps = self.substeps
        ctrl = np.ascontiguousarray(self.ctrl[first_block : first_block + n])
        t0 = d.time
        root_q = np.empty((n, 7))
        root_v = np.empty((n, 6))
        sens = np.empty((n, m.nsensordata))
        acc_rec = np.empty((n, 4, 6))
        block_kernel()(
            m._address, d._address, substeps, law, self.contact_inputs, self._idx, d.sensordata,
            d.qfrc_applied, d.xfrc_applied, d.xipos, d.xmat, ctrl, d.ctrl, d.qpos, d.qvel, root_q,
            root_v, sens, acc_rec,
        )  # fmt: skip
        # MuJoCo advances d.time by one timestep per step: the block ends are these times
        t_rec = t0 + m.opt.timestep * substeps * np.arange(1, n + 1)
        k = float(substeps)
        loaded = acc_rec[..., 4]
        with np.errstate(invalid="ignore", divide="ignore"):
            abs_slip = np.where(loaded > 0, acc_rec[..., 2] / loaded, np.nan)
            at_limit = np.where(loaded > 0, acc_rec[..., 3] / loaded, 0.0)
        return RunRecord(
            t_s=t_rec,
            root_q=root_q,
            root_v=root_v,
            sensordata=sens,
            rolling_torque_nm=acc_rec[..., 5] / k,
            roll_power_w=acc_rec[..., 0] / k,
            slip_power_w=acc_rec[..., 1] / k,
            abs_slip_speed_mps=abs_slip,
            at_limit_fraction=at_limit,
            loaded_fraction=loaded / k,
        )

    def speed_drift(self, speed_mps: float, n_periods: int) -> tuple[float, float]:
        """Start at ``speed_mps``; return (last-period mean speed, its change over the last
        period) [m/s] after ``n_periods`` periods (the first absorbs the start transient)."""
        period = self.period_s
        n = max(2, round(n_periods * period / self.block_s))
        out = self.run(speed_mps, n)
        t, x = out.t_s, out.root_q[:, 0]
        ends = t[-1] - period * np.array([2.0, 1.0, 0.0])
        xb = np.interp(ends, t, x)
        v = np.diff(xb) / period
        self.last_probe = (float(speed_mps), out, float(v[1]), float(v[1] - v[0]))
        return float(v[1]), float(v[1] - v[0])


def concat_records(a: RunRecord, b: RunRecord) -> RunRecord:
    """One record of ``a`` followed by ``b`` (``b`` resumed where ``a`` ended)."""
    from dataclasses import fields

    return RunRecord(
        **{f.name: np.concatenate([getattr(a, f.name), getattr(b, f.name)]) for f in fields(a)}
    )
