"""The one function that builds a robot's MuJoCo model (:func:`build_spec`), and its index.

The robot (a :class:`locopower.sim.robot.Robot`, by default the built-in Roller-Walker; see
``/work/shared/spec/roller-walker.md`` section 1 and ``assets/README.md``) is a sprawling
quadruped: a low box body and four lateral legs, each with

* ``yaw_<leg>``  (joint 1, vertical axis, gear 693): steers the wheel, angle theta;
* ``hip_<leg>``  (joint 2, pitch, gear 863) and ``knee_<leg>`` (joint 3, pitch, gear 551): set the
  wheel's reach ``d`` along the axle and its height;
* ``ankle_<leg>``: a passive pitch joint held by an ideal belt (a fixed tendon
  ``hip + knee + ankle`` constrained to 0) so that the wheel axle stays horizontal, in the leg's
  vertical plane, whatever the knee angle;
* each actuated joint has a servo made of two MuJoCo actuators, ``pos_<joint>`` (stiffness
  ``kp`` about an angle target) and ``vel_<joint>`` (damping ``kv`` about a rate target); both
  targets are actuator activations integrating their controls, so they move continuously
  between control updates (piecewise-linear through the trajectory); the joint torque
  is their sum ``kp (q_ref - q) + kv (qd_ref - qd)`` (sensor ``tau_<joint>``);
* ``wheel_<leg>``: the free-rolling passive wheel (hinge about the axle), collision shape a sphere
  ``tyre_<leg>`` of the wheel radius.

Leg names are ``FL, FR, HL, HR`` (front/hind, left/right). Every element is looked up by name.
The MJCF file ``assets/roller_walker.xml`` holds the built-in robot's values (a test checks
file = built-in); :func:`build_spec` patches every value of a robot through
:class:`mujoco.MjSpec`, so any robot file gives its own model.
"""

from __future__ import annotations

import copy
import functools
import math
from dataclasses import dataclass
from importlib import resources
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from locopower.energetics import STANDARD_GRAVITY_MPS2
from locopower.errors import ConfigError
from locopower.sim.contact import CONTACT_SOLIMP, CONTACT_SOLREF, MU_N_VINYL
from locopower.sim.robot import LEG_FRONT, LEG_SIDE, LEGS, Robot, builtin_robot

if TYPE_CHECKING:
    from locopower.sim.params import SimParams

__all__ = [
    "LEGS",
    "LEG_FRONT",
    "LEG_JOINTS",
    "LEG_SIDE",
    "ModelIndex",
    "ModelSettings",
    "Robot",
    "build_spec",
    "default_mjcf",
    "load_indexed_model",
    "load_model",
    "model_mass_kg",
]

#: The three actuated joints of a leg, in order (joint 1, 2, 3 of the spec's gear table).
LEG_JOINTS: tuple[str, ...] = ("yaw", "hip", "knee")


_INTEGRATORS = {
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "Euler": mujoco.mjtIntegrator.mjINT_EULER,
}


def _leg_hip_position(robot: Robot, leg: str) -> list[float]:
    x, y = robot.hip_xy_m(leg)
    return [x, y, 0.0]


def default_mjcf() -> str:
    """Text of ``assets/roller_walker.xml`` (the model of the built-in robot)."""
    return resources.files("locopower.sim").joinpath("assets/roller_walker.xml").read_text()


@dataclass(frozen=True)
class ModelSettings:
    """What besides the robot fixes a compiled model: floor friction, step and integrator.

    Parameters
    ----------
    mu_n
        Coulomb friction of the wheel-floor contact (the surface's; vinyl 0.417).
    timestep_s
        Integration step [s].
    integrator
        MuJoCo integrator (``"implicitfast"``, ``"implicit"``, ``"Euler"``).
    """

    mu_n: float = MU_N_VINYL
    timestep_s: float = 0.001
    integrator: str = "implicitfast"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mu_n) and self.mu_n > 0):
            raise ConfigError(f"mu_n={self.mu_n!r} must be a finite friction coefficient > 0.")
        if self.integrator not in _INTEGRATORS:
            raise ConfigError(
                f"integrator={self.integrator!r} must be one of {sorted(_INTEGRATORS)}."
            )
        if not CONTACT_SOLREF[0] >= 2 * self.timestep_s:
            raise ConfigError(
                f"timestep_s={self.timestep_s} s: the contact time constant {CONTACT_SOLREF[0]} "
                "s must be >= 2 steps (MuJoCo contact stability); take a smaller step."
            )

    @classmethod
    def of(cls, params: SimParams | None, mu_n: float = MU_N_VINYL) -> ModelSettings:
        """The settings of ``params`` (step, integrator) on a floor of friction ``mu_n``."""
        if params is None:
            return cls(mu_n=mu_n)
        return cls(mu_n=mu_n, timestep_s=params.timestep_s, integrator=params.integrator)


def build_spec(
    robot: Robot | None = None,
    settings: ModelSettings | None = None,
    *,
    explicit_lateral: bool = False,
    lock_wheels: bool = False,
) -> mujoco.MjSpec:
    """MjSpec of the robot with every value patched from ``robot`` (default: the built-in).

    ``robot`` is used as given (its rotor inertia included: apply a :class:`SimParams`'
    overrides with :func:`locopower.sim.params.resolve_drive` first); ``settings`` gives the
    floor friction, the step and the integrator (default :class:`ModelSettings`); gravity is
    :data:`locopower.energetics.STANDARD_GRAVITY_MPS2`.

    With ``explicit_lateral`` the model is that of the explicit contact laws
    (:mod:`locopower.sim.lateral`), which apply every tangential force of the wheel-floor contact
    themselves (the lateral law along the axle, the rolling resistance along the rolling
    direction): each tyre is a sphere of the wheel radius, excluded from default collisions, in
    one frictionless (``condim 1``) ``<pair>`` with the floor, so MuJoCo's constraint solver only
    carries the four normal forces; the wheel hinges are removed (with no friction on the tyre
    nothing acts on a wheel's spin, whose inertia, 0.15 kg per wheel reflected to the rolling
    direction, is left out: 1.6 % of the robot's mass), and the solver is PGS on a dense Jacobian
    (the fastest for four frictionless rows; the same solution as Newton within its
    tolerance). Otherwise (``rigid`` law) a sphere tyre collides by default with MuJoCo's
    elliptic Coulomb cone (condim 3) on a spinning wheel. ``lock_wheels`` activates the wheel-lock
    equalities (the crawl's soles; condim 3 stick friction). Welding the soles instead (4 fewer
    DOFs and rows) moved the crawl's foot-slip power (a soft-friction residue of ~0.05 W) by
    4 %, beyond the reference's 3 %, so the locked hinges stay.
    """
    cfg = robot or builtin_robot()
    st = settings or ModelSettings()
    spec = mujoco.MjSpec.from_string(default_mjcf())
    if lock_wheels and not explicit_lateral:
        for leg in LEGS:
            spec.equality(f"lock_{leg}").active = True
    spec.option.timestep = st.timestep_s
    spec.option.integrator = _INTEGRATORS[st.integrator]
    spec.option.gravity = [0.0, 0.0, -STANDARD_GRAVITY_MPS2]
    # sparse constraint Jacobian: ~30 % faster steps here than the dense one MuJoCo's "auto"
    # picks for nv < 60 (same results to round-off)
    spec.option.jacobian = mujoco.mjtJacobian.mjJAC_SPARSE
    # one constraint island (the four wheels share the body): island bookkeeping only costs,
    # 4 % of the instructions of a step (callgrind); same results to round-off
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_ISLAND)
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.body("torso").pos = [0.0, 0.0, cfg.ride_height_m]
    torso = spec.geom("torso")
    torso.size = list(cfg.body_half_size_m)
    torso.mass = cfg.body_mass_kg
    floor = spec.geom("floor")
    floor.friction = [st.mu_n, 0.0, 0.0]
    floor.solref = list(CONTACT_SOLREF)
    floor.solimp = [*CONTACT_SOLIMP, 0.5, 2.0]
    arm = cfg.armature_kgm2
    for leg in LEGS:
        spec.body(f"coxa_{leg}").pos = _leg_hip_position(cfg, leg)
        spec.body(f"thigh_{leg}").pos = [cfg.coxa_length_m, 0.0, 0.0]
        spec.body(f"shank_{leg}").pos = [cfg.thigh_length_m, 0.0, 0.0]
        spec.body(f"ankle_{leg}").pos = [cfg.shank_length_m, 0.0, 0.0]
        for name, length, mass in (
            ("coxa", cfg.coxa_length_m, cfg.coxa_mass_kg),
            ("thigh", cfg.thigh_length_m, cfg.thigh_mass_kg),
            ("shank", cfg.shank_length_m, cfg.shank_mass_kg),
        ):
            g = spec.geom(f"{name}_{leg}")
            g.fromto = [0.0, 0.0, 0.0, length, 0.0, 0.0]
            g.mass = mass
        spec.geom(f"ankle_{leg}").mass = cfg.ankle_mass_kg
        wheel = spec.geom(f"wheel_{leg}")
        wheel.size = [cfg.wheel_radius_m, cfg.wheel_half_width_m, 0.0]
        wheel.mass = cfg.wheel_mass_kg
        tyre = spec.geom(f"tyre_{leg}")
        tyre.size = [cfg.wheel_radius_m, 0.0, 0.0]
        tyre.friction = [st.mu_n, 0.0, 0.0]
        tyre.solref = list(CONTACT_SOLREF)
        tyre.solimp = [*CONTACT_SOLIMP, 0.5, 2.0]
        if explicit_lateral:
            tyre.contype = 0
            tyre.conaffinity = 0
            # normal force only: the compiled loop applies both tangential forces
            spec.add_pair(
                name=f"tyre_pair_{leg}",
                geomname1="floor",
                geomname2=f"tyre_{leg}",
                condim=1,
                friction=[st.mu_n, 0.0, 0.0, 0.0, 0.0],
                solref=list(CONTACT_SOLREF),
                solimp=[*CONTACT_SOLIMP, 0.5, 2.0],
            )
            spec.delete(spec.sensor(f"wheelvel_{leg}"))
            spec.delete(spec.equality(f"lock_{leg}"))
            spec.delete(spec.joint(f"wheel_{leg}"))
            _level_ankle_by_kinematics(spec, leg)
        for k, jname in enumerate(LEG_JOINTS):
            spec.joint(f"{jname}_{leg}").armature = arm[k]
            kp, kv = cfg.servo_kp_nm_per_rad[k], cfg.servo_kv_nms_per_rad[k]
            pos = spec.actuator(f"pos_{jname}_{leg}")  # force = kp * act - kp * q
            pos.gainprm[0] = kp
            pos.biasprm[:3] = [0.0, -kp, 0.0]
            vel = spec.actuator(f"vel_{jname}_{leg}")  # force = kv * act - kv * qd
            vel.gainprm[0] = kv
            vel.biasprm[:3] = [0.0, 0.0, -kv]
    if explicit_lateral:
        spec.option.solver = mujoco.mjtSolver.mjSOL_PGS
        spec.option.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    return spec


def _level_ankle_by_kinematics(spec: mujoco.MjSpec, leg: str) -> None:
    """Replace the ankle belt of ``leg`` by its kinematics (explicit contact laws only).

    The belt ``hip + knee + ankle = 0`` keeps the ankle and wheel bodies at the orientation of
    the coxa while the hub follows the shank's tip. Under an explicit law the tyre is a
    frictionless sphere centred on the ankle axis, so the contact does not depend on the
    wheel body's orientation: the ankle joint, its tendon and its equality (4 of the 8
    constraint rows of a step) go, the ankle and wheel ride on the shank's tip, and what the
    belt did is done where it shows:

    * the contact law reads the level wheel's frame from a site ``level_<leg>`` on the coxa
      (sensors ``axle_<leg>``, ``hubangvel_<leg>``: the axle direction and angular velocity of
      the belt-levelled wheel), the hub's position and velocity from ``hub_<leg>`` as before;
    * the belt carries the moment of the tyre's tangential forces about the ankle axis to the
      coxa, not to the hip and knee: the compiled loop applies that component to the coxa
      (:func:`locopower.sim.lateral.block_kernel`);
    * the ankle fork's mass (its centre 3 cm above the axis on the level ankle) sits on the
      axis, so that the shank's pitch does not swing it: no pitch moment of its weight, as on
      the level ankle.

    Left out (each under 1e-3 of what it sits beside): the fork's 3 cm offset in the leg's
    inertia, the ankle's 0.001 kg m^2 armature and the ankle and wheel's own pitch inertia
    (3e-4 kg m^2) now turning with the shank, against hip and knee armatures of 1.57 and
    0.64 kg m^2.
    """
    spec.delete(spec.sensor(f"tilt_{leg}"))
    spec.delete(spec.equality(f"level_{leg}"))
    spec.delete(spec.tendon(f"level_{leg}"))
    spec.delete(spec.joint(f"ankle_{leg}"))
    spec.geom(f"ankle_{leg}").pos = [0.0, 0.0, 0.0]
    spec.body(f"coxa_{leg}").add_site(name=f"level_{leg}")
    for name in (f"axle_{leg}", f"hubangvel_{leg}"):
        spec.sensor(name).objname = f"level_{leg}"


def load_model(
    robot: Robot | None = None,
    settings: ModelSettings | None = None,
    *,
    explicit_lateral: bool = False,
    lock_wheels: bool = False,
) -> mujoco.MjModel:
    """Compile the MuJoCo model of ``robot`` (default: the built-in robot; ``settings``,
    ``explicit_lateral`` and ``lock_wheels`` as in :func:`build_spec`).

    Returns
    -------
    mujoco.MjModel
        The model, the caller's own copy (the compiled model of each configuration is kept, so
        the runs of a sweep compile it once: compiling costs ~10-40 ms, as much as a fraction of
        a second of simulation); use :class:`ModelIndex` to find joints, actuators and sensors
        by name.
    """
    return load_indexed_model(
        robot, settings, explicit_lateral=explicit_lateral, lock_wheels=lock_wheels
    )[0]


def load_indexed_model(
    robot: Robot | None = None,
    settings: ModelSettings | None = None,
    *,
    explicit_lateral: bool = False,
    lock_wheels: bool = False,
) -> tuple[mujoco.MjModel, ModelIndex]:
    """:func:`load_model` and the :class:`ModelIndex` of the model (both kept per
    configuration; the model is the caller's own copy, the index is shared: do not modify it)."""
    m, ix = _compiled(
        robot or builtin_robot(), settings or ModelSettings(), bool(explicit_lateral),
        bool(lock_wheels),
    )  # fmt: skip
    return copy.deepcopy(m), ix


def model_mass_kg(robot: Robot | None = None) -> float:
    """Total mass of the compiled model of ``robot`` [kg] (read back from MuJoCo once)."""
    return load_indexed_model(robot, explicit_lateral=True)[1].total_mass_kg


@functools.lru_cache(maxsize=16)
def _compiled(
    robot: Robot, settings: ModelSettings, explicit_lateral: bool, lock_wheels: bool
) -> tuple[mujoco.MjModel, ModelIndex]:
    spec = build_spec(robot, settings, explicit_lateral=explicit_lateral, lock_wheels=lock_wheels)
    m = spec.compile()
    ix = ModelIndex.from_model(m)
    if not math.isclose(ix.total_mass_kg, robot.total_mass_kg, rel_tol=1e-9):
        raise ConfigError(
            f"the compiled model of robot {robot.name!r} weighs {ix.total_mass_kg:.6g} kg, not "
            f"its body.total_mass_kg = {robot.total_mass_kg:g} kg (a model element left out?)."
        )
    return m, ix


@dataclass(frozen=True)
class ModelIndex:
    """Addresses of the named elements a simulation needs, resolved once by name.

    Arrays are ordered by :data:`LEGS` and, for joints, ``LEG_JOINTS`` within a leg (shape (12,)
    for the actuated joints, (4,) for per-wheel quantities). In a model without wheel hinges
    (explicit contact laws: :func:`build_spec`) the wheel-hinge addresses
    ``wheel_qpos, wheel_dof, wheel_joint, wheel_speed_adr, wheel_lock_eq`` are -1, and so are
    the ankle-belt addresses ``ankle_qpos, ankle_dof, tilt_adr`` (ankles levelled by kinematics).
    """

    joint_qpos: np.ndarray
    joint_dof: np.ndarray
    pos_actuator: np.ndarray
    vel_actuator: np.ndarray
    pos_act_adr: np.ndarray
    vel_act_adr: np.ndarray
    ankle_qpos: np.ndarray
    ankle_dof: np.ndarray
    wheel_qpos: np.ndarray
    wheel_dof: np.ndarray
    load_sensor_adr: np.ndarray
    wheel_joint: np.ndarray
    tyre_geom: np.ndarray
    hub_velocity_adr: np.ndarray
    axle_adr: np.ndarray
    wheel_speed_adr: np.ndarray
    hub_position_adr: np.ndarray
    hub_angvel_adr: np.ndarray
    wheel_body: np.ndarray
    com_adr: int
    wheel_lock_eq: np.ndarray
    joint_torque_adr: np.ndarray
    joint_speed_adr: np.ndarray
    tilt_adr: np.ndarray
    coxa_body: np.ndarray
    torso_body: int
    root_qpos: int
    root_dof: int
    total_mass_kg: float

    @property
    def wheel_hinges(self) -> bool:
        """Whether the wheels spin on hinges (``rigid`` law) or are welded to their ankles."""
        return bool(self.wheel_dof[0] >= 0)

    @property
    def ankle_belts(self) -> bool:
        """Whether the ankles are joints held level by belt equalities (``rigid`` law, the
        crawl) or levelled by kinematics on the shanks' tips (explicit laws: no ankle joint)."""
        return bool(self.ankle_dof[0] >= 0)

    @classmethod
    def from_model(cls, m: mujoco.MjModel) -> ModelIndex:
        """Resolve every address by element name (raises ``KeyError`` if one is missing)."""

        def jq(n: str) -> int:
            return int(m.jnt_qposadr[m.joint(n).id])

        def jd(n: str) -> int:
            return int(m.jnt_dofadr[m.joint(n).id])

        names = [f"{j}_{leg}" for leg in LEGS for j in LEG_JOINTS]

        def sadr(n: str) -> int:
            return int(m.sensor_adr[m.sensor(n).id])

        hinges = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "wheel_FL") >= 0

        def wheel(f) -> np.ndarray:
            return np.array([f(leg) if hinges else -1 for leg in LEGS])

        belts = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "ankle_FL") >= 0

        def belt(f) -> np.ndarray:
            return np.array([f(leg) if belts else -1 for leg in LEGS])

        return cls(
            joint_qpos=np.array([jq(n) for n in names]),
            joint_dof=np.array([jd(n) for n in names]),
            pos_actuator=np.array([m.actuator(f"pos_{n}").id for n in names]),
            vel_actuator=np.array([m.actuator(f"vel_{n}").id for n in names]),
            pos_act_adr=np.array([m.actuator_actadr[m.actuator(f"pos_{n}").id] for n in names]),
            vel_act_adr=np.array([m.actuator_actadr[m.actuator(f"vel_{n}").id] for n in names]),
            ankle_qpos=belt(lambda leg: jq(f"ankle_{leg}")),
            ankle_dof=belt(lambda leg: jd(f"ankle_{leg}")),
            wheel_qpos=wheel(lambda leg: jq(f"wheel_{leg}")),
            wheel_dof=wheel(lambda leg: jd(f"wheel_{leg}")),
            wheel_joint=wheel(lambda leg: m.joint(f"wheel_{leg}").id),
            load_sensor_adr=np.array([sadr(f"load_{leg}") for leg in LEGS]),
            tyre_geom=np.array([m.geom(f"tyre_{leg}").id for leg in LEGS]),
            hub_velocity_adr=np.array([sadr(f"hubvel_{leg}") for leg in LEGS]),
            axle_adr=np.array([sadr(f"axle_{leg}") for leg in LEGS]),
            wheel_speed_adr=wheel(lambda leg: sadr(f"wheelvel_{leg}")),
            hub_position_adr=np.array([sadr(f"hubpos_{leg}") for leg in LEGS]),
            hub_angvel_adr=np.array([sadr(f"hubangvel_{leg}") for leg in LEGS]),
            wheel_body=np.array([m.body(f"wheel_{leg}").id for leg in LEGS]),
            com_adr=sadr("com"),
            wheel_lock_eq=wheel(lambda leg: m.equality(f"lock_{leg}").id),
            joint_torque_adr=np.array([sadr(f"tau_{n}") for n in names]),
            joint_speed_adr=np.array([sadr(f"qd_{n}") for n in names]),
            tilt_adr=belt(lambda leg: sadr(f"tilt_{leg}")),
            coxa_body=np.array([m.body(f"coxa_{leg}").id for leg in LEGS]),
            torso_body=int(m.body("torso").id),
            root_qpos=jq("root"),
            root_dof=jd("root"),
            total_mass_kg=float(np.sum(m.body_mass)),
        )
