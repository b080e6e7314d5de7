"""DC motor model of the Roller-Walker's geared servo joints (spec section 5), as pure functions.

Equivalent circuit per joint: armature resistance ``R_a`` in series; a loss resistance ``R_h`` in
parallel with the ideal motor stands for iron, friction and other losses::

    tau_m = tau_j / (eta_g * xi_g)          omega_m = xi_g * omega_j
    E_m = K * omega_m      tau_m = K * i_m      i_m = (V_a - E_m) / R_a - E_m / R_h
    V_a = R_a * (tau_m / K + (1 / R_a + 1 / R_h) * K * omega_m)
    i_a = tau_m / K + K * omega_m / R_h
    R_h = 4 * eta_max * R_a / (1 - eta_max)**2

Two gear models give ``tau_m`` (``MotorParameters.gear_model``):

* ``"constant"`` (the spec's and the original analysis's): ``tau_m = tau_j / (eta_g xi_g)`` in
  every case, so a back-driven or standing joint draws the full lifting current;
* ``"coulomb"`` (gear friction as a Coulomb torque at the teeth): when the motor drives the load
  (``tau_j omega_j > 0``) ``tau_m = tau_j / (eta_f xi_g)``; when the load drives the motor
  (``tau_j omega_j < 0``) friction opposes the motion and helps hold the load,
  ``tau_m = tau_j eta_b / xi_g`` with the back-drive efficiency
  ``eta_b = max(0, 2 - 1/eta_f)`` (the standard Coulomb-friction relation between the two
  directions; ``eta_b = 0`` at ``eta_f <= 0.5``: self-locking). **Standing joint**
  (``omega_j = 0``): static friction holds at least as much as sliding friction, so the least
  motor torque that holds the load is the back-drive value ``tau_j eta_b / xi_g`` (zero for a
  self-locking drive); that is the rule used (``tau_j omega_j <= 0`` takes the back-drive
  branch).

Electrical power ``V_a * i_a`` turns negative when the joint is back-driven hard enough to
regenerate; :func:`electrical_power_w` either counts that (``negative="count"``: an ideal drive
recovers it) or clips it to zero (``"clip"``: the servo driver burns it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from locopower.errors import ConfigError

NegativePower = Literal["count", "clip"]
NEGATIVE_POWER_CHOICES: tuple[str, ...] = ("count", "clip")
GEAR_MODEL_CHOICES: tuple[str, ...] = ("constant", "coulomb")


def loss_resistance_ohm(eta_max: float, r_a_ohm: float) -> float:
    """Loss resistance ``R_h = 4 eta_max R_a / (1 - eta_max)^2`` [ohm] from the peak efficiency."""
    if not (0 < eta_max < 1):
        raise ConfigError(f"eta_max={eta_max!r} must lie in (0, 1).")
    return 4.0 * eta_max * r_a_ohm / (1.0 - eta_max) ** 2


def max_efficiency(r_h_ohm: float, r_a_ohm: float) -> float:
    """Peak efficiency implied by ``R_h`` and ``R_a`` (inverse of :func:`loss_resistance_ohm`)."""
    rho = r_h_ohm / r_a_ohm
    return (math.sqrt(rho + 1.0) - 1.0) ** 2 / rho


@dataclass(frozen=True)
class MotorParameters:
    """Electrical and gear parameters of the joint drives (the spec section 5 table for the
    built-in robot: ``builtin_robot().motor()``, :meth:`locopower.sim.robot.Robot.motor`).

    Parameters
    ----------
    r_a_ohm
        Armature resistance [ohm].
    r_h_ohm
        Parallel loss resistance [ohm]; use :meth:`from_eta_max` to derive it from a datasheet's
        maximum efficiency.
    k_nm_per_a
        Torque constant = back-EMF constant [N m/A] = [V s/rad].
    gear_ratios
        Reduction ratios ``xi_g`` of joints 1, 2, 3 of a leg (yaw, hip, knee).
    eta_g
        Reduction efficiency (0, 1]: the constant efficiency of the ``constant`` model, the
        forward (motor drives load) efficiency ``eta_f`` of the ``coulomb`` model.
    gear_model
        ``"constant"`` (default here: the spec's model) or ``"coulomb"``. Simulations take the
        model from :class:`locopower.sim.params.SimParams` (default ``coulomb``) and every other
        value from the robot.
    eta_back
        Back-drive efficiency of the ``coulomb`` model; ``None``: ``max(0, 2 - 1/eta_g)``.
    """

    r_a_ohm: float
    r_h_ohm: float
    k_nm_per_a: float
    gear_ratios: tuple[float, float, float]
    eta_g: float
    gear_model: str = "constant"
    eta_back: float | None = None

    def __post_init__(self) -> None:
        for name in ("r_a_ohm", "r_h_ohm", "k_nm_per_a"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{name}={v!r} must be a finite number > 0.")
        if not (0 < self.eta_g <= 1):
            raise ConfigError(f"eta_g={self.eta_g!r} must lie in (0, 1].")
        if self.gear_model not in GEAR_MODEL_CHOICES:
            raise ConfigError(
                f"gear_model={self.gear_model!r} must be one of {GEAR_MODEL_CHOICES}."
            )
        if self.eta_back is not None and not (0 <= self.eta_back <= 1):
            raise ConfigError(f"eta_back={self.eta_back!r} must lie in [0, 1] (or be None).")
        if len(self.gear_ratios) != 3 or any(not (g > 0) for g in self.gear_ratios):
            raise ConfigError(f"gear_ratios={self.gear_ratios!r} must be three numbers > 0.")

    @classmethod
    def from_eta_max(cls, eta_max: float, *, r_a_ohm: float, **kwargs) -> MotorParameters:
        """Parameters with ``R_h`` computed from the maximum efficiency ``eta_max``."""
        return cls(r_a_ohm=r_a_ohm, r_h_ohm=loss_resistance_ohm(eta_max, r_a_ohm), **kwargs)

    @property
    def eta_back_effective(self) -> float:
        """Back-drive efficiency of the ``coulomb`` model (``eta_back`` or ``2 - 1/eta_g``)."""
        if self.eta_back is not None:
            return float(self.eta_back)
        return max(0.0, 2.0 - 1.0 / self.eta_g)

    @property
    def eta_max(self) -> float:
        """Peak motor efficiency implied by ``R_h`` and ``R_a``."""
        return max_efficiency(self.r_h_ohm, self.r_a_ohm)

    def joint_gears(self, n_legs: int = 4) -> NDArray[np.float64]:
        """Gear ratio of every actuated joint, leg after leg, shape (3 * n_legs,)."""
        return np.tile(np.asarray(self.gear_ratios, dtype=float), n_legs)


def motor_torque_nm(joint_torque_nm: ArrayLike, gear: ArrayLike, eta_g: float) -> NDArray:
    """Motor torque ``tau_m = tau_j / (eta_g xi_g)`` [N m]."""
    return np.asarray(joint_torque_nm, dtype=float) / (eta_g * np.asarray(gear, dtype=float))


def gear_motor_torque_nm(
    joint_torque_nm: ArrayLike, joint_speed_radps: ArrayLike, gear: ArrayLike, p: MotorParameters
) -> NDArray:
    """Motor torque [N m] of the gear model of ``p`` (see the module docstring for the rule).

    ``constant``: ``tau_j / (eta_g xi)``. ``coulomb``: ``tau_j / (eta_f xi)`` while the motor
    drives (``tau_j omega_j > 0``), ``tau_j eta_b / xi`` while back-driven or standing.
    """
    tau = np.asarray(joint_torque_nm, dtype=float)
    g = np.asarray(gear, dtype=float)
    if p.gear_model == "constant":
        return tau / (p.eta_g * g)
    driving = tau * np.asarray(joint_speed_radps, dtype=float) > 0
    return np.where(driving, tau / (p.eta_g * g), tau * p.eta_back_effective / g)


def motor_speed_radps(joint_speed_radps: ArrayLike, gear: ArrayLike) -> NDArray:
    """Motor speed ``omega_m = xi_g omega_j`` [rad/s]."""
    return np.asarray(joint_speed_radps, dtype=float) * np.asarray(gear, dtype=float)


def armature_voltage_v(
    motor_torque: ArrayLike, motor_speed: ArrayLike, p: MotorParameters
) -> NDArray:
    """Armature voltage ``V_a = R_a (tau_m / K + (1/R_a + 1/R_h) K omega_m)`` [V]."""
    tau_m = np.asarray(motor_torque, dtype=float)
    w_m = np.asarray(motor_speed, dtype=float)
    k = p.k_nm_per_a
    return p.r_a_ohm * (tau_m / k + (1.0 / p.r_a_ohm + 1.0 / p.r_h_ohm) * k * w_m)


def armature_current_a(
    motor_torque: ArrayLike, motor_speed: ArrayLike, p: MotorParameters
) -> NDArray:
    """Armature current ``i_a = tau_m / K + K omega_m / R_h`` [A]."""
    k = p.k_nm_per_a
    return np.asarray(motor_torque, dtype=float) / k + k * np.asarray(motor_speed) / p.r_h_ohm


def electrical_power_w(
    joint_torque_nm: ArrayLike,
    joint_speed_radps: ArrayLike,
    gear: ArrayLike,
    p: MotorParameters,
    *,
    negative: NegativePower = "count",
) -> NDArray[np.float64]:
    """Electrical power ``V_a i_a`` drawn by each joint drive [W], same shape as the inputs.

    Parameters
    ----------
    joint_torque_nm, joint_speed_radps
        Joint-side torque [N m] and speed [rad/s], broadcastable with ``gear``.
    gear
        Reduction ratio of each joint.
    p
        Motor parameters.
    negative
        ``"count"`` keeps regenerative (negative) power, ``"clip"`` sets it to zero.
    """
    if negative not in NEGATIVE_POWER_CHOICES:
        raise ConfigError(
            f"negative={negative!r} is not one of {NEGATIVE_POWER_CHOICES}: choose 'count' "
            "(regenerated power is recovered) or 'clip' (it is dissipated)."
        )
    power, _ = electrical_power_and_copper_loss_w(joint_torque_nm, joint_speed_radps, gear, p)
    if negative == "clip":
        power = np.maximum(power, 0.0)
    return power


def electrical_power_and_copper_loss_w(
    joint_torque_nm: ArrayLike, joint_speed_radps: ArrayLike, gear: ArrayLike, p: MotorParameters
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Electrical power ``V_a i_a`` [W] (negative when regenerating) and the armature's Joule
    heat ``R_a i_a^2`` [W] of each joint drive, under the gear model of ``p``."""
    tau_m = gear_motor_torque_nm(joint_torque_nm, joint_speed_radps, gear, p)
    w_m = motor_speed_radps(joint_speed_radps, gear)
    i_a = armature_current_a(tau_m, w_m, p)
    return armature_voltage_v(tau_m, w_m, p) * i_a, p.r_a_ohm * i_a**2
