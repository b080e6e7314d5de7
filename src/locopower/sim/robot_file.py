"""Robot files: the YAML description of a leg-wheel robot (``--robot FILE``), read and written.

A robot file is a YAML mapping of sections, each a mapping of values whose names end in their
unit (``wheel: {radius_m: 0.05}``); triples are per joint ``[yaw, hip, knee]``. Everything left
out takes the built-in Roller-Walker's value (``assets/roller_walker.yaml``, itself such a file:
read it for every key, its unit and why it has its value). Unknown sections and keys are refused
naming the nearest known one; the robot is then checked for physical sense
(:mod:`locopower.sim.robot_checks`). Every problem is one :class:`~locopower.errors.ConfigError`
line naming the file, the key, the value and the fix.

``motor`` takes either ``r_h_ohm`` or the datasheet's peak efficiency ``eta_max`` (then
``R_h = 4 eta_max R_a / (1 - eta_max)^2``), not both.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from locopower.errors import ConfigError
from locopower.sim.robot import Robot, builtin_robot
from locopower.sim.robot_schema import (
    FIELD_KEYS,
    LEGS,
    SCHEMA,
    _err,
    field_values,
    parse_yaml,
)

__all__ = [
    "FIELD_KEYS",
    "SCHEMA",
    "builtin_robot",
    "load_robot",
    "parse_yaml",
    "robot_from_mapping",
    "robot_to_mapping",
    "robot_yaml",
]

#: Largest robot file read [bytes] (a robot is a few dozen numbers).
MAX_BYTES = 256_000


def robot_from_mapping(doc: Any, *, where: str = "robot", base: Robot | None = None) -> Robot:
    """A :class:`Robot` from a parsed robot file (sections of values) over ``base`` (``None``:
    the file must give every key, as the built-in file does)."""
    names = frozenset(Robot.__dataclass_fields__)
    values = field_values(
        doc, where=where, base=None if base is None else base.to_dict(), fields=names
    )
    try:
        return Robot(**values)
    except ConfigError as exc:
        raise _err(where, str(exc)) from None


def load_robot(path: str | Path) -> Robot:
    """Read a robot file (defaults: the built-in robot). Raises ConfigError on any problem."""
    from locopower.fileio import read_text

    p = Path(path)
    where = f"--robot {p}"
    text = read_text(
        p, "--robot file", fix="give a robot YAML file (see `locopower robot show`)",
        max_bytes=MAX_BYTES, error=ConfigError,
    )  # fmt: skip
    doc = parse_yaml(text, where)
    if doc is None:
        raise _err(where, "is empty; give at least the values that differ from the built-in.")
    return robot_from_mapping(doc, where=where, base=builtin_robot())


def robot_to_mapping(robot: Robot) -> dict[str, Any]:
    """The robot as robot-file sections (every key; inverse of :func:`robot_from_mapping`)."""
    d = robot.to_dict()
    out: dict[str, Any] = {"name": d["name"]}
    for section, keys in SCHEMA.items():
        sec: dict[str, Any] = {}
        for k, f in keys.items():
            if f == "eta_max":
                continue
            if f.startswith("hip_") and f[4:] in LEGS:
                sec[k] = d["hip_positions_m"][LEGS.index(f[4:])]
            else:
                sec[k] = d[f]
        out[section] = sec
    return out


def robot_yaml(robot: Robot) -> str:
    """The resolved robot as robot-file YAML text (reads back to an equal robot)."""
    import yaml

    class _Dumper(yaml.SafeDumper):
        pass

    def flow_list(dumper, data):  # lists (triples, [x, y]) on one line, sections in blocks
        return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=True)

    _Dumper.add_representer(list, flow_list)
    head = f"# robot {robot.name}, hash {robot.hash} (locopower robot show)\n"
    body = yaml.dump(robot_to_mapping(robot), Dumper=_Dumper, sort_keys=False)
    return head + body
