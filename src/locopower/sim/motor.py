"""DC motor model of the Roller-Walker's geared servo joints (spec section 5), as pure functions.

Equivalent circuit per joint: armature resistance ``R_a`` in series; a loss resistance ``R_h`` in
parallel with the ideal motor stands for iron, friction and other losses::

    tau_m = tau_j / (eta_g * xi_g)          omega_m = xi_g * omega_j
    E_m = K * omega_m      tau_m = K * i_m      i_m = (V_a - E_m) / R_a - E_m / R_h
    V_a = R_a * (tau_m / K + (1 / R_a + 1 / R_h) * K * omega_m)
    i_a = tau_m / K + K * omega_m / R_h
    R_h = 4 * eta_max * R_a / (1 - eta_max)**2

The gear efficiency ``eta_g`` is a constant that divides the joint torque in both power
directions, as in the original analysis. Electrical power ``V_a * i_a`` turns negative when the
joint is back-driven hard enough to regenerate; :func:`electrical_power_w` either counts that
(``negative="count"``: an ideal drive recovers it) or clips it to zero (``"clip"``: the servo
driver burns it).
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
    """Electrical and gear parameters of the joint drives (defaults: spec section 5 table).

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
        Constant reduction efficiency (0, 1].
    """

    r_a_ohm: float = 2.27
    r_h_ohm: float = 55.8
    k_nm_per_a: float = 0.0118
    gear_ratios: tuple[float, float, float] = (693.0, 863.0, 551.0)
    eta_g: float = 0.50

    def __post_init__(self) -> None:
        for name in ("r_a_ohm", "r_h_ohm", "k_nm_per_a"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{name}={v!r} must be a finite number > 0.")
        if not (0 < self.eta_g <= 1):
            raise ConfigError(f"eta_g={self.eta_g!r} must lie in (0, 1].")
        if len(self.gear_ratios) != 3 or any(not (g > 0) for g in self.gear_ratios):
            raise ConfigError(f"gear_ratios={self.gear_ratios!r} must be three numbers > 0.")

    @classmethod
    def from_eta_max(cls, eta_max: float, **kwargs: float) -> MotorParameters:
        """Parameters with ``R_h`` computed from the maximum efficiency ``eta_max``."""
        r_a = float(kwargs.pop("r_a_ohm", cls.r_a_ohm))
        return cls(r_a_ohm=r_a, r_h_ohm=loss_resistance_ohm(eta_max, r_a), **kwargs)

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
    tau_m = motor_torque_nm(joint_torque_nm, gear, p.eta_g)
    w_m = motor_speed_radps(joint_speed_radps, gear)
    power = armature_voltage_v(tau_m, w_m, p) * armature_current_a(tau_m, w_m, p)
    if negative == "clip":
        power = np.maximum(power, 0.0)
    return power
