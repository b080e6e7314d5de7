"""Energy, distance and time objectives for XRL planning, power limits and the energy heuristic.

Edge costs (sbmpo.md, "XRL planning problem"): energy ``(P_i + P_o) T`` [J], distance
``v T`` [m] (arc length), time ``T`` [s].

The energy heuristic is ``d * e_min`` where ``d`` is the straight-line distance to the goal
region and ``e_min`` the minimum energy per metre ``P / v`` over the *whole* admissible control
box (every frequency and turn gain in the model's tested ranges, and straight motion), not only
over the sampled controls. Every edge costs ``(P / v) * arc length >= e_min * chord``, so the
heuristic is admissible and consistent. ``e_min`` is the certified lower bound of
:mod:`locopower.planning.energy.bound` (branch-and-bound on the closed form
``a(rho) + b(rho) / v``, a proof rather than a sample: a minimum over sampled points would err
high and make the heuristic inadmissible); :mod:`.minimum` also reports where the minimum is,
found by dense evaluation and bounded optimisation. For the published model it is at
the slowest gait on a gentle arc (t_g ~ 0.04), below both the gentlest arc (t_g = 0) and the
straight limit -- the non-monotonic behaviour xrl-hexapod.md warns about.

Tie-break rules (the secondary cost that orders paths of equal primary cost):
distance -> ``"time"`` (fastest of the shortest) by default, or ``"energy"``;
time -> ``"energy"``; energy -> ``"time"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import FloatArray, GoalRegion, ObjectiveBase
from locopower.planning.energy.minimum import min_energy_per_metre
from locopower.planning.models.xrl import XrlSystemModel

CostName = Literal["energy", "distance", "time"]
COST_NAMES: tuple[str, ...] = ("energy", "distance", "time")
TieBreak = Literal["time", "energy", "distance"]

#: Relative safety margin taken off heuristics against round-off (keeps them admissible).
_H_MARGIN = 1e-9


def goal_distances_m(
    states: ArrayLike, goal: GoalRegion, position_dims: tuple[int, ...] = (0, 1)
) -> NDArray[np.float64]:
    """Lower bound [m] on the straight-line distance from each state (k, n) to the goal region.

    Uses the ball (``||p - c|| - radius``) and/or the box on the position dimensions; when both
    are given the goal is their intersection, so the larger bound holds. Never negative; (k,).
    """
    s = np.atleast_2d(np.asarray(states, dtype=float))
    dims = list(position_dims)
    p = s[:, dims]
    c = np.asarray(goal.center, dtype=float)[dims]
    d = np.zeros(s.shape[0])
    if goal.radius is not None:
        d = np.maximum(d, np.linalg.norm(p - c, axis=1) - goal.radius)
    if goal.box_tolerance is not None:
        tol = np.asarray(goal.box_tolerance, dtype=float)[dims]
        gap = np.maximum(np.abs(p - c) - tol, 0.0)
        gap = np.where(np.isfinite(tol), gap, 0.0)
        d = np.maximum(d, np.linalg.norm(gap, axis=1))
    return d


def goal_distance_m(
    state: ArrayLike, goal: GoalRegion, position_dims: tuple[int, ...] = (0, 1)
) -> float:
    """:func:`goal_distances_m` of one state (n,) [m]."""
    return float(goal_distances_m(np.asarray(state, dtype=float)[None, :], goal, position_dims)[0])


# --- minimum energy per metre ------------------------------------------------------------------
def _opt_limit(name: str, value: float | None) -> None:
    if value is not None and not (value > 0):
        raise ConfigError(f"{name}={value!r} must be a power > 0 W, or left out for no limit.")


@dataclass(frozen=True)
class PowerLimits:
    """Actuator power limits [W]; ``None`` means unlimited.

    Parameters
    ----------
    max_side_power_w
        Limit on each side (three legs) alike.
    max_left_power_w, max_right_power_w
        Limits on the left (legs 1-3) and right (legs 4-6) side.
    max_total_power_w
        Limit on ``P_i + P_o``.

    A control is allowed when every applicable power is ``<=`` its limit. Which side is inner
    follows the turn direction (see :meth:`XrlSystemModel.side_powers_w`).
    """

    max_side_power_w: float | None = None
    max_left_power_w: float | None = None
    max_right_power_w: float | None = None
    max_total_power_w: float | None = None

    def __post_init__(self) -> None:
        for name in (
            "max_side_power_w",
            "max_left_power_w",
            "max_right_power_w",
            "max_total_power_w",
        ):
            _opt_limit(name, getattr(self, name))

    @property
    def is_unlimited(self) -> bool:
        return all(
            getattr(self, n) is None
            for n in (
                "max_side_power_w",
                "max_left_power_w",
                "max_right_power_w",
                "max_total_power_w",
            )
        )

    def allowed(self, model: XrlSystemModel, controls: ArrayLike) -> NDArray[np.bool_]:
        """Boolean mask (b,) of the controls (b, 3) whose powers respect every limit."""
        u = model.check_controls(controls)
        left, right = model.side_powers_w(u)
        total = model.total_power_w(u)
        ok = np.ones(u.shape[0], dtype=bool)
        inf = math.inf
        side = self.max_side_power_w if self.max_side_power_w is not None else inf
        lim_l = min(side, self.max_left_power_w if self.max_left_power_w is not None else inf)
        lim_r = min(side, self.max_right_power_w if self.max_right_power_w is not None else inf)
        ok &= left <= lim_l
        ok &= right <= lim_r
        if self.max_total_power_w is not None:
            ok &= total <= self.max_total_power_w
        return ok

    def filter(self, model: XrlSystemModel, controls: ArrayLike) -> FloatArray:
        """The controls (b', 3) that respect every limit."""
        u = model.check_controls(controls)
        return u[self.allowed(model, u)]

    def to_dict(self) -> dict:
        return {
            "max_side_power_w": self.max_side_power_w,
            "max_left_power_w": self.max_left_power_w,
            "max_right_power_w": self.max_right_power_w,
            "max_total_power_w": self.max_total_power_w,
        }


# --- per-edge quantities -----------------------------------------------------------------------
def edge_energies_j(
    model: XrlSystemModel, controls: ArrayLike, durations_s: ArrayLike
) -> NDArray[np.float64]:
    """Energy ``(P_i + P_o) T`` [J] of each edge; controls (b, 3), durations (b,) [s]."""
    u = model.check_controls(controls)
    return model.total_power_w(u) * np.asarray(durations_s, dtype=float).reshape(-1)


def edge_lengths_m(
    model: XrlSystemModel, controls: ArrayLike, durations_s: ArrayLike
) -> NDArray[np.float64]:
    """Arc length ``v T`` [m] of each edge; controls (b, 3), durations (b,) [s]."""
    u = model.check_controls(controls)
    return model.speed_mps(u) * np.asarray(durations_s, dtype=float).reshape(-1)


class _XrlObjective(ObjectiveBase):
    """Shared machinery: per-control caches of power and speed (controls repeat every edge)."""

    name: str = ""

    def __init__(self, model: XrlSystemModel, tie_break: TieBreak) -> None:
        if tie_break not in ("time", "energy", "distance"):
            raise ConfigError(
                f"tie_break={tie_break!r} is not a tie-break rule; use time, energy or distance."
            )
        self.model = model
        self.tie_break = tie_break
        self._cache: dict[tuple[float, float, float], tuple[float, float]] = {}

    @property
    def tie_break_name(self) -> str:
        """The tie-break rule's name (reported with results)."""
        return self.tie_break

    def _power_speed(self, control: FloatArray) -> tuple[float, float]:
        key = (float(control[0]), float(control[1]), float(control[2]))
        hit = self._cache.get(key)
        if hit is None:
            u = np.asarray(key)[None, :]
            hit = (float(self.model.total_power_w(u)[0]), float(self.model.speed_mps(u)[0]))
            self._cache[key] = hit
        return hit

    def _cost(self, kind: str, control: FloatArray, duration_s: float) -> float:
        power_w, speed_mps = self._power_speed(control)
        if kind == "energy":
            return power_w * duration_s
        if kind == "distance":
            return speed_mps * duration_s
        return float(duration_s)

    def edge_cost(self, states: FloatArray, control: FloatArray, duration_s: float) -> float:
        """Primary cost of one edge (see the class docstring for units)."""
        return self._cost(self.name, control, duration_s)

    def tie_break_cost(self, states: FloatArray, control: FloatArray, duration_s: float) -> float:
        """Secondary cost ordering paths of equal primary cost (:attr:`tie_break`)."""
        return self._cost(self.tie_break, control, duration_s)

    def _costs(self, kind: str, controls: FloatArray, durations_s: FloatArray) -> FloatArray:
        T = np.asarray(durations_s, dtype=float).reshape(-1)
        if kind == "time":
            return T.copy()
        v, _, p = self.model.motion_and_power(controls)
        return (p if kind == "energy" else v) * T

    def edge_costs(
        self, edges: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> FloatArray:
        """Primary cost (b,) of the edges of one expansion; controls (b, 3), durations (b,)."""
        return self._costs(self.name, controls, durations_s)

    def tie_break_costs(
        self, edges: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> FloatArray:
        """Secondary cost (b,) of the edges of one expansion."""
        return self._costs(self.tie_break, controls, durations_s)

    def heuristics(self, states: FloatArray, goal: GoalRegion) -> FloatArray:
        """Heuristic (b,) of states (b, 3) (same values as :meth:`heuristic`, row by row)."""
        s = np.atleast_2d(np.asarray(states, dtype=float))
        return self._rate() * goal_distances_m(s, goal, self.model.position_dims)

    def goal_distance_scale(self, goal: GoalRegion, position_dims: tuple[int, ...]):
        """Planner hook: for ball goals the heuristic is the lower-bound rate times the goal
        distance ``max(|p - c| - radius, 0)`` the planner computes anyway; else ``None``."""
        ball = goal.box_tolerance is None and goal.radius is not None
        same = tuple(position_dims) == tuple(self.model.position_dims)
        return self._rate() if ball and same else None

    def compiled_costs_why(self, model) -> str:
        """Compiled-backend declaration (:mod:`~locopower.planning.core.kernel_spec`): every XRL
        edge cost depends on the control and duration only; '' unless the objective belongs
        to another model or a subclass overrides a cost."""
        from locopower.planning.core.kernel_spec import overridden

        over = overridden(self, _XrlObjective, ("edge_costs", "tie_break_costs", "heuristics"))
        if over:
            return f"{type(self).__name__} overrides {over}"
        if model is not self.model:
            return "the XRL objective belongs to another model"
        return ""

    def compiled_heuristic(self, goal: GoalRegion, position_dims: tuple[int, ...], ball: bool):
        """Compiled-backend declaration: the lower-bound rate times the goal-ball gap."""
        from locopower.planning.core.kernel_spec import CompiledHeuristic

        scale = self.goal_distance_scale(goal, position_dims) if ball else None
        if scale is None:
            return "the objective offers no goal-distance scale for this goal"
        return CompiledHeuristic("scaled-gap", (float(scale),))

    def heuristic(self, state: FloatArray, goal: GoalRegion) -> float:
        """Admissible cost to go from ``state`` (3,): goal distance [m] x a lower-bound rate."""
        return float(self.heuristics(np.asarray(state, dtype=float)[None, :], goal)[0])

    def _rate(self) -> float:  # primary cost per metre of straight-line distance, lower bound
        raise NotImplementedError

    def describe(self) -> str:
        return f"minimum {self.name}, ties broken by {self.tie_break}"


class XrlEnergyObjective(_XrlObjective):
    """Minimum energy ``sum (P_i + P_o) T`` [J]; heuristic ``d * e_min`` (admissible).

    Parameters
    ----------
    model
        The XRL system model (its power model and straight mode define the energy).
    tie_break
        Secondary cost, default ``"time"``.
    energy_per_metre_min_j
        Override of ``e_min`` [J/m]; by default :func:`min_energy_per_metre` of the model.
        A larger value can make the heuristic inadmissible.
    """

    name = "energy"

    def __init__(
        self,
        model: XrlSystemModel,
        tie_break: TieBreak = "time",
        energy_per_metre_min_j: float | None = None,
    ) -> None:
        super().__init__(model, tie_break)
        if energy_per_metre_min_j is None:
            self.minimum = min_energy_per_metre(model.robot)
            e = self.minimum.energy_per_metre_j
        else:
            self.minimum = None
            e = float(energy_per_metre_min_j)
        if not (e > 0 and math.isfinite(e)):
            raise ConfigError(
                f"minimum energy per metre {e!r} J/m must be > 0 for an energy heuristic; the "
                "power model predicts non-positive power somewhere in its range. Check the "
                "model file."
            )
        self.energy_per_metre_min_j = e

    def _rate(self) -> float:
        return self.energy_per_metre_min_j * (1.0 - _H_MARGIN)


class XrlDistanceObjective(_XrlObjective):
    """Minimum arc length ``sum v T`` [m]; heuristic: straight-line distance to the goal region.

    Distance is indifferent to speed, so the tie-break rule decides the gait: ``"time"`` (the
    default) picks the fastest of the shortest paths, ``"energy"`` the cheapest.
    """

    name = "distance"

    def __init__(self, model: XrlSystemModel, tie_break: TieBreak = "time") -> None:
        super().__init__(model, tie_break)

    def _rate(self) -> float:
        return 1.0 - _H_MARGIN


class XrlTimeObjective(_XrlObjective):
    """Minimum duration ``sum T`` [s]; heuristic ``d / v_max``; ties broken by energy.

    ``v_max`` is the top speed of the model's range, or, with ``limits``, an upper bound on the
    fastest gait the power limits allow anywhere in the control box
    (:func:`max_speed_under_limits`), which keeps the heuristic admissible but much tighter.
    """

    name = "time"

    def __init__(
        self,
        model: XrlSystemModel,
        tie_break: TieBreak = "energy",
        limits: PowerLimits | None = None,
    ) -> None:
        super().__init__(model, tie_break)
        if limits is None or limits.is_unlimited:
            self.max_speed_mps = float(model.robot.kinematics.speed_range_mps[1])
        else:
            self.max_speed_mps = max_speed_under_limits(model, limits)

    def _rate(self) -> float:
        return (1.0 - _H_MARGIN) / self.max_speed_mps


def max_speed_under_limits(model: XrlSystemModel, limits: PowerLimits, n_grid: int = 401) -> float:
    """Upper bound [m/s] on the speed of any gait in the control box that respects ``limits``.

    Dense evaluation over (frequency, turn gain) for both turn directions and straight motion;
    the bound is the speed one frequency grid step above the fastest allowed grid gait (power is
    linear in speed at a fixed radius, so the allowed speeds at each radius form an interval and
    the step covers the discretisation). Returns the range's top speed if nothing is excluded.
    """
    kin = model.robot.kinematics
    f = np.linspace(*kin.frequency_range_hz, n_grid)
    g = np.linspace(*kin.turn_gain_range, n_grid)
    F, G = np.meshgrid(f, g, indexing="ij")
    rows = [np.column_stack([f, np.zeros_like(f), np.zeros_like(f)])]
    for d in (1.0, -1.0):
        rows.append(np.column_stack([F.ravel(), G.ravel(), np.full(F.size, d)]))
    u = np.vstack(rows)
    ok = limits.allowed(model, u)
    if not ok.any():
        raise ConfigError(
            f"the power limits {limits.to_dict()} exclude every gait of the model; raise them."
        )
    i = int(np.searchsorted(f, u[ok, 0].max()))
    f_cap = f[min(i + 1, n_grid - 1)]
    return float(kin.speed_mps(f_cap))


def make_objective(
    cost: str,
    model: XrlSystemModel,
    tie_break: TieBreak | None = None,
    limits: PowerLimits | None = None,
) -> _XrlObjective:
    """The XRL objective named ``cost`` (energy, distance or time) with its default tie-break;
    ``limits`` tighten the time heuristic (see :class:`XrlTimeObjective`)."""
    if cost == "energy":
        return XrlEnergyObjective(model, tie_break or "time")
    if cost == "distance":
        return XrlDistanceObjective(model, tie_break or "time")
    if cost == "time":
        return XrlTimeObjective(model, tie_break or "energy", limits)
    raise ConfigError(f"cost={cost!r} is not a cost; use one of {', '.join(COST_NAMES)}.")
