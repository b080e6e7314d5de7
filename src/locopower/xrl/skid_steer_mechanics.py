"""Contact mechanics of the skid-steer turning model: the tripod geometry, the ICR solve and
the friction terms (equations in :mod:`locopower.xrl.skid_steer`, which builds the power model
on them).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

from locopower.errors import ConfigError

GRAVITY_MPS2 = 9.80665


def _positive(name: str, value: float, *, zero_ok: bool = False) -> None:
    ok = math.isfinite(value) and (value >= 0 if zero_ok else value > 0)
    if not ok:
        raise ConfigError(
            f"{name}={value!r} must be a finite number {'>= 0' if zero_ok else '> 0'}."
        )


@dataclass(frozen=True)
class SkidSteerGeometry:
    """Mass and contact geometry of a hexapod in a tripod gait (defaults: nominal XRL).

    Parameters
    ----------
    mass_kg
        Robot mass ``m`` [kg] (nominal XRL: 8 kg).
    gravity_mps2
        Gravitational acceleration ``g`` [m/s^2].
    half_length_m
        ``l``: fore-aft distance [m] of the front and rear legs' touchdown points from the centre
        of mass (nominal XRL: 0.22 m).
    half_track_m
        ``w``: lateral distance [m] of each side's touchdown line from the centre line (nominal
        XRL: 0.20 m).
    stance_length_m
        ``L``: body travel during one stance [m], ``k_v d_f`` (XRL: 0.16 m/Hz x 0.65).
    sweep_rad
        ``phi_s``: leg sweep during stance [rad] (Buehler clock; XRL 0.785); ``r_leg = L / phi_s``.
    """

    mass_kg: float = 8.0
    gravity_mps2: float = GRAVITY_MPS2
    half_length_m: float = 0.22
    half_track_m: float = 0.20
    stance_length_m: float = 0.104
    sweep_rad: float = 0.785

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            _positive(f"SkidSteerGeometry.{name}", float(value))
        if self.mass_kg > 1e4:
            raise ConfigError(
                f"SkidSteerGeometry.mass_kg={self.mass_kg:g} kg is not a legged robot's mass; "
                "expected 0-1e4 kg (nominal XRL: 8 kg)."
            )

    @property
    def weight_n(self) -> float:
        """``m g`` [N]."""
        return self.mass_kg * self.gravity_mps2

    @property
    def leg_radius_m(self) -> float:
        """``r_leg = L / phi_s`` [m]: stride per radian of stance sweep."""
        return self.stance_length_m / self.sweep_rad

    def tripods(self) -> list[tuple[NDArray, NDArray, NDArray, NDArray]]:
        """The two support tripods: ``(x [m], y [m], load share, side 0=inner/1=outer)``."""
        ll, w = self.half_length_m, self.half_track_m
        a = (np.array([ll, -ll, 0.0]), np.array([w, w, -w]), np.array([0.25, 0.25, 0.5]))
        b = (np.array([0.0, ll, -ll]), np.array([w, -w, -w]), np.array([0.5, 0.25, 0.25]))
        return [(*a, np.array([0, 0, 1])), (*b, np.array([0, 1, 1]))]


#: The XRL's leg length for the stride-per-cycle plausibility check [m]: the leg radius of the
#: Buehler clock's stance sweep, ``r_leg = L / phi_s`` of the nominal geometry (0.104 m over
#: 0.785 rad), see :func:`locopower.plausibility.relative_checks`.
XRL_LEG_LENGTH_M = SkidSteerGeometry().stance_length_m / SkidSteerGeometry().sweep_rad


def shear_factor(z: NDArray[np.float64]) -> NDArray[np.float64]:
    """``g(z) = 1 - (1 - exp(-z)) / z``: stance-mean friction over ``mu N`` (``g(inf) = 1``)."""
    z = np.asarray(z, dtype=float)
    small = z < 1e-4
    with np.errstate(divide="ignore", invalid="ignore"):
        big = np.where(np.isinf(z), 1.0, 1.0 + np.expm1(-z) / np.where(small, 1.0, z))
    zs = np.where(small, z, 0.0)
    return np.where(small, zs / 2 - zs * zs / 6 + zs**3 / 24, big)


def _weights(geom, x, y, n, side, icr, kappa_over_rho):
    """Per-contact ``n g / d``, the slip offsets ``y_s - y_j`` and distances ``d``."""
    dy = icr[:, side] - y  # (k, 3)
    d = np.sqrt(x * x + dy * dy) + 1e-15
    z = d * kappa_over_rho[:, None]
    return n * shear_factor(z) / d, dy, d


def _residual(geom, tri, icr, kor):
    x, y, n, side = tri
    wgt, dy, _ = _weights(geom, x, y, n, side, icr, kor)
    s = np.sum(wgt, axis=1)
    r1 = np.sum(wgt * dy, axis=1) / s
    r2 = np.sum(wgt * (x * x - y * dy), axis=1) / s
    return np.stack([r1, r2], axis=1)


def _elastic_icr(tri) -> NDArray[np.float64]:
    """ICRs of the elastic limit (gentle turns: ``g ~ z / 2``, weights = load shares)."""
    x, y, n, side = tri
    m = np.zeros((2, 2))
    rhs = np.zeros(2)
    for j in range(3):
        m[0, side[j]] += n[j]
        rhs[0] += n[j] * y[j]
        m[1, side[j]] -= n[j] * y[j]
        rhs[1] -= n[j] * (x[j] ** 2 + y[j] ** 2)
    return np.linalg.solve(m, rhs)


def solve_icr(
    geom: SkidSteerGeometry, tri, kappa_over_rho: NDArray[np.float64], *, tol: float = 1e-12
) -> NDArray[np.float64]:
    """ICRs ``(y_i, y_o)`` [m] of one tripod, shape (k, 2), for ``L / (rho K)`` values (k,).

    Damped Newton on the two equilibrium equations (vectorised, finite-difference Jacobian),
    started from the elastic limit.
    """
    kor = np.asarray(kappa_over_rho, dtype=float).reshape(-1)
    icr = np.tile(_elastic_icr(tri), (kor.size, 1))
    h = 1e-7 * geom.half_track_m
    r = _residual(geom, tri, icr, kor)
    for _ in range(60):
        norm = np.max(np.abs(r), axis=1)
        todo = norm > tol * geom.half_track_m
        if not todo.any():
            break
        jac = np.empty((kor.size, 2, 2))
        for k in range(2):
            e = icr.copy()
            e[:, k] += h
            jac[:, :, k] = (_residual(geom, tri, e, kor) - r) / h
        det = jac[:, 0, 0] * jac[:, 1, 1] - jac[:, 0, 1] * jac[:, 1, 0]
        det = np.where(np.abs(det) < 1e-300, 1e-300, det)
        step = np.stack(
            [
                (jac[:, 1, 1] * r[:, 0] - jac[:, 0, 1] * r[:, 1]) / det,
                (-jac[:, 1, 0] * r[:, 0] + jac[:, 0, 0] * r[:, 1]) / det,
            ],
            axis=1,
        )
        step = np.clip(step, -geom.half_track_m, geom.half_track_m)
        lam = np.ones(kor.size)
        for _ in range(20):  # backtrack where the step does not reduce the residual
            trial = icr - lam[:, None] * step
            r_new = _residual(geom, tri, trial, kor)
            worse = todo & (np.max(np.abs(r_new), axis=1) > norm)
            if not worse.any():
                break
            lam = np.where(worse, lam / 2, lam)
        icr = np.where(todo[:, None], trial, icr)
        r = np.where(todo[:, None], r_new, r)
    return icr


_TERMS_CACHE: dict = {}
#: Radius [m] at which a pivot turn (``rho = 0``) is evaluated, as the limit ``rho -> 0+``.
PIVOT_RADIUS_M = 1e-7


def _friction_terms(geom: SkidSteerGeometry, shear_modulus_m: float, rho: NDArray[np.float64]):
    """Longitudinal friction per unit ``mu m g``, ``u_s / v`` and ICRs, each (2, 2, k).

    They depend on the geometry, ``K`` and ``rho`` only (not on ``mu``, ``mu_r``, ``c``), so a
    fit that varies those reuses them (cached per argument set, last 64 kept).
    """
    key = (geom, shear_modulus_m, rho.tobytes())
    hit = _TERMS_CACHE.get(key)
    if hit is not None:
        return hit
    # a pivot turn is the limit rho -> 0+: the foot at its side's ICR sticks (elastic), the
    # others slide (Coulomb); evaluating at 1e-7 m reaches the limit to ~1e-7 relative
    rho_eval = np.where(rho == 0, PIVOT_RADIUS_M, rho)
    kor = geom.stance_length_m / (rho_eval * shear_modulus_m)  # 0 when straight
    fx_all = np.zeros((2, 2, rho.size))
    ratio = np.ones((2, 2, rho.size))
    icr = np.full((2, 2, rho.size), np.inf)
    curved = np.isfinite(rho)
    if curved.any():
        for t, tri in enumerate(geom.tripods()):
            x, y, n, side = tri
            y_s = solve_icr(geom, tri, kor[curved])
            wgt, dy, _ = _weights(geom, x, y, n, side, y_s, kor[curved])
            for s in (0, 1):
                fx_all[t, s, curved] = -np.sum(np.where(side == s, wgt * dy, 0.0), axis=1)
                with np.errstate(divide="ignore", invalid="ignore"):
                    ratio[t, s, curved] = np.where(
                        rho[curved] > 0, 1.0 - y_s[:, s] / rho[curved], np.inf
                    )
                icr[t, s, curved] = y_s[:, s]
    out = (fx_all, ratio, icr)
    for a in out:
        a.setflags(write=False)
    if len(_TERMS_CACHE) >= 64:
        _TERMS_CACHE.pop(next(iter(_TERMS_CACHE)))
    _TERMS_CACHE[key] = out
    return out
