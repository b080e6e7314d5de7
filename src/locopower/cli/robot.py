"""``locopower robot show [FILE]``: the resolved robot of a robot file and the MJCF it builds."""

from __future__ import annotations

import json

import click

from locopower.cli._common import emit_json, ensure_out_dir, json_option
from locopower.sim.params import LATERAL_LAWS


@click.group("robot", help="Robot files: inspect the robot a file describes.")
def command() -> None:
    """Robot files (``--robot FILE`` of the simulation commands)."""


@command.command(
    "show",
    help=(
        "Print the robot FILE describes with every value resolved (what the file leaves out is "
        "the built-in Roller-Walker's; no FILE: the built-in robot), its derived quantities "
        "(body mass, reflected rotor inertia, the d0/theta0 ranges its workspace allows) and "
        "its hash, and write OUT/<name>.yaml (the resolved robot file) and OUT/<name>.xml "
        "(the MuJoCo model it builds: open it in MuJoCo's viewer, `python -m mujoco.viewer "
        "--mjcf=OUT/<name>.xml`)."
    ),
    epilog="Example: locopower robot show my_robot.yaml --out out/robot",
)
@click.argument("robot_file", required=False, type=click.Path(dir_okay=False))
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default="out/robot",
    show_default=True,
    help="Folder for <name>.yaml and <name>.xml.",
)
@click.option(
    "--lateral-law",
    type=click.Choice(LATERAL_LAWS),
    default="slip-angle",
    show_default=True,
    help="Which model to write: the explicit laws' (condim-1 tyres, no wheel hinges, ankles "
    "levelled by kinematics; the compiled loop applies the tyres' tangential forces) or "
    "rigid's (spinning wheels in MuJoCo's friction cone, ankles held level by belts).",
)
@json_option
def show(robot_file: str | None, out_dir: str, lateral_law: str, as_json: bool) -> None:
    from locopower.sim import gait_table
    from locopower.sim.model import ModelSettings, build_spec, model_mass_kg
    from locopower.sim.params import SimParams, resolve_drive
    from locopower.sim.robot import builtin_robot, design_parameters
    from locopower.sim.robot_file import load_robot, robot_to_mapping, robot_yaml

    robot = load_robot(robot_file) if robot_file else builtin_robot()
    params = SimParams(lateral_law=lateral_law)
    spec = build_spec(
        resolve_drive(robot, params),
        ModelSettings.of(params),
        explicit_lateral=lateral_law != "rigid",
    )
    out = ensure_out_dir(out_dir)
    stem = "".join(c if c.isalnum() or c in "-_." else "_" for c in robot.name)
    xml, yml = out / f"{stem}.xml", out / f"{stem}.yaml"
    xml.write_text(spec.to_xml(), encoding="utf-8")
    yml.write_text(robot_yaml(robot), encoding="utf-8")
    bounds = gait_table.bounds("skating", robot)
    derived = {
        "body_mass_kg": robot.body_mass_kg,
        "leg_mass_kg": robot.leg_mass_kg,
        "model_mass_kg": model_mass_kg(robot),
        "armature_kgm2": list(robot.armature_kgm2),
        "motor_eta_max": robot.motor().eta_max,
        "d0_m_range": list(bounds["d0_m"]),
        "theta0_rad_range": list(bounds["theta0_rad"]),
        "reach_m_range": [robot.d_offset_m, robot.d_offset_m + robot.reach_span_m],
    }
    doc = {
        "name": robot.name,
        "hash": robot.hash,
        "source": str(robot_file) if robot_file else "built-in",
        "robot": robot_to_mapping(robot),
        "derived": derived,
        "design_parameters": list(design_parameters()),
        "files": [str(yml), str(xml)],
    }
    if as_json:
        emit_json(doc)
        return
    click.echo(robot_yaml(robot).rstrip())
    click.echo(f"# derived: {json.dumps(derived)}")
    click.echo(f"wrote {yml}, {xml} (model of the {lateral_law} law)")


__all__ = ["command", "show"]
