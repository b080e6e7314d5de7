"""The Roller-Walker studies of the spec (roller-walker.md section 6) as sweep presets.

Each preset gives value specs (see :func:`locopower.studies.grid.parse_values`) for the swept and
the fixed parameters; parameters it leaves out take the simulation's defaults
(:data:`locopower.sim.api.SKATING_DEFAULTS`: d0 = 0.05 m, theta0 = 0.15 rad, omega = pi rad/s,
phi = pi/2 rad). Ranges the spec leaves open are chosen here and documented. These are the
only definitions of the studies: ``sweep --study NAME`` and the report
(:mod:`locopower.report.sections`) both read them (the report's ``--full`` mode refines them
with :meth:`StudyPreset.axes`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from locopower.errors import ConfigError
from locopower.sim import gait_table

#: Skating parameters, in the column order of sweep tables (from the gait table).
SKATING_PARAMS: tuple[str, ...] = tuple(p.name for p in gait_table.parameters("skating"))
#: Crawl-gait parameters (from the gait table).
CRAWL_PARAMS: tuple[str, ...] = tuple(p.name for p in gait_table.parameters("crawl"))
#: Units of the parameters, for messages (from the gait table).
UNITS: dict[str, str] = gait_table.units()


@dataclass(frozen=True)
class StudyPreset:
    """A named sweep of the spec.

    Parameters
    ----------
    name
        Preset name (``--study NAME``).
    gait
        ``"skating"`` or ``"crawl"``.
    specs
        Parameter -> value spec; omitted skating parameters take the simulation defaults.
    description
        One line for ``--help`` and reports.
    """

    name: str
    gait: str
    specs: Mapping[str, str]
    description: str

    def __post_init__(self) -> None:
        if self.gait not in gait_table.GAITS:
            raise ConfigError(f"preset {self.name!r}: gait {self.gait!r} is not skating or crawl.")
        allowed = {p.name: p for p in gait_table.parameters(self.gait)}
        bad = sorted(set(self.specs) - set(allowed))
        if bad:
            raise ConfigError(f"preset {self.name!r}: unknown parameters {bad}.")
        from locopower.studies.grid import ParameterGrid

        for name, values in ParameterGrid.from_specs(self.specs).axes.items():
            for v in values:  # a preset never needs --extrapolate
                allowed[name].check(v, what=f"preset {self.name!r}: {name}")

    def axes(self, refine: int = 1) -> dict[str, tuple[float, ...]]:
        """The preset's values per parameter (those in ``specs`` only), optionally refined.

        Parameters
        ----------
        refine
            1: the preset as defined (what ``sweep --study NAME`` runs and the report's default
            mode); 2: every swept axis of ``n`` evenly spaced values becomes ``2 n - 1`` values
            over the same range (the report's ``--full`` mode: twice as fine).
        """
        import numpy as np

        from locopower.studies.grid import ParameterGrid

        if refine not in (1, 2):
            raise ConfigError(f"refine={refine!r} must be 1 or 2.")
        axes = ParameterGrid.from_specs(self.specs).axes
        if refine == 1:
            return dict(axes)
        out = {}
        for k, v in axes.items():
            if len(v) > 1:
                v = tuple(float(x) for x in np.linspace(v[0], v[-1], 2 * len(v) - 1))
            out[k] = v
        return out


_PI = repr(math.pi)
_HALF_PI = repr(math.pi / 2)

#: The presets, by name.
STUDIES: dict[str, StudyPreset] = {
    p.name: p
    for p in (
        StudyPreset(
            "map",
            "skating",
            {
                "d0_m": "0.03:0.08:6",
                "theta0_rad": "0.05:0.4:15",
                "omega_radps": _PI,
                "phi_rad": _HALF_PI,
            },
            "study 2: (d0, theta0) map, d0 0.03-0.08 m (6) x theta0 0.05-0.4 rad (15), omega pi",
        ),
        StudyPreset(
            "omega",
            "skating",
            {"d0_m": "0.05", "theta0_rad": "0.15", "omega_radps": "1:10:10", "phi_rad": _HALF_PI},
            "study 3: omega 1-10 rad/s (10 values) at d0 0.05 m, theta0 0.15 rad",
        ),
        StudyPreset(
            "d0",
            "skating",
            {
                "d0_m": "0.02:0.08:10",
                "theta0_rad": "0.15",
                "omega_radps": "3.14",
                "phi_rad": _HALF_PI,
            },
            "study 4: d0 0.02-0.08 m (10 values) at theta0 0.15 rad, omega 3.14 rad/s",
        ),
        StudyPreset(
            "theta0",
            "skating",
            {
                "d0_m": "0.08",
                "theta0_rad": "0.05:0.4:10",
                "omega_radps": "3.14",
                "phi_rad": _HALF_PI,
            },
            "study 4: theta0 0.05-0.4 rad (10 values) at d0 0.08 m, omega 3.14 rad/s",
        ),
        StudyPreset(
            "crawl",
            "crawl",
            {"speed_mps": "0.01:0.12:12"},
            "study 5: crawl gait at speeds 0.01-0.12 m/s (12 values)",
        ),
    )
}


def study_preset(name: str) -> StudyPreset:
    """The preset called ``name``; :class:`ConfigError` listing the choices otherwise."""
    try:
        return STUDIES[name]
    except KeyError:
        raise ConfigError(
            f"--study {name!r} is not a known study; choose one of {sorted(STUDIES)}."
        ) from None


def point_function(
    gait: str = "skating",
    *,
    negative_power: str = "count",
    extrapolate: bool = False,
    params=None,
    robot=None,
    design: bool = False,
    **gait_options: float,
):
    """The simulation's point function for ``gait``, with options bound (picklable).

    Parameters
    ----------
    gait
        ``"skating"`` (:func:`locopower.sim.api.run_skating_point`) or ``"crawl"``
        (:func:`locopower.sim.api.run_crawl_point`).
    negative_power
        Regenerated electrical power counted (``"count"``) or clipped (``"clip"``).
    extrapolate
        Allow parameters outside the simulation's validity range.
    params
        :class:`locopower.sim.params.SimParams` of every run (``None``: the built-in defaults).
        Bound into the returned partial, so it is part of a sweep's settings hash.
    robot
        :class:`locopower.sim.robot.Robot` of every run (``None``: the built-in robot). Bound
        into the partial too (its repr is its name and hash): a results folder of another
        robot has another settings hash.
    design
        The points also hold design parameters (``--robot-param``): the function is
        :func:`locopower.sim.design.run_design_point` on ``robot``.
    gait_options
        Further keywords of the crawl's point function (``lateral_reach_m``,
        ``ride_height_m``); ``None`` values are left out.

    Raises
    ------
    ConfigError
        For an unknown gait.
    """
    import functools

    from locopower.sim import api
    from locopower.sim.design import run_design_point
    from locopower.sim.params import SimParams
    from locopower.sim.robot import builtin_robot

    bound = {"negative_power": negative_power, "extrapolate": extrapolate}
    bound["params"] = params if params is not None else SimParams()
    bound["robot"] = robot if robot is not None else builtin_robot()
    if gait not in ("skating", "crawl"):
        raise ConfigError(f"--gait {gait!r} is not one of 'skating', 'crawl'.")
    if gait == "skating" and gait_options:
        raise ConfigError(f"options {sorted(gait_options)} apply to the crawl gait only.")
    extra = {k: float(v) for k, v in gait_options.items() if v is not None}
    if design:
        return functools.partial(run_design_point, gait=gait, **bound, **extra)
    if gait == "skating":
        return functools.partial(api.run_skating_point, **bound)
    return functools.partial(api.run_crawl_point, **bound, **extra)


def parameter_bounds(gait: str = "skating", robot=None) -> dict[str, tuple[float, float]]:
    """Validity range of each parameter of ``gait`` (:mod:`locopower.sim.gait_table`; for
    ``robot``'s workspace), by name."""
    return gait_table.bounds(gait, robot)


def parameter_defaults(gait: str = "skating", robot=None) -> dict[str, float]:
    """Default value of each parameter of ``gait`` (:mod:`locopower.sim.gait_table`; for
    ``robot``), by name."""
    return gait_table.defaults(gait, robot)
