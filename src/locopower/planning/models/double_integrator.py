"""One-dimensional double integrator ``x'' = a``, integrated exactly."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import FloatArray, SystemModelBase
from locopower.planning.core.memo import memo_per_arrays
from locopower.planning.models.registry import MIN_CHECK_SPACING_M, RobotSpec, register
from locopower.planning.models.unicycle import speed_reach_m, substep_count


@dataclass(frozen=True)
class DoubleIntegrator(SystemModelBase):
    """State ``(x_m, v_mps)``; control ``(accel_mps2,)``; exact constant-acceleration edges.

    Parameters
    ----------
    check_spacing_m
        Maximum distance travelled between consecutive states of an edge.
    speed_limit_mps
        States with ``|v| > speed_limit_mps`` are invalid (``inf``: no limit).
    """

    check_spacing_m: float = 0.05
    speed_limit_mps: float = math.inf

    state_names: tuple[str, ...] = ("x_m", "v_mps")
    control_names: tuple[str, ...] = ("accel_mps2",)
    position_dims: tuple[int, ...] = (0,)
    angle_dims: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if not (self.check_spacing_m > 0 and math.isfinite(self.check_spacing_m)):
            raise ConfigError(
                f"check_spacing_m={self.check_spacing_m!r} must be a positive finite distance [m]."
            )
        if not self.speed_limit_mps > 0:
            raise ConfigError(f"speed_limit_mps={self.speed_limit_mps!r} must be > 0 (or inf).")

    @property
    def node_spacing_m(self) -> float:
        """The most travel [m] between consecutive checked states of an edge
        (``check_spacing_m``)."""
        return float(self.check_spacing_m)

    def propagate_batch(
        self, state: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> FloatArray:
        """Edges ``(b, k+1, 2)`` for accelerations ``(b, 1)`` and durations ``(b,)`` [s]."""
        x0, v0 = np.asarray(state, dtype=float)[:2].tolist()
        base = self._base(controls, durations_s)
        abs_a_t, dur, a_max, t_common = base[:4]
        if t_common is None:
            reach = float(np.max((abs(v0) + abs_a_t) * dur))
        else:  # equal durations: the maximum is at the largest |a| (rounding is monotone)
            reach = (abs(v0) + a_max * t_common) * t_common
        k = substep_count(reach, self.check_spacing_m)
        t, half_a_t2, a_t = self._grid(base, k)
        out = np.empty((dur.shape[0], k + 1, 2))
        out[:, :, 0] = x0 + v0 * t + half_a_t2
        out[:, :, 1] = v0 + a_t
        return out

    def _base(self, controls: FloatArray, durations_s: FloatArray):
        """Per (controls, durations) pair (cached for read-only arrays): ``|a| T``, ``T``,
        ``max |a| T`` (``|a| T`` of the largest ``|a|``), the common duration or ``None``."""
        return memo_per_arrays(
            self, "_base_cache", controls, durations_s,
            self._base_uncached, controls, durations_s, read_only=True,
        )  # fmt: skip

    def _base_uncached(self, controls: FloatArray, durations_s: FloatArray):
        a = np.asarray(controls, dtype=float)[:, 0]
        dur = np.asarray(durations_s, dtype=float)
        common = float(dur[0]) if dur.size and (dur == dur[0]).all() else None
        return (np.abs(a) * dur, dur, float(np.abs(a).max()) if a.size else 0.0, common, a, {})

    @staticmethod
    def _grid(base, k: int):
        """Node times ``t (b, k+1)``, ``0.5 a t^2`` and ``a t`` for ``k`` sub-steps (cached)."""
        grids = base[5]
        hit = grids.get(k)
        if hit is None:
            dur, a = base[1], base[4]
            t = dur[:, None] * (np.arange(k + 1) / k)
            hit = grids[k] = (t, 0.5 * a[:, None] * t * t, a[:, None] * t)
        return hit

    def reach_m(self, state: FloatArray, controls: FloatArray, durations_s: FloatArray) -> float:
        """Upper bound [m] on ``|x - x0|`` over the edges of :meth:`propagate_batch`:
        ``(|v0| + max|a| T) T``."""
        return speed_reach_m(self, float(state[1]), controls, durations_s, 0)

    def propagate(self, state: FloatArray, control: FloatArray, duration_s: float) -> FloatArray:
        """Edge ``(k+1, 2)`` from ``state`` (2,) under ``control`` (1,) for ``duration_s`` [s]."""
        return self.propagate_batch(
            np.asarray(state, dtype=float),
            np.asarray(control, dtype=float).reshape(1, 1),
            np.asarray([duration_s], dtype=float),
        )[0]

    def states_valid(self, states: FloatArray) -> np.ndarray:
        """``|v| <= speed_limit_mps`` for each row of ``states`` (k, 2)."""
        return np.abs(np.asarray(states)[:, 1]) <= self.speed_limit_mps


# --- registration ------------------------------------------------------------------------------
def _from_scenario(rnode, base_dir, robot_override):
    spacing = rnode.number("check_spacing_m", 0.05, low=MIN_CHECK_SPACING_M, unit="m")
    return DoubleIntegrator(check_spacing_m=spacing), None


def _objective(model, cost: str, tie_break: str | None, controls):
    """Distance along x, or time with the bang-bang bound at the largest sampled ``|a|``."""
    from locopower.planning.core.double_integrator_time import DoubleIntegratorTimeObjective
    from locopower.planning.core.objectives import DistanceObjective

    if cost != "time":
        return DistanceObjective((0,), tie_break=tie_break or "time")
    return DoubleIntegratorTimeObjective(
        float(np.max(np.abs(controls[:, 0]))), tie_break=tie_break or "none"
    )


register(
    RobotSpec(
        name="double-integrator",
        kernel="double-integrator",
        model_class=DoubleIntegrator,
        n_states=2,
        n_controls=1,
        description="1-D double integrator x'' = a: (x, v), control a",
        from_scenario=_from_scenario,
        objective=_objective,
        planar=False,
    )
)
