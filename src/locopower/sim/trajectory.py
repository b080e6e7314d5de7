"""Skating leg trajectory of the Roller-Walker (spec section 3), all four legs in support.

For a leg with phase offset ``psi`` (0 for the front legs, ``phi_fr = 3*pi/2`` for the hind legs)::

    d(t)     = d_offset + d0 * (sin(omega*t + 3*pi/2 + psi) + 1)
    theta(t) = -theta0 * sin(omega*t + 3*pi/2 + phi + psi)

Left and right legs move mirror-symmetrically. Sign convention (see
:mod:`locopower.sim.kinematics`): ``theta > 0`` turns the outer end of the leg and of the wheel
axle towards the front. With ``phi = pi/2`` this gives ``theta = -theta0 * sin(omega*t + psi)``
while ``d' = d0 * omega * sin(omega*t + psi)``: the wheel's axle points outward-backward while the
foot pushes outward, so positive ``d0, theta0, omega`` propel the robot forward (+x) at about the
quasi-static no-slip speed ``d0 * omega / theta0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from locopower.errors import ConfigError

#: Phase of the hind legs relative to the front legs [rad] (spec: phi_fr = 3*pi/2).
PHI_FR_RAD = 1.5 * math.pi


@dataclass(frozen=True)
class SkatingTrajectory:
    """Reach and steering of each leg versus time.

    Parameters
    ----------
    d0_m
        Reach amplitude [m], ``>= 0``; the reach swings over ``[d_offset, d_offset + 2 d0]``.
    theta0_rad
        Steering amplitude [rad], ``>= 0``.
    omega_radps
        Oscillation frequency [rad/s], ``> 0``.
    phi_rad
        Phase between the reach and steering oscillations [rad].
    d_offset_m
        Smallest reach [m].
    phi_fr_rad
        Phase of the hind legs relative to the front legs [rad].
    """

    d0_m: float
    theta0_rad: float
    omega_radps: float
    phi_rad: float = math.pi / 2
    d_offset_m: float = 0.22
    phi_fr_rad: float = PHI_FR_RAD

    def __post_init__(self) -> None:
        for name in ("d0_m", "theta0_rad"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ConfigError(f"{name}={v!r} must be a finite number >= 0.")
        if not (math.isfinite(self.omega_radps) and self.omega_radps > 0):
            raise ConfigError(f"omega_radps={self.omega_radps!r} must be a finite number > 0.")
        for name in ("phi_rad", "phi_fr_rad", "d_offset_m"):
            if not math.isfinite(getattr(self, name)):
                raise ConfigError(f"{name}={getattr(self, name)!r} must be finite.")

    @property
    def period_s(self) -> float:
        """Oscillation period ``2 pi / omega`` [s]."""
        return 2.0 * math.pi / self.omega_radps

    @property
    def quasi_static_speed_mps(self) -> float:
        """No-slip estimate ``d0 * omega / theta0`` of the forward speed [m/s] (phi = pi/2)."""
        if self.theta0_rad == 0:
            return math.inf if self.d0_m > 0 else 0.0
        return self.d0_m * self.omega_radps / self.theta0_rad

    def leg_phase_rad(self, front: bool) -> float:
        """Phase offset ``psi`` of a front (0) or hind (``phi_fr``) leg [rad]."""
        return 0.0 if front else self.phi_fr_rad

    def reach(self, t_s: ArrayLike, front: bool) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Reach ``d`` [m] and its rate ``d'`` [m/s] at times ``t_s`` (any shape)."""
        a = self.omega_radps * np.asarray(t_s, dtype=float) + 1.5 * math.pi
        a = a + self.leg_phase_rad(front)
        d = self.d_offset_m + self.d0_m * (np.sin(a) + 1.0)
        return d, self.d0_m * self.omega_radps * np.cos(a)

    def steering(
        self, t_s: ArrayLike, front: bool
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Steering ``theta`` [rad] and its rate [rad/s] at times ``t_s`` (any shape)."""
        a = self.omega_radps * np.asarray(t_s, dtype=float) + 1.5 * math.pi + self.phi_rad
        a = a + self.leg_phase_rad(front)
        return (
            -self.theta0_rad * np.sin(a),
            -self.theta0_rad * self.omega_radps * np.cos(a),
        )
