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

import math
import re
from importlib import resources
from pathlib import Path
from typing import Any

from locopower.errors import ConfigError
from locopower.sim.robot import LEGS, Robot
from locopower.sim.robot_checks import nearest

#: Section -> file key -> :class:`Robot` field (``hips`` keys fill ``hip_positions_m``).
SCHEMA: dict[str, dict[str, str]] = {
    "body": {
        "total_mass_kg": "total_mass_kg",
        "half_size_m": "body_half_size_m",
        "ride_height_m": "ride_height_m",
    },
    "hips": {f"{leg}_xy_m": f"hip_{leg}" for leg in LEGS},
    "legs": {
        k: k
        for k in (
            "coxa_length_m thigh_length_m shank_length_m coxa_mass_kg thigh_mass_kg "
            "shank_mass_kg ankle_mass_kg"
        ).split()
    },
    "wheel": {"radius_m": "wheel_radius_m", "width_m": "wheel_width_m", "mass_kg": "wheel_mass_kg"},
    "workspace": {"d_offset_m": "d_offset_m", "reach_span_m": "reach_span_m"},
    "joints": {k: k for k in ("yaw_limit_rad", "hip_range_rad", "knee_range_rad")},
    "servo": {"kp_nm_per_rad": "servo_kp_nm_per_rad", "kv_nms_per_rad": "servo_kv_nms_per_rad"},
    "motor": {
        "r_a_ohm": "motor_r_a_ohm",
        "r_h_ohm": "motor_r_h_ohm",
        "eta_max": "eta_max",
        "k_nm_per_a": "motor_k_nm_per_a",
        "rotor_inertia_kgm2": "rotor_inertia_kgm2",
    },
    "gears": {
        "ratios": "gear_ratios",
        "eta_forward": "gear_eta_forward",
        "eta_back": "gear_eta_back",
    },
    "supply": {
        "voltage_v": "supply_voltage_v",
        "current_a": "supply_current_a",
        "basal_power_w": "basal_power_w",
    },
}
#: :class:`Robot` field -> ``section.key`` (for messages).
FIELD_KEYS: dict[str, str] = {
    "name": "name",
    "hip_positions_m": "hips",
    **{f: f"{s}.{k}" for s, keys in SCHEMA.items() for k, f in keys.items()},
}
#: Largest robot file read [bytes] (a robot is a few dozen numbers).
MAX_BYTES = 256_000
BUILTIN_FILE = "assets/roller_walker.yaml"
_TUPLES = {"body_half_size_m": 3, "servo_kp_nm_per_rad": 3, "servo_kv_nms_per_rad": 3,
           "gear_ratios": 3, "hip_range_rad": 2, "knee_range_rad": 2}  # fmt: skip


_EXPONENT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")


def _err(where: str, msg: str) -> ConfigError:
    return ConfigError(f"{where}: {msg}")


def _number(where: str, k: str, v: Any, *, null: bool = False) -> float | None:
    if v is None and null:
        return None
    if isinstance(v, str) and _EXPONENT.fullmatch(v.strip()):
        v = float(v)  # YAML 1.1 reads 1e-6 (no dot) as text; it is a number to a user
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise _err(where, f"{k}={v!r} must be a number (in the unit its name ends with).")
    if not math.isfinite(float(v)):
        raise _err(where, f"{k}={v!r} must be a finite number.")
    return float(v)


def _value(where: str, k: str, field: str, v: Any) -> Any:
    n = _TUPLES.get(field)
    if field.startswith("hip_") and field[4:] in LEGS:
        n = 2
    if n is None:
        return _number(where, k, v, null=field == "gear_eta_back")
    if not (isinstance(v, list) and len(v) == n):
        what = "[x, y]" if field.startswith("hip_") else f"a list of {n} numbers"
        if n == 3:
            what += " (yaw, hip, knee)" if field != "body_half_size_m" else " (x, y, z)"
        raise _err(where, f"{k}={v!r} must be {what}.")
    return tuple(_number(where, k, x) for x in v)


def robot_from_mapping(doc: Any, *, where: str = "robot", base: Robot | None = None) -> Robot:
    """A :class:`Robot` from a parsed robot file (sections of values) over ``base`` (default:
    the built-in robot; ``base=None`` while reading the built-in file itself needs every key)."""
    if not isinstance(doc, dict):
        raise _err(where, f"expected a mapping of sections ({', '.join(SCHEMA)}), got "
                   f"{type(doc).__name__}.")  # fmt: skip
    values: dict[str, Any] = {} if base is None else base.to_dict()
    hips = list(values.get("hip_positions_m", [None] * 4))
    eta_max = None
    for section, body in doc.items():
        if section == "name":
            if not isinstance(body, str):
                raise _err(where, f"name={body!r} must be a text.")
            values["name"] = body
            continue
        if section not in SCHEMA:
            hint = nearest(str(section), ["name", *SCHEMA])
            raise _err(where, f"unknown section {section!r}{hint}; sections: name, "
                       f"{', '.join(SCHEMA)}.")  # fmt: skip
        if not isinstance(body, dict):
            raise _err(where, f"section {section!r} must be a mapping of key: value.")
        for k, v in body.items():
            keys = SCHEMA[section]
            if k not in keys:
                other = [f"{s}.{kk}" for s, ks in SCHEMA.items() for kk in ks if kk == k]
                hint = f" (it belongs in {other[0]})" if other else nearest(str(k), keys)
                raise _err(where, f"unknown key {section}.{k}{hint}; {section} takes "
                           f"{', '.join(keys)}.")  # fmt: skip
            field, dotted = keys[k], f"{section}.{k}"
            if field == "eta_max":
                eta_max = _number(where, dotted, v)
                continue
            val = _value(where, dotted, field, v)
            if field.startswith("hip_") and field[4:] in LEGS:
                hips[LEGS.index(field[4:])] = val
            else:
                values[field] = val
    if eta_max is not None:
        if "r_h_ohm" in doc.get("motor", {}):
            raise _err(where, "motor takes r_h_ohm or eta_max, not both; remove one.")
        if not 0 < eta_max < 1:
            raise _err(where, f"motor.eta_max={eta_max!r} must lie in (0, 1).")
        r_a = values["motor_r_a_ohm"]
        values["motor_r_h_ohm"] = 4.0 * eta_max * r_a / (1.0 - eta_max) ** 2
    if any(h is None for h in hips):
        missing = [f"hips.{leg}_xy_m" for leg, h in zip(LEGS, hips, strict=True) if h is None]
        raise _err(where, f"missing {', '.join(missing)}.")
    values["hip_positions_m"] = tuple(tuple(h) for h in hips)
    names = {f for f in Robot.__dataclass_fields__}
    missing = sorted(names - set(values))
    if missing:
        raise _err(where, f"missing {', '.join(FIELD_KEYS.get(m, m) for m in missing)}.")
    values = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
    try:
        return Robot(**values)
    except ConfigError as exc:
        raise _err(where, str(exc)) from None


def parse_yaml(text: str, where: str) -> Any:
    """Parse YAML text; a syntax error becomes one ConfigError line with its position."""
    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or type(exc).__name__
        raise _err(where, f"not valid YAML{at} ({problem}); fix the syntax.") from None


def load_robot(path: str | Path) -> Robot:
    """Read a robot file (defaults: the built-in robot). Raises ConfigError on any problem."""
    from locopower.sim.robot import builtin_robot

    p = Path(path)
    where = f"--robot {p}"
    if not p.exists():
        raise _err(where, "no such file; give a robot YAML file (see `locopower robot show`).")
    if not p.is_file():
        raise _err(where, "is not a regular file; give a robot YAML file.")
    if p.stat().st_size > MAX_BYTES:
        raise _err(where, f"is {p.stat().st_size} bytes, more than a robot file's {MAX_BYTES}; "
                   "is it the right file?")  # fmt: skip
    try:
        text = p.read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise _err(where, f"cannot read it as UTF-8 text ({type(exc).__name__}).") from None
    if "\x00" in text:
        raise _err(where, "is a binary file, not a YAML robot file.")
    doc = parse_yaml(text, where)
    if doc is None:
        raise _err(where, "is empty; give at least the values that differ from the built-in.")
    return robot_from_mapping(doc, where=where, base=builtin_robot())


def read_builtin() -> Robot:
    """The built-in robot from its package file (every key given)."""
    text = resources.files("locopower.sim").joinpath(BUILTIN_FILE).read_text(encoding="utf-8")
    return robot_from_mapping(parse_yaml(text, BUILTIN_FILE), where=BUILTIN_FILE, base=None)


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
