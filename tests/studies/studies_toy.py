"""A cheap, picklable, analytic stand-in for the Roller-Walker point function (tests only).

Each specific resistance is a quadratic bowl in (d0, theta0) with its own known minimum
(:data:`MINIMA`), so optimisers and heat-map markers can be checked against closed forms.
Parameters outside the skating workspace raise, like the real simulation.
"""

from __future__ import annotations

import math

from locopower.errors import ConfigError

MASS_KG = 37.6
G = 9.80665
#: metric -> (d0_m, theta0_rad, minimum value) of the bowl.
MINIMA = {
    "eps_wh": (0.050, 0.20, 0.03),
    "eps_j": (0.040, 0.30, 0.20),
    "eps_e": (0.065, 0.15, 1.10),
}
CALLS = {"n": 0}  # counts calls made in this process (serial executor)


def eps(metric: str, d0: float, theta0: float, omega: float = math.pi) -> float:
    d_star, t_star, base = MINIMA[metric]
    bowl = ((d0 - d_star) / 0.05) ** 2 + ((theta0 - t_star) / 0.35) ** 2
    return base * (1.0 + bowl) * (1.0 + 0.01 * (omega - math.pi) ** 2)


def toy_point(point, *, duration_s=None, seed=0):
    CALLS["n"] += 1
    d0 = point["d0_m"]
    theta0 = point["theta0_rad"]
    omega = point.get("omega_radps", math.pi)
    if not (0.0 < d0 <= 0.08):
        raise ConfigError(f"d0_m={d0:g} m is outside [0, 0.08] m")
    if not (0.0 < theta0 <= 0.4):
        raise ConfigError(f"theta0_rad={theta0:g} rad is outside [0, 0.4] rad")
    speed = d0 * omega / theta0
    out = {"speed_mps": speed}
    for key, level in (("eps_wh", "wh"), ("eps_j", "j"), ("eps_e", "e")):
        out[key] = eps(key, d0, theta0, omega)
        out[f"power_{level}_w"] = out[key] * MASS_KG * G * speed
    out["steady_state"] = theta0 < 0.38  # an unsteady corner, to test require_steady
    out["seed_echo"] = float(seed)
    out["duration_echo_s"] = math.nan if duration_s is None else float(duration_s)
    return out


class Interrupt:
    """Serial-only point function raising KeyboardInterrupt on call ``at`` (1-based)."""

    def __init__(self, at: int) -> None:
        self.at = at
        self.calls = 0

    def __call__(self, point, *, duration_s=None, seed=0):
        self.calls += 1
        if self.calls == self.at:
            raise KeyboardInterrupt
        return toy_point(point, duration_s=duration_s, seed=seed)


def crash_point(point, *, duration_s=None, seed=0):
    """Kill the worker process at theta0 > 0.4 (as a segfaulting simulation would)."""
    import os

    if point["theta0_rad"] > 0.4:
        os._exit(3)
    return toy_point(point, duration_s=duration_s, seed=seed)
