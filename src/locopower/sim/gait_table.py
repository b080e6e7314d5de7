"""The gait parameters of the Roller-Walker simulation, in one table.

Each parameter's name (with its unit), unit, default, validity range and description are
written once, in :data:`GAIT_PARAMETERS`. The simulation's checks
(:func:`locopower.sim.api.resolve_skating_point`, :func:`locopower.sim.api.run_crawl_point`),
the sweep presets' checks (:mod:`locopower.studies.presets`) and the command-line options with
their help texts (``simulate``, ``sweep``, ``optimize``: :mod:`locopower.cli._sim_options`) are
all made from it, so a range or a default is changed here and nowhere else.

Ranges (inclusive): d0 within the hardware's 0.08 m workspace, theta0 within the +-0.4 rad
steering range, omega from 0.5 rad/s (slower gaits need minutes of simulated time per point) up
to 4 pi rad/s (2 Hz; the servo and the contact model are not validated beyond), phi one full
turn; the crawl's commanded speed 0.01-0.12 m/s (spec study 5). ``d0 = 0`` or ``theta0 = 0``
run (the robot does not propel itself: speed ~0, epsilons NaN, steady_state False).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from locopower.errors import ConfigError, OutOfValidityRangeError

if TYPE_CHECKING:
    from locopower.sim.robot import Robot

__all__ = [
    "GAITS",
    "GAIT_PARAMETERS",
    "GaitParameter",
    "bounds",
    "defaults",
    "for_robot",
    "parameter",
    "parameters",
    "units",
]

#: The gaits of the simulation.
GAITS: tuple[str, ...] = ("skating", "crawl")


@dataclass(frozen=True)
class GaitParameter:
    """One gait parameter: what it is, its unit, default and validity range.

    Parameters
    ----------
    name
        Keyword and column name, ending in its unit (``"d0_m"``); the option is ``--d0-m``.
    gait
        The gait it belongs to (one of :data:`GAITS`).
    unit
        Unit for messages and help (``"m"``, ``"rad"``, ``"rad/s"``, ``"m/s"``).
    default
        Value used when none is given [unit].
    low, high
        Validity range [unit], inclusive; outside it a value is refused unless extrapolating.
    description
        What it is, for help texts (``"reach amplitude d0"``).
    positive
        The value must be > 0 even when extrapolating (a frequency, a speed).
    """

    name: str
    gait: str
    unit: str
    default: float
    low: float
    high: float
    description: str
    positive: bool = False

    def __post_init__(self) -> None:
        if self.gait not in GAITS:
            raise ConfigError(f"gait parameter {self.name!r}: gait {self.gait!r} not in {GAITS}.")
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise ConfigError(f"gait parameter {self.name!r}: range [{self.low}, {self.high}].")
        if not (self.low <= self.default <= self.high):
            raise ConfigError(
                f"gait parameter {self.name!r}: default {self.default} outside "
                f"[{self.low}, {self.high}]."
            )
        if self.positive and self.low <= 0:
            raise ConfigError(f"gait parameter {self.name!r}: a positive range starts above 0.")

    @property
    def option(self) -> str:
        """The command-line option, ``--d0-m`` for ``d0_m``."""
        return "--" + self.name.replace("_", "-")

    @property
    def label(self) -> str:
        """``"Reach amplitude d0 [m]"``: the description with its unit, for help texts."""
        return f"{self.description[0].upper()}{self.description[1:]} [{self.unit}]"

    def range_text(self) -> str:
        """``"[0, 0.08] m"``."""
        return f"[{self.low:g}, {self.high:g}] {self.unit}"

    def check(self, value: object, *, extrapolate: bool = False, what: str = "") -> float:
        """``value`` as a float inside the validity range.

        Parameters
        ----------
        value
            The value given (a number or its text).
        extrapolate
            Accept a finite value outside the range (a positive parameter stays > 0).
        what
            How the value is named in messages (default ``name``: ``"d0_m"``; a command
            passes its option, ``"--d0-m"``).

        Raises
        ------
        ConfigError
            For a value that is not a finite number (or not > 0 where it must be).
        OutOfValidityRangeError
            For a value outside the range, unless ``extrapolate``.
        """
        what = what or self.name
        try:
            v = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise ConfigError(f"{what}={value!r} is not a number.") from None
        if not math.isfinite(v):
            raise ConfigError(f"{what}={value!r} must be finite.")
        if self.positive and v <= 0:
            raise ConfigError(f"{what}={v:g} {self.unit} must be > 0.")
        if not extrapolate and not (self.low <= v <= self.high):
            fix = "--extrapolate" if what.startswith("--") else "extrapolate=True (--extrapolate)"
            raise OutOfValidityRangeError(
                f"{what}={v:g} {self.unit} is outside the {self.gait} gait's validity range "
                f"{self.range_text()}; choose a value inside it, or pass {fix} to simulate "
                "anyway."
            )
        return v


#: The table: every gait parameter of the simulation, skating's in the column order of sweeps.
GAIT_PARAMETERS: tuple[GaitParameter, ...] = (
    GaitParameter("d0_m", "skating", "m", 0.05, 0.0, 0.08, "reach amplitude d0"),
    GaitParameter("theta0_rad", "skating", "rad", 0.15, 0.0, 0.4, "steering amplitude theta0"),
    GaitParameter(
        "omega_radps", "skating", "rad/s", math.pi, 0.5, 4 * math.pi,
        "oscillation frequency omega", positive=True,
    ),
    GaitParameter(
        "phi_rad", "skating", "rad", math.pi / 2, -math.pi, math.pi,
        "phase phi between reach and steering",
    ),
    GaitParameter(
        "speed_mps", "crawl", "m/s", 0.06, 0.01, 0.12, "commanded crawl speed", positive=True
    ),
)  # fmt: skip

_BY_NAME = {p.name: p for p in GAIT_PARAMETERS}


def parameters(gait: str | None = None) -> tuple[GaitParameter, ...]:
    """The parameters of ``gait`` (all of them for ``None``), in table order."""
    if gait is not None and gait not in GAITS:
        raise ConfigError(f"--gait {gait!r} is not one of {', '.join(map(repr, GAITS))}.")
    return tuple(p for p in GAIT_PARAMETERS if gait is None or p.gait == gait)


def parameter(name: str) -> GaitParameter:
    """The parameter called ``name``; :class:`ConfigError` listing the names otherwise."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise ConfigError(
            f"unknown gait parameter {name!r}; expected one of {list(_BY_NAME)}."
        ) from None


def for_robot(p: GaitParameter, robot: Robot | None) -> GaitParameter:
    """``p`` with the range the robot's workspace allows: the skating reach amplitude up to
    ``reach_span_m / 2``, the steering amplitude up to ``min(0.4 rad, yaw_limit_rad)`` (0.4 rad:
    the steering the model is validated for); the built-in robot's are the table's."""
    if robot is None:
        return p
    if p.name == "d0_m":
        high = robot.d0_max_m
    elif p.name == "theta0_rad":
        high = min(p.high, robot.yaw_limit_rad)
    else:
        return p
    return replace(p, high=high, default=min(p.default, high))


def defaults(gait: str, robot: Robot | None = None) -> dict[str, float]:
    """Default value of each parameter of ``gait`` (for ``robot``), by name."""
    return {p.name: for_robot(p, robot).default for p in parameters(gait)}


def bounds(gait: str, robot: Robot | None = None) -> dict[str, tuple[float, float]]:
    """Validity range ``(low, high)`` of each parameter of ``gait`` (for ``robot``: see
    :func:`for_robot`), by name."""
    return {p.name: (for_robot(p, robot).low, for_robot(p, robot).high) for p in parameters(gait)}


def units() -> dict[str, str]:
    """Unit of every gait parameter, by name."""
    return {p.name: p.unit for p in GAIT_PARAMETERS}
