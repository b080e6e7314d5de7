"""Analytic inverse kinematics of a Roller-Walker leg: (d, theta, foot height) -> joint angles.

Frames: each leg's coxa frame has x pointing outward along the wheel axle (when the yaw joint is
at zero), z up, origin on the yaw axis at the hip pitch axis height. In the leg's vertical plane
the hip pitch axis sits ``coxa_length_m`` outward; the thigh and shank form a knee-up 2R chain to
the wheel centre. Pitch angles are measured from the outward horizontal, positive raising the
outer end (joint axes ``0 -1 0``). The ankle is held level by the belt constraint
(``ankle = -(hip + knee)``), so the wheel centre alone fixes hip and knee.

Steering sign: ``theta > 0`` turns the outer end of the leg (and of the axle) towards the front
of the robot, on both sides. The yaw joint turns about +z, so ``q_yaw = -side * theta`` with side
= +1 for the left legs and -1 for the right legs (:data:`locopower.sim.model.LEG_SIDE`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from locopower.errors import ConfigError


class LegAngles(NamedTuple):
    """Joint angles of one leg [rad], arrays of the input's broadcast shape."""

    yaw: NDArray[np.float64]
    hip: NDArray[np.float64]
    knee: NDArray[np.float64]


def leg_ik(
    reach_m: ArrayLike,
    drop_m: ArrayLike,
    theta_rad: ArrayLike,
    *,
    side: int,
    coxa_m: float,
    thigh_m: float,
    shank_m: float,
) -> LegAngles:
    """Joint angles placing the wheel centre at reach ``d`` and depth ``drop`` with steering theta.

    Parameters
    ----------
    reach_m
        Horizontal distance ``d`` from the yaw axis to the wheel centre, along the axle [m].
    drop_m
        Depth of the wheel centre below the hip pitch axis [m] (positive = below).
    theta_rad
        Steering angle theta [rad] (positive: outer end towards the front).
    side
        +1 for a left leg, -1 for a right leg.
    coxa_m, thigh_m, shank_m
        Link lengths [m].

    Returns
    -------
    LegAngles
        ``yaw, hip, knee`` [rad], broadcast shape of the inputs.

    Raises
    ------
    ConfigError
        If a target lies outside the leg's workspace.
    """
    if side not in (-1, 1):
        raise ConfigError(f"side={side!r} must be +1 (left leg) or -1 (right leg).")
    x = np.asarray(reach_m, dtype=float) - coxa_m
    z = -np.asarray(drop_m, dtype=float)
    dist = np.hypot(x, z)
    cos_b = (thigh_m**2 + dist**2 - shank_m**2) / (2.0 * thigh_m * dist)
    if np.any(~(np.abs(cos_b) <= 1.0)):
        bad = float(np.max(dist))
        raise ConfigError(
            f"foot target at distance {bad:.4g} m from the hip pitch axis is outside the leg's "
            f"workspace [{abs(thigh_m - shank_m):.4g}, {thigh_m + shank_m:.4g}] m; reduce d0_m "
            "or the step height."
        )
    hip = np.arctan2(z, x) + np.arccos(cos_b)  # knee above the hip-foot line
    knee_x = thigh_m * np.cos(hip)
    knee_z = thigh_m * np.sin(hip)
    shank_abs = np.arctan2(z - knee_z, x - knee_x)
    knee = shank_abs - hip
    yaw = -side * np.asarray(theta_rad, dtype=float) + 0.0 * hip
    return LegAngles(yaw=yaw, hip=hip, knee=knee)


def leg_fk(
    yaw_rad: ArrayLike,
    hip_rad: ArrayLike,
    knee_rad: ArrayLike,
    *,
    side: int,
    coxa_m: float,
    thigh_m: float,
    shank_m: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Forward kinematics: (reach d [m], drop [m], theta [rad]) of the wheel centre.

    The inverse of :func:`leg_ik` (used by tests and by the crawl gait's support polygon).
    """
    hip = np.asarray(hip_rad, dtype=float)
    knee = np.asarray(knee_rad, dtype=float)
    x = coxa_m + thigh_m * np.cos(hip) + shank_m * np.cos(hip + knee)
    z = thigh_m * np.sin(hip) + shank_m * np.sin(hip + knee)
    return x, -z, -side * np.asarray(yaw_rad, dtype=float)
