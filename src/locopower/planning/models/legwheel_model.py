"""The leg-wheel robot model (the Roller-Walker) that skates or walks, for the planner.

State ``(x_m, y_m, yaw_rad, mode)`` with ``mode`` 0 = walk (wheels turned into soles, the
crawl), 1 = skate (the passive wheels roll, the legs push sideways). Controls
``(action, curvature_1pm, spin_radps)``:

- ``action 0`` (move): in the current mode along an arc of curvature ``curvature_1pm`` [1/m]
  (0: straight). The speed is the mode table's on the surface under the body centre, so a move
  is slower where the floor is; skating arcs are no tighter than ``skate_min_turn_radius_m``.
- ``action 1`` (spin, walking only): turn on the spot at ``spin_radps`` [rad/s] (signed).
- ``action 2`` (switch): turn the wheels between rolling and sole; the position stays, the
  mode flips at the end, it lasts ``switch_duration_s`` and draws ``switch_power_w`` above basal.

Power = the table's ``power_w`` of the mode on the surface + the basal power (spinning draws the
walking power of the surface); energy is the integral of power over time: every edge is cut
into ``k`` equal time steps (at most ``check_spacing_m`` of travel each); during step ``i`` the
robot moves at the speed and draws the power of the surface under state ``i`` (exact arc
geometry, piecewise-constant speed). A state is valid where its mode is feasible on its surface
(an infeasible table row forbids the mode there). A surface boundary crossed inside a step is
seen one step late, at most ``check_spacing_m`` of travel.

Defaults (change them in the scenario's ``robot:`` section):

- ``skate_min_turn_radius_m = 1.5``: the skater steers by a bias on the wheel steering (leg
  yaw); the leg yaw range is +-0.4 rad and the skating gait itself uses about 0.2-0.3 rad of it,
  leaving a bias of about 0.2 rad; with the feet about 0.3 m from the body centre along the body,
  ``R = 0.3 / tan(0.2) ~ 1.5 m``. An assumption, not a measurement.
- ``switch_duration_s = 8`` and ``switch_power_w = 30``: the ankle roll joint of each leg turns
  its wheel into a sole one leg at a time (the other three keep the robot statically stable):
  lift, rotate, set down, about 2 s per leg; the joints draw about 30 W above basal while doing
  it. A switch therefore costs ``(30 + basal) * 8`` J (896 J with 82 W basal).
- ``spin_rate_radps = 0.2``: the crawl turning on the spot (about the yaw rate of a crawl whose
  feet step 0.18 m on a 0.45 m circle each 2 s period).
- ``walk = "min-energy"``: the walking speed on each surface is the table's feasible walk row
  with the least energy per metre including basal (``"fastest"`` or ``"slowest"`` instead).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import FloatArray, SystemModelBase
from locopower.planning.core.terrain import SurfaceMap
from locopower.planning.models.mode_table import MODES, WALK_CHOICES, ModeTable
from locopower.planning.models.unicycle import wrap_angle

WALK, SKATE = 0, 1
MOVE, SPIN, SWITCH = 0, 1, 2
ACTION_NAMES = ("move", "spin", "switch")


@dataclass(frozen=True, eq=False)
class LegwheelModel(SystemModelBase):
    """Leg-wheel robot with walk and skate modes on a labelled floor (see the module docstring).

    Parameters
    ----------
    table
        The mode table (speeds and powers per surface and mode, basal power).
    terrain
        Surfaces under each position (names from the table); ``None``: the table's first
        surface everywhere.
    skate_min_turn_radius_m
        Tightest skating arc [m].
    switch_duration_s, switch_power_w
        Duration [s] and power above basal [W] of one mode switch.
    spin_rate_radps
        Yaw rate [rad/s] of walking on the spot.
    walk
        Which walk row per surface: ``"min-energy"``, ``"fastest"`` or ``"slowest"``.
    modes
        Modes the robot may use (``("walk",)``: walking only); a switch into another is not
        offered and moves in it are refused.
    check_spacing_m
        Most travel [m] between consecutive checked states of an edge.
    """

    table: ModeTable
    terrain: SurfaceMap | None = None
    skate_min_turn_radius_m: float = 1.5
    switch_duration_s: float = 8.0
    switch_power_w: float = 30.0
    spin_rate_radps: float = 0.2
    walk: str = "min-energy"
    modes: tuple[str, ...] = MODES
    check_spacing_m: float = 0.05
    # [last propagated batch, last edge metrics]: identity-keyed, results unchanged
    _cache: list = field(default_factory=lambda: [None, None, None], init=False, repr=False)
    # per read-only (controls, durations) batch of the sampler: its mode-dependent invariants
    _plans: dict = field(default_factory=dict, init=False, repr=False)

    state_names: tuple[str, ...] = ("x_m", "y_m", "yaw_rad", "mode")
    control_names: tuple[str, ...] = ("action", "curvature_1pm", "spin_radps")
    position_dims: tuple[int, ...] = (0, 1)
    angle_dims: tuple[int, ...] = (2,)

    def __post_init__(self) -> None:
        for name in ("skate_min_turn_radius_m", "switch_duration_s", "spin_rate_radps",
                     "check_spacing_m"):  # fmt: skip
            v = getattr(self, name)
            if not (v > 0 and math.isfinite(v)):
                raise ConfigError(f"legwheel {name}={v!r} must be a positive finite number.")
        if not (self.switch_power_w >= 0 and math.isfinite(self.switch_power_w)):
            raise ConfigError(f"legwheel switch_power_w={self.switch_power_w!r} must be >= 0 W.")
        if self.walk not in WALK_CHOICES:
            raise ConfigError(f"legwheel walk={self.walk!r} must be one of {WALK_CHOICES}.")
        modes = tuple(self.modes)
        if not modes or any(m not in MODES for m in modes) or len(set(modes)) != len(modes):
            raise ConfigError(f"legwheel modes={modes} must be distinct names from {MODES}.")
        object.__setattr__(self, "modes", modes)
        names = self.table.surface_names
        terrain = self.terrain or SurfaceMap(names, names[0])
        if terrain.names != names:
            raise ConfigError(
                f"terrain surfaces {terrain.names} must be the mode table's {names} (in order)."
            )
        object.__setattr__(self, "terrain", terrain)
        speed = np.zeros((len(names), 2))
        power = np.zeros((len(names), 2))
        feas = np.zeros((len(names), 2), dtype=bool)
        for i, s in enumerate(names):
            for m, mode in enumerate(MODES):
                op = self.table.operating_point(s, mode, self.walk)
                if op is not None:
                    speed[i, m], power[i, m], feas[i, m] = op.speed_mps, op.total_power_w, True
        for a in (speed, power, feas):
            a.setflags(write=False)
        object.__setattr__(self, "speed_mps_table", speed)  # (surfaces, 2) [m/s], 0: infeasible
        object.__setattr__(self, "power_w_table", power)  # (surfaces, 2) incl. basal [W]
        object.__setattr__(self, "feasible_table", feas)  # (surfaces, 2)
        allowed = np.array([mode in modes for mode in MODES])
        object.__setattr__(self, "allowed_modes", allowed)

    # --- derived quantities ----------------------------------------------------------------------

    @property
    def node_spacing_m(self) -> float:
        """The most travel [m] between consecutive checked states of an edge
        (``check_spacing_m``)."""
        return float(self.check_spacing_m)

    @property
    def basal_power_w(self) -> float:
        """Basal power [W] (the table's)."""
        return self.table.basal_power_w

    @property
    def switch_energy_j(self) -> float:
        """Energy of one switch ``(switch_power_w + basal) * switch_duration_s`` [J]."""
        return (self.switch_power_w + self.basal_power_w) * self.switch_duration_s

    def energy_per_metre_min_j(self, surfaces: tuple[str, ...] | None = None) -> float:
        """Least ``(power + basal) / speed`` [J/m] over the allowed modes on ``surfaces``
        (default: every surface of the table); ``inf`` if none is feasible."""
        idx = self._surface_rows(surfaces)
        ok = self.feasible_table[idx] & self.allowed_modes
        if not ok.any():
            return math.inf
        return float(np.min(self.power_w_table[idx][ok] / self.speed_mps_table[idx][ok]))

    def speed_max_mps(self, surfaces: tuple[str, ...] | None = None) -> float:
        """Fastest allowed mode's speed [m/s] on ``surfaces`` (default: all)."""
        idx = self._surface_rows(surfaces)
        ok = self.feasible_table[idx] & self.allowed_modes
        return float(np.max(self.speed_mps_table[idx][ok])) if ok.any() else 0.0

    def _surface_rows(self, surfaces):
        names = self.table.surface_names
        return [names.index(self.table.check_surface(s)) for s in (surfaces or names)]

    # --- propagation ------------------------------------------------------------------------------
    def propagate_batch(
        self, state: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> FloatArray:
        """Edges ``(b, k + 1, 4)`` from ``state`` (4,) under ``controls`` (b, 3) for
        ``durations_s`` (b,) [s] (see the module docstring for the integration)."""
        key = (state, controls, durations_s)
        state = np.asarray(state, dtype=float)
        mode = round(state[3])
        if mode not in (WALK, SKATE):
            raise ConfigError(f"legwheel state mode={state[3]!r} must be 0 (walk) or 1 (skate).")
        _u, _dur, b, action, move, k, dt, kappa, spin, steps = self._batch_plan(
            controls, durations_s, mode
        )
        # Pass 1: every move at the speed of the surface under the start state (one lookup of
        # all rows). An edge whose rows 0..k-1 all lie on that surface is then exact; the others
        # are integrated again step by step (pass 2), each step at its own surface's speed.
        surf0 = self.state_surface(key[0])
        v0 = np.where(move, self.speed_mps_table[surf0, mode], 0.0)
        arc = (v0 * dt)[:, None] * steps  # (b, k + 1) path length travelled [m]
        out = np.empty((b, k + 1, 4))
        out[:, :, 3] = mode
        self._place(out, state, kappa, arc)
        surf = self.terrain.surface_index(out[:, :, :2].reshape(-1, 2)).reshape(b, k + 1)
        redo = np.flatnonzero(move & (surf[:, :k] != surf0).any(axis=1))
        if redo.size:
            a = np.zeros(redo.size)
            sub = out[redo]
            for i in range(k + 1):
                arc[redo, i] = a
                self._place(sub[:, i : i + 1], state, kappa[redo], a[:, None])
                surf[redo, i] = self.terrain.surface_index(sub[:, i, :2])
                if i < k:
                    a = a + self.speed_mps_table[surf[redo, i], mode] * dt[redo]
            out[redo] = sub
        out[:, :, 2] += (spin * dt)[:, None] * steps
        out[:, :, 2] = wrap_angle(out[:, :, 2])
        out[action == SWITCH, k, 3] = 1 - mode
        self._cache[0] = (*key, out, surf, arc[:, -1].copy())
        return out

    def state_surface(self, state: FloatArray) -> int:
        """Surface index under ``state`` (its first two entries), memoised for the last state
        object and position (the sampler and the propagation of one expansion look up the same
        state)."""
        last = self._cache[2]
        x, y = float(state[0]), float(state[1])
        if last is not None and last[0] is state and last[1] == x and last[2] == y:
            return last[3]
        surf = self.terrain.surface_at(x, y)
        self._cache[2] = (state, x, y, surf)
        return surf

    def _batch_plan(self, controls, durations_s, mode: int):
        """The parts of :meth:`propagate_batch` that depend on the controls, durations and mode
        only, memoised per (controls, durations) object (the sampler returns the same
        read-only arrays for equal cases): ``u, dur, b, action, move, k, dt, kappa, spin,
        steps``."""
        memo = self._plans
        hit = memo.get((id(controls), id(durations_s), mode))
        if hit is not None and hit[0] is controls and hit[1] is durations_s:
            return hit[2]
        u = np.asarray(controls, dtype=float).reshape(-1, 3)
        dur = np.asarray(durations_s, dtype=float).reshape(-1)
        b = u.shape[0]
        action = u[:, 0].astype(np.int64)
        if np.any((action < MOVE) | (action > SWITCH)) or np.any(u[:, 0] != action):
            raise ConfigError(f"legwheel actions {u[:, 0].tolist()} must be 0, 1 or 2.")
        move = action == MOVE
        vmax = float(np.max(self.speed_mps_table[:, mode]))
        travel = float(np.max(vmax * dur[move])) if move.any() else 0.0
        k = max(1, math.ceil(travel / self.check_spacing_m - 1e-12))
        dt = dur / k  # (b,)
        kappa = np.where(move, u[:, 1], 0.0)
        spin = np.where(action == SPIN, u[:, 2], 0.0)
        steps = np.arange(k + 1)
        out = (u, dur, b, action, move, k, dt, kappa, spin, steps)
        frozen = isinstance(controls, np.ndarray) and isinstance(durations_s, np.ndarray)
        if frozen and not controls.flags.writeable and not durations_s.flags.writeable:
            if len(memo) > 4096:
                memo.clear()
            memo[(id(controls), id(durations_s), mode)] = (controls, durations_s, out)
        return out

    @staticmethod
    def _place(out: np.ndarray, state: np.ndarray, kappa: np.ndarray, arc: np.ndarray) -> None:
        """Write x, y, yaw of ``out (b, j, 4)`` from path lengths ``arc (b, j)`` [m] along arcs
        of curvatures ``kappa (b,)`` [1/m] from ``state`` (exact circular-arc geometry)."""
        kap = kappa[:, None]
        small = np.abs(kap) < 1e-12
        safe = np.where(small, 1.0, kap)
        turn = kap * arc
        dx = np.where(small, arc, np.sin(turn) / safe)
        dy = np.where(small, 0.0, (1.0 - np.cos(turn)) / safe)
        c0, s0 = math.cos(state[2]), math.sin(state[2])
        out[:, :, 0] = state[0] + c0 * dx - s0 * dy
        out[:, :, 1] = state[1] + s0 * dx + c0 * dy
        out[:, :, 2] = state[2] + turn

    def propagate(self, state: FloatArray, control: FloatArray, duration_s: float) -> FloatArray:
        """Edge ``(k + 1, 4)`` from ``state`` under one ``control`` (3,) for ``duration_s``."""
        return self.propagate_batch(
            state, np.asarray(control, float)[None, :], np.asarray([duration_s], float)
        )[0]

    def reach_m(self, state: FloatArray, controls: FloatArray, durations_s: FloatArray) -> float:
        """Upper bound [m] on how far any edge of the batch moves: ``max v * T`` of the moves."""
        mode = round(state[3])
        if mode in (WALK, SKATE):
            _, dur, _, _, move, _, _, _, _, _ = self._batch_plan(controls, durations_s, mode)
            if not move.any():
                return 0.0
            vmax = float(np.max(self.speed_mps_table[:, mode]))
            return float(np.max(vmax * dur[move]))
        u = np.asarray(controls, dtype=float).reshape(-1, 3)
        move = u[:, 0] == MOVE
        if not move.any():
            return 0.0
        vmax = float(np.max(self.speed_mps_table[:, mode]))
        return float(np.max(vmax * np.asarray(durations_s, dtype=float)[move]))

    # --- validity ---------------------------------------------------------------------------------
    def states_valid(self, states: FloatArray) -> np.ndarray:
        """Whether each state's mode (0/1) is feasible on the surface under it, (k,)."""
        s = np.atleast_2d(np.asarray(states, dtype=float))
        mode = np.rint(s[:, 3])
        ok = (mode == WALK) | (mode == SKATE)
        surf = self.terrain.surface_index(s[:, :2])
        ok[ok] = self.feasible_table[surf[ok], mode[ok].astype(np.int64)]
        return ok

    def why_invalid(self, state: FloatArray) -> str:
        """Why ``state`` (4,) is not a valid state ('' when it is)."""
        s = np.asarray(state, dtype=float)
        if s[3] not in (WALK, SKATE):
            return f"mode={s[3]:g} must be 0 (walk) or 1 (skate)"
        surface = self.terrain.surfaces_at(s[None, :2])[0]
        mode = MODES[int(s[3])]
        if not self.feasible_table[self.terrain.index_of(surface), int(s[3])]:
            return (
                f"the robot cannot {mode} on {surface!r} at ({s[0]:g}, {s[1]:g}) "
                f"({self.table.reason(surface, mode)})"
            )
        return ""

    def edge_states_valid(
        self, state: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> np.ndarray:
        """:meth:`states_valid` of the flattened rows of the last :meth:`propagate_batch`
        (from its surface lookups), else computed afresh."""
        hit = self._hit(state, controls, durations_s)
        if hit is None:
            return self.states_valid(
                self.propagate_batch(state, controls, durations_s).reshape(-1, 4)
            )
        _, _, _, out, surf, _ = hit
        mode = out[:, :, 3].astype(np.int64)
        return self.feasible_table[surf, mode].reshape(-1)

    def _hit(self, state, controls, durations_s):
        c = self._cache[0]
        if c is not None and c[0] is state and c[1] is controls and c[2] is durations_s:
            return c
        return None

    # --- per-edge energy, time and distance ------------------------------------------------------
    def edge_metrics(
        self, edges: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> dict[str, np.ndarray]:
        """Per edge (b,): ``energy_j``, ``duration_s``, ``distance_m`` (arc length),
        ``walked_m``, ``skated_m``, ``switches``, ``spin_walk_m`` (walking speed x duration
        of a spin) and ``mode`` (at the edge's start).

        ``edges (b, k + 1, 4)`` as returned by :meth:`propagate_batch`; the surfaces are those
        of the last batch when ``edges`` is it, else looked up again (the same values).
        """
        memo = self._cache[1]
        if memo is not None and memo[0] is edges and memo[1] is controls and memo[2] is durations_s:
            return memo[3]  # the cost and the tie-break of one batch share the metrics
        e = np.asarray(edges, dtype=float)
        if e.ndim == 2:
            e = e[None]
        u = np.asarray(controls, dtype=float).reshape(-1, 3)
        dur = np.asarray(durations_s, dtype=float).reshape(-1)
        b, k1, _ = e.shape
        c = self._cache[0]
        if c is not None and c[3] is edges:
            surf, arc = c[4], c[5]
        else:
            surf = self.terrain.surface_index(e[:, :, :2].reshape(-1, 2)).reshape(b, k1)
            arc = None
        mode = np.rint(e[:, 0, 3]).astype(np.int64)
        action = u[:, 0].astype(np.int64)
        k = k1 - 1
        dt = dur / k
        rows = surf[:, :k]
        m2 = np.broadcast_to(mode[:, None], rows.shape)
        feas = self.feasible_table[rows, m2]
        p = np.where(feas, self.power_w_table[rows, m2], 0.0)
        energy = p.sum(axis=1) * dt
        if arc is None:
            v = np.where(feas, self.speed_mps_table[rows, m2], 0.0)
            arc = np.where(action == MOVE, v.sum(axis=1) * dt, 0.0)
        switch = action == SWITCH
        energy = np.where(switch, (self.switch_power_w + self.basal_power_w) * dur, energy)
        out = {
            "energy_j": energy,
            "duration_s": dur.copy(),
            "distance_m": arc,
            "walked_m": np.where(mode == WALK, arc, 0.0),
            "skated_m": np.where(mode == SKATE, arc, 0.0),
            "switches": switch.astype(float),
            # what the crawl would have walked while spinning (the skate-first cost's price of
            # a spin, so that turning on the spot is not free)
            "spin_walk_m": np.where(
                action == SPIN, self.speed_mps_table[surf[:, 0], WALK] * dur, 0.0
            ),
            "mode": mode,
        }
        self._cache[1] = (edges, controls, durations_s, out)
        return out

    def edge_energies_j(
        self, edges: FloatArray, controls: FloatArray, durations_s: FloatArray
    ) -> np.ndarray:
        """Energy [J] of each edge (b,): the integral of (table power + basal) over time."""
        return self.edge_metrics(edges, controls, durations_s)["energy_j"]

    @property
    def surface_names(self) -> tuple[str, ...]:
        """The surfaces a terrain may name (the mode table's)."""
        return self.table.surface_names

    def with_terrain(self, terrain: SurfaceMap) -> LegwheelModel:
        """A copy on another floor (the scenario loader's ``terrain:`` hook)."""
        return self.with_options(terrain=terrain)

    def with_options(self, **changes) -> LegwheelModel:
        """A copy with some parameters changed (e.g. ``modes=("walk",)``)."""
        import dataclasses

        return dataclasses.replace(self, **changes)
