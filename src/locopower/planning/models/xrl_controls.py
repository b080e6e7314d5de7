"""The XRL planner's branch-out set: the control grid and its fixed-step / fixed-period sampler.

Controls ``(f_hz, turn_gain, turn_dir)`` of :mod:`locopower.planning.models.xrl` (whose
scenario reader builds them from a scenario's ``samples:`` section); the values must lie in the
robot's tested ranges unless extrapolation is asked for.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from locopower.errors import ConfigError, OutOfValidityRangeError
from locopower.planning.core.interfaces import FloatArray
from locopower.planning.core.samplers import ExplicitSampler
from locopower.xrl.model import XrlModel

__all__ = ["XrlControlSampler", "control_grid"]


class _XrlArcModel(Protocol):
    """What the sampler needs of :class:`~locopower.planning.models.xrl.XrlSystemModel`."""

    def check_controls(self, controls: ArrayLike) -> FloatArray: ...

    def speed_mps(self, controls: ArrayLike) -> NDArray[np.float64]: ...


#: Turn directions (as in :mod:`locopower.planning.models.xrl`).
_RIGHT, _STRAIGHT, _LEFT = -1, 0, 1


def _require_in(name: str, values: NDArray[np.float64], low: float, high: float) -> None:
    if np.any((values < low - 1e-12) | (values > high + 1e-12)):
        bad = values[(values < low - 1e-12) | (values > high + 1e-12)][0]
        raise OutOfValidityRangeError(
            f"{name}={bad:g} is outside the model's tested range [{low:g}, {high:g}]; choose "
            "values inside it or set extrapolate: true."
        )


def control_grid(
    robot: XrlModel,
    frequencies_hz: ArrayLike,
    turn_gains: ArrayLike,
    *,
    include_straight: bool = True,
    both_directions: bool = True,
    extrapolate: bool = False,
) -> FloatArray:
    """The XRL branch-out set: every frequency x every turn gain x each turn direction.

    Parameters
    ----------
    robot
        Model whose tested ranges the values must respect (unless ``extrapolate``).
    frequencies_hz
        Gait frequencies [Hz], shape (nf,).
    turn_gains
        Turn gains (dimensionless), shape (ng,).
    include_straight
        Add one straight control (``turn_dir = 0``, ``turn_gain = 0``) per frequency.
    both_directions
        Turn left and right (otherwise left only).

    Returns
    -------
    ndarray, shape (nf * (ng * ndir + straight), 3)
        Rows ``(f_hz, turn_gain, turn_dir)``.
    """
    f = np.unique(np.asarray(frequencies_hz, dtype=float).reshape(-1))
    g = np.unique(np.asarray(turn_gains, dtype=float).reshape(-1))
    if f.size == 0:
        raise ConfigError("control_grid needs at least one gait frequency.")
    if not extrapolate:
        _require_in("f_hz", f, *robot.kinematics.frequency_range_hz)
        _require_in("turn_gain", g, *robot.kinematics.turn_gain_range)
    dirs = (_LEFT, _RIGHT) if both_directions else (_LEFT,)
    rows = []
    for fi in f:
        if include_straight:
            rows.append((fi, 0.0, _STRAIGHT))
        for gi in g:
            for d in dirs:
                rows.append((fi, gi, d))
    if not rows:
        raise ConfigError("control_grid produced no controls; give turn gains or straight.")
    return np.asarray(rows, dtype=float)


class XrlControlSampler(ExplicitSampler):
    """A fixed branch-out set with one duration per control (``ControlSampler`` protocol).

    Build it with :meth:`fixed_step` (every edge has the same length, so slow, economical gaits
    leave their grid cell exactly like fast ones) or :meth:`fixed_period` (one sampling period
    ``T`` for all controls, as in classic SBMPO). An
    :class:`~locopower.planning.core.samplers.ExplicitSampler`, so the planner trusts its shapes.

    Parameters
    ----------
    controls
        Controls (b, 3) ``(f_hz, turn_gain, turn_dir)``.
    durations_s
        Duration of each control's edge (b,) [s].
    """

    def __init__(self, controls: ArrayLike, durations_s: ArrayLike) -> None:
        u = np.atleast_2d(np.asarray(controls, dtype=float))
        if u.size == 0 or u.shape[0] == 0:
            raise ConfigError(
                "the XRL control set is empty (power limits or settings excluded every control); "
                "raise the power limits or add slower gaits."
            )
        if u.shape[1] != 3:
            raise ConfigError(f"XRL controls must have shape (b, 3); got {u.shape}.")
        super().__init__(u, np.asarray(durations_s, dtype=float).reshape(-1))

    @classmethod
    def fixed_step(
        cls, model: _XrlArcModel, controls: ArrayLike, step_length_m: float
    ) -> XrlControlSampler:
        """Every edge travels ``step_length_m`` [m] of arc: ``T_j = L / v_j``."""
        if not (step_length_m > 0 and math.isfinite(step_length_m)):
            raise ConfigError(f"step_length_m={step_length_m!r} must be a finite number > 0 m.")
        u = model.check_controls(controls)
        return cls(u, step_length_m / model.speed_mps(u))

    @classmethod
    def fixed_period(
        cls, model: _XrlArcModel, controls: ArrayLike, duration_s: float
    ) -> XrlControlSampler:
        """Every edge lasts ``duration_s`` [s] (slow gaits then make shorter edges)."""
        if not (duration_s > 0 and math.isfinite(duration_s)):
            raise ConfigError(f"duration_s={duration_s!r} must be a finite number > 0 s.")
        u = model.check_controls(controls)
        return cls(u, np.full(u.shape[0], float(duration_s)))
