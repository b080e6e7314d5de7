"""Kinematic Ackermann (bicycle) car with rate-controlled speed and steering, RK4 sub-steps."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import FloatArray, SystemModelBase
from locopower.planning.core.memo import memo_per_arrays
from locopower.planning.models.registry import MIN_CHECK_SPACING_M, RobotSpec, register
from locopower.planning.models.unicycle import planar_objective, speed_reach_m, substep_count


def _given(value):
    return value


@dataclass(frozen=True)
class AckermannCar(SystemModelBase):
    """State ``(x_m, y_m, yaw_rad, v_mps, steer_rad)``; controls ``(accel_mps2, steer_rate_radps)``.

    ``x' = v cos(yaw)``, ``y' = v sin(yaw)``, ``yaw' = v tan(steer) / L``, ``v' = a``,
    ``steer' = steer_rate``, integrated with classical RK4 sub-steps. Because ``v`` and ``steer``
    are linear in time under constant controls, the RK4 stages of all sub-steps can be evaluated
    at once (vectorised over controls *and* sub-steps); the result is identical to stepping the
    five-state RK4 sub-step by sub-step.

    A state is valid (to a round-off tolerance of 1e-9) when
    ``speed_limits_mps[0] <= v <= speed_limits_mps[1]``, ``|steer| <= max_steer_rad`` and the
    lateral acceleration ``v^2 |tan(steer)| / L`` is at most ``max_lateral_accel_mps2``.
    Edges leaving these limits are invalid (never clipped).

    Parameters
    ----------
    wheelbase_m
        Axle distance ``L`` [m] (problem C: 1 m).
    check_spacing_m
        Maximum distance between consecutive checked states of an edge [m].
    max_substep_s
        Longest RK4 sub-step [s] (accuracy); the sub-step count is the larger of both demands
        (for the longest duration of a batch and the largest admissible speed).
    """

    wheelbase_m: float = 1.0
    speed_limits_mps: tuple[float, float] = (0.0, 5.0)
    max_steer_rad: float = math.pi / 6
    max_lateral_accel_mps2: float = 10.0
    check_spacing_m: float = 0.25
    max_substep_s: float = 0.1

    state_names: tuple[str, ...] = ("x_m", "y_m", "yaw_rad", "v_mps", "steer_rad")
    control_names: tuple[str, ...] = ("accel_mps2", "steer_rate_radps")
    position_dims: tuple[int, ...] = (0, 1)
    angle_dims: tuple[int, ...] = (2,)

    def __post_init__(self) -> None:
        for name in ("wheelbase_m", "check_spacing_m", "max_substep_s", "max_steer_rad"):
            val = getattr(self, name)
            if not (val > 0 and math.isfinite(val)):
                raise ConfigError(f"{name}={val!r} must be positive and finite.")
        lo, hi = self.speed_limits_mps
        if not lo <= hi:
            raise ConfigError(f"speed_limits_mps={self.speed_limits_mps} needs low <= high.")
        if not self.max_lateral_accel_mps2 > 0:
            raise ConfigError(
                f"max_lateral_accel_mps2={self.max_lateral_accel_mps2!r} must be > 0 (or inf)."
            )

    def _time_grid(self, controls: FloatArray, durations_s: FloatArray, k: int):
        """State-independent pieces of the sub-step grid, cached per (controls, durations, k)."""
        return memo_per_arrays(
            self, "_cache", controls, durations_s,
            self._time_grid_uncached, controls, durations_s, k, extra=(k,),
        )  # fmt: skip

    def _time_grid_uncached(self, controls: FloatArray, durations_s: FloatArray, k: int):
        u = np.asarray(controls, dtype=float)
        dur = np.asarray(durations_s, dtype=float)
        acc = u[:, 0:1]
        rate = u[:, 1:2]
        h = dur[:, None] / k  # (b, 1)
        t = h * np.arange(k + 1)  # node times (b, k+1)
        tm = t[:, :-1] + 0.5 * h  # sub-step midpoints (b, k)
        return (h, acc * t, acc * tm, rate * t, rate * tm)

    def _relative(self, controls: FloatArray, durations_s: FloatArray, v0: float, d0: float):
        """Everything of an edge batch that depends on the initial speed and steering only.

        Speed and steering are linear in time, so the yaw-rate samples, the cumulated yaw
        increments and the RK4 stage offsets are functions of ``(v0, d0)`` and the controls;
        on a planning lattice these repeat, so they are cached per
        ``(controls, durations, v0, d0)`` (the arithmetic is the same either way).
        """
        return memo_per_arrays(
            self, "_rel_cache", controls, durations_s,
            self._relative_uncached, controls, durations_s, v0, d0,
            extra=(v0, d0), max_entries=4096,
        )  # fmt: skip

    def _relative_uncached(self, controls: FloatArray, durations_s: FloatArray, v0: float,
                           d0: float):  # fmt: skip
        k = self._substeps(controls, durations_s, v0)
        rx, ry, dyaw, template, valid = self._shapes(
            controls, durations_s, k, np.array([v0]), np.array([d0])
        )
        out = (rx[0], ry[0], dyaw[0], template[0], valid[0])
        for arr in out:
            arr.setflags(write=False)
        return (k, *out)

    def _substeps(self, controls: FloatArray, durations_s: FloatArray, v0: float) -> int:
        """RK4 sub-steps of the edges from speed ``v0`` (the same for every ``v0`` when the
        speed limits are finite)."""
        u = np.asarray(controls, dtype=float)
        tmax = float(np.asarray(durations_s, dtype=float).max())
        # Sub-steps: the speed of a *valid* edge never exceeds the speed limits, so with
        # finite limits the count depends on the duration only and every control's edge is
        # the same whichever other controls share the batch (so ``propagate`` of one control
        # reproduces the planner's edge); invalid edges are rejected whatever their spacing.
        lo, hi = self.speed_limits_mps
        vmax = max(abs(lo), abs(hi))
        if not math.isfinite(vmax):
            vmax = abs(v0) + float(np.abs(u[:, 0]).max()) * tmax
        return max(
            substep_count(vmax * tmax, self.check_spacing_m),
            math.ceil(tmax / self.max_substep_s - 1e-12),
        )

    def _shapes(self, controls: FloatArray, durations_s: FloatArray, k: int, v0, d0):
        """The edge shapes of :meth:`edge_shapes` for ``p`` (speed, steering) pairs at once
        (``v0``, ``d0``: ``(p,)``), all with ``k`` sub-steps: ``rx, ry, dyaw`` ``(p, b, k)``,
        ``template`` ``(p, b, k+1, 5)``, ``valid`` ``(p, b (k+1))``. Element by element the
        same arithmetic for every ``p`` (so one pair's shapes are the same bits alone or in a
        batch)."""
        h, _, atm, _, rtm = self._time_grid(controls, durations_s, k)
        v0 = np.asarray(v0, dtype=float)[:, None, None]
        d0 = np.asarray(d0, dtype=float)[:, None, None]
        v, steer, template, valid = self._speed_steer(controls, durations_s, k, v0, d0)
        inv_l = 1.0 / self.wheelbase_m
        vm = atm + v0
        g = v * np.tan(steer) * inv_l  # yaw rate at the nodes
        gm = vm * np.tan(rtm + d0) * inv_l  # and at the sub-step midpoints
        p, b = v.shape[0], v.shape[1]
        h6 = h / 6.0
        # RK4 on yaw' = g(t) (Simpson per sub-step), cumulated over sub-steps (relative yaw).
        dyaw = np.cumsum(h6 * (g[:, :, :-1] + 4.0 * gm + g[:, :, 1:]), axis=2)
        # The four RK4 stage headings of every sub-step relative to the edge's initial heading
        # (one complex exp), and the position increments they give, cumulated: the edge's
        # shape in the frame of its initial state. ``propagate_batch`` rotates and translates
        # it (the compiled planner kernel does the same arithmetic).
        yaw_sub = np.zeros((p, b, k))
        yaw_sub[:, :, 1:] = dyaw[:, :, :-1]
        offsets = np.zeros((4, p, b, k))
        offsets[1] = 0.5 * h * g[:, :, :-1]
        offsets[2] = 0.5 * h * gm
        offsets[3] = h * gm
        # (Real arithmetic on the stage directions (cos, sin): the bits of the complex form
        # v exp(i yaw) summed, at a third of its cost.)
        yaw = offsets + yaw_sub
        cz, sz = np.cos(yaw), np.sin(yaw)
        v0s, v1s, vm2 = v[:, :, :-1], v[:, :, 1:], 2.0 * vm
        dx = v0s * cz[0] + vm2 * (cz[1] + cz[2]) + v1s * cz[3]
        dy = v0s * sz[0] + vm2 * (sz[1] + sz[2]) + v1s * sz[3]
        dx *= h6
        dy *= h6
        rx = np.cumsum(dx, axis=2)
        ry = np.cumsum(dy, axis=2)
        return rx, ry, dyaw, template, valid

    def _speed_steer(self, controls: FloatArray, durations_s: FloatArray, k: int, v0, d0):
        """Speed ``v`` and steering ``steer`` ``(p, b, k+1)`` of every node of the edges from
        ``p`` pairs (``v0``, ``d0``: ``(p, 1, 1)``), both also in ``template``
        ``(p, b, k+1, 5)`` (the pose columns unset), and :meth:`states_valid` of each node
        ``(p, b (k+1))``."""
        _, at, _, rt, _ = self._time_grid(controls, durations_s, k)
        v = at + v0
        steer = rt + d0
        template = np.empty((*v.shape, 5))
        template[..., 3] = v
        template[..., 4] = steer
        valid = self.states_valid(template.reshape(-1, 5)).reshape(v.shape[0], -1)
        return v, steer, template, valid

    def _substeps_many(self, controls: FloatArray, durations_s: FloatArray, v0s) -> list[int]:
        """:meth:`_substeps` of each speed of ``v0s`` (computed once with finite limits)."""
        if all(math.isfinite(x) for x in self.speed_limits_mps):
            return [self._substeps(controls, durations_s, 0.0)] * len(v0s)
        return [self._substeps(controls, durations_s, v) for v in v0s]

    def edge_ends_many(
        self, controls: FloatArray, durations_s: FloatArray, v0s: FloatArray, steer0s: FloatArray
    ) -> tuple[FloatArray, FloatArray, np.ndarray]:
        """Where the edges from ``p`` (speed, steering) pairs end, without their shapes (the
        compiled backend's breadth-first search over the pairs reachable from a start).

        Returns ``(v_end, steer_end, ok)``, each ``(p, b)``: the last node's speed [m/s] and
        steering [rad] (the bits of :meth:`edge_shapes`' ``template[:, -1, 3:5]``), and whether
        every node of the edge is valid (:meth:`states_valid`).
        """
        v0s = np.asarray(v0s, dtype=float).reshape(-1)
        steer0s = np.asarray(steer0s, dtype=float).reshape(-1)
        b = np.asarray(controls).shape[0]
        ends = np.empty((v0s.size, b, 2))
        ok = np.empty((v0s.size, b), dtype=bool)
        ks = self._substeps_many(controls, durations_s, v0s.tolist())
        for k in sorted(set(ks)):  # one batch per sub-step count (one with finite limits)
            rows = [i for i, ki in enumerate(ks) if ki == k]
            _, _, template, valid = self._speed_steer(
                controls, durations_s, k, v0s[rows, None, None], steer0s[rows, None, None]
            )
            ends[rows] = template[:, :, -1, 3:5]
            ok[rows] = valid.reshape(len(rows), b, k + 1).all(axis=2)
        return ends[..., 0], ends[..., 1], ok

    def edge_shapes_many(
        self, controls: FloatArray, durations_s: FloatArray, v0s: FloatArray, steer0s: FloatArray
    ) -> list[tuple[FloatArray, FloatArray, FloatArray, FloatArray, np.ndarray]]:
        """:meth:`edge_shapes` of many (speed, steering) pairs, vectorised over the pairs
        (the compiled backend tabulates every pair reachable from a start this way).

        Parameters
        ----------
        controls, durations_s
            Controls ``(b, 2)`` and durations ``(b,)`` [s].
        v0s, steer0s
            Initial speeds [m/s] and steering angles [rad], ``(p,)``.

        Returns
        -------
        list
            Per pair, ``(rx, ry, dyaw, template, valid)`` as :meth:`edge_shapes` returns them
            (the same values, bit for bit, read-only), and cached as theirs: a later
            :meth:`edge_shapes` or :meth:`propagate_batch` from one of these pairs reuses them.
        """
        v0s = np.asarray(v0s, dtype=float).reshape(-1)
        steer0s = np.asarray(steer0s, dtype=float).reshape(-1)
        ks = self._substeps_many(controls, durations_s, v0s.tolist())
        out: list = [None] * v0s.size
        for k in sorted(set(ks)):  # one batch per sub-step count (one with finite limits)
            rows = [i for i, ki in enumerate(ks) if ki == k]
            shapes = self._shapes(controls, durations_s, k, v0s[rows], steer0s[rows])
            for arr in shapes:
                arr.setflags(write=False)
            for j, i in enumerate(rows):
                rel = (k, *(a[j] for a in shapes))
                v0, d0 = float(v0s[i]), float(steer0s[i])
                rel = memo_per_arrays(
                    self, "_rel_cache", controls, durations_s, _given, rel,
                    extra=(v0, d0), max_entries=4096,
                )  # fmt: skip
                out[i] = rel[1:]
        return out

    def edge_shapes(
        self, controls: FloatArray, durations_s: FloatArray, v0: float, steer0: float
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, np.ndarray]:
        """The edges from speed ``v0`` and steering ``steer0`` in their start frame.

        Returns ``(rx, ry, dyaw, template, valid)``: positions ``(b, k)`` [m] and heading
        changes ``(b, k)`` [rad] of sub-step nodes 1..k relative to the start state (its
        position at the origin, heading 0), the speed and steering of every node in
        ``template[:, :, 3:5]`` (``(b, k+1, 5)``) and :meth:`states_valid` of every node
        (``(b (k+1),)``). Read-only, cached.
        """
        return self._relative(controls, durations_s, float(v0), float(steer0))[1:]

    def propagate_batch(
        self, state: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> FloatArray:
        """Edges ``(b, k+1, 5)`` for controls ``(b, 2)`` and durations ``(b,)`` [s].

        The cached shape (:meth:`edge_shapes`) rotated by the heading and translated to the
        position: ``x = (rx cos(yaw0) - ry sin(yaw0)) + x0``, ``y = (rx sin(yaw0) + ry
        cos(yaw0)) + y0``, ``yaw = wrap(yaw0 + dyaw)``.
        """
        x0, y0, yaw0, v0, d0 = np.asarray(state, dtype=float).tolist()
        _, rx, ry, dyaw, template, _ = self._relative(controls, durations_s, v0, d0)
        c0 = math.cos(yaw0)
        s0 = math.sin(yaw0)
        out = template.copy()
        out[:, 0, 0] = x0
        out[:, 0, 1] = y0
        out[:, 0, 2] = yaw0
        _place(out, rx, ry, dyaw, x0, y0, yaw0, c0, s0)
        return out

    def path_edges(
        self, states: FloatArray, controls: FloatArray, durations_s: FloatArray, which,
        shapes=None,
    ) -> tuple[FloatArray, ...]:  # fmt: skip
        """Edge ``e`` is ``propagate_batch(states[e], controls, durations_s)[which[e]]``, bit
        for bit (the same cached shapes and arithmetic, for the chosen control of each state
        only and vectorised over the states): a result's dense path, ``E`` arrays
        ``(k+1, 5)``. ``shapes``: optional ``fn(v0, d0) -> (rx, ry, dyaw, template) or None``
        giving :meth:`edge_shapes`' first four arrays (bit for bit; e.g. the compiled backend's
        table of this car and controls), used where it has them."""
        states = np.asarray(states, dtype=float).reshape(-1, 5)
        which = np.asarray(which, dtype=np.int64).reshape(-1).tolist()
        rows = states.tolist()
        picked = []
        for (_, _, yaw0, v0, d0), j in zip(rows, which, strict=True):
            known = shapes(v0, d0) if shapes is not None else None
            if known is not None:
                rx, ry, dyaw, template = known
            else:
                _, rx, ry, dyaw, template, _ = self._relative(controls, durations_s, v0, d0)
            picked.append((rx[j], ry[j], dyaw[j], template[j], math.cos(yaw0), math.sin(yaw0)))
        out: list = [None] * len(rows)
        for k in {p[0].shape[0] for p in picked}:  # one batch per sub-step count
            idx = [e for e, p in enumerate(picked) if p[0].shape[0] == k]
            rx, ry, dyaw, edges = (np.array([picked[e][i] for e in idx]) for i in range(4))
            c0 = np.array([picked[e][4] for e in idx])[:, None]
            s0 = np.array([picked[e][5] for e in idx])[:, None]
            x0, y0, yaw0 = (states[idx, i : i + 1] for i in range(3))
            edges[:, 0, :3] = states[idx, :3]
            _place(edges, rx, ry, dyaw, x0, y0, yaw0, c0, s0)
            for i, e in enumerate(idx):
                out[e] = edges[i]
        return tuple(out)

    def edge_lengths_m(
        self, edges: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> FloatArray:
        """Exact path length ``int_0^T |v0 + a t| dt`` [m] of each edge (``(b,)``), with ``v0``
        the edges' initial speed ``edges[:, 0, 3]``; usable as a distance cost or tie-break."""
        v0 = np.asarray(edges)[:, 0, 3]
        a = np.asarray(controls, dtype=float)[:, 0]
        t = np.asarray(durations_s, dtype=float)
        v1 = v0 + a * t
        same_sign = v0 * v1 >= 0.0
        safe_a = np.where(a == 0.0, 1.0, np.abs(a))
        return np.where(same_sign, 0.5 * np.abs(v0 + v1) * t, (v0 * v0 + v1 * v1) / (2.0 * safe_a))

    def edge_states_valid(
        self, state: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> np.ndarray:
        """Planner hook: :meth:`states_valid` of every row of ``propagate_batch(state,
        controls, durations_s)``, flattened to ``(b (k+1),)`` (read-only). Speed and steering
        depend only on ``(v0, steer0)`` and the controls, so this is cached with the edges."""
        v0, d0 = float(state[3]), float(state[4])
        return self._relative(controls, durations_s, v0, d0)[5]

    def reach_m(self, state: FloatArray, controls: FloatArray, durations_s: FloatArray) -> float:
        """Upper bound [m] on the distance from ``state``'s position to any state of the edges
        of :meth:`propagate_batch`: ``(|v0| + max|a| T) T`` (each RK4 sub-step moves at most
        ``h max|v|``, since its four stage directions are unit vectors)."""
        return speed_reach_m(self, float(state[3]), controls, durations_s, 0)

    def propagate(self, state: FloatArray, control: FloatArray, duration_s: float) -> FloatArray:
        """Edge ``(k+1, 5)`` from ``state`` (5,) under ``control`` (2,) for ``duration_s`` [s]."""
        return self.propagate_batch(
            np.asarray(state, dtype=float),
            np.asarray(control, dtype=float)[None, :],
            np.asarray([duration_s], dtype=float),
        )[0]

    def states_valid(self, states: FloatArray) -> np.ndarray:
        """Speed, steering and lateral-acceleration limits for each row of ``states`` (k, 5)."""
        states = np.asarray(states)
        v = states[:, 3]
        d = states[:, 4]
        lo, hi = self.speed_limits_mps
        lat = v * v * np.abs(np.tan(d)) / self.wheelbase_m
        eps = 1e-9  # round-off of the sub-step times only; limits are otherwise exact
        return (
            (v >= lo - eps)
            & (v <= hi + eps)
            & (np.abs(d) <= self.max_steer_rad + eps)
            & (lat <= self.max_lateral_accel_mps2 + eps)
        )


# --- registration ------------------------------------------------------------------------------
def _from_scenario(rnode, base_dir, robot_override):
    kw = {
        "wheelbase_m": rnode.number("wheelbase_m", 1.0, low=0, low_open=True, unit="m"),
        "max_steer_rad": rnode.number(
            "max_steer_rad", math.pi / 6, low=0, high=math.pi / 2, low_open=True, unit="rad"
        ),
        "max_lateral_accel_mps2": rnode.number(
            "max_lateral_accel_mps2", 10.0, low=0, low_open=True, unit="m/s^2"
        ),
        "check_spacing_m": rnode.number("check_spacing_m", 0.25, low=MIN_CHECK_SPACING_M, unit="m"),
    }
    lim = rnode.numbers("speed_limits_mps", [0.0, 5.0], length=2, unit="m/s")
    if lim[0] > lim[1]:
        raise rnode.error(
            f"{rnode.where('speed_limits_mps')}={lim} needs low <= high", "swap the values"
        )
    kw["speed_limits_mps"] = (lim[0], lim[1])
    return AckermannCar(**kw), None


def _objective(model, cost: str, tie_break: str | None, controls):
    """Distance as for any planar robot; time with the speed-aware bound: the gap covered from
    the current speed, accelerating at most at the largest sampled dv/dt up to the speed limit
    (as reference problem C)."""
    from locopower.planning.core.objectives import TimeObjective

    if cost == "distance":
        return planar_objective(model, cost, tie_break, controls)
    return TimeObjective(
        float(model.speed_limits_mps[1]),
        model.position_dims,
        tie_break=tie_break or "distance",
        speed_dim=3,
        max_accel_mps2=float(max(np.max(controls[:, 0]), 1e-9)),
        length_fn=model.edge_lengths_m,
    )


register(
    RobotSpec(
        name="ackermann",
        kernel="car-shapes",
        model_class=AckermannCar,
        n_states=5,
        n_controls=2,
        description="kinematic car: (x, y, yaw, speed, steer), controls (dv/dt, dsteer/dt)",
        from_scenario=_from_scenario,
        objective=_objective,
    )
)


def _place(edges, rx, ry, dyaw, x0, y0, yaw0, c0, s0) -> None:
    """Edges ``(n, k+1, 5)`` from their shapes relative to the start (``rx, ry, dyaw``,
    ``(n, k)``): rotated by the start heading (``c0 = cos yaw0``, ``s0 = sin yaw0``), moved to
    the start ``(x0, y0)``, headings wrapped to ``[-pi, pi)``; in place, sub-steps 1..k (the
    start row is the caller's). Scalars or ``(n, 1)`` columns for the start."""
    edges[:, 1:, 0] = (rx * c0 - ry * s0) + x0
    edges[:, 1:, 1] = (rx * s0 + ry * c0) + y0
    edges[:, 1:, 2] = dyaw + yaw0
    yaw = edges[:, :, 2]
    np.remainder(yaw + np.pi, 2.0 * np.pi, out=yaw)
    yaw -= np.pi
