"""Is a simulated run a run of skating? Workspace checks before, physical checks after.

The gait-parameter bounds of :mod:`locopower.sim.api` say where the model is *validated*;
``--extrapolate`` lifts them. What it must not lift is physics: a run whose numbers describe no
robot is reported as a failed run with its reason, never as a result. Two checks:

:func:`check_gait_workspace` (before a run, always, with or without ``extrapolate``)
    every gait parameter against the robot's workspace: the reach ``d(t)`` within the legs'
    reach ``[d_offset - coxa, d_offset + 0.16 - coxa]`` (also enforced by the IK), the steering
    amplitude within the robot's leg-yaw range, and a run long enough to hold
    one whole gait period after the settling time (the averaging window).

:func:`check_run` (after a run) the run itself:

- *diverged*: a non-finite sample, or a body speed above :data:`MAX_BODY_SPEED_MPS`;
- *tipped over*: the body tilted beyond :data:`MAX_TILT_RAD` or sank below half its starting
  height (the wheels no longer carry it);
- *moving backwards*: the mean speed opposes the direction the gait propels in (``sign(sin
  phi)``: ``phi = pi/2`` skates forward, ``phi = -pi/2`` is the mirrored gait and skates
  backwards; near ``phi = 0, pi`` there is no expected direction and nothing is checked);
- *stalled*: the mean speed is below :data:`STALL_SPEED_MPS` in magnitude: the gait does not
  move the robot, and a specific resistance ``P / (m g V)`` of a standing robot is a division
  by (almost) zero, not a number of its locomotion;
- *off the commanded speed* (a gait with a commanded speed, the crawl): the measured mean speed
  is outside :data:`COMMANDED_SPEED_FRACTION` of the commanded one (e.g. a crawl posture whose
  feet cannot push: 0.2 % of 0.06 m/s, eps_e 352);
- *beyond the actuators*: the motor terminal voltage ``V_a = R_a i_a + K omega_m`` or the
  armature current ``i_a`` a joint needs (from its torque and speed through the motor model)
  exceeds the robot's supply (:class:`ActuatorLimits`: ``supply.voltage_v``,
  ``supply.current_a`` of the robot file) for more than 1 % of the averaging window. The
  voltage bounds torque and speed together: a DC motor can give a torque only up to
  ``K (V_s - K omega_m) / R_a`` at speed ``omega_m``.

:class:`NonPhysicalRunError` carries the reason; a sweep records it as a failed row.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from locopower.errors import ConfigError, LocopowerError
from locopower.sim.model import LEG_JOINTS, LEGS

if TYPE_CHECKING:
    from locopower.sim.motor import MotorParameters
    from locopower.sim.result import SimResult
    from locopower.sim.robot import Robot

__all__ = [
    "MAX_BODY_SPEED_MPS",
    "MAX_TILT_RAD",
    "STALL_SPEED_MPS",
    "ActuatorLimits",
    "NonPhysicalRunError",
    "check_gait_workspace",
    "check_run",
    "check_window_duration",
    "run_problems",
]

#: Body speed above which a run is taken as diverged [m/s] (10x the fastest validated gait).
MAX_BODY_SPEED_MPS = 25.0
#: Body tilt (angle of its z axis from the vertical) beyond which the robot has tipped over.
MAX_TILT_RAD = math.pi / 4
#: Mean speed below which a run is taken as stalled [m/s] (the backwards check's floor; the
#: slowest validated gaits move at 0.01 m/s).
STALL_SPEED_MPS = 0.002
#: Range of measured / commanded mean speed a gait with a commanded speed must keep (the
#: validated crawls keep it within 1 %; half or twice the command is another motion).
COMMANDED_SPEED_FRACTION = (0.5, 1.5)
#: Fraction of the averaging window that may exceed the actuator envelope (spikes at contact
#: events are single samples; a gait beyond the actuators exceeds it every period).
ACTUATOR_EXCESS_FRACTION = 0.01


class NonPhysicalRunError(LocopowerError):
    """The run did not skate (diverged, tipped over, moved backwards, stalled, missed its
    commanded speed, or needed more than the actuators can give): its numbers describe no
    robot. The message gives the reason; ``result`` is the void run (:class:`SimResult`, for
    inspection only; ``None`` when not raised by :func:`check_run`)."""

    result: SimResult | None = None


@dataclass(frozen=True)
class ActuatorLimits:
    """What the joint drives can give (a robot's supply: :meth:`of`).

    Parameters
    ----------
    supply_voltage_v
        Highest motor terminal voltage [V].
    supply_current_a
        Highest armature current of one drive [A].
    """

    supply_voltage_v: float
    supply_current_a: float = math.inf

    def __post_init__(self) -> None:
        if not (math.isfinite(self.supply_voltage_v) and self.supply_voltage_v > 0):
            raise ConfigError(
                f"supply_voltage_v={self.supply_voltage_v!r} must be a finite voltage > 0 V."
            )
        if not self.supply_current_a > 0:
            raise ConfigError(f"supply_current_a={self.supply_current_a!r} must be > 0 A.")

    @classmethod
    def of(cls, robot: Robot) -> ActuatorLimits:
        """The supply limits of ``robot`` (robot file section ``supply``)."""
        return cls(robot.supply_voltage_v, robot.supply_current_a)


def check_gait_workspace(
    d0_m: float,
    theta0_rad: float,
    omega_radps: float,
    phi_rad: float,
    duration_s: float,
    cfg: Robot,
    *,
    settle_s: float | None = None,
) -> None:
    """Refuse gait parameters the robot cannot perform, whatever ``extrapolate`` says: the
    reach amplitude within the robot's workspace (``d0 <= reach_span_m / 2``), the steering
    within its yaw limit.

    Raises
    ------
    ConfigError
        Naming the parameter, its value, the workspace limit and the fix.
    """
    # the trajectory's reach d(t) = d_offset + d0 (1 + sin) spans [d_offset, d_offset + 2 d0];
    # the legs' workspace is [d_offset, d_offset + span] m (built-in: span 0.16, d0 <= 0.08 m)
    span, yaw = cfg.reach_span_m, cfg.yaw_limit_rad
    if not (0 <= d0_m <= span / 2 + 1e-12):
        raise ConfigError(
            f"d0_m={d0_m:g} m needs a reach up to {cfg.d_offset_m + 2 * d0_m:g} m, beyond the "
            f"legs' workspace [{cfg.d_offset_m:g}, {cfg.d_offset_m + span:g}] m of robot "
            f"{cfg.name!r}; choose 0 <= d0_m <= {span / 2:g} m (--extrapolate cannot lift the "
            "workspace)."
        )
    if not abs(theta0_rad) <= yaw:
        raise ConfigError(
            f"theta0_rad={theta0_rad:g} rad is beyond the leg-yaw range +-{yaw:.4g} rad of robot "
            f"{cfg.name!r} (the wheel cannot be steered further); choose |theta0| <= "
            f"{yaw:.4g} rad (validated: <= 0.4 rad). --extrapolate cannot lift it."
        )
    if not abs(phi_rad) <= 2 * math.pi:
        raise ConfigError(
            f"phi_rad={phi_rad:g} rad: the phase is periodic; give it in [-pi, pi] "
            "(validated) or at most [-2 pi, 2 pi] with --extrapolate."
        )
    period_s = 2 * math.pi / omega_radps
    settle = min(max(2.0 * period_s, 2.0), 0.4 * duration_s) if settle_s is None else settle_s
    # default settling is <= 0.4 T, so T >= P / 0.6 always suffices
    check_window_duration(duration_s, period_s, settle, need_s=period_s / 0.6)


def check_window_duration(
    duration_s: float, period_s: float, settle_s: float, *, need_s: float | None = None
) -> None:
    """Refuse a run too short to hold one whole gait period after ``settle_s`` (its averages
    would be NaN). ``need_s`` is the shortest duration to suggest (default settle + period)."""
    if duration_s - settle_s < period_s * (1 - 1e-9):
        need = settle_s + period_s if need_s is None else need_s
        raise ConfigError(
            f"duration_s={duration_s:g} s cannot hold one gait period ({period_s:.4g} s) after "
            f"the settling time ({settle_s:.4g} s), so there is nothing to average; use "
            f"--duration-s >= {need:.4g} s (several periods after settling for a steady state)."
        )


def _tilt_rad(quat_wxyz: np.ndarray) -> np.ndarray:
    """Angle between the body's z axis and the world's z axis [rad], shape (n,)."""
    _, x, y, _ = np.asarray(quat_wxyz, dtype=float).T
    cos_tilt = 1.0 - 2.0 * (x * x + y * y)
    return np.arccos(np.clip(cos_tilt, -1.0, 1.0))


def run_problems(
    res: SimResult,
    motor: MotorParameters,
    *,
    root_quat_wxyz: np.ndarray | None = None,
    limits: ActuatorLimits | None = None,
) -> list[str]:
    """Reasons why a skating run is not physical (empty if it is).

    Parameters
    ----------
    res
        The run.
    motor
        Motor model used for the electrical power.
    root_quat_wxyz
        Body orientation samples, shape (n, 4) (tilt check; skipped if ``None``).
    limits
        Actuator envelope (default: the built-in robot's supply).
    """
    from locopower.sim.motor import (
        armature_current_a,
        armature_voltage_v,
        motor_speed_radps,
        motor_torque_nm,
    )

    if limits is None:
        from locopower.sim.robot import builtin_robot

        limits = ActuatorLimits.of(builtin_robot())
    s = res.series
    reasons: list[str] = []
    arrays = {k: np.asarray(v, dtype=float) for k, v in s.items()}
    bad = [k for k, v in arrays.items() if not np.all(np.isfinite(v))]
    if bad:
        return [f"diverged: non-finite {', '.join(bad[:3])} samples"]
    v_peak = float(np.max(np.hypot(arrays["vx_mps"], arrays["vy_mps"])))
    if v_peak > MAX_BODY_SPEED_MPS:
        return [f"diverged: body speed reached {v_peak:.3g} m/s (> {MAX_BODY_SPEED_MPS:g} m/s)"]
    if root_quat_wxyz is not None:
        tilt = float(np.max(_tilt_rad(root_quat_wxyz)))
        if tilt > MAX_TILT_RAD:
            reasons.append(
                f"tipped over: the body tilted {math.degrees(tilt):.0f} deg from upright "
                f"(> {math.degrees(MAX_TILT_RAD):.0f} deg)"
            )
    z = arrays["z_m"]
    if z.size and float(z.min()) < 0.5 * float(z[0]):
        reasons.append(
            f"tipped over: the body sank to {z.min():.3g} m from {z[0]:.3g} m (the wheels no "
            "longer carry it)"
        )
    speed = float(res.metrics.get("speed_mps", math.nan))
    phi = float(res.params.get("phi_rad", math.pi / 2))
    direction = math.sin(phi)
    tol = max(0.002, 0.02 * abs(float(res.metrics.get("quasi_static_speed_mps", 0.0)) or 0.0))
    tol = min(tol, 0.05)
    if abs(direction) > 0.1 and math.isfinite(speed) and speed * math.copysign(1, direction) < -tol:
        where = "forward" if direction > 0 else "backwards"
        reasons.append(
            f"moving backwards: mean speed {speed:.3g} m/s against the direction the gait "
            f"propels ({where} for phi_rad={phi:.3g})"
        )
    reasons += _speed_problems(speed, res.metrics.get("commanded_speed_mps"))
    sel = (res.t_s > res.window.start_s) & (res.t_s <= res.window.end_s)
    if not sel.any():
        sel = np.ones_like(res.t_s, dtype=bool)
    gears = motor.joint_gears()
    tau_m = motor_torque_nm(arrays["joint_torque_nm"][sel], gears, motor.eta_g)
    w_m = motor_speed_radps(arrays["joint_speed_radps"][sel], gears)
    volts = np.abs(armature_voltage_v(tau_m, w_m, motor))  # (n, 12)
    over = np.mean(volts > limits.supply_voltage_v, axis=0)
    if np.any(over > ACTUATOR_EXCESS_FRACTION):
        j = int(np.argmax(np.quantile(volts, 0.99, axis=0)))
        names = [f"{jn}_{leg}" for leg in LEGS for jn in LEG_JOINTS]
        k = int(np.argmax(volts[:, j]))
        reasons.append(
            f"beyond the actuators: joint {names[j]} needs {volts[k, j]:.3g} V at its motor "
            f"({arrays['joint_torque_nm'][sel][k, j]:.3g} N m at "
            f"{arrays['joint_speed_radps'][sel][k, j]:.3g} rad/s) for {100 * over[j]:.0f} % of "
            f"the window, above the {limits.supply_voltage_v:g} V supply"
        )
    amps = np.abs(armature_current_a(tau_m, w_m, motor))
    over_i = np.mean(amps > limits.supply_current_a, axis=0)
    if np.any(over_i > ACTUATOR_EXCESS_FRACTION):
        j = int(np.argmax(over_i))
        names = [f"{jn}_{leg}" for leg in LEGS for jn in LEG_JOINTS]
        reasons.append(
            f"beyond the actuators: joint {names[j]} draws up to {amps[:, j].max():.3g} A for "
            f"{100 * over_i[j]:.0f} % of the window, above the {limits.supply_current_a:g} A "
            "supply limit"
        )
    return reasons


def _speed_problems(speed_mps: float, commanded_mps: float | None) -> list[str]:
    """The stalled and off-the-commanded-speed checks (see the module docstring)."""
    if not math.isfinite(speed_mps):
        return []  # no averaging window (a fall or a short run): reported elsewhere
    out = []
    if commanded_mps is not None and math.isfinite(commanded_mps) and commanded_mps > 0:
        ratio = speed_mps / commanded_mps
        low, high = COMMANDED_SPEED_FRACTION
        if not low <= ratio <= high:
            out.append(
                f"off the commanded speed: moved {100 * ratio:.3g} % of the commanded speed "
                f"({speed_mps:.3g} of {commanded_mps:.3g} m/s; expected {100 * low:g}-"
                f"{100 * high:g} %)"
            )
    if abs(speed_mps) < STALL_SPEED_MPS and not out:
        out.append(
            f"stalled: mean speed {speed_mps:.3g} m/s (below {STALL_SPEED_MPS:g} m/s): the gait "
            "does not move the robot, so its specific resistances are undefined"
        )
    return out


def check_run(
    res: SimResult,
    motor: MotorParameters,
    *,
    root_quat_wxyz: np.ndarray | None = None,
    limits: ActuatorLimits | None = None,
    gait: str = "skate",
) -> None:
    """Raise :class:`NonPhysicalRunError` if :func:`run_problems` finds anything (``gait``
    words the message: "did not skate" / "did not crawl")."""
    reasons = run_problems(res, motor, root_quat_wxyz=root_quat_wxyz, limits=limits)
    if reasons:
        p = ", ".join(f"{k}={v:.4g}" for k, v in res.params.items())
        err = NonPhysicalRunError(
            f"the run at {p} did not {gait}: {'; '.join(reasons)}. Its numbers are void; choose "
            "gait parameters inside the validated ranges (drop --extrapolate)."
        )
        err.result = res
        raise err
