"""Result of one simulated run (:class:`SimResult`) and its assembly from per-block samples."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from locopower.sim.contact import MU_N_VINYL
from locopower.sim.metrics import (
    SteadyWindow,
    positive_joint_power_w,
    specific_resistances,
    steady_window,
)
from locopower.sim.model import LEG_JOINTS, LEGS, ModelIndex
from locopower.sim.motor import MotorParameters, electrical_power_and_copper_loss_w
from locopower.sim.robot import Robot

if TYPE_CHECKING:
    from locopower.sim.runner import RunRecord


@dataclass(frozen=True)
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
        wheel_speed_radps, rolling_torque_nm, slip_speed_mps, rolling_speed_mps,
        axle_tilt_rad`` (n, 4),
        ``power_wh_w, power_j_w, power_e_w, power_contact_normal_w`` (n,).
    window
        Averaging window and steady-state verdict.
    metrics
        ``speed_mps, power_wh_w, power_j_w, power_e_w, eps_wh, eps_j, eps_e, steady_state``
        plus extras: the contact (``power_roll_w``, ``power_slip_w`` the lateral slip work of
        the law, ``slip_speed_mean_mps``, ``friction_limit_share``, ``speed_over_v_qs``,
        ``eps_wh_identity`` = ``mu_t v_qs / v``, ``wheel_load_std_n``,
        ``power_contact_normal_w``, ``power_contact_friction_w``), the ankle belts
        (``axle_tilt_rms_rad``, ``axle_tilt_max_rad``: the levelling error hip + knee + ankle;
        0 under the explicit laws, whose ankles are levelled by kinematics),
        the drives
        (``power_j_net_w``, ``power_e_<yaw|hip|knee>_w``, ``power_i2r_<type>_w``,
        ``i2r_share_<type>``), bookkeeping (``lateral_drift_m, yaw_drift_rad,
        quasi_static_speed_mps, duration_s, sim_time_s, wall_time_s, real_time_factor``) and
        the simulation parameters (``lateral_law``, ``gear_model``, ...).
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
        ax.axhline(
            self.metrics["speed_mps"],
            color="C2",
            lw=1,
            label=f"mean speed in the window ({self.metrics['speed_mps']:.3g} m/s)",
        )
        ax.set_xlabel("time [s]")
        ax.set_ylabel("forward velocity [m/s]")
        ax.set_title(self.info.get("title", ""), fontsize=9)
        ax.legend(loc="lower right", fontsize=8)
        return ax


@dataclass(frozen=True)
class RunContext:
    """What :func:`assemble_result` needs besides the samples of a run.

    Attributes
    ----------
    params
        Gait parameters (reported in the result).
    period_s
        Gait period [s].
    reference_speed_mps
        Skating: the no-slip speed ``d0 omega / theta0``; crawl: the commanded speed [m/s].
    cfg, motor, ix
        The simulated robot (drive overrides applied), motor model, model addresses.
    lateral_law
        The lateral contact law of the run.
    mu_t
        Rolling-resistance coefficient (for the identity ``mu_t v_qs / v``).
    mu_n
        Friction along the axle (for the share of steps at the friction limit).
    negative_power
        ``"count"`` or ``"clip"``.
    settle_s
        Time excluded before averaging [s] (None: 2 periods, >= 2 s, <= 40 % of the run).
    wall_s, duration_s, sim_time_s
        Wall time [s], simulated time of the measured run [s], all simulated time (probes
        included) [s].
    substeps, total_mass_kg, min_periods
        Steps per sample, robot mass [kg], least periods for a steady verdict.

    extra_metrics
        Further metrics to report as they are (warm-start speed, probes, simulation params).
    """

    params: dict[str, float]
    period_s: float
    reference_speed_mps: float
    cfg: Robot
    motor: MotorParameters
    ix: ModelIndex
    lateral_law: str
    mu_t: float
    negative_power: str
    settle_s: float | None
    wall_s: float
    duration_s: float
    sim_time_s: float
    substeps: int
    total_mass_kg: float
    min_periods: int = 4
    mu_n: float = MU_N_VINYL
    extra_metrics: dict[str, Any] = field(default_factory=dict)


JOINT_TYPES: tuple[str, ...] = LEG_JOINTS


def _mean(x: NDArray[np.float64], sel: NDArray[np.bool_]) -> float:
    return float(x[sel].mean()) if sel.any() else math.nan


def _yaw(quat: NDArray[np.float64]) -> NDArray[np.float64]:
    w, x, y, z = quat.T
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def assemble_result(rec: RunRecord, ctx: RunContext) -> SimResult:
    """Series, averaging window and metrics of one run from its per-block samples (internal to
    :mod:`locopower.sim`)."""
    t, root_q, root_v, sens = rec.t_s, rec.root_q, rec.root_v, rec.sensordata
    cfg, ix, motor = ctx.cfg, ctx.ix, ctx.motor
    period = ctx.period_s
    settle_s = ctx.settle_s
    if settle_s is None:
        settle_s = min(max(2.0 * period, 2.0), 0.4 * float(t[-1]))
    r = cfg.wheel_radius_m

    def per_wheel(adr: NDArray[np.int_]) -> NDArray[np.float64]:
        return np.stack([sens[:, a : a + 3] for a in adr], axis=1)  # (n, 4, 3)

    force = per_wheel(ix.load_sensor_adr)  # MuJoCo's contact force on each tyre, world frame
    hub_v = per_wheel(ix.hub_velocity_adr)
    axle = per_wheel(ix.axle_adr)
    if ix.wheel_hinges:
        wheel_w = sens[:, ix.wheel_speed_adr]
    else:
        # welded wheel under an explicit law: the spin it would have rolling without slip,
        # -v_t / r, v_t the floor point's velocity along z x a (lateral.py)
        hub_w = per_wheel(ix.hub_angvel_adr)
        ax_, ay_ = axle[..., 0], axle[..., 1]
        v_t = (
            -hub_v[..., 0] * ay_
            + hub_v[..., 1] * ax_
            + r * (hub_w[..., 0] * ax_ + hub_w[..., 1] * ay_)
        )
        wheel_w = -v_t / r
    act_f = sens[:, ix.joint_torque_adr]
    act_v = sens[:, ix.joint_speed_adr]
    loads = force[..., 2]
    # contact-point velocity: hub velocity plus the spin's r * w * (z x a)
    z_x_a = np.stack([-axle[..., 1], axle[..., 0], np.zeros_like(loads)], axis=-1)
    v_contact = hub_v + r * wheel_w[..., None] * z_x_a
    # MuJoCo's own friction work -F.v (sideways under 'rigid'; rolling direction otherwise):
    # its mean is a discretisation residue of soft friction when nothing slides (can be < 0)
    p_friction_mj = -(force[..., :2] * v_contact[..., :2]).sum(axis=-1).sum(axis=1)
    p_normal = -(force[..., 2] * v_contact[..., 2]).sum(axis=-1)
    a_h = axle[..., :2] / np.maximum(np.linalg.norm(axle[..., :2], axis=-1, keepdims=True), 1e-12)
    slip = np.einsum("nwk,nwk->nw", hub_v, axle)
    roll_dir = z_x_a / np.linalg.norm(z_x_a, axis=-1, keepdims=True)
    v_roll = -np.einsum("nwk,nwk->nw", hub_v, roll_dir)
    p_roll = rec.roll_power_w.sum(axis=1)
    loaded = loads > 0
    if ctx.lateral_law == "rigid":
        p_slip = p_friction_mj
        v_axle = np.einsum("nwk,nwk->nw", v_contact[..., :2], a_h)
        f_lat = np.abs(np.einsum("nwk,nwk->nw", force[..., :2], a_h))
        at_limit = loaded & (f_lat >= 0.98 * ctx.mu_n * np.maximum(loads, 0.0))
        abs_slip_w = np.where(loaded, np.abs(v_axle), np.nan)
        limit_w = at_limit.astype(float)
        weight_w = loaded.astype(float)
    else:
        p_slip = rec.slip_power_w.sum(axis=1)
        abs_slip_w = rec.abs_slip_speed_mps
        limit_w = rec.at_limit_fraction * rec.loaded_fraction
        weight_w = rec.loaded_fraction
    if ix.ankle_belts:
        tilt = sens[:, ix.tilt_adr]  # hip + knee + ankle: the belt's levelling error [rad]
    else:  # ankles levelled by kinematics (explicit laws): no levelling error
        tilt = np.zeros((t.size, 4))
    p_j = positive_joint_power_w(act_f, act_v)
    gears = motor.joint_gears()
    p_e_joint, p_i2r_joint = electrical_power_and_copper_loss_w(act_f, act_v, gears, motor)
    p_e_count = p_e_joint.sum(axis=1)
    p_e_clip = np.maximum(p_e_joint, 0.0).sum(axis=1)
    p_e = p_e_clip if ctx.negative_power == "clip" else p_e_count
    win = steady_window(t, root_q[:, 0], period, settle_s=settle_s, min_periods=ctx.min_periods)
    sel = (t > win.start_s) & (t <= win.end_s)
    if win.n_periods >= 1:
        x_a, x_b = np.interp([win.start_s, win.end_s], t, root_q[:, 0])
        speed = float((x_b - x_a) / (win.end_s - win.start_s))
    else:
        speed = math.nan
    # lateral slip work of the law: never negative. Under 'rigid' the mean of MuJoCo's
    # constraint work is ~0 +- a discretisation residue; a negative residue is no dissipation
    slip_mean = _mean(p_slip, sel)
    if ctx.lateral_law == "rigid" and math.isfinite(slip_mean):
        slip_mean = max(slip_mean, 0.0)
    roll_mean = _mean(p_roll, sel)
    p_wh_series = p_roll + (np.maximum(p_slip, 0.0) if ctx.lateral_law == "rigid" else p_slip)
    powers = {"wh": roll_mean + slip_mean, "j": _mean(p_j, sel), "e": _mean(p_e, sel)}
    eps = specific_resistances(powers, ctx.total_mass_kg, speed)
    w_sel = weight_w[sel]
    with np.errstate(invalid="ignore", divide="ignore"):
        slip_speed_mean = (
            float(np.nansum(abs_slip_w[sel] * w_sel) / w_sel.sum()) if w_sel.sum() > 0 else math.nan
        )
        limit_share = float(limit_w[sel].sum() / w_sel.sum()) if w_sel.sum() > 0 else math.nan
    v_ref = ctx.reference_speed_mps
    speed_ratio = speed / v_ref if v_ref > 0 else math.nan
    identity = ctx.mu_t * v_ref / speed if speed > 0 and v_ref > 0 else math.nan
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
        "rolling_torque_nm": rec.rolling_torque_nm,
        "slip_speed_mps": slip,
        "rolling_speed_mps": v_roll,
        "power_wh_w": p_wh_series,
        "power_slip_w": p_slip,
        "power_j_w": p_j,
        "power_e_w": p_e,
        "power_contact_normal_w": p_normal,
        "axle_tilt_rad": tilt,
    }
    drives: dict[str, float] = {}
    p_e_mean_joint = p_e_joint[sel].mean(axis=0) if sel.any() else np.full(12, math.nan)
    p_i2r_mean_joint = p_i2r_joint[sel].mean(axis=0) if sel.any() else np.full(12, math.nan)
    for k, jt in enumerate(JOINT_TYPES):
        pe = float(p_e_mean_joint[k::3].sum())
        pr = float(p_i2r_mean_joint[k::3].sum())
        drives[f"power_e_{jt}_w"] = pe
        drives[f"power_i2r_{jt}_w"] = pr
        drives[f"i2r_share_{jt}"] = pr / pe if pe > 0 else math.nan
    drives["power_i2r_w"] = float(p_i2r_mean_joint.sum())
    drives["i2r_share"] = drives["power_i2r_w"] / powers["e"] if powers["e"] > 0 else math.nan
    wall_s = ctx.wall_s
    metrics: dict[str, Any] = {
        "speed_mps": speed,
        "power_wh_w": powers["wh"],
        "power_j_w": powers["j"],
        "power_e_w": powers["e"],
        **eps,
        "steady_state": bool(win.steady and speed > 0),
        "power_e_count_w": _mean(p_e_count, sel),
        "power_e_clip_w": _mean(p_e_clip, sel),
        "power_roll_w": roll_mean,
        "power_slip_w": slip_mean,
        "slip_speed_mean_mps": slip_speed_mean,
        "friction_limit_share": limit_share,
        "speed_over_v_qs": speed_ratio,
        "eps_wh_identity": identity,
        "wheel_load_std_n": float(loads[sel].std(axis=0).mean()) if sel.any() else math.nan,
        "power_contact_normal_w": _mean(p_normal, sel),
        "power_contact_friction_w": _mean(p_friction_mj, sel),
        "power_j_net_w": _mean((act_f * act_v).sum(axis=1), sel),
        "axle_tilt_rms_rad": float(np.sqrt(np.mean(tilt[sel] ** 2))) if sel.any() else math.nan,
        "axle_tilt_max_rad": float(np.abs(tilt[sel]).max()) if sel.any() else math.nan,
        **drives,
        "speed_drift_mps": win.drift_mps,
        "lateral_drift_m": float(root_q[-1, 1] - root_q[0, 1]),
        "yaw_drift_rad": float(_yaw(root_q[-1:, 3:7])[0] - _yaw(root_q[:1, 3:7])[0]),
        "min_body_height_m": float(root_q[:, 2].min()),
        "quasi_static_speed_mps": v_ref,
        "window_start_s": win.start_s,
        "window_periods": win.n_periods,
        "duration_s": ctx.duration_s,
        "sim_time_s": ctx.sim_time_s,
        "wall_time_s": wall_s,
        "real_time_factor": ctx.sim_time_s / wall_s if wall_s > 0 else math.inf,
        "substeps": ctx.substeps,
        "mass_kg": ctx.total_mass_kg,
        "negative_power": ctx.negative_power,
        **ctx.extra_metrics,
    }
    title = ", ".join(f"{k}={v:.3g}" for k, v in ctx.params.items())
    return SimResult(
        params=dict(ctx.params),
        t_s=t,
        series=series,
        window=win,
        metrics=metrics,
        info={"period_s": period, "title": title},
    )
