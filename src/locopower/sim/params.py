"""The simulation's uncertain physics in one frozen, picklable object: :class:`SimParams`.

A :class:`SimParams` holds what the spec does not fix and a user may want to change or calibrate:
the wheel's lateral (axle-direction) contact law and its parameters, the gear model of the joint
drives, the integration step and the integrator, and overrides of the robot's calibratable drive
values (rotor inertia, gear efficiencies: ``None``, the default, keeps the robot file's;
:func:`locopower.sim.params.resolve_drive`). Its defaults are the values calibrated to the
shipped hardware measurement (``locopower/data/roller_walker_calibrated.json``, written by
``locopower calibrate``, with its provenance; the built-in robot file holds the calibrated
rotor inertia); :func:`load_params_file` reads the same format (``--params FILE`` on the CLI).

Lateral laws (``lateral_law``), applied along the horizontal axle direction at the floor point
under each hub (see :mod:`locopower.sim.lateral`):

* ``"slip-angle"`` (default): cornering stiffness per unit load,
  ``F = -clip(c_a F_z v_axle / max(|v_roll|, v_min), +-mu_n F_z)``; rate-independent like
  Coulomb friction (``c_a`` in 1/rad);
* ``"fds"``: ODE's force-dependent slip, ``F = -clip(v_axle / k, +-mu_n F_z)`` (``k`` in m/s per
  N, 0.001 in the original simulator);
* ``"rigid"``: MuJoCo's elliptic Coulomb cone on a sphere tyre, laterally rigid below the cone
  (the model before these laws; kept for comparison).

Gear models (``gear_model``, see :mod:`locopower.sim.motor`): ``"coulomb"`` (default; forward
efficiency ``eta_forward``, back-drive efficiency ``eta_back = max(0, 2 - 1/eta_forward)`` unless
given; both the robot's unless overridden here) or ``"constant"`` (the spec's constant
efficiency in both directions).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, fields, replace
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from locopower.errors import ConfigError

if TYPE_CHECKING:
    from locopower.sim.robot import Robot

LATERAL_LAWS: tuple[str, ...] = ("slip-angle", "fds", "rigid")
GEAR_MODELS: tuple[str, ...] = ("coulomb", "constant")
#: Integrators usable with the split ``mj_step1`` / force / ``mj_step2`` loop (not RK4).
INTEGRATORS: tuple[str, ...] = ("implicitfast", "implicit", "Euler")

#: Package data file holding the calibrated defaults and their provenance.
CALIBRATED_FILE = "roller_walker_calibrated.json"


def _read_calibrated() -> dict[str, Any]:
    text = resources.files("locopower").joinpath(f"data/{CALIBRATED_FILE}").read_text()
    return json.loads(text)


_CAL = _read_calibrated()["params"]


#: Range of each positive parameter [its unit]: orders of magnitude around any real value, so
#: that 1e-300 or 1e300 (a unit slip, a typo) is refused rather than simulated.
_POSITIVE_RANGES: dict[str, tuple[float, float]] = {
    "cornering_stiffness_per_rad": (1e-3, 1e3),
    "fds_k_mps_per_n": (1e-9, 10.0),
    "slip_v_min_mps": (1e-4, 10.0),
    "rotor_inertia_kgm2": (1e-12, 1.0),
}


def _finite_positive(name: str, value: float, unit: str) -> None:
    from locopower.numbers import check_number

    low, high = _POSITIVE_RANGES[name]
    fix = f"Give it in the --params file or as --{name.replace('_', '-')}."
    check_number(value, name, low=low, high=high, unit=unit, parse_text=False, fix=fix)


@dataclass(frozen=True)
class SimParams:
    """Contact law, gear model, rotor inertia and integration settings of a simulation.

    Parameters
    ----------
    lateral_law
        ``"slip-angle"``, ``"fds"`` or ``"rigid"`` (see the module docstring).
    cornering_stiffness_per_rad
        ``c_a`` of the slip-angle law [1/rad]: lateral force per unit load per radian of slip
        angle, below saturation.
    fds_k_mps_per_n
        ``k`` of the FDS law [m/s per N]: sideways slip speed per newton of lateral force.
    slip_v_min_mps
        Rolling speed below which the slip-angle law uses ``v_min`` instead of ``|v_roll|``
        [m/s] (keeps the law finite for a wheel at rest).
    gear_model
        ``"coulomb"`` or ``"constant"``.
    eta_forward
        Override of the robot's gear efficiency when the motor drives the load (``None``: the
        robot file's ``gears.eta_forward``, 0.5 for the built-in robot: the spec's eta_g).
    eta_back
        Override of the back-drive efficiency of the ``coulomb`` model (``None``: the robot's
        ``gears.eta_back``, itself ``None`` meaning ``max(0, 2 - 1/eta_forward)``).
    rotor_inertia_kgm2
        Override of the robot's motor rotor inertia [kg m^2] (``None``: the robot file's
        ``motor.rotor_inertia_kgm2``); the joint armature is ``J * xi_g**2``.
    timestep_s
        Integration step [s].
    integrator
        MuJoCo integrator: ``"implicitfast"``, ``"implicit"`` or ``"Euler"``.
    """

    lateral_law: str = _CAL["lateral_law"]
    cornering_stiffness_per_rad: float = _CAL["cornering_stiffness_per_rad"]
    fds_k_mps_per_n: float = _CAL["fds_k_mps_per_n"]
    slip_v_min_mps: float = _CAL["slip_v_min_mps"]
    gear_model: str = _CAL["gear_model"]
    eta_forward: float | None = None
    eta_back: float | None = None
    rotor_inertia_kgm2: float | None = None
    timestep_s: float = _CAL["timestep_s"]
    integrator: str = _CAL["integrator"]

    def __post_init__(self) -> None:
        if self.lateral_law not in LATERAL_LAWS:
            raise ConfigError(
                f"lateral_law={self.lateral_law!r} is not one of {LATERAL_LAWS} (--lateral-law)."
            )
        if self.gear_model not in GEAR_MODELS:
            raise ConfigError(
                f"gear_model={self.gear_model!r} is not one of {GEAR_MODELS} (--gear-model)."
            )
        if self.integrator not in INTEGRATORS:
            raise ConfigError(
                f"integrator={self.integrator!r} is not one of {INTEGRATORS} (--integrator); "
                "RK4 cannot run the split step that applies the lateral force."
            )
        _finite_positive("cornering_stiffness_per_rad", self.cornering_stiffness_per_rad, "1/rad")
        _finite_positive("fds_k_mps_per_n", self.fds_k_mps_per_n, "m/s/N")
        _finite_positive("slip_v_min_mps", self.slip_v_min_mps, "m/s")
        if self.rotor_inertia_kgm2 is not None:
            _finite_positive("rotor_inertia_kgm2", self.rotor_inertia_kgm2, "kg m^2")
        from locopower.numbers import check_number

        if self.eta_forward is not None:
            check_number(
                self.eta_forward, "eta_forward", low=0, high=1, low_open=True, parse_text=False
            )
        if self.eta_back is not None:
            check_number(self.eta_back, "eta_back", low=0, high=1, parse_text=False)
        ts = self.timestep_s
        if not (isinstance(ts, int | float) and not isinstance(ts, bool) and 1e-5 <= ts <= 0.0025):
            raise ConfigError(
                f"timestep_s={self.timestep_s!r} s must lie in [1e-05, 0.0025] s (--timestep-s); "
                "the contact time constant 0.005 s needs at least 2 steps."
            )

    def for_robot(self, robot: Robot) -> SimParams:
        """These parameters with every drive override left ``None`` filled in from ``robot``
        (what a run of that robot uses; a calibration's start values)."""
        return replace(
            self,
            rotor_inertia_kgm2=(
                robot.rotor_inertia_kgm2
                if self.rotor_inertia_kgm2 is None
                else self.rotor_inertia_kgm2
            ),
            eta_forward=robot.gear_eta_forward if self.eta_forward is None else self.eta_forward,
            eta_back=robot.gear_eta_back if self.eta_back is None else self.eta_back,
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON-ready) of every field."""
        return asdict(self)

    def with_(self, **changes: Any) -> SimParams:
        """A copy with some fields changed (validated)."""
        return replace(self, **changes)

    @classmethod
    def from_mapping(cls, values: dict[str, Any], *, base: SimParams | None = None) -> SimParams:
        """Parameters from a mapping of field names to values over ``base`` (default: the
        calibrated defaults); unknown names raise :class:`ConfigError`."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - names)
        if unknown:
            raise ConfigError(
                f"unknown simulation parameter(s) {unknown}; expected a subset of {sorted(names)}."
            )
        return replace(base or cls(), **values)


def resolve_drive(robot: Robot, params: SimParams) -> Robot:
    """The robot with the drive values ``params`` overrides (rotor inertia, gear
    efficiencies; ``None`` keeps the robot's): the one place the two meet."""
    changes = {
        name: getattr(params, p)
        for name, p in (
            ("rotor_inertia_kgm2", "rotor_inertia_kgm2"),
            ("gear_eta_forward", "eta_forward"),
            ("gear_eta_back", "eta_back"),
        )
        if getattr(params, p) is not None
    }
    return replace(robot, **changes) if changes else robot


def load_params_file(path: str | Path, *, base: SimParams | None = None) -> SimParams:
    """Read a parameter file written by ``locopower calibrate`` (or by hand).

    The file is JSON: either ``{"params": {...}, ...}`` (calibrate's format, with provenance
    beside) or a flat ``{name: value}`` object of :class:`SimParams` fields.

    Raises
    ------
    ConfigError
        When the file is missing, not JSON, or holds unknown or invalid values.
    """
    from locopower.fileio import read_json

    p = Path(path)
    doc = read_json(
        p, "--params file", fix="give a JSON file written by `locopower calibrate`",
        error=ConfigError,
    )  # fmt: skip
    values = doc.get("params", doc)
    if not isinstance(values, dict):
        raise ConfigError(f"--params {p}: 'params' must be a JSON object of parameter values.")
    try:
        return SimParams.from_mapping(values, base=base)
    except ConfigError as exc:
        raise ConfigError(f"--params file {str(p)!r}: {exc}") from None


def calibrated_provenance() -> dict[str, Any]:
    """Provenance of the built-in defaults (measurement, fit, residuals), from the data file."""
    doc = _read_calibrated()
    return {k: v for k, v in doc.items() if k != "params"}
