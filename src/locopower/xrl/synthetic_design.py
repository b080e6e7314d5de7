"""What a synthetic XRL experiment is: its design, noise, motor and known truth.

Configuration records of :mod:`locopower.xrl.synthetic` (frozen, validated on construction):
:class:`ExperimentDesign` (which trials), :class:`NoiseSpec` (how noisy), :class:`MotorConstants`
(the made-up motor behind the raw current signal), :class:`SyntheticTruth` (the known model the
logs are drawn from; :func:`physics_truth` for the skid-steer physics one), and
:func:`design_table`, the true gait, speed and radius of every trial of a design.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from locopower.errors import ConfigError
from locopower.xrl.clock import BuehlerGait, TurnPerturbation
from locopower.xrl.kinematics import PUBLISHED_KINEMATICS, KinematicModel
from locopower.xrl.model import XrlModel, published_model
from locopower.xrl.power_model import PowerModel
from locopower.xrl.skid_steer import PhysicsPowerModel
from locopower.xrl.torque import SYNTHETIC_XRL_TORQUE, TorqueModel

__all__ = [
    "MAX_REPEATS",
    "TRUTHS",
    "XRL_FREQUENCIES_HZ",
    "XRL_TURN_GAINS",
    "ExperimentDesign",
    "MotorConstants",
    "NoiseSpec",
    "SyntheticTruth",
    "design_table",
    "physics_truth",
]

XRL_FREQUENCIES_HZ: tuple[float, ...] = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1)
XRL_TURN_GAINS: tuple[float, ...] = (0.0, 0.04, 0.1, 0.2, 0.4, 0.5, 0.6)


@dataclass(frozen=True)
class MotorConstants:
    """Made-up motor of the synthetic XRL leg.

    Parameters
    ----------
    torque_constant_nm_per_a
        Motor torque constant ``K_t`` [N m/A] (at the motor shaft).
    gear_ratio
        Gearbox ratio (dimensionless); leg torque = ``K_t * gear * I``.
    resistance_ohm
        Phase-to-phase resistance ``R`` [ohm].
    """

    torque_constant_nm_per_a: float = 0.05
    gear_ratio: float = 18.0
    resistance_ohm: float = 0.3

    def __post_init__(self) -> None:
        if not (self.torque_constant_nm_per_a > 0 and self.gear_ratio > 0):
            raise ConfigError("MotorConstants: torque constant and gear ratio must be > 0.")
        if not (self.resistance_ohm >= 0):
            raise ConfigError(
                f"MotorConstants.resistance_ohm={self.resistance_ohm:g} must be >= 0."
            )

    @property
    def amps_per_leg_nm(self) -> float:
        """Current per unit leg torque, ``1 / (K_t gear)`` [A/(N m)]."""
        return 1.0 / (self.torque_constant_nm_per_a * self.gear_ratio)


#: Cap on the trials per (frequency, turn gain) combination of a synthetic experiment.
MAX_REPEATS = 1000


@dataclass(frozen=True)
class ExperimentDesign:
    """Which trials the synthetic experiment runs.

    Parameters
    ----------
    frequencies_hz, turn_gains
        Every combination is run ``repeats`` times.
    repeats
        Trials per combination (>= 1).
    straight_as_inf
        Log ``t_g = 0`` trials as straight (``turn_radius_m = inf``, power and torque at the
        models' straight limit) instead of at ``rho(0)``.
    turn_directions
        Cycled over the repeats of each combination (``("left", "right")`` alternates).
    """

    frequencies_hz: tuple[float, ...] = XRL_FREQUENCIES_HZ
    turn_gains: tuple[float, ...] = XRL_TURN_GAINS
    repeats: int = 1
    straight_as_inf: bool = False
    turn_directions: tuple[str, ...] = ("left",)

    def __post_init__(self) -> None:
        if not (isinstance(self.repeats, int) and 1 <= self.repeats <= MAX_REPEATS):
            raise ConfigError(
                f"repeats={self.repeats} must be an integer in [1, {MAX_REPEATS}] (CLI: "
                "--repeats); more trials per combination add nothing a fit can use."
            )
        if not self.frequencies_hz or not self.turn_gains:
            raise ConfigError("ExperimentDesign needs at least one frequency and one turn gain.")
        for d in self.turn_directions:
            if d not in ("left", "right"):
                raise ConfigError(f"turn direction {d!r} must be 'left' or 'right'.")


@dataclass(frozen=True)
class NoiseSpec:
    """Noise of the synthetic logs (standard deviations).

    Parameters
    ----------
    speed_pct, radius_pct
        Camera-tracking error of measured speed and radius [% of truth].
    power_pct, torque_pct
        Trial-to-trial scatter of side power and torque [% of truth].
    unstable_inner_radius_m, unstable_inner_factor
        Below this true radius [m] the inner torque scatter is multiplied by this factor.
    torque_sample_nm, angular_velocity_sample_radps, current_sample_a
        White noise on each raw sample [N m], [rad/s], [A].
    """

    speed_pct: float = 2.0
    radius_pct: float = 3.0
    power_pct: float = 3.0
    torque_pct: float = 3.0
    unstable_inner_radius_m: float = 2.14
    unstable_inner_factor: float = 3.0
    torque_sample_nm: float = 0.05
    angular_velocity_sample_radps: float = 0.05
    current_sample_a: float = 0.05

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not (np.isfinite(value) and value >= 0):
                raise ConfigError(f"NoiseSpec.{name}={value!r} must be finite and >= 0.")

    @classmethod
    def none(cls) -> NoiseSpec:
        """Noise-free logs (the truth exactly, up to raw-signal sampling error)."""
        return cls(0.0, 0.0, 0.0, 0.0, 2.14, 1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class SyntheticTruth:
    """The known model the synthetic logs are drawn from (defaults: see module docstring)."""

    kinematics: KinematicModel = PUBLISHED_KINEMATICS
    power: PowerModel = field(default_factory=lambda: published_model().power)
    torque: TorqueModel = SYNTHETIC_XRL_TORQUE
    motor: MotorConstants = MotorConstants()
    duty_factor: float = 0.65
    offset_rad: float = -0.314
    sweep_rad: float = 0.785
    perturbation: TurnPerturbation = field(default_factory=TurnPerturbation)

    def gait(self, frequency_hz: float, turn_gain: float, turn_direction: str) -> BuehlerGait:
        return BuehlerGait(
            frequency_hz,
            turn_gain,
            self.duty_factor,
            self.offset_rad,
            self.sweep_rad,
            self.perturbation,
            turn_direction,  # type: ignore[arg-type]
        )

    def model(self) -> XrlModel:
        """The truth as an :class:`XrlModel` (torque included), marked synthetic."""
        physics = isinstance(self.power, PhysicsPowerModel)
        return XrlModel(
            kinematics=self.kinematics,
            power=self.power,
            name="XRL synthetic truth (physics)" if physics else "XRL synthetic truth",
            synthetic=True,
            source="locopower.xrl.synthetic.SyntheticTruth",
            # the physics model's torque is its own (power.side_torques_nm)
            torque=None if isinstance(self.torque, PhysicsPowerModel) else self.torque.to_dict(),
            meta={"motor": self.motor.__dict__, **({"truth": "physics"} if physics else {})},
        )


def physics_truth(model: PhysicsPowerModel | None = None) -> SyntheticTruth:
    """A truth whose side power and torque come from the skid-steer physics model
    (:mod:`locopower.xrl.skid_steer`; default parameters made up, see
    :class:`~locopower.xrl.skid_steer.SkidSteerParameters`), kinematics as published."""
    phys = model or PhysicsPowerModel(
        speed_range_mps=PUBLISHED_KINEMATICS.speed_range_mps,
        radius_range_m=PUBLISHED_KINEMATICS.radius_range_m,
    )
    return SyntheticTruth(power=phys, torque=phys)


#: Truth families of ``synth-logs --truth``.
TRUTHS: tuple[str, ...] = ("empirical", "physics")


def design_table(design: ExperimentDesign, truth: SyntheticTruth) -> pd.DataFrame:
    """True gait, speed [m/s] and radius [m] of every trial of ``design``."""
    rows = []
    for f in design.frequencies_hz:
        for g in design.turn_gains:
            for r in range(design.repeats):
                straight = design.straight_as_inf and g == 0
                rows.append(
                    {
                        "f_hz": float(f),
                        "turn_gain": float(g),
                        "turn_direction": design.turn_directions[r % len(design.turn_directions)],
                        "true_speed_mps": float(truth.kinematics.speed_mps(f)),
                        "true_turn_radius_m": np.inf
                        if straight
                        else float(truth.kinematics.turn_radius_m(g)),
                    }
                )
    out = pd.DataFrame(rows)
    out.insert(0, "trial", np.arange(len(out)))
    return out
