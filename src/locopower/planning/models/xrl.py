"""The XRL hexapod as an SBMPO system model: skid-steered arcs at constant gait.

State ``(x_m, y_m, yaw_rad)``; control ``(f_hz, turn_gain, turn_dir)`` with ``turn_dir`` in
``{-1 (right), 0 (straight), +1 (left)}``. Per edge the gait is constant: forward speed
``v = k_v f`` and turn radius ``rho(t_g)`` from the XRL kinematic model
(:class:`locopower.xrl.kinematics.KinematicModel`), yaw rate ``turn_dir * v / rho``. A straight
control (``turn_dir = 0``) ignores ``turn_gain`` and drives ``rho = inf``. Arcs are integrated in
closed form, so every state the planner returns lies exactly on the model's trajectory.

Side mapping (xrl-hexapod.md section 1): in a left turn the left legs (1-3) are the *inner* side,
in a right turn the right legs (4-6) are. Straight motion has no inner side: both sides are
reported at ``max(P_i, P_o)`` for per-side limits (conservative), while the total stays
``P_i + P_o``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import FloatArray, SystemModelBase
from locopower.planning.core.memo import memo_per_arrays
from locopower.planning.models.registry import MIN_CHECK_SPACING_M, RobotSpec, register
from locopower.planning.models.xrl_controls import XrlControlSampler, control_grid
from locopower.xrl.model import XrlModel, published_model

#: Turn directions: right (clockwise, yaw decreasing), straight, left (counter-clockwise).
RIGHT, STRAIGHT, LEFT = -1, 0, 1

#: Yaw rates below this [rad/s] drive the straight-line limit of the arc formulae.
STRAIGHT_YAW_RATE_RPS = 1e-12


def arc_states(
    state: ArrayLike, speed_mps: float, yaw_rate_rps: float, times_s: ArrayLike
) -> FloatArray:
    """Closed-form states of a planar body at constant speed and yaw rate.

    Parameters
    ----------
    state
        Initial ``(x_m, y_m, yaw_rad)``, shape (3,).
    speed_mps
        Forward speed ``v`` [m/s].
    yaw_rate_rps
        Yaw rate ``omega`` [rad/s]; 0 drives straight.
    times_s
        Times since the initial state [s], shape (k,).

    Returns
    -------
    ndarray, shape (k, 3)
        ``x = x0 + v/omega (sin(yaw0 + omega t) - sin yaw0)``,
        ``y = y0 - v/omega (cos(yaw0 + omega t) - cos yaw0)``, ``yaw = yaw0 + omega t``
        (the straight-line limit when ``|omega| < 1e-12``). Yaw is not wrapped.
    """
    x0, y0, th0 = (float(s) for s in np.asarray(state, dtype=float)[:3])
    t = np.asarray(times_s, dtype=float)
    out = np.empty((t.size, 3))
    if abs(yaw_rate_rps) < STRAIGHT_YAW_RATE_RPS:
        out[:, 0] = x0 + speed_mps * t * math.cos(th0)
        out[:, 1] = y0 + speed_mps * t * math.sin(th0)
        out[:, 2] = th0
        return out
    th = th0 + yaw_rate_rps * t
    r = speed_mps / yaw_rate_rps
    out[:, 0] = x0 + r * (np.sin(th) - math.sin(th0))
    out[:, 1] = y0 - r * (np.cos(th) - math.cos(th0))
    out[:, 2] = th
    return out


@dataclass(frozen=True)
class XrlSystemModel(SystemModelBase):
    """SBMPO system model of the XRL hexapod (see the module docstring).

    Parameters
    ----------
    robot
        Kinematic and power model; default the published XRL model with straight motion
        modelled as the ``rho -> inf`` limit.
    sample_spacing_m
        Largest distance [m] between consecutive states returned by :meth:`propagate`; keep it
        below the thinnest obstacle (and below the body radius) so validity checks cannot tunnel.
    extrapolate
        Allow gaits outside the model's tested ranges (otherwise they raise
        :class:`~locopower.errors.OutOfValidityRangeError`).
    """

    robot: XrlModel = field(default_factory=published_model)
    sample_spacing_m: float = 0.1
    extrapolate: bool = False

    state_names: tuple[str, ...] = ("x_m", "y_m", "yaw_rad")
    control_names: tuple[str, ...] = ("f_hz", "turn_gain", "turn_dir")
    position_dims: tuple[int, ...] = (0, 1)
    angle_dims: tuple[int, ...] = (2,)
    _memo: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not (self.sample_spacing_m > 0 and math.isfinite(self.sample_spacing_m)):
            raise ConfigError(
                f"sample_spacing_m={self.sample_spacing_m!r} must be a finite number > 0 m; "
                "use e.g. half the robot's body radius."
            )

    @property
    def node_spacing_m(self) -> float:
        """The most travel [m] between consecutive checked states of an edge
        (``sample_spacing_m``)."""
        return float(self.sample_spacing_m)

    def control_limits(self) -> tuple[FloatArray, FloatArray]:
        """``(low, high)`` (3,): the tested gait frequency [Hz] and turn gain ranges, and the
        turn direction's -1..+1 (a declared capability, see ``SystemModelBase``)."""
        kin = self.robot.kinematics
        low = np.array([kin.frequency_range_hz[0], kin.turn_gain_range[0], -1.0])
        high = np.array([kin.frequency_range_hz[1], kin.turn_gain_range[1], 1.0])
        return low, high

    # --- gait -> motion ----------------------------------------------------------------------
    def check_controls(self, controls: ArrayLike) -> FloatArray:
        """Validate controls (b, 3) or (3,); return them as a float array of shape (b, 3).

        Raises
        ------
        ConfigError
            When ``turn_dir`` is not one of -1, 0, +1.
        OutOfValidityRangeError
            When ``f_hz`` or (for turns) ``turn_gain`` leaves the tested range and
            ``extrapolate`` is false.
        """
        u = np.atleast_2d(np.asarray(controls, dtype=float))
        if u.ndim != 2 or u.shape[1] != 3:
            raise ConfigError(
                f"XRL controls must have shape (b, 3) = (f_hz, turn_gain, turn_dir); got {u.shape}."
            )
        bad = ~np.isin(u[:, 2], (-1.0, 0.0, 1.0))
        if bad.any():
            raise ConfigError(
                f"turn_dir={u[bad, 2][0]:g} is not a turn direction; use -1 (right), 0 "
                "(straight) or +1 (left)."
            )
        kin = self.robot.kinematics
        kin.speed_mps(u[:, 0], extrapolate=self.extrapolate)
        turning = u[:, 2] != 0
        kin.turn_radius_m(u[turning, 1], extrapolate=self.extrapolate)
        return u

    def speed_mps(self, controls: ArrayLike) -> NDArray[np.float64]:
        """Forward speed [m/s] of each control, shape (b,) (or a scalar array for one control)."""
        u = np.asarray(controls, dtype=float)
        return self.robot.kinematics.speed_mps(u[..., 0], extrapolate=self.extrapolate)

    def turn_radius_m(self, controls: ArrayLike) -> NDArray[np.float64]:
        """Turn radius [m] of each control; ``inf`` for straight controls."""
        u = np.asarray(controls, dtype=float)
        g = np.where(u[..., 2] == 0, self.robot.kinematics.turn_gain_range[0], u[..., 1])
        rho = self.robot.kinematics.turn_radius_m(g, extrapolate=self.extrapolate)
        return np.where(u[..., 2] == 0, np.inf, rho)

    def yaw_rate_rps(self, controls: ArrayLike) -> NDArray[np.float64]:
        """Signed yaw rate ``turn_dir * v / rho`` [rad/s] (positive = left, counter-clockwise)."""
        u = np.asarray(controls, dtype=float)
        return u[..., 2] * self.speed_mps(u) / self.turn_radius_m(u)

    def inner_outer_power_w(
        self, controls: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Inner- and outer-side power [W] of each control (model's raw sides)."""
        u = np.asarray(controls, dtype=float)
        return self.robot.power.side_powers_w(
            self.speed_mps(u), self.turn_radius_m(u), extrapolate=self.extrapolate
        )

    def side_powers_w(self, controls: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Left-side (legs 1-3) and right-side (legs 4-6) power [W] of each control.

        Left turn: left = inner, right = outer; right turn: mirrored; straight: both sides at
        ``max(P_i, P_o)`` (the model has no inner side when straight).
        """
        u = np.asarray(controls, dtype=float)
        p_i, p_o = self.inner_outer_power_w(u)
        d = u[..., 2]
        hi = np.maximum(p_i, p_o)
        left = np.where(d > 0, p_i, np.where(d < 0, p_o, hi))
        right = np.where(d > 0, p_o, np.where(d < 0, p_i, hi))
        return left, right

    def total_power_w(self, controls: ArrayLike) -> NDArray[np.float64]:
        """Total power ``P_i + P_o`` [W] of each control."""
        p_i, p_o = self.inner_outer_power_w(controls)
        return p_i + p_o

    def motion_and_power(
        self, controls: FloatArray
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Speed [m/s], yaw rate [rad/s] and total power [W] of controls (b, 3), each (b,).

        Validated and memoised per distinct control array (the planner asks for the same
        branch-out set at every expansion).
        """
        u = np.ascontiguousarray(controls, dtype=float)
        key = (u.shape, u.tobytes())
        hit = self._memo.get(key)
        if hit is None:
            u = self.check_controls(u)
            hit = (self.speed_mps(u), self.yaw_rate_rps(u), self.total_power_w(u))
            for a in hit:
                a.setflags(write=False)
            if len(self._memo) > 4096:
                self._memo.clear()
            self._memo[key] = hit
        return hit

    # --- SystemModel protocol ----------------------------------------------------------------
    def n_substeps(self, speed_mps: float, duration_s: float) -> int:
        """Intervals needed so consecutive samples are at most ``sample_spacing_m`` apart."""
        return max(1, math.ceil(speed_mps * duration_s / self.sample_spacing_m - 1e-9))

    def propagate(self, state: FloatArray, control: FloatArray, duration_s: float) -> FloatArray:
        """Exact arc from ``state`` (3,) under ``control`` (3,) for ``duration_s`` [s].

        Returns
        -------
        ndarray, shape (k + 1, 3)
            Row 0 is ``state`` (yaw wrapped); rows are evenly spaced in time, at most
            ``sample_spacing_m`` apart along the arc. Yaw is wrapped to ``[-pi, pi)``.
        """
        u = self.check_controls(control)[0]
        if not (duration_s > 0):
            raise ConfigError(f"duration_s={duration_s!r} must be > 0 s.")
        v = float(self.speed_mps(u))
        omega = float(self.yaw_rate_rps(u))
        k = self.n_substeps(v, duration_s)
        out = arc_states(state, v, omega, np.linspace(0.0, duration_s, k + 1))
        out[:, 2] = wrap_angle(out[:, 2])
        return out

    def propagate_batch(
        self, state: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> FloatArray:
        """Propagate many controls from one state at once.

        Parameters
        ----------
        state
            Parent state (3,).
        controls
            Controls (b, 3).
        durations_s
            Per-control durations (b,) [s].

        Returns
        -------
        ndarray, shape (b, k + 1, 3)
            One common ``k`` (the largest any control needs), so every edge is sampled at least
            as finely as :meth:`propagate` would. Yaw is wrapped to ``[-pi, pi)``.
        """
        x0, y0, th0 = np.asarray(state, dtype=float)[:3].tolist()
        wt, straight, r, neg_r, dist, shape = self._batch_pieces(controls, durations_s)
        th = th0 + wt
        dx_arc = r * (np.sin(th) - math.sin(th0))
        dy_arc = neg_r * (np.cos(th) - math.cos(th0))
        out = np.empty(shape)
        if straight is None:  # no straight control: np.where would pick the arcs everywhere
            out[..., 0] = x0 + dx_arc
            out[..., 1] = y0 + dy_arc
        else:
            out[..., 0] = x0 + np.where(straight, dist * math.cos(th0), dx_arc)
            out[..., 1] = y0 + np.where(straight, dist * math.sin(th0), dy_arc)
        out[..., 2] = wrap_angle(th)
        return out

    def arc_terms(self, controls: FloatArray, durations_s: FloatArray):
        """The state-independent terms of every edge's closed-form arc (what the compiled
        backend evaluates; the same arrays :meth:`propagate_batch` uses).

        Returns ``(omega t (b, k+1) [rad], straight (b, 1) bool or None, r (b, 1) [m], -r,
        v t (b, k+1) [m], shape (b, k+1, 3))`` with ``r = v / omega``. Cached per pair of
        read-only arrays; raises :class:`~locopower.errors.ConfigError` for bad durations.
        """
        return self._batch_pieces(controls, durations_s)

    def rollout_positions_batch(
        self, start: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """Positions of many whole plans from one start at once (closed-form arcs).

        Parameters
        ----------
        start
            Start state ``(x_m, y_m, yaw_rad)``, shape (3,).
        controls
            ``B`` plans of ``n`` controls each, shape (B, n, 3) (validated).
        durations_s
            Their durations [s], shape (B, n).

        Returns
        -------
        x, y : ndarray, shape (B, n, K)
            Node positions [m] of every segment, ``K`` equally spaced in time per segment (its
            start included, its end the next segment's start), at most ``sample_spacing_m``
            apart on the batch's longest arc. The same arcs as :meth:`propagate`.
        """
        U = np.asarray(controls, dtype=float)
        D = np.asarray(durations_s, dtype=float)
        B, n, _ = U.shape
        flat = self.check_controls(U.reshape(-1, 3))
        v = self.speed_mps(flat).reshape(B, n)
        om = self.yaw_rate_rps(flat).reshape(B, n)
        nodes = max(2, math.ceil(float(np.max(v * D)) / self.sample_spacing_m - 1e-9) + 1)
        dth = om * D
        x0, y0, th0 = (float(c) for c in np.asarray(start, dtype=float)[:3])
        th_s = th0 + np.concatenate([np.zeros((B, 1)), np.cumsum(dth, axis=1)[:, :-1]], axis=1)
        frac = np.linspace(0.0, 1.0, nodes)
        th_n = th_s[..., None] + dth[..., None] * frac
        straight = np.abs(om) < STRAIGHT_YAW_RATE_RPS
        r = (v / np.where(straight, 1.0, om))[..., None]
        run = (v * D)[..., None] * frac
        s_s, c_s = np.sin(th_s)[..., None], np.cos(th_s)[..., None]
        dx = np.where(straight[..., None], run * c_s, r * (np.sin(th_n) - s_s))
        dy = np.where(straight[..., None], run * s_s, -r * (np.cos(th_n) - c_s))
        zero = np.zeros((B, 1))
        xs = x0 + np.concatenate([zero, np.cumsum(dx[..., -1], axis=1)[:, :-1]], axis=1)
        ys = y0 + np.concatenate([zero, np.cumsum(dy[..., -1], axis=1)[:, :-1]], axis=1)
        return xs[..., None] + dx, ys[..., None] + dy

    def _batch_pieces(self, controls: FloatArray, durations_s: FloatArray):
        """State-independent parts of :meth:`propagate_batch` (validated; cached per pair of
        read-only arrays, as the planner's samplers hand out)."""
        return memo_per_arrays(
            self, "_batch_cache", controls, durations_s,
            self._batch_pieces_uncached, controls, durations_s, read_only=True,
        )  # fmt: skip

    def _batch_pieces_uncached(self, controls: FloatArray, durations_s: FloatArray):
        u = np.asarray(controls, dtype=float)
        T = np.asarray(durations_s, dtype=float).reshape(-1)
        v, omega, _ = self.motion_and_power(u)
        if T.shape[0] != u.shape[0] or not np.all(T > 0):
            raise ConfigError(
                f"durations_s must be {u.shape[0]} values > 0 s, one per control; got {T}."
            )
        k = max(1, math.ceil(float(np.max(v * T)) / self.sample_spacing_m - 1e-9))
        t = T[:, None] * np.linspace(0.0, 1.0, k + 1)[None, :]  # (b, k+1)
        straight = np.abs(omega) < STRAIGHT_YAW_RATE_RPS
        safe = np.where(straight, 1.0, omega)
        r = (v / safe)[:, None]
        return (
            omega[:, None] * t,
            straight[:, None] if straight.any() else None,
            r,
            -r,
            v[:, None] * t,
            (u.shape[0], k + 1, 3),
        )

    def reach_m(self, state: FloatArray, controls: FloatArray, durations_s: FloatArray) -> float:
        """Upper bound [m] on the distance from ``state``'s position to any state of the edges
        of :meth:`propagate_batch`: the longest arc ``max v T`` (cached per array pair)."""

        def longest_arc() -> float:
            v = self.motion_and_power(np.asarray(controls, dtype=float))[0]
            return float(np.max(np.abs(v) * np.asarray(durations_s, dtype=float).reshape(-1)))

        return memo_per_arrays(self, "_reach_cache", controls, durations_s, longest_arc)

    def states_valid(self, states: FloatArray) -> NDArray[np.bool_]:
        """Every finite state is valid for the XRL (no speed or steering states), shape (k,)."""
        s = np.atleast_2d(np.asarray(states, dtype=float))
        return np.all(np.isfinite(s), axis=1)


def wrap_angle(yaw_rad: ArrayLike) -> NDArray[np.float64]:
    """Wrap angles into ``[-pi, pi)``."""
    a = np.asarray(yaw_rad, dtype=float)
    return (a + np.pi) % (2 * np.pi) - np.pi


# --- registration ------------------------------------------------------------------------------
def _from_scenario(rnode, base_dir, robot_override):
    from pathlib import Path

    from locopower.xrl.power_model import STRAIGHT_MODES

    model_file = rnode.string("model_file", None)
    straight = rnode.string("straight", "limit", choices=STRAIGHT_MODES)
    extrapolate = rnode.boolean("extrapolate", False)
    spacing = rnode.number("check_spacing_m", 0.1, low=MIN_CHECK_SPACING_M, unit="m")
    if robot_override is not None:
        robot = robot_override
    elif model_file is not None:
        path = Path(model_file)
        robot = XrlModel.load(path if path.is_absolute() else base_dir / path)
    else:
        robot = published_model()
    robot = robot.with_straight(straight)
    return XrlSystemModel(robot, sample_spacing_m=spacing, extrapolate=extrapolate), robot


def _sampler(s, model, limits):
    """The ``samples:`` section of an XRL scenario: gait frequencies x turn gains (and straight,
    both directions), filtered by the power limits; fixed period or fixed step length."""
    kin = model.robot.kinematics
    f0, f1 = kin.frequency_range_hz
    g0, g1 = kin.turn_gain_range
    ext = model.extrapolate
    fr = s.numbers(
        "frequencies_hz", [f0, 0.5 * (f0 + f1), f1], low=-math.inf if ext else f0,
        high=math.inf if ext else f1, unit="Hz",
    )  # fmt: skip
    tg = s.numbers(
        "turn_gains", [g0, 0.04, 0.2, g1], min_length=0, low=-math.inf if ext else g0,
        high=math.inf if ext else g1,
    )  # fmt: skip
    straight = s.boolean("straight", True)
    both = s.boolean("both_directions", True)
    step = s.number("step_length_m", None, low=0, low_open=True, unit="m")
    dur = s.number("duration_s", None, low=0, low_open=True, unit="s")
    s.finish()
    if not fr or (not tg and not straight):
        raise s.error("'samples' gives no XRL controls", "add frequencies and turn gains")
    u = control_grid(
        model.robot, fr, tg, include_straight=straight, both_directions=both, extrapolate=ext
    )
    excluded = 0
    if limits is not None:
        kept = limits.filter(model, u)
        excluded = len(u) - len(kept)
        if len(kept) == 0:
            raise s.error(
                "'power_limits' exclude every sampled control",
                "raise the limits or add slower gaits / gentler turns",
            )
        u = kept
    if dur is not None:
        return XrlControlSampler.fixed_period(model, u, dur), excluded
    return XrlControlSampler.fixed_step(model, u, step or 1.0), excluded


register(
    RobotSpec(
        name="xrl",
        kernel="arcs",
        model_class=XrlSystemModel,
        n_states=3,
        n_controls=2,
        description="XRL hexapod (skid-steered arcs at constant gait) with its power model",
        from_scenario=_from_scenario,
        sampler=_sampler,
        power_model=True,
    )
)
