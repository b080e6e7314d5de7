"""Options shared by the simulation study commands (``sweep``, ``optimize``)."""

from __future__ import annotations

import click

from locopower.cli._common import FLOAT, INT
from locopower.sim import gait_table
from locopower.sim.params import LATERAL_LAWS

#: How ``sweep`` reads a gait parameter's value.
VALUES_SPEC = "a number, a list 'a,b,c' or a range 'start:stop:count' (inclusive)"
#: How ``optimize`` reads a gait parameter's value.
BOUNDS_SPEC = "'low:high' to optimise it within bounds, or a number to hold it fixed"

duration_option = click.option(
    "--duration-s",
    type=FLOAT,
    default=None,
    help="Simulated time per run [s] (default: the simulation's, 10 gait periods, >= 20 s).",
)
negative_power_option = click.option(
    "--negative-power",
    type=click.Choice(["count", "clip"]),
    default="count",
    show_default=True,
    help="Regenerated electrical power in power_e_w and eps_e: count it (recovered) or clip it "
    "to zero (burnt).",
)
workers_option = click.option(
    "--workers",
    type=INT,
    default=None,
    help="Local worker processes (default: the number of CPUs; 1 runs in this process).",
)
scheduler_option = click.option(
    "--scheduler",
    default=None,
    metavar="ADDRESS",
    help="Run on a Dask distributed cluster (e.g. tcp://host:8786) instead of local processes.",
)
mixed_settings_option = click.option(
    "--mixed-settings",
    is_flag=True,
    help="Let the output folder's table hold rows run with other settings (seed, duration, "
    "options, version), told apart by settings_hash; by default such a folder is refused.",
)


def sim_params_options(command):
    """Add the simulation-physics options (``--params FILE`` plus one option per field of
    :class:`locopower.sim.params.SimParams`) to a click command.

    The wrapped command receives a ``sim_params`` keyword: the parameters of ``--params FILE``
    (default: the built-in calibrated defaults) with every option given on the command line
    applied over them; and a ``robot`` keyword: the robot of ``--robot FILE`` (default: the
    built-in Roller-Walker, :class:`locopower.sim.robot.Robot`). An option of another lateral
    law or gear model than the one in force (e.g. ``--cornering-stiffness-per-rad`` with
    ``--lateral-law rigid``) is refused (:mod:`locopower.cli._applies`).
    """
    import functools

    from locopower.cli._applies import refuse_inapplicable

    options = [
        click.option(
            "--robot",
            "robot_file",
            type=click.Path(dir_okay=False),
            default=None,
            metavar="FILE",
            help="Robot file (YAML: body, hips, legs, wheel, workspace, joints, servo, motor, "
            "gears, supply; units in the key names; what it leaves out is the built-in "
            "Roller-Walker's). See `locopower robot show`. Default: the built-in robot.",
        ),
        click.option(
            "--params",
            "params_file",
            type=click.Path(dir_okay=False),
            default=None,
            help="JSON parameter file (written by `locopower calibrate`); options below override "
            "it. Default: the built-in parameters calibrated to the shipped hardware run.",
        ),
        click.option(
            "--lateral-law",
            type=click.Choice(LATERAL_LAWS),
            default=None,
            help="Sideways (axle-direction) wheel contact law: slip-angle (cornering stiffness, "
            "default), fds (ODE force-dependent slip) or rigid (MuJoCo's Coulomb cone, no slip "
            "below it).",
        ),
        click.option(
            "--cornering-stiffness-per-rad",
            type=FLOAT,
            default=None,
            help="slip-angle law: lateral force per unit wheel load per radian of slip angle "
            "[1/rad] (default: calibrated).",
        ),
        click.option(
            "--fds-k-mps-per-n",
            type=FLOAT,
            default=None,
            help="fds law: sideways slip speed per newton of lateral force [m/s/N] "
            "(default 0.001, the original simulator's).",
        ),
        click.option(
            "--slip-v-min-mps",
            type=FLOAT,
            default=None,
            help="slip-angle law: rolling speed floor of the slip angle [m/s] (default 0.1).",
        ),
        click.option(
            "--gear-model",
            type=click.Choice(["coulomb", "constant"]),
            default=None,
            help="Gear efficiency model: coulomb (forward eta_f, back-drive max(0, 2 - 1/eta_f): "
            "self-locking at 0.5; default) or constant (eta_g both ways, the spec's).",
        ),
        click.option(
            "--eta-forward",
            type=FLOAT,
            default=None,
            help="Gear efficiency when the motor drives the load [-] (default: the robot "
            "file's gears.eta_forward, 0.5).",
        ),
        click.option(
            "--eta-back",
            type=FLOAT,
            default=None,
            help="coulomb gear: back-drive efficiency [-] (default: the robot file's, "
            "max(0, 2 - 1/eta_forward)).",
        ),
        click.option(
            "--rotor-inertia-kgm2",
            type=FLOAT,
            default=None,
            help="Motor rotor inertia [kg m^2]; joint armature = J xi_g^2 (default: the robot "
            "file's motor.rotor_inertia_kgm2, calibrated for the built-in robot).",
        ),
        click.option(
            "--timestep-s",
            type=FLOAT,
            default=None,
            help="Physics time step [s] (default 0.001; range [1e-5, 0.0025]).",
        ),
        click.option(
            "--integrator",
            type=click.Choice(["implicitfast", "implicit", "Euler"]),
            default=None,
            help="MuJoCo integrator (default implicitfast).",
        ),
    ]
    names = (
        "lateral_law cornering_stiffness_per_rad fds_k_mps_per_n slip_v_min_mps gear_model "
        "eta_forward eta_back rotor_inertia_kgm2 timestep_s integrator"
    ).split()

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        from locopower.sim.params import SimParams, load_params_file
        from locopower.sim.robot import builtin_robot
        from locopower.sim.robot_file import load_robot

        robot_file = kwargs.pop("robot_file")
        kwargs["robot"] = load_robot(robot_file) if robot_file else builtin_robot()
        params_file = kwargs.pop("params_file")
        given = {n: kwargs.pop(n) for n in names}
        base = load_params_file(params_file) if params_file else SimParams()
        params = SimParams.from_mapping(
            {k: v for k, v in given.items() if v is not None}, base=base
        )
        # Options of another lateral law or gear model than the one in force are refused.
        refuse_inapplicable({"lateral_law": params.lateral_law, "gear_model": params.gear_model})
        kwargs["sim_params"] = params
        return command(*args, **kwargs)

    for opt in reversed(options):
        wrapper = opt(wrapper)
    return wrapper


def crawl_posture_options(command):
    """Add the crawl posture options ``--lateral-reach-m`` and ``--ride-height-m`` [m]."""
    command = click.option(
        "--ride-height-m",
        type=FLOAT,
        default=None,
        help="Crawl posture: height of the hip pitch axes above the floor [m] (default 0.2025).",
    )(command)
    return click.option(
        "--lateral-reach-m",
        type=FLOAT,
        default=None,
        help="Crawl posture: sideways distance from the hip yaw axis to the foot [m] "
        "(default 0.30).",
    )(command)


def gait_parameter_options(kind: str, gait: str | None = None):
    """Add one option per gait parameter of ``gait`` (all gaits for ``None``), made from the gait
    table (:mod:`locopower.sim.gait_table`: name, unit, default, range and help text).

    Parameters
    ----------
    kind
        ``"value"``: one number (``simulate``); ``"values"``: a value spec, a number, a list or
        a range (``sweep``); ``"bounds"``: ``low:high`` or a number (``optimize``).
    gait
        Only that gait's parameters (``"skating"``, ``"crawl"``), or all of them.

    The wrapped command receives one ``gait_values`` keyword: parameter name -> the value given
    (``None`` where the option was left out), in table order.
    """
    import functools

    if kind not in ("value", "values", "bounds"):
        raise ValueError(f"kind={kind!r} must be 'value', 'values' or 'bounds'")
    table = gait_table.parameters(gait)

    def help_text(p: gait_table.GaitParameter) -> str:
        what = p.label
        if gait is None and p.gait != gait_table.GAITS[0]:
            what = f"{p.gait.capitalize()} gait only: {p.description} [{p.unit}]"
        valid = f"default {p.default:.4g}, range [{p.low:.4g}, {p.high:.4g}]"
        if kind == "value":
            return f"{what} ({valid})."
        spec = VALUES_SPEC if kind == "values" else BOUNDS_SPEC
        return f"{what}: {spec} ({valid})."

    def decorate(command):
        @functools.wraps(command)
        def wrapper(*args, **kwargs):
            kwargs["gait_values"] = {p.name: kwargs.pop(p.name) for p in table}
            return command(*args, **kwargs)

        for p in reversed(table):
            wrapper = click.option(
                p.option,
                p.name,
                type=FLOAT if kind == "value" else str,
                default=None,
                help=help_text(p),
            )(wrapper)
        return wrapper

    return decorate


robot_param_option = click.option(
    "--robot-param",
    "robot_params",
    multiple=True,
    metavar="NAME=SPEC",
    help="A design axis over a robot parameter (repeatable): NAME one of the robot's scalar "
    "fields (wheel_radius_m, total_mass_kg, thigh_length_m, rotor_inertia_kgm2, ...; "
    "`locopower robot show --json` lists them) or gear_ratio_scale / mass_scale (multiply "
    "every gear ratio / every mass), SPEC as for the gait parameters, e.g. "
    "wheel_radius_m=0.03:0.06:4. Each design is checked like a robot file; one that fails "
    "is a failed row with the reason.",
)


def parse_robot_params(items: tuple[str, ...], gait_names: tuple[str, ...]) -> dict[str, str]:
    """``--robot-param NAME=SPEC`` items as ``{name: spec}``, names checked (one Error line
    naming the nearest design parameter for a typo)."""
    from locopower.errors import ConfigError
    from locopower.sim.robot import design_parameters
    from locopower.sim.robot_schema import nearest

    out: dict[str, str] = {}
    known = design_parameters()
    for item in items:
        name, sep, spec = str(item).partition("=")
        name, spec = name.strip(), spec.strip()
        if not sep or not name or not spec:
            raise ConfigError(
                f"--robot-param {item!r}: expected NAME=SPEC, e.g. wheel_radius_m=0.03:0.06:4."
            )
        if name not in known:
            raise ConfigError(
                f"--robot-param {name}: not a robot design parameter{nearest(name, known)}; "
                f"choose one of {', '.join(known)}."
            )
        if name in out:
            raise ConfigError(f"--robot-param {name} is given twice; give each parameter once.")
        if name in gait_names:
            raise ConfigError(f"--robot-param {name} is a gait parameter; use --{name}.")
        out[name] = spec
    return out


def check_designs(robot, axes: dict[str, list[float]]) -> None:
    """Refuse, before any run, a design value the robot checks reject (one Error line naming
    the parameter and its value). Each axis is checked at each of its values with the other
    design parameters at the robot's own values (their combinations are checked per run)."""
    from locopower.errors import ConfigError
    from locopower.sim.robot import with_design

    for name, values in axes.items():
        for v in values:
            try:
                with_design(robot, {name: v})
            except ConfigError as exc:
                raise ConfigError(f"--robot-param {name}={v:g}: {exc}") from None
