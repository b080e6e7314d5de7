"""A physics-based turning model of a skid-steered hexapod (the analytical model the XRL paper
asked for).

The mechanics are those of a skid-steered wheeled vehicle in steady curvilinear motion (Yu,
Chuy, Collins and Hollis, "Analysis and experimental verification for dynamic modeling of a
skid-steered wheeled vehicle", IEEE T-RO 26(2), 2010, and "Dynamic modeling and power modeling
of robotic skid-steered wheeled vehicles", in Mobile Robots - Current Trends, InTech, 2011),
applied to the ground contacts of a tripod gait. Written from the equations, quasi-static (the
centripetal force ``m v^2 / rho`` is neglected, as in the papers' steady-state analysis).

Geometry (body frame, ``x`` forward, ``y`` towards the turn centre, origin at the centre of mass):
legs touch down at ``x in {+l, 0, -l}`` on the lines ``y = +w`` (inner side) and ``y = -w``
(outer side). A tripod stands on two legs of one side (``x = +-l``, a quarter of the weight each)
and the middle leg of the other (half the weight): static balance of a tripod whose centre of
mass is at the origin. The two tripods alternate, each half a cycle (double support neglected).

Kinematics: the body moves at speed ``v`` with yaw rate ``Omega = v / rho``. Each side's legs
drive their feet backwards at the side's stride speed ``u_s``; a foot at ``(x_j, y_j)`` then slides
over the ground at ``Omega (y_s - y_j, x_j)``, where ``y_s = (v - u_s) / Omega`` is the side's
instantaneous centre of rotation (ICR, on the lateral axis by the fore-aft symmetry of a tripod).

Contact friction (the shear-stress law of Yu et al., ``tau = p mu (1 - exp(-j / K))``): a foot's
shear displacement grows with its slip during stance, ``j = Omega d_j t``, ``d_j`` its distance to
its side's ICR, over the stance time ``t_s = L / v`` (``L``: body travel per stance). Averaged over
the stance the friction force is ``mu N_j g(z_j)``, ``z_j = Omega d_j t_s / K = d_j L / (rho K)``,
``g(z) = 1 - (1 - exp(-z)) / z``, directed against the slip. ``g -> z / 2`` for gentle turns
(elastic: lateral force ~ 1 / rho, zero when straight) and ``g -> 1`` (Coulomb) for tight ones.

Equilibrium: longitudinal force ``sum f_x = 0`` and yaw moment ``sum (x f_y - y f_x) = 0`` fix the
two ICRs ``y_i, y_o`` (lateral force balance holds by symmetry). Each leg also pays the stride
resistance ``mu_r N_j`` (the legged counterpart of rolling resistance). Per side:

    traction  F_s = mu_r m g / 2 + sum_{j in s} f_{x,j}              [N]
    torque    tau_s = r_leg F_s                                      [N m]  (cycle-mean sum)
    power     P_s = |F_s u_s| + c tau_s^2,  u_s = v (1 - y_s / rho)   [W]

``r_leg = L / phi_s`` is the lever from leg angle to stride (the Buehler clock: a stance sweeps
``phi_s`` while the body travels ``L``), so ``u_s / r_leg`` is the side's stance angular speed; the
copper loss ``c tau^2`` stands for ``I^2 R`` with ``I ~ tau``. Hence ``P_s = A_s(rho) v + B_s(rho)``
with ``A_s, B_s >= 0``: straight motion costs only the resistance term (``A = mu_r m g / 2`` per
side), every turn radius down to a pivot turn (``rho -> 0+``: the sliding feet at Coulomb
friction, a foot at its side's ICR sticking; finite torque and finite power per unit yaw rate)
is defined, and no straight-motion choice is needed.

As Yu et al. found for wheeled skid-steered vehicles, the outer side's torque grows as the
radius shrinks while the inner side's falls (it brakes: the friction tractions of the two sides
cancel, so ``tau_i + tau_o = r_leg mu_r m g`` at every radius); the model's power counts a
braking side's ``|F u|`` as spent (no regeneration). Logs in which the inner torque rises in
tight turns (the XRL's) show a cost this mechanism does not explain.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from locopower.errors import ConfigError
from locopower.xrl.kinematics import check_within
from locopower.xrl.power_model import SidePowerSums
from locopower.xrl.skid_steer_mechanics import (
    GRAVITY_MPS2,
    PIVOT_RADIUS_M,
    XRL_LEG_LENGTH_M,
    SkidSteerGeometry,
    _friction_terms,
    _positive,
    shear_factor,
    solve_icr,
)

__all__ = [
    "GRAVITY_MPS2",
    "KIND",
    "PARAMETER_INFO",
    "PIVOT_RADIUS_M",
    "XRL_LEG_LENGTH_M",
    "PhysicsPowerModel",
    "SideMechanics",
    "SkidSteerGeometry",
    "SkidSteerParameters",
    "shear_factor",
    "solve_icr",
]

KIND = "physics-skid-steer"


@dataclass(frozen=True)
class SkidSteerParameters:
    """The fitted (terrain- and robot-dependent) parameters.

    The defaults are made up (nothing of the kind is published for the XRL): the truth of
    ``locopower synth-logs --truth physics``, chosen plausible for rubber feet on vinyl.

    Parameters
    ----------
    resistance_coefficient
        ``mu_r``: stride resistance per unit weight (dimensionless; the legged counterpart of
        the rolling-resistance coefficient; straight-line energy per metre is ``mu_r m g``).
    friction_coefficient
        ``mu``: Coulomb friction coefficient of the feet on the ground (dimensionless).
    shear_modulus_m
        ``K``: shear deformation modulus [m] of the law ``mu p (1 - exp(-j / K))``; the slip at
        which friction reaches 63 % of ``mu N``.
    copper_loss_w_per_nm2
        ``c``: copper loss per squared side torque [W/(N m)^2] (``R / (K_t G)^2`` lumped).
    """

    resistance_coefficient: float = 1.0
    friction_coefficient: float = 0.7
    shear_modulus_m: float = 0.005
    copper_loss_w_per_nm2: float = 0.02

    def __post_init__(self) -> None:
        _positive("resistance_coefficient", self.resistance_coefficient, zero_ok=True)
        _positive("friction_coefficient", self.friction_coefficient, zero_ok=True)
        _positive("shear_modulus_m", self.shear_modulus_m)
        _positive("copper_loss_w_per_nm2", self.copper_loss_w_per_nm2, zero_ok=True)


#: What each parameter means and its unit (for reports and ``fit`` output).
PARAMETER_INFO: dict[str, tuple[str, str]] = {
    "resistance_coefficient": ("mu_r", "stride resistance per unit weight [-]"),
    "friction_coefficient": ("mu", "foot-ground friction coefficient [-]"),
    "shear_modulus_m": ("K", "shear deformation modulus [m]"),
    "copper_loss_w_per_nm2": ("c", "copper loss per squared side torque [W/(N m)^2]"),
    "leg_radius_m": ("r_leg", "torque per unit stride force [m]"),
}


@dataclass(frozen=True)
class SideMechanics:
    """Per-side cycle means at some turn radii (arrays of shape (k,), inner then outer).

    Attributes
    ----------
    traction_n
        ``F_s / (m g)`` per tripod, shape (2 tripods, 2 sides, k): stride force over weight.
    stride_speed_ratio
        ``u_s / v`` per tripod, shape (2, 2, k) (``inf`` when ``rho = 0``: a pivot turn).
    icr_m
        ``(y_i, y_o)`` per tripod [m], shape (2, 2, k).
    """

    traction_n: NDArray[np.float64]
    stride_speed_ratio: NDArray[np.float64]
    icr_m: NDArray[np.float64]


@dataclass(frozen=True)
class PhysicsPowerModel(SidePowerSums):
    """Skid-steer power model of a hexapod (module docstring), a drop-in for ``PowerModel``.

    Parameters
    ----------
    params
        Fitted parameters.
    geometry
        Mass and contact geometry.
    leg_radius_m
        Torque per unit stride force [m]; ``None``: the clock's ``L / phi_s``.
    speed_range_mps
        Speeds [m/s] the parameters were fitted on (the resistance coefficient is only known
        there; outside it refuses unless ``extrapolate``).
    radius_range_m
        Turn radii [m] the parameters were fitted on (information only: the mechanics hold for
        every radius, straight and pivot included).
    uncertainty
        Standard errors and correlations of the fit (information, written to the file).
    """

    params: SkidSteerParameters = SkidSteerParameters()
    geometry: SkidSteerGeometry = field(default_factory=SkidSteerGeometry)
    leg_radius_m: float | None = None
    speed_range_mps: tuple[float, float] = (0.08, 0.176)
    radius_range_m: tuple[float, float] = (1.198, 14.68)
    uncertainty: dict | None = None

    #: no straight-motion choice: the mechanics have straight motion (``rho = inf``) exactly
    straight: str = "exact"

    def __post_init__(self) -> None:
        v0, v1 = self.speed_range_mps
        if not (0 < v0 < v1 < np.inf):
            raise ConfigError(f"speed_range_mps={self.speed_range_mps} must be 0 < min < max.")
        if self.leg_radius_m is not None:
            _positive("leg_radius_m", float(self.leg_radius_m))
        if self.straight != "exact":
            raise ConfigError(
                f"straight={self.straight!r}: the physics model has straight motion exactly; "
                "it takes no straight-motion choice."
            )

    kind = KIND

    @property
    def lever_m(self) -> float:
        return self.geometry.leg_radius_m if self.leg_radius_m is None else self.leg_radius_m

    def with_straight(self, straight: str) -> PhysicsPowerModel:
        """The same model: straight motion is exact in the mechanics (no choice to make)."""
        return self

    def with_params(self, **kw: Any) -> PhysicsPowerModel:
        return replace(self, params=replace(self.params, **kw))

    # --- mechanics -----------------------------------------------------------------------------
    def mechanics(self, turn_radius_m: ArrayLike) -> SideMechanics:
        """Tractions, stride speeds and ICRs at radii ``rho`` [m] (flattened; ``0 <= rho <= inf``;
        ``0`` is a pivot turn, ``inf`` straight)."""
        rho = np.asarray(turn_radius_m, dtype=float).reshape(-1)
        if np.any(~(rho >= 0)):
            raise ConfigError(f"turn_radius_m={rho[~(rho >= 0)][0]:g} m must be >= 0 or inf.")
        p = self.params
        fx, ratio, icr = _friction_terms(self.geometry, p.shear_modulus_m, rho)
        traction = p.friction_coefficient * fx + 0.5 * p.resistance_coefficient
        return SideMechanics(traction, ratio, icr)

    def side_coefficients(
        self, turn_radius_m: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(A, B)`` of ``P_s = A_s v + B_s``, each shape (2 sides, k): A [W/(m/s)], B [W].

        Not defined at a pivot turn (``rho = 0``): use :meth:`pivot_side_powers_w`.
        """
        mech = self.mechanics(turn_radius_m)
        if np.any(np.isinf(mech.stride_speed_ratio)):
            raise ConfigError(
                "turn_radius_m=0 is a pivot turn: power there is per unit yaw rate; use "
                "pivot_side_powers_w(yaw_rate_rps)."
            )
        mg = self.geometry.weight_n
        a = mg * np.mean(np.abs(mech.traction_n * mech.stride_speed_ratio), axis=0)
        tau = self.lever_m * mg * mech.traction_n
        b = self.params.copper_loss_w_per_nm2 * np.mean(tau * tau, axis=0)
        return a, b

    def side_torques_nm(
        self, turn_radius_m: ArrayLike, *, extrapolate: bool = True
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Cycle-mean summed torque [N m] of the inner and outer legs at ``rho`` [m] (any shape,
        ``0`` = pivot turn, ``inf`` = straight). Defined for every radius (``extrapolate`` is
        accepted for the ``TorqueModel`` interface and has no effect)."""
        rho = np.asarray(turn_radius_m, dtype=float)
        mech = self.mechanics(rho)
        tau = self.lever_m * self.geometry.weight_n * np.mean(mech.traction_n, axis=0)
        return tau[0].reshape(rho.shape), tau[1].reshape(rho.shape)

    def pivot_side_powers_w(self, yaw_rate_rps: float) -> tuple[float, float]:
        """Inner and outer power [W] of a pivot turn (``v = 0``) at yaw rate ``Omega`` [rad/s]:
        the feet slide about the side ICRs at ``Omega |y_s|`` under Coulomb friction."""
        om = float(yaw_rate_rps)
        _positive("yaw_rate_rps", abs(om), zero_ok=True)
        mech = self.mechanics([0.0])
        mg = self.geometry.weight_n
        speed = np.abs(om * mech.icr_m[..., 0])  # (tripod, side)
        f = mech.traction_n[..., 0]
        tau = self.lever_m * mg * f
        p = mg * np.abs(f) * speed + self.params.copper_loss_w_per_nm2 * tau * tau
        return float(np.mean(p[:, 0])), float(np.mean(p[:, 1]))

    # --- the PowerModel interface ---------------------------------------------------------------
    def side_powers_w(
        self,
        speed_mps: ArrayLike,
        turn_radius_m: ArrayLike,
        *,
        extrapolate: bool = False,
        allow_negative: bool = False,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Inner and outer power [W] at speed ``v`` [m/s] and turn radius ``rho`` [m] (> 0 or
        ``inf``). Raises :class:`OutOfValidityRangeError` for speeds outside the fitted range
        unless ``extrapolate``; every radius is physical. ``allow_negative`` is accepted for the
        ``PowerModel`` interface (the power is never negative)."""
        from locopower.xrl.power_model import _check_domain

        v, rho = np.broadcast_arrays(
            np.asarray(speed_mps, dtype=float), np.asarray(turn_radius_m, dtype=float)
        )
        _check_domain(v, rho)
        check_within("speed_mps", v, *self.speed_range_mps, "m/s", extrapolate)
        uniq, inv = np.unique(rho.reshape(-1), return_inverse=True)
        a, b = self.side_coefficients(uniq)
        vv = v.reshape(-1)
        p_i = (a[0][inv] * vv + b[0][inv]).reshape(v.shape)
        p_o = (a[1][inv] * vv + b[1][inv]).reshape(v.shape)
        from locopower.plausibility import MAX_POWER_W, check_plausible

        for side, p in (("inner", p_i), ("outer", p_o)):
            check_plausible(f"power_{side}_w", p, MAX_POWER_W, "W", where="model prediction")
        return p_i, p_o

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": KIND,
            "parameters": asdict(self.params),
            "geometry": asdict(self.geometry),
            "leg_radius_m": self.leg_radius_m,
            "speed_range_mps": list(self.speed_range_mps),
            "radius_range_m": list(self.radius_range_m),
            "uncertainty": self.uncertainty,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> PhysicsPowerModel:
        try:
            return cls(
                params=SkidSteerParameters(**{k: float(v) for k, v in d["parameters"].items()}),
                geometry=SkidSteerGeometry(**{k: float(v) for k, v in d["geometry"].items()}),
                leg_radius_m=None if d.get("leg_radius_m") is None else float(d["leg_radius_m"]),
                speed_range_mps=tuple(float(x) for x in d["speed_range_mps"]),
                radius_range_m=tuple(float(x) for x in d["radius_range_m"]),
                uncertainty=d.get("uncertainty"),
            )
        except KeyError as exc:
            raise ConfigError(f"physics power model is missing key {exc.args[0]!r}.") from None
        except TypeError as exc:
            raise ConfigError(f"physics power model has an unknown or bad key ({exc}).") from None

    def describe(self) -> str:
        """One line with the parameters and their units."""
        p = self.params
        return (
            f"mu_r = {p.resistance_coefficient:.4g}, mu = {p.friction_coefficient:.4g}, "
            f"K = {p.shear_modulus_m:.4g} m, c = {p.copper_loss_w_per_nm2:.4g} W/(N m)^2, "
            f"r_leg = {self.lever_m:.4g} m (m = {self.geometry.mass_kg:g} kg, "
            f"l = {self.geometry.half_length_m:g} m, w = {self.geometry.half_track_m:g} m, "
            f"L = {self.geometry.stance_length_m:.4g} m)"
        )
