"""Unicycle (differential-drive / skid-steer) kinematics with exact arc integration."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.interfaces import FloatArray


def wrap_angle(angle_rad: FloatArray | float) -> FloatArray:
    """Wrap angles [rad] to ``[-pi, pi)``."""
    return (np.asarray(angle_rad) + np.pi) % (2.0 * np.pi) - np.pi


def substep_count(path_length_m: float, check_spacing_m: float, min_substeps: int = 1) -> int:
    """Number of sub-steps ``k`` so that consecutive checked states are <= ``check_spacing_m``."""
    return max(min_substeps, math.ceil(path_length_m / check_spacing_m - 1e-12))


@dataclass(frozen=True)
class Unicycle:
    """State ``(x_m, y_m, yaw_rad)``; controls ``(speed_mps, yaw_rate_radps)``.

    Constant controls over an edge give a straight line or a circular arc, integrated exactly.
    The yaw of every returned state is wrapped to ``[-pi, pi)``.

    Parameters
    ----------
    check_spacing_m
        Maximum distance between consecutive states of an edge (validity is checked on each), so
        an obstacle thicker than about ``check_spacing_m - 2 * body radius`` cannot be tunnelled.
    """

    check_spacing_m: float = 0.05

    state_names: tuple[str, ...] = ("x_m", "y_m", "yaw_rad")
    control_names: tuple[str, ...] = ("speed_mps", "yaw_rate_radps")
    position_dims: tuple[int, ...] = (0, 1)
    angle_dims: tuple[int, ...] = (2,)

    def __post_init__(self) -> None:
        if not (self.check_spacing_m > 0 and math.isfinite(self.check_spacing_m)):
            raise ConfigError(
                f"check_spacing_m={self.check_spacing_m!r} must be a positive finite distance [m]."
            )

    def propagate_batch(
        self, state: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> FloatArray:
        """Edges ``(b, k+1, 3)`` for controls ``(b, 2)`` and durations ``(b,)`` [s]."""
        controls = np.asarray(controls, dtype=float)
        durations_s = np.asarray(durations_s, dtype=float)
        v = controls[:, 0]
        w = controls[:, 1]
        length = float(np.max(np.abs(v) * durations_s))
        k = substep_count(length, self.check_spacing_m)
        t = durations_s[:, None] * (np.arange(k + 1) / k)  # (b, k+1)
        yaw0 = float(state[2])
        dyaw = w[:, None] * t
        yaw = yaw0 + dyaw
        # Exact arc: dx = v t * sinc-like terms; small |w t| falls back to the straight line.
        small = np.abs(dyaw) < 1e-9
        safe = np.where(small, 1.0, dyaw)
        s0, c0 = math.sin(yaw0), math.cos(yaw0)
        sy, cy = np.sin(yaw), np.cos(yaw)
        vt = v[:, None] * t
        fx = np.where(small, c0, (sy - s0) / safe)
        fy = np.where(small, s0, (c0 - cy) / safe)
        out = np.empty((controls.shape[0], k + 1, 3))
        out[:, :, 0] = state[0] + vt * fx
        out[:, :, 1] = state[1] + vt * fy
        out[:, :, 2] = (yaw + np.pi) % (2.0 * np.pi) - np.pi
        return out

    def propagate(self, state: FloatArray, control: FloatArray, duration_s: float) -> FloatArray:
        """Edge ``(k+1, 3)`` from ``state`` (3,) under ``control`` (2,) for ``duration_s`` [s]."""
        return self.propagate_batch(
            np.asarray(state, dtype=float),
            np.asarray(control, dtype=float)[None, :],
            np.asarray([duration_s], dtype=float),
        )[0]

    def states_valid(self, states: FloatArray) -> np.ndarray:
        """Every state of a unicycle is valid (limits on speed are the sampler's business)."""
        return np.ones(np.asarray(states).shape[0], dtype=bool)

    def edge_lengths_m(
        self, edges: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> FloatArray:
        """Exact path length ``|v| * T`` [m] of each edge (``(b,)``); usable as a distance cost."""
        return np.abs(np.asarray(controls)[:, 0]) * np.asarray(durations_s)
