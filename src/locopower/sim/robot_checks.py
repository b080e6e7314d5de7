"""Physical checks of a :class:`locopower.sim.robot.Robot`, run on construction.

Each check raises one :class:`~locopower.errors.ConfigError` naming the robot-file key
(``wheel.radius_m``), its value, what it must be and the fix: numbers finite and of the right
shape; masses, lengths and motor constants positive; a body mass left after the legs; hips on
their sides; a workspace the legs reach, inside the hip and knee ranges; a wheel that fits the
leg (below the hip axis, smaller than the shank, clear of the body).
"""

from __future__ import annotations

import math
from typing import Any

from locopower.errors import ConfigError
from locopower.sim.kinematics import leg_ik
from locopower.sim.robot_schema import FIELD_KEYS, LEG_FRONT, LEG_SIDE, LEGS

#: A :class:`locopower.sim.robot.Robot` (not imported: the robot imports these checks).
Robot = Any

_POSITIVE = (
    "total_mass_kg ride_height_m coxa_length_m thigh_length_m shank_length_m coxa_mass_kg "
    "thigh_mass_kg shank_mass_kg ankle_mass_kg wheel_radius_m wheel_width_m wheel_mass_kg "
    "d_offset_m reach_span_m yaw_limit_rad motor_r_a_ohm motor_r_h_ohm motor_k_nm_per_a "
    "rotor_inertia_kgm2 supply_voltage_v supply_current_a"
).split()
_POSITIVE_TRIPLES = (
    "body_half_size_m",
    "servo_kp_nm_per_rad",
    "servo_kv_nms_per_rad",
    "gear_ratios",
)


def key(field: str) -> str:
    """The robot-file key (``section.key``) of a :class:`Robot` field."""
    return FIELD_KEYS.get(field, field)


def _fail(field: str, value: Any, must: str, fix: str = "") -> None:
    v = list(value) if isinstance(value, tuple) else value
    raise ConfigError(f"{key(field)}={v!r} {must}{'; ' + fix if fix else ''}.")


def _finite(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _numbers(r: Robot, field: str, n: int) -> None:
    v = getattr(r, field)
    if not (isinstance(v, tuple) and len(v) == n and all(_finite(x) for x in v)):
        _fail(field, v, f"must be a list of {n} finite numbers")


def check_robot(r: Robot) -> None:
    """Raise :class:`ConfigError` for the first value of ``r`` that makes no physical sense."""
    if not (isinstance(r.name, str) and r.name.strip() and len(r.name) <= 80):
        _fail("name", r.name, "must be a non-empty text of at most 80 characters")
    for f in _POSITIVE:
        v = getattr(r, f)
        if not (_finite(v) and v > 0):
            _fail(f, v, "must be a finite number > 0")
    if not (_finite(r.basal_power_w) and r.basal_power_w >= 0):
        _fail("basal_power_w", r.basal_power_w, "must be a finite power >= 0 W")
    for f in _POSITIVE_TRIPLES:
        _numbers(r, f, 3)
        if not all(x > 0 for x in getattr(r, f)):
            _fail(f, getattr(r, f), "must be three numbers > 0 (yaw, hip, knee)")
    for f in ("hip_range_rad", "knee_range_rad"):
        _numbers(r, f, 2)
        lo, hi = getattr(r, f)
        if not lo < hi:
            _fail(f, getattr(r, f), "must be [low, high] with low < high")
    if not (
        isinstance(r.hip_positions_m, tuple)
        and len(r.hip_positions_m) == 4
        and all(
            isinstance(p, tuple) and len(p) == 2 and all(map(_finite, p)) for p in r.hip_positions_m
        )
    ):
        _fail("hip_positions_m", r.hip_positions_m, "must hold an [x, y] pair per leg")
    if not (0 < r.gear_eta_forward <= 1 if _finite(r.gear_eta_forward) else False):
        _fail("gear_eta_forward", r.gear_eta_forward, "must lie in (0, 1]")
    eb = r.gear_eta_back
    if eb is not None and not (_finite(eb) and 0 <= eb <= 1):
        _fail("gear_eta_back", eb, "must lie in [0, 1] or be null (then max(0, 2 - 1/eta))")
    if r.yaw_limit_rad > math.pi / 2 + 1e-12:
        _fail("yaw_limit_rad", r.yaw_limit_rad, "must be <= pi/2 (the wheel would face backwards)")
    _check_masses(r)
    _check_hips(r)
    _check_wheel(r)
    _check_workspace(r)


def _check_masses(r: Robot) -> None:
    if r.body_mass_kg <= 0:
        _fail(
            "total_mass_kg",
            r.total_mass_kg,
            f"leaves no mass for the body after the four legs ({4 * r.leg_mass_kg:.4g} kg)",
            "raise it or lighten the links",
        )


def _check_hips(r: Robot) -> None:
    for leg, (x, y) in zip(LEGS, r.hip_positions_m, strict=True):
        if y * LEG_SIDE[leg] <= 0:
            side = "left (y > 0)" if LEG_SIDE[leg] > 0 else "right (y < 0)"
            _fail(f"hip_{leg}", [x, y], f"must lie on the {side} side of the body")
    fx = [x for leg, (x, _) in zip(LEGS, r.hip_positions_m, strict=True) if LEG_FRONT[leg]]
    hx = [x for leg, (x, _) in zip(LEGS, r.hip_positions_m, strict=True) if not LEG_FRONT[leg]]
    if min(fx) <= max(hx):
        _fail(
            "hip_FL", list(r.hip_positions_m[0]), "front hips must lie ahead of the hind hips (x)"
        )


def _check_workspace(r: Robot) -> None:
    drop = r.foot_drop_m
    lmax = r.thigh_length_m + r.shank_length_m
    lmin = abs(r.thigh_length_m - r.shank_length_m)
    far = math.hypot(r.d_offset_m + r.reach_span_m - r.coxa_length_m, drop)
    near = math.hypot(r.d_offset_m - r.coxa_length_m, drop)
    if drop <= 0 or far >= lmax or near <= lmin:
        raise ConfigError(
            f"legs.thigh_length_m={r.thigh_length_m}, legs.shank_length_m={r.shank_length_m} "
            f"and body.ride_height_m={r.ride_height_m} cannot reach d in [{r.d_offset_m:g}, "
            f"{r.d_offset_m + r.reach_span_m:g}] m (workspace.d_offset_m + reach_span_m): the "
            f"hip-to-wheel distance spans [{near:.4g}, {far:.4g}] m, the leg [{lmin:.4g}, "
            f"{lmax:.4g}] m; lengthen the links, lower the body or shrink the workspace."
        )
    for d in (r.d_offset_m, r.d_offset_m + r.reach_span_m):
        a = leg_ik(
            d, drop, 0.0, side=1, coxa_m=r.coxa_length_m, thigh_m=r.thigh_length_m,
            shank_m=r.shank_length_m,
        )  # fmt: skip
        for f, q in (("hip_range_rad", float(a.hip)), ("knee_range_rad", float(a.knee))):
            lo, hi = getattr(r, f)
            if not lo <= q <= hi:
                _fail(
                    f,
                    getattr(r, f),
                    f"excludes {q:.4g} rad, the joint angle at reach d = {d:g} m of the workspace",
                    "widen the range or shrink the workspace",
                )


def _check_wheel(r: Robot) -> None:
    if r.wheel_radius_m >= r.shank_length_m:
        _fail(
            "wheel_radius_m",
            r.wheel_radius_m,
            f"must be smaller than legs.shank_length_m = {r.shank_length_m} m (the wheel hangs "
            "from the shank)",
        )
    if r.foot_drop_m <= r.wheel_radius_m:
        _fail(
            "wheel_radius_m",
            r.wheel_radius_m,
            f"must be below half of body.ride_height_m = {r.ride_height_m} m so the wheel hangs "
            "below the hip axis",
            "raise the body or take a smaller wheel",
        )
    inner = min(abs(y) for _, y in r.hip_positions_m) + r.d_offset_m - r.wheel_half_width_m
    clear_side = inner > r.body_half_size_m[1]
    clear_below = 2 * r.wheel_radius_m < r.ride_height_m - r.body_half_size_m[2]
    if not (clear_side or clear_below):
        _fail(
            "wheel_radius_m",
            r.wheel_radius_m,
            "makes the wheel hit the body (it is neither outside the body's side nor below its "
            "bottom at the smallest reach)",
            "take a smaller or narrower wheel, or a larger workspace.d_offset_m",
        )
