"""Result of one simulated run (:class:`SimResult`) and its assembly from per-block samples."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from locopower.sim.metrics import (
    SteadyWindow,
    positive_joint_power_w,
    specific_resistances,
    steady_window,
)
from locopower.sim.model import LEG_JOINTS, LEGS
from locopower.sim.motor import electrical_power_w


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
    min_periods: int = 4,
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
    win = steady_window(t, root_q[:, 0], period, settle_s=settle_s, min_periods=min_periods)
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
