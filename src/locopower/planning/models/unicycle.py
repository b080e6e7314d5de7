"""Unicycle (differential-drive / skid-steer) kinematics with exact arc integration."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import FloatArray, SystemModelBase
from locopower.planning.core.memo import memo_per_arrays
from locopower.planning.models.registry import MIN_CHECK_SPACING_M, RobotSpec, register


def wrap_angle(angle_rad: FloatArray | float) -> FloatArray:
    """Wrap angles [rad] to ``[-pi, pi)``."""
    return (np.asarray(angle_rad) + np.pi) % (2.0 * np.pi) - np.pi


def substep_count(path_length_m: float, check_spacing_m: float, min_substeps: int = 1) -> int:
    """Number of sub-steps ``k`` so that consecutive checked states are <= ``check_spacing_m``."""
    return max(min_substeps, math.ceil(path_length_m / check_spacing_m - 1e-12))


def speed_reach_m(
    owner, speed0: float, controls: FloatArray, durations_s: FloatArray, accel_col: int = 0
) -> float:
    """``max_j (|speed0| + |a_j| T_j) T_j`` bounded by ``(|speed0| + max|a| max T) max T`` [m].

    The largest distance a body starting at speed ``speed0`` [m/s] can travel under any of the
    accelerations ``controls[:, accel_col]`` during its duration; ``max|a|`` and ``max T`` are
    cached on ``owner`` per (controls, durations) array pair.
    """

    def extremes() -> tuple[float, float]:
        a = float(np.max(np.abs(np.asarray(controls, dtype=float)[:, accel_col])))
        return a, float(np.max(np.asarray(durations_s, dtype=float)))

    a, t = memo_per_arrays(owner, "_reach_cache", controls, durations_s, extremes,
                           extra=(accel_col,))  # fmt: skip
    return (abs(speed0) + a * t) * t


#: Body-frame offsets by value (:meth:`Unicycle._body_frame_uncached`).
_BODY_BY_VALUE: dict[tuple, tuple] = {}


@dataclass(frozen=True)
class Unicycle(SystemModelBase):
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

    @property
    def node_spacing_m(self) -> float:
        """The most travel [m] between consecutive checked states of an edge
        (``check_spacing_m``)."""
        return float(self.check_spacing_m)

    def body_frame_offsets(self, controls: FloatArray, durations_s: FloatArray):
        """Every edge's nodes relative to its start, in the body frame (what the compiled
        backend rotates and translates; the same arrays :meth:`propagate_batch` uses).

        Returns ``(offsets (b (k+1), 3), shape (b, k+1, 3), dyaw_min, dyaw_max, reach_m)``:
        ``(dx, dy, dyaw)`` [m, m, rad] per node, the extreme heading changes [rad] and the
        longest arc [m]. Cached per pair of arrays.
        """
        return self._body_frame(controls, durations_s)

    def _body_frame(self, controls: FloatArray, durations_s: FloatArray):
        """Body-frame offsets ``(dx, dy, dyaw)``: ``(flat (b(k+1), 3), shape, dyaw min, max)``."""
        return memo_per_arrays(
            self, "_cache", controls, durations_s,
            self._body_frame_uncached, controls, durations_s,
        )  # fmt: skip

    def _body_frame_uncached(self, controls: FloatArray, durations_s: FloatArray):
        u = np.asarray(controls, dtype=float)
        dur = np.asarray(durations_s, dtype=float)
        # Shared by equal models and control values (a problem built afresh reuses them).
        key = (type(self), self, u.shape, u.tobytes(), dur.shape, dur.tobytes())
        hit = _BODY_BY_VALUE.get(key)
        if hit is None:
            hit = self._body_frame_computed(u, dur)
            if len(_BODY_BY_VALUE) >= 64:
                _BODY_BY_VALUE.clear()
            _BODY_BY_VALUE[key] = hit
        return hit

    def _body_frame_computed(self, u: np.ndarray, dur: np.ndarray):
        v = u[:, 0:1]
        w = u[:, 1:2]
        k = substep_count(float(np.max(np.abs(v[:, 0]) * dur)), self.check_spacing_m)
        t = dur[:, None] * (np.arange(k + 1) / k)
        dyaw = w * t
        small = np.abs(dyaw) < 1e-9
        safe = np.where(small, 1.0, dyaw)
        vt = v * t
        dx = np.where(small, vt, vt * np.sin(dyaw) / safe)
        dy = np.where(small, 0.5 * vt * dyaw, vt * (1.0 - np.cos(dyaw)) / safe)
        body = np.stack([dx, dy, dyaw], axis=-1)
        reach = float(np.max(np.abs(v[:, 0]) * dur))  # arc length bounds the displacement
        flat = body.reshape(-1, 3)
        flat.setflags(write=False)
        return (flat, body.shape, float(dyaw.min()), float(dyaw.max()), reach)

    def propagate_batch(
        self, state: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> FloatArray:
        """Edges ``(b, k+1, 3)`` for controls ``(b, 2)`` and durations ``(b,)`` [s].

        The arc offsets in the body frame depend only on the controls and durations; they are
        cached per (controls, durations) array pair and rotated into the world frame.
        """
        flat, shape, dmin, dmax, _ = self._body_frame(controls, durations_s)
        yaw0 = float(state[2])
        c0, s0 = math.cos(yaw0), math.sin(yaw0)
        # Rotate (dx, dy) by yaw0 and shift; dyaw passes through: one matmul for all rows.
        rot = np.array([[c0, s0, 0.0], [-s0, c0, 0.0], [0.0, 0.0, 1.0]])
        out = flat @ rot
        out += state
        if not (-math.pi <= yaw0 + dmin and yaw0 + dmax < math.pi):  # wrap only when needed
            yaw = out[:, 2]
            yaw += math.pi
            np.remainder(yaw, 2.0 * math.pi, out=yaw)
            yaw -= math.pi
        return out.reshape(shape)

    def path_edges(
        self, states: FloatArray, controls: FloatArray, durations_s: FloatArray, which
    ) -> tuple[FloatArray, ...]:
        """Edge ``e`` is ``propagate_batch(states[e], controls, durations_s)[which[e]]``, bit
        for bit (the chosen control's cached arc of each state, rotated by one stacked matrix
        product and wrapped where that batch would be): a result's dense path, ``E`` arrays
        ``(k+1, 3)``."""
        flat, shape, dmin, dmax, _ = self._body_frame(controls, durations_s)
        states = np.asarray(states, dtype=float).reshape(-1, 3)
        body = flat.reshape(shape)[np.asarray(which, dtype=np.int64).reshape(-1)]
        yaw0 = states[:, 2].tolist()
        cs = [(math.cos(y), math.sin(y)) for y in yaw0]
        rot = np.array([[[c0, s0, 0.0], [-s0, c0, 0.0], [0.0, 0.0, 1.0]] for c0, s0 in cs])
        out = np.matmul(body, rot.reshape(-1, 3, 3))
        out += states[:, None, :]
        wrap = [not (-math.pi <= y + dmin and y + dmax < math.pi) for y in yaw0]
        if any(wrap):
            yaw = out[wrap, :, 2]
            yaw += math.pi
            np.remainder(yaw, 2.0 * math.pi, out=yaw)
            yaw -= math.pi
            out[wrap, :, 2] = yaw
        return tuple(out)

    def reach_m(self, state: FloatArray, controls: FloatArray, durations_s: FloatArray) -> float:
        """Upper bound [m] on the distance from ``state``'s position to any state of the edges
        of ``propagate_batch(state, controls, durations_s)``: ``max |v| T`` (cached)."""
        return self._body_frame(controls, durations_s)[4]

    def propagate(self, state: FloatArray, control: FloatArray, duration_s: float) -> FloatArray:
        """Edge ``(k+1, 3)`` from ``state`` (3,) under ``control`` (2,) for ``duration_s`` [s]."""
        return self.propagate_batch(
            np.asarray(state, dtype=float),
            np.asarray(control, dtype=float)[None, :],
            np.asarray([duration_s], dtype=float),
        )[0]

    @property
    def always_valid(self) -> bool:
        """``states_valid`` is identically true (lets the planner skip the call)."""
        return True

    def states_valid(self, states: FloatArray) -> np.ndarray:
        """Every state of a unicycle is valid (limits on speed are the sampler's business)."""
        return np.ones(np.asarray(states).shape[0], dtype=bool)

    def edge_lengths_m(
        self, edges: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> FloatArray:
        """Exact path length ``|v| * T`` [m] of each edge (``(b,)``); usable as a distance cost.

        Cached per (controls, durations) array pair, like the arc offsets.
        """

        def lengths() -> FloatArray:
            out = np.abs(np.asarray(controls)[:, 0]) * np.asarray(durations_s)
            out.setflags(write=False)
            return out

        return memo_per_arrays(self, "_length_cache", controls, durations_s, lengths)


# --- registration ------------------------------------------------------------------------------
def _from_scenario(rnode, base_dir, robot_override):
    spacing = rnode.number("check_spacing_m", 0.05, low=MIN_CHECK_SPACING_M, unit="m")
    return Unicycle(check_spacing_m=spacing), None


def planar_objective(model, cost: str, tie_break: str | None, controls):
    """Distance (the model's exact edge lengths where it has them) or time at the fastest
    sampled speed ``|controls[:, 0]|`` (tie-breaks: time, distance by default)."""
    from locopower.planning.core.objectives import DistanceObjective, TimeObjective

    if cost == "distance":
        return DistanceObjective(
            model.position_dims, length_fn=model.edge_lengths_m, tie_break=tie_break or "time"
        )
    vmax = float(np.max(np.abs(controls[:, 0])))
    return TimeObjective(vmax, model.position_dims, tie_break=tie_break or "distance")


register(
    RobotSpec(
        name="unicycle",
        kernel="body-frame",
        model_class=Unicycle,
        n_states=3,
        n_controls=2,
        description="differential drive / skid steer: (x, y, yaw), controls (speed, yaw rate)",
        from_scenario=_from_scenario,
        objective=planar_objective,
        step_length_samples=True,
    )
)
