"""Specific resistance (cost of transport), shared by simulation, measurement and the chart.

``epsilon = P / (m g V) = E / (m g L)`` is dimensionless; a block sliding with friction
coefficient ``mu`` has ``epsilon = mu``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from locopower.errors import ConfigError

#: Standard gravity [m/s^2].
STANDARD_GRAVITY_MPS2 = 9.80665


def specific_resistance(
    power_w: ArrayLike,
    mass_kg: float,
    speed_mps: ArrayLike,
    *,
    g_mps2: float = STANDARD_GRAVITY_MPS2,
) -> NDArray[np.float64]:
    """Dimensionless specific resistance ``P / (m g V)``.

    Parameters
    ----------
    power_w
        Time-averaged power [W], any shape.
    mass_kg
        Total mass [kg], > 0.
    speed_mps
        Time-averaged speed [m/s], > 0, broadcastable with ``power_w``.

    Raises
    ------
    ConfigError
        If the mass or any speed is not positive.
    """
    if not (mass_kg > 0):
        raise ConfigError(f"mass_kg={mass_kg!r} must be > 0 kg.")
    v = np.asarray(speed_mps, dtype=float)
    if np.any(~(v > 0)):
        raise ConfigError(
            f"speed_mps={v.min() if v.size else v!r} must be > 0 m/s: specific resistance is "
            "undefined for a robot that does not move forward."
        )
    return np.asarray(power_w, dtype=float) / (mass_kg * g_mps2 * v)
