"""The robot file's layout: sections, keys, their :class:`~locopower.sim.robot.Robot` fields.

Shared by the robot (:mod:`locopower.sim.robot`, which reads the built-in file), the robot-file
reader and writer (:mod:`locopower.sim.robot_file`) and the checks
(:mod:`locopower.sim.robot_checks`); it imports none of them. Turning a parsed file into field
values (units in the key names, unknown keys refused with the nearest known one, one
:class:`~locopower.errors.ConfigError` line per problem) happens here: :func:`field_values`.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterable
from typing import Any

from locopower.errors import ConfigError

#: Leg names in model order: front-left, front-right, hind-left, hind-right.
LEGS: tuple[str, ...] = ("FL", "FR", "HL", "HR")
#: +1 for legs on the left (+y) side, -1 on the right.
LEG_SIDE: dict[str, int] = {"FL": 1, "FR": -1, "HL": 1, "HR": -1}
#: True for the front legs.
LEG_FRONT: dict[str, bool] = {"FL": True, "FR": True, "HL": False, "HR": False}
#: The built-in robot's file, in the package ``locopower.sim``.
BUILTIN_FILE = "assets/roller_walker.yaml"


def nearest(name: str, known: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest known name, or an empty string."""
    close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.5)
    return f" (did you mean {close[0]!r}?)" if close else ""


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


def field_values(
    doc: Any, *, where: str, base: dict[str, Any] | None, fields: frozenset[str]
) -> dict[str, Any]:
    """The :class:`~locopower.sim.robot.Robot` field values of a parsed robot file (sections
    of values) over ``base`` (a robot's ``to_dict()``; ``None``: the file must give every one
    of ``fields``)."""
    if not isinstance(doc, dict):
        raise _err(where, f"expected a mapping of sections ({', '.join(SCHEMA)}), got "
                   f"{type(doc).__name__}.")  # fmt: skip
    values: dict[str, Any] = {} if base is None else dict(base)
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
    missing = sorted(fields - set(values))
    if missing:
        raise _err(where, f"missing {', '.join(FIELD_KEYS.get(m, m) for m in missing)}.")
    return {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}


def parse_yaml(text: str, where: str) -> Any:
    """Parse YAML text; a syntax error becomes one ConfigError line with its position."""
    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        from locopower.errors import yaml_error_line

        raise _err(where, f"not valid YAML: {yaml_error_line(exc)}") from None
