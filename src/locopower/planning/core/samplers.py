"""Control samplers: the branch-out set ``U_s`` of controls and their per-control durations.

Durations may be one sampling period for all controls, one per control, or computed from the
controls (e.g. :func:`step_length_durations`: a fixed step length, so slow controls still leave
their grid cell).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import FloatArray

DurationSpec = float | Sequence[float] | FloatArray | Callable[[FloatArray], FloatArray]


def step_length_durations(
    step_length_m: float, speed_fn: Callable[[FloatArray], FloatArray] | int = 0
) -> Callable[[FloatArray], FloatArray]:
    """Durations ``step_length_m / |speed(u)|`` [s] so every control travels the same length.

    Parameters
    ----------
    step_length_m
        Path length per edge [m].
    speed_fn
        Speed [m/s] of each control row ``(b, m) -> (b,)``, or the index of the speed column.
    """
    if not (step_length_m > 0 and math.isfinite(step_length_m)):
        raise ConfigError(f"step_length_m={step_length_m!r} must be positive and finite.")

    def durations(controls: FloatArray) -> FloatArray:
        speed = (
            np.asarray(controls)[:, speed_fn] if isinstance(speed_fn, int) else speed_fn(controls)
        )
        speed = np.abs(np.asarray(speed, dtype=float))
        if not (speed > 0).all():
            raise ConfigError("step_length_durations needs a non-zero speed for every control.")
        return step_length_m / speed

    return durations


def _resolve_durations(spec: DurationSpec, controls: FloatArray) -> FloatArray:
    b = controls.shape[0]
    if callable(spec):
        d = np.asarray(spec(controls), dtype=float).reshape(-1)
    elif np.ndim(spec) == 0:
        d = np.full(b, float(spec))
    else:
        d = np.asarray(spec, dtype=float).reshape(-1)
    if d.shape != (b,):
        raise ConfigError(f"durations have shape {d.shape}; expected ({b},), one per control.")
    if not (np.isfinite(d).all() and (d > 0).all()):
        raise ConfigError(f"durations must be positive and finite [s]; got {d}.")
    return d


def _as_controls(controls) -> FloatArray:
    u = np.asarray(controls, dtype=float)
    if u.ndim == 1:
        u = u[:, None]
    if u.ndim != 2 or u.shape[0] == 0 or not np.isfinite(u).all():
        raise ConfigError(f"controls must be a finite (b, m) array with b >= 1; got {u.shape}.")
    return u


class ExplicitSampler:
    """A fixed list of controls ``(b, m)`` with durations (float, ``(b,)`` or callable).

    Both are checked when the sampler is made (finite controls, positive finite durations)
    and read-only afterwards (arrays and attributes), so planners trust them unchecked."""

    def __init__(self, controls, durations_s: DurationSpec) -> None:
        u = _as_controls(controls)
        d = _resolve_durations(durations_s, u)
        u.setflags(write=False)
        d.setflags(write=False)
        self._controls, self._durations_s = u, d

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        for a in (self._controls, self._durations_s):  # (unpickled arrays are writeable)
            a.setflags(write=False)

    @property
    def controls(self) -> FloatArray:
        """The controls ``(b, m)`` (read-only)."""
        return self._controls

    @property
    def durations_s(self) -> FloatArray:
        """Their durations ``(b,)`` [s] (read-only)."""
        return self._durations_s

    def samples(self, state: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The same controls ``(b, m)`` and durations ``(b,)`` at every state."""
        return self.controls, self.durations_s

    def __len__(self) -> int:
        return self.controls.shape[0]


def is_fixed(sampler) -> bool:
    """Whether ``sampler`` gives the same checked controls at every state: an
    :class:`ExplicitSampler` (or a subclass) that keeps :meth:`ExplicitSampler.samples`."""
    return isinstance(sampler, ExplicitSampler) and type(sampler).samples is ExplicitSampler.samples


class GridSampler(ExplicitSampler):
    """The Cartesian product of per-dimension control values (first dimension varies slowest)."""

    def __init__(self, axes: Sequence[Sequence[float]], durations_s: DurationSpec) -> None:
        axes = [np.asarray(a, dtype=float).reshape(-1) for a in axes]
        if not axes or any(a.size == 0 for a in axes):
            raise ConfigError("GridSampler needs at least one non-empty value list per dimension.")
        super().__init__(np.array(list(itertools.product(*axes))), durations_s)


def box_extremes(low: Sequence[float], high: Sequence[float]) -> FloatArray:
    """The ``2^m`` corners and the centre of the control box, ``(2^m + 1, m)``."""
    lo = np.asarray(low, dtype=float)
    hi = np.asarray(high, dtype=float)
    corners = np.array(list(itertools.product(*zip(lo, hi, strict=True))))
    return np.vstack([corners, 0.5 * (lo + hi)])


class HaltonSampler(ExplicitSampler):
    """``count`` low-dispersion Halton points over the box ``[low, high]`` (scipy.stats.qmc).

    Parameters
    ----------
    low, high
        Control box bounds ``(m,)``.
    count
        Number of Halton points.
    durations_s
        Durations (float, ``(b,)`` for the *final* set, or callable on the controls).
    include_extremes
        Prepend the box corners and centre (e.g. fastest, slowest, straight).
    extra_controls
        Further controls ``(e, m)`` always included (prepended after the extremes).
    seed
        Seed of the scrambled sequence (``None``: unscrambled, deterministic).
    """

    def __init__(
        self,
        low: Sequence[float],
        high: Sequence[float],
        count: int,
        durations_s: DurationSpec,
        *,
        include_extremes: bool = True,
        extra_controls=None,
        seed: int | None = None,
    ) -> None:
        from scipy.stats import qmc

        lo = np.asarray(low, dtype=float).reshape(-1)
        hi = np.asarray(high, dtype=float).reshape(-1)
        if lo.shape != hi.shape or not (np.isfinite(lo).all() and np.isfinite(hi).all()):
            raise ConfigError(f"low={lo} and high={hi} must be finite and of equal length.")
        if not (lo <= hi).all():
            raise ConfigError(f"low={lo} must be <= high={hi} in every dimension.")
        if count < 0:
            raise ConfigError(f"count={count!r} must be >= 0.")
        parts = []
        if include_extremes:
            parts.append(box_extremes(lo, hi))
        if extra_controls is not None:
            parts.append(_as_controls(extra_controls))
        if count > 0:
            engine = qmc.Halton(d=lo.size, scramble=seed is not None, seed=seed)
            parts.append(lo + engine.random(count) * (hi - lo))
        if not parts:
            raise ConfigError(
                "HaltonSampler with count=0 needs include_extremes or extra_controls."
            )
        controls = np.unique(np.vstack(parts), axis=0) if include_extremes else np.vstack(parts)
        super().__init__(controls, durations_s)


class StateDependentSampler:
    """Controls computed from the state: ``fn(state (n,)) -> (controls (b, m), durations (b,))``.

    ``b`` may vary with the state (0 is allowed: no admissible control there).
    """

    def __init__(self, fn: Callable[[FloatArray], tuple[FloatArray, FloatArray]]) -> None:
        self.fn = fn

    def samples(self, state: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Controls ``(b, m)`` and durations ``(b,)`` at ``state``."""
        u, d = self.fn(state)
        return np.asarray(u, dtype=float), np.asarray(d, dtype=float)


class FilteredSampler:
    """Keep only the controls of ``base`` for which ``keep(state, controls, durations)`` holds.

    E.g. a power-limit filter: ``keep`` returns ``power_w(controls) <= limit_w`` (``(b,)`` bool).
    Filtered arrays are memoised per (base arrays, mask): while the mask does not change the
    same array objects are returned, which keeps the models' per-control-set caches effective.
    """

    def __init__(
        self,
        base,
        keep: Callable[[FloatArray, FloatArray, FloatArray], np.ndarray],
    ) -> None:
        self.base = base
        self.keep = keep
        self._memo: dict = {}

    def samples(self, state: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The base sampler's controls and durations where ``keep`` is true."""
        u, d = self.base.samples(state)
        mask = np.asarray(self.keep(state, u, d), dtype=bool)
        key = (id(u), id(d), mask.tobytes())
        hit = self._memo.get(key)
        if hit is not None and hit[0] is u and hit[1] is d:
            return hit[2], hit[3]
        uf, df = u[mask], d[mask]
        uf.setflags(write=False)
        df.setflags(write=False)
        if len(self._memo) > 256:
            self._memo.clear()
        self._memo[key] = (u, d, uf, df)
        return uf, df
