"""Where an XRL model's least energy per metre lies: :func:`min_energy_per_metre`.

The minimum of ``P(v, rho) / v`` [J/m] over the model's whole tested gait box and straight
motion, located by dense evaluation and bounded optimisation (the gait that attains it), beside
the certified lower bound of :mod:`locopower.planning.energy.bound` that the planner's energy
heuristic multiplies by.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from locopower.errors import ConfigError
from locopower.planning.core.memo import ModelMemo
from locopower.planning.energy.bound import xrl_energy_per_metre_bound, xrl_model_key
from locopower.xrl.model import XrlModel

__all__ = ["EnergyPerMetreMinimum", "min_energy_per_metre"]


@dataclass(frozen=True)
class EnergyPerMetreMinimum:
    """Where a robot's energy per metre ``P / v`` is smallest over its admissible gaits.

    Attributes
    ----------
    energy_per_metre_j
        The minimum [J/m] over the whole control box including straight motion.
    f_hz, turn_gain, straight
        The minimising gait (``turn_gain`` is meaningless when ``straight``).
    arc_min_j_per_m
        Minimum over arcs only [J/m].
    straight_min_j_per_m
        Minimum over straight motion only [J/m].
    gentlest_arc_j_per_m
        At the minimising frequency on the gentlest tested arc (smallest turn gain) [J/m].
    """

    energy_per_metre_j: float
    f_hz: float
    turn_gain: float
    straight: bool
    arc_min_j_per_m: float
    straight_min_j_per_m: float
    gentlest_arc_j_per_m: float

    @property
    def weaving_cheaper(self) -> bool:
        """True when some arc is cheaper per metre than straight motion (the model may weave)."""
        return self.arc_min_j_per_m < self.straight_min_j_per_m

    def to_dict(self) -> dict:
        return {
            "energy_per_metre_j": self.energy_per_metre_j,
            "f_hz": self.f_hz,
            "turn_gain": self.turn_gain,
            "straight": self.straight,
            "arc_min_j_per_m": self.arc_min_j_per_m,
            "straight_min_j_per_m": self.straight_min_j_per_m,
            "gentlest_arc_j_per_m": self.gentlest_arc_j_per_m,
            "weaving_cheaper": self.weaving_cheaper,
        }


def min_energy_per_metre(robot: XrlModel, *, n_grid: int = 121) -> EnergyPerMetreMinimum:
    """Minimum of ``P(v, rho) / v`` [J/m] over the model's whole tested gait box and straight.

    Dense evaluation on an ``n_grid x n_grid`` grid of (frequency, turn gain), then a bounded
    L-BFGS-B refinement from the best grid points and a bounded scalar search over the turn gain
    at both frequency limits (``P / v = a(rho) + b(rho) / v`` is monotonic in ``v`` at fixed
    ``rho``, so its minimum over ``v`` lies at a speed limit) locate the minimum (``f_hz``,
    ``turn_gain``, the ``*_min_j_per_m`` fields: values attained, so they may err high).
    ``energy_per_metre_j``, which the heuristic uses, is the certified lower bound of
    :func:`locopower.planning.energy.bound.xrl_energy_per_metre_bound` (never above the true
    minimum; within 1e-9 of it).
    """
    if n_grid < 3:
        raise ConfigError(f"n_grid={n_grid} must be >= 3.")
    return _MIN_JPM(robot, int(n_grid))


def _min_energy_per_metre(robot: XrlModel, n_grid: int) -> EnergyPerMetreMinimum:
    # scipy.optimize (~0.4 s to import) only here: a plan that never asks for this bound does
    # not pay for it at start-up.
    from scipy.optimize import minimize, minimize_scalar

    kin, pw = robot.kinematics, robot.power
    f0, f1 = kin.frequency_range_hz
    g0, g1 = kin.turn_gain_range

    def jpm(f: float | NDArray, g: float | NDArray) -> NDArray[np.float64]:
        v = kin.speed_mps(np.clip(f, f0, f1))
        rho = kin.turn_radius_m(np.clip(g, g0, g1))
        return pw.energy_per_metre_j(v, rho)

    F, G = np.meshgrid(np.linspace(f0, f1, n_grid), np.linspace(g0, g1, n_grid), indexing="ij")
    E = jpm(F, G)
    candidates: list[tuple[float, float, float]] = []  # (j/m, f, g)
    for idx in np.argsort(E, axis=None)[:5]:
        i, j = np.unravel_index(idx, E.shape)
        candidates.append((float(E[i, j]), float(F[i, j]), float(G[i, j])))
        res = minimize(
            lambda z: float(jpm(z[0], z[1])),
            x0=[F[i, j], G[i, j]],
            bounds=[(f0, f1), (g0, g1)],
            method="L-BFGS-B",
        )
        candidates.append((float(res.fun), float(res.x[0]), float(res.x[1])))
    for f_end in (f0, f1):
        res = minimize_scalar(
            lambda g, f=f_end: float(jpm(f, g)), bounds=(g0, g1), method="bounded"
        )
        candidates.append((float(res.fun), f_end, float(res.x)))
    e_arc, f_arc, g_arc = min(candidates)

    f_dense = np.linspace(f0, f1, n_grid)
    e_straight_all = pw.energy_per_metre_j(kin.speed_mps(f_dense), np.inf)
    j = int(np.argmin(e_straight_all))
    e_straight, f_straight = float(e_straight_all[j]), float(f_dense[j])
    # straight is linear in 1/v too: check both ends exactly
    for f_end in (f0, f1):
        e_end = float(pw.energy_per_metre_j(kin.speed_mps(f_end), np.inf))
        if e_end < e_straight:
            e_straight, f_straight = e_end, f_end

    straight = e_straight < e_arc
    f_best = f_straight if straight else f_arc
    gentlest = float(jpm(f_best, g0))
    return EnergyPerMetreMinimum(
        energy_per_metre_j=xrl_energy_per_metre_bound(robot).lower_j_per_m,
        f_hz=f_best,
        turn_gain=0.0 if straight else g_arc,
        straight=straight,
        arc_min_j_per_m=e_arc,
        straight_min_j_per_m=e_straight,
        gentlest_arc_j_per_m=gentlest,
    )


# --- power limits ------------------------------------------------------------------------------


#: Once per model value and grid size in a process.
_MIN_JPM = ModelMemo(_min_energy_per_metre, xrl_model_key)
