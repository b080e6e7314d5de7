"""The simulated robot: one frozen, validated description of a leg-wheel quadruped (:class:`Robot`).

A :class:`Robot` is everything physical the simulation knows about the machine: body size and
mass, per-leg hip positions, link lengths and masses, the passive wheels, joint limits and the
workspace of the skating gait (from which the d0/theta0 bounds follow), the servo gains, the DC
motor constants, the gear ratios and efficiencies, the supply's voltage and current limits and
the basal power. It has no defaults of its own: the built-in Roller-Walker is the robot file
``assets/roller_walker.yaml`` (:func:`builtin_robot`), and a user's robot file
(:mod:`locopower.sim.robot_file`) fills what it leaves out from that file.

What is not the robot lives elsewhere: the floor (``mu_n``, ``mu_t``:
:mod:`locopower.sim.surfaces`), the contact model's softness (:mod:`locopower.sim.contact`), and
the uncertain physics and numerics (lateral law, gear model, step, integrator:
:class:`locopower.sim.params.SimParams`). ``SimParams`` may override the three calibrated drive
values, rotor inertia and gear efficiencies (``None``, the default, keeps the robot's);
:func:`locopower.sim.params.resolve_drive` applies them, in one place.

Leg order is ``FL, FR, HL, HR``; per-joint triples are (yaw, hip, knee).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, fields, replace
from typing import TYPE_CHECKING, Any

from locopower.errors import ConfigError
from locopower.sim.robot_checks import check_robot
from locopower.sim.robot_schema import BUILTIN_FILE, LEG_FRONT, LEG_SIDE, LEGS, nearest

if TYPE_CHECKING:
    from locopower.sim.motor import MotorParameters

__all__ = [
    "LEGS",
    "LEG_FRONT",
    "LEG_SIDE",
    "Robot",
    "builtin_robot",
    "design_parameters",
    "with_design",
]

Triple = tuple[float, float, float]


@dataclass(frozen=True, repr=False)
class Robot:
    """A leg-wheel quadruped with passive wheels: geometry, masses, drives and supply.

    Every field carries its unit; triples are per joint (yaw, hip, knee), ranges ``(low,
    high)``. Construct it from a robot file (:func:`locopower.sim.robot_file.load_robot`), from
    :func:`builtin_robot`, or with :meth:`with_` from another robot; construction validates it
    (:class:`~locopower.errors.ConfigError` naming the value and the fix).

    Parameters
    ----------
    name
        Short name, recorded with every result beside :attr:`hash`.
    total_mass_kg
        Whole robot [kg]; the body gets what the four legs leave.
    body_half_size_m
        Half length, width and height of the body box [m].
    ride_height_m
        Standing height of the hip pitch axes and the body centre above the floor [m].
    hip_positions_m
        Yaw axis of each leg in the body frame, ``((x, y), ...)`` in :data:`LEGS` order [m].
    coxa_length_m, thigh_length_m, shank_length_m
        Yaw axis to hip pitch axis (horizontal), hip to knee, knee to wheel centre [m].
    coxa_mass_kg, thigh_mass_kg, shank_mass_kg, ankle_mass_kg
        Link masses of one leg [kg].
    wheel_radius_m, wheel_width_m, wheel_mass_kg
        Passive wheel (a solid cylinder for its inertia) [m], [m], [kg].
    d_offset_m
        Smallest reach ``d`` of the skating trajectory (yaw axis to wheel centre along the
        axle) [m].
    reach_span_m
        Reach range beyond ``d_offset_m`` the legs can skate over [m]; ``d0 <= span / 2``.
    yaw_limit_rad
        Leg-yaw (steering) range, +- [rad]; ``|theta0|`` is bounded by it.
    hip_range_rad, knee_range_rad
        Hip and knee pitch ranges [rad]; the workspace must lie inside them (checked, not
        enforced in the model: the servo targets of the skating workspace never reach them).
    servo_kp_nm_per_rad, servo_kv_nms_per_rad
        Joint servo stiffness [N m/rad] and damping [N m s/rad] per joint.
    motor_r_a_ohm, motor_r_h_ohm, motor_k_nm_per_a
        DC motor armature resistance, parallel loss resistance [ohm] and torque constant
        [N m/A] (spec section 5).
    rotor_inertia_kgm2
        Rotor (plus first gear stage) inertia [kg m^2]; joint armature ``J xi_g^2``.
    gear_ratios
        Reduction ratios ``xi_g`` per joint [-].
    gear_eta_forward
        Gear efficiency when the motor drives the load [-].
    gear_eta_back
        Back-drive efficiency of the ``coulomb`` gear model [-]; ``None``:
        ``max(0, 2 - 1/eta_forward)``.
    supply_voltage_v
        Highest motor terminal voltage the supply gives [V].
    supply_current_a
        Highest armature current one drive may draw [A].
    basal_power_w
        Power drawn with the legs off the ground (servo drivers, computers) [W].
    """

    name: str
    total_mass_kg: float
    body_half_size_m: Triple
    ride_height_m: float
    hip_positions_m: tuple[tuple[float, float], ...]
    coxa_length_m: float
    thigh_length_m: float
    shank_length_m: float
    coxa_mass_kg: float
    thigh_mass_kg: float
    shank_mass_kg: float
    ankle_mass_kg: float
    wheel_radius_m: float
    wheel_width_m: float
    wheel_mass_kg: float
    d_offset_m: float
    reach_span_m: float
    yaw_limit_rad: float
    hip_range_rad: tuple[float, float]
    knee_range_rad: tuple[float, float]
    servo_kp_nm_per_rad: Triple
    servo_kv_nms_per_rad: Triple
    motor_r_a_ohm: float
    motor_r_h_ohm: float
    motor_k_nm_per_a: float
    rotor_inertia_kgm2: float
    gear_ratios: Triple
    gear_eta_forward: float
    gear_eta_back: float | None
    supply_voltage_v: float
    supply_current_a: float
    basal_power_w: float

    def __post_init__(self) -> None:
        check_robot(self)

    # -- derived quantities ------------------------------------------------------------------
    @property
    def leg_mass_kg(self) -> float:
        """Mass of one leg including its wheel [kg]."""
        return (
            self.coxa_mass_kg
            + self.thigh_mass_kg
            + self.shank_mass_kg
            + self.ankle_mass_kg
            + self.wheel_mass_kg
        )

    @property
    def body_mass_kg(self) -> float:
        """Body mass (batteries and computers included) [kg]."""
        return self.total_mass_kg - 4 * self.leg_mass_kg

    @property
    def foot_drop_m(self) -> float:
        """Vertical distance from the hip pitch axis down to the wheel centre when standing [m]."""
        return self.ride_height_m - self.wheel_radius_m

    @property
    def wheel_half_width_m(self) -> float:
        """Half the wheel width [m] (MuJoCo's cylinder size)."""
        return self.wheel_width_m / 2

    @property
    def armature_kgm2(self) -> Triple:
        """Reflected rotor inertia ``J_rotor * xi_g**2`` of joints 1, 2, 3 [kg m^2]."""
        return tuple(self.rotor_inertia_kgm2 * g**2 for g in self.gear_ratios)  # type: ignore[return-value]

    @property
    def d0_max_m(self) -> float:
        """Largest skating reach amplitude the workspace allows, ``reach_span_m / 2`` [m]."""
        return self.reach_span_m / 2

    def hip_xy_m(self, leg: str) -> tuple[float, float]:
        """Yaw-axis position ``(x, y)`` of ``leg`` in the body frame [m]."""
        return self.hip_positions_m[LEGS.index(leg)]

    # -- identity ----------------------------------------------------------------------------
    @property
    def hash(self) -> str:
        """12 hex digits identifying the physics (every field but ``name``)."""
        doc = {k: v for k, v in self.to_dict().items() if k != "name"}
        text = json.dumps(doc, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    @property
    def label(self) -> str:
        """``name@hash``, as results record it."""
        return f"{self.name}@{self.hash}"

    def __repr__(self) -> str:
        # short and stable: a sweep's settings hash includes the repr of its point function
        return f"Robot({self.name!r}, hash={self.hash!r})"

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of every field (tuples as lists: JSON-ready)."""

        def plain(v: Any) -> Any:
            return [plain(x) for x in v] if isinstance(v, tuple | list) else v

        return {k: plain(v) for k, v in asdict(self).items()}

    def with_(self, **changes: Any) -> Robot:
        """A copy with some fields changed (validated); unknown names raise ConfigError."""
        names = {f.name for f in fields(self)}
        unknown = sorted(set(changes) - names)
        if unknown:
            raise ConfigError(
                f"unknown robot field {unknown[0]!r}{nearest(unknown[0], names)}; fields: "
                f"{', '.join(sorted(names))}."
            )
        return replace(self, **changes)

    def scaled_masses(self, factor: float) -> Robot:
        """The robot with every mass (total and each link) multiplied by ``factor``."""
        return self.with_(
            **{
                f.name: getattr(self, f.name) * factor
                for f in fields(self)
                if f.name.endswith("_kg")
            }
        )

    def motor(self, gear_model: str = "constant") -> MotorParameters:
        """The motor model of the joint drives (:mod:`locopower.sim.motor`)."""
        from locopower.sim.motor import MotorParameters

        return MotorParameters(
            r_a_ohm=self.motor_r_a_ohm,
            r_h_ohm=self.motor_r_h_ohm,
            k_nm_per_a=self.motor_k_nm_per_a,
            gear_ratios=self.gear_ratios,
            eta_g=self.gear_eta_forward,
            gear_model=gear_model,
            eta_back=self.gear_eta_back,
        )


def design_parameters() -> tuple[str, ...]:
    """Names a design axis (``--robot-param NAME=...``) may vary: every scalar number of the
    robot, plus ``gear_ratio_scale`` (multiplies the three gear ratios) and ``mass_scale``
    (every mass)."""
    hints = {f.name: f.type for f in fields(Robot)}
    scalar = tuple(n for n, t in hints.items() if t in ("float", float))
    return (*scalar, "gear_ratio_scale", "mass_scale")


def with_design(robot: Robot, values: dict[str, float]) -> Robot:
    """``robot`` with the design parameters ``values`` (see :func:`design_parameters`)."""
    known = design_parameters()
    changes: dict[str, Any] = {}
    for k, v in values.items():
        if k not in known:
            raise ConfigError(
                f"--robot-param {k}: not a design parameter{nearest(k, known)}; choose one of "
                f"{', '.join(known)}."
            )
        if k == "gear_ratio_scale":
            changes["gear_ratios"] = tuple(g * float(v) for g in robot.gear_ratios)
        elif k != "mass_scale":
            changes[k] = float(v)
    out = robot.with_(**changes) if changes else robot
    if "mass_scale" in values:
        out = out.scaled_masses(float(values["mass_scale"]))
    return out


_BUILTIN: Robot | None = None


def builtin_robot() -> Robot:
    """The built-in Roller-Walker (``locopower/sim/assets/roller_walker.yaml``)."""
    global _BUILTIN
    if _BUILTIN is None:
        from importlib import resources

        from locopower.sim.robot_schema import field_values, parse_yaml

        text = resources.files("locopower.sim").joinpath(BUILTIN_FILE).read_text("utf-8")
        doc = parse_yaml(text, BUILTIN_FILE)
        names = frozenset(f.name for f in fields(Robot))
        _BUILTIN = Robot(**field_values(doc, where=BUILTIN_FILE, base=None, fields=names))
    return _BUILTIN
