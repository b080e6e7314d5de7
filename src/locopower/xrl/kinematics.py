"""Kinematic model of the XRL: speed from gait frequency, turn radius from turn gain.

``v = k_v * f`` and ``rho = A exp(-B t_g) + C`` (xrl-hexapod.md section 4). The fitted radius
curve never reaches a straight line (``rho(0) = 14.68 m`` for the published model), so straight
motion is a separate, explicit choice: ``turn_gain=None`` / ``turn_radius_m=inf``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from locopower.errors import ConfigError, OutOfValidityRangeError
from locopower.xrl.curves import ExpCurve

_EXTRAPOLATE_HINT = (
    "Pass extrapolate=True (CLI: --extrapolate) to evaluate outside the tested range."
)


def check_within(
    name: str, values: NDArray[np.float64], low: float, high: float, unit: str, extrapolate: bool
) -> None:
    """Raise :class:`OutOfValidityRangeError` unless every value lies in ``[low, high]``.

    A tolerance of 1e-9 relative absorbs round-off at the ends of the range.
    """
    if extrapolate:
        return
    tol = 1e-9 * max(abs(low), abs(high), 1.0)
    bad = values[(values < low - tol) | (values > high + tol) | np.isnan(values)]
    if bad.size:
        raise OutOfValidityRangeError(
            f"{name}={bad.flat[0]:g} {unit} is outside the model's validity range "
            f"[{low:g}, {high:g}] {unit}. {_EXTRAPOLATE_HINT}"
        )


@dataclass(frozen=True)
class KinematicModel:
    """Forward speed and turn radius of a skid-steered hexapod as functions of its gait.

    Parameters
    ----------
    speed_per_hz
        ``k_v`` in ``v = k_v f`` [m/s per Hz = m].
    radius
        Turn radius curve ``rho(t_g)`` [m] of the turn gain (dimensionless).
    frequency_range_hz
        Tested gait frequencies ``(f_min, f_max)`` [Hz].
    turn_gain_range
        Tested turn gains ``(t_g_min, t_g_max)`` (dimensionless).
    """

    speed_per_hz: float
    radius: ExpCurve
    frequency_range_hz: tuple[float, float]
    turn_gain_range: tuple[float, float]

    def __post_init__(self) -> None:
        if not (self.speed_per_hz > 0):
            raise ConfigError(f"speed_per_hz={self.speed_per_hz:g} must be > 0 m/Hz.")
        f0, f1 = self.frequency_range_hz
        g0, g1 = self.turn_gain_range
        if not (0 < f0 < f1):
            raise ConfigError(
                f"frequency_range_hz={self.frequency_range_hz} must be 0 < min < max."
            )
        if not (0 <= g0 < g1):
            raise ConfigError(f"turn_gain_range={self.turn_gain_range} must be 0 <= min < max.")
        if self.radius.is_constant or self.radius.A <= 0:
            raise ConfigError("radius curve must decrease with turn gain (A > 0, B > 0).")

    # --- speed ---------------------------------------------------------------------------------
    @property
    def speed_range_mps(self) -> tuple[float, float]:
        """Speeds reached over the tested frequency range [m/s]."""
        f0, f1 = self.frequency_range_hz
        return (self.speed_per_hz * f0, self.speed_per_hz * f1)

    def speed_mps(
        self, frequency_hz: ArrayLike, *, extrapolate: bool = False
    ) -> NDArray[np.float64]:
        """Forward speed [m/s] at gait frequency ``f`` [Hz] (any shape)."""
        f = np.asarray(frequency_hz, dtype=float)
        check_within("frequency_hz", f, *self.frequency_range_hz, "Hz", extrapolate)
        return self.speed_per_hz * f

    def frequency_hz(
        self, speed_mps: ArrayLike, *, extrapolate: bool = False
    ) -> NDArray[np.float64]:
        """Gait frequency [Hz] giving forward speed ``v`` [m/s] (inverse of :meth:`speed_mps`)."""
        v = np.asarray(speed_mps, dtype=float)
        check_within("speed_mps", v, *self.speed_range_mps, "m/s", extrapolate)
        return v / self.speed_per_hz

    # --- turn radius ---------------------------------------------------------------------------
    @property
    def radius_range_m(self) -> tuple[float, float]:
        """Turn radii reached over the tested turn-gain range ``(rho_min, rho_max)`` [m]."""
        g0, g1 = self.turn_gain_range
        return (float(self.radius(g1)), float(self.radius(g0)))

    def turn_radius_m(
        self, turn_gain: ArrayLike, *, extrapolate: bool = False
    ) -> NDArray[np.float64]:
        """Turn radius [m] at turn gain ``t_g`` (dimensionless, any shape)."""
        g = np.asarray(turn_gain, dtype=float)
        check_within("turn_gain", g, *self.turn_gain_range, "", extrapolate)
        return self.radius(g)

    def turn_gain(
        self, turn_radius_m: ArrayLike, *, extrapolate: bool = False
    ) -> NDArray[np.float64]:
        """Turn gain giving turn radius ``rho`` [m] (inverse of :meth:`turn_radius_m`).

        Raises for ``rho <= C`` (the asymptote is never reached) and for straight motion
        (``rho = inf``), which has no turn gain in this model.
        """
        rho = np.asarray(turn_radius_m, dtype=float)
        if np.any(np.isinf(rho)):
            raise ConfigError(
                "turn_radius_m=inf (straight) has no turn gain: the fitted radius curve never "
                "reaches a straight line. Model straight motion explicitly."
            )
        check_within("turn_radius_m", rho, *self.radius_range_m, "m", extrapolate)
        return self.radius.inverse(rho)

    def to_dict(self) -> dict:
        return {
            "speed_per_hz": self.speed_per_hz,
            "radius": self.radius.to_dict(),
            "frequency_range_hz": list(self.frequency_range_hz),
            "turn_gain_range": list(self.turn_gain_range),
        }

    @classmethod
    def from_dict(cls, d: dict) -> KinematicModel:
        try:
            return cls(
                speed_per_hz=float(d["speed_per_hz"]),
                radius=ExpCurve.from_dict(d["radius"]),
                frequency_range_hz=tuple(float(x) for x in d["frequency_range_hz"]),
                turn_gain_range=tuple(float(x) for x in d["turn_gain_range"]),
            )
        except KeyError as exc:
            raise ConfigError(f"kinematic model is missing key {exc.args[0]!r}.") from None


#: The published XRL kinematic model (xrl-hexapod.md section 4).
PUBLISHED_KINEMATICS = KinematicModel(
    speed_per_hz=0.16,
    radius=ExpCurve(13.92, 5.78, 0.764),
    frequency_range_hz=(0.5, 1.1),
    turn_gain_range=(0.0, 0.6),
)
