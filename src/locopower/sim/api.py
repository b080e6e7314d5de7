"""Stable single-run API used by studies (sweeps, optimisation, executors) and the CLI.

``run_skating_point`` is a top-level, picklable, deterministic function: one MuJoCo simulation
of straight skating at the given gait parameters, returning plain floats and bools.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

from locopower.errors import ConfigError
from locopower.sim import gait_table
from locopower.sim.motor import NEGATIVE_POWER_CHOICES, NegativePower

if TYPE_CHECKING:
    from locopower.sim.params import SimParams
    from locopower.sim.robot import Robot
    from locopower.sim.surfaces import Surface

#: Default skating parameters (spec study 1 and the centre of studies 3 and 4), from the gait
#: table (:mod:`locopower.sim.gait_table`).
SKATING_DEFAULTS: dict[str, float] = gait_table.defaults("skating")
#: Validity range of each skating parameter (inclusive), from the gait table (which says why).
SKATING_BOUNDS: dict[str, tuple[float, float]] = gait_table.bounds("skating")

#: Keys every run returns (plus extras such as ``duration_s``, ``sim_time_s``, ``wall_time_s``).
METRIC_KEYS: tuple[str, ...] = (
    "speed_mps",
    "power_wh_w",
    "power_j_w",
    "power_e_w",
    "eps_wh",
    "eps_j",
    "eps_e",
    "steady_state",
)


def default_duration_s(omega_radps: float) -> float:
    """Default simulated time [s]: 10 gait periods, at least 20 s (warm start included)."""
    return max(20.0, 10.0 * 2.0 * math.pi / omega_radps)


def resolve_skating_point(
    point: Mapping[str, float], *, extrapolate: bool = False, robot: Robot | None = None
) -> dict[str, float]:
    """Fill missing parameters from :data:`SKATING_DEFAULTS` and check them against the bounds
    (those of ``robot``'s workspace: :func:`locopower.sim.gait_table.for_robot`).

    Raises
    ------
    ConfigError
        For an unknown parameter name or a non-finite value.
    OutOfValidityRangeError
        For a value outside :data:`SKATING_BOUNDS` (unless ``extrapolate``).
    """
    unknown = set(point) - set(SKATING_DEFAULTS)
    if unknown:
        raise ConfigError(
            f"unknown skating parameter(s) {sorted(unknown)}; expected a subset of "
            f"{list(SKATING_DEFAULTS)}."
        )
    out = gait_table.defaults("skating", robot)
    for k, v in point.items():
        p = gait_table.for_robot(gait_table.parameter(k), robot)
        out[k] = p.check(v, extrapolate=extrapolate)
    return out


def run_skating_point(
    point: Mapping[str, float],
    *,
    duration_s: float | None = None,
    seed: int = 0,
    negative_power: NegativePower = "count",
    extrapolate: bool = False,
    warm_start: bool = True,
    params: SimParams | None = None,
    surface: Surface | str | None = None,
    robot: Robot | None = None,
) -> dict[str, float | bool | str]:
    """Simulate straight skating once and return its metrics.

    Parameters
    ----------
    point
        Any subset of ``d0_m`` [m], ``theta0_rad`` [rad], ``omega_radps`` [rad/s], ``phi_rad``
        [rad]; missing keys take :data:`SKATING_DEFAULTS`.
    duration_s
        Simulated time of the measured run [s], settling included (default
        :func:`default_duration_s`).
    seed
        Recorded only: the simulation is deterministic (no random input), so equal arguments
        give equal results on the same machine.
    negative_power
        Regenerated electrical power in ``power_e_w``: ``"count"`` or ``"clip"`` (both are
        also returned as ``power_e_count_w`` / ``power_e_clip_w``).
    extrapolate
        Allow parameters outside :data:`SKATING_BOUNDS`.
    warm_start
        Start near the steady state found by
        :func:`locopower.sim.skating.find_steady_speed` (default; its probes add to
        ``sim_time_s``) or from rest (then give a long ``duration_s``).
    params
        Lateral contact law, gear model, rotor inertia, time step, integrator
        (:class:`locopower.sim.params.SimParams`; default: the calibrated defaults).
    surface
        Floor: a :class:`locopower.sim.surfaces.Surface` or a built-in name (its rolling
        resistance ``mu_t`` and wheel-floor friction ``mu_n``); default ``None``: vinyl, the
        spec's floor.
    robot
        The robot (default: the built-in Roller-Walker); its name and hash come back as
        ``robot_name``, ``robot_hash``.

    Returns
    -------
    dict
        :data:`METRIC_KEYS` plus extras (``d0_m`` ... ``phi_rad``, ``power_roll_w``,
        ``power_slip_w``, ``power_j_net_w``, ``quasi_static_speed_mps``, ``duration_s``,
        ``sim_time_s``, ``wall_time_s``, ``real_time_factor``, ``seed``, ...). Epsilons are NaN
        when the robot does not move forward.

    Raises
    ------
    OutOfValidityRangeError
        For a parameter outside :data:`SKATING_BOUNDS` (a :class:`LocopowerError`).
    """
    from locopower.sim.skating import simulate_skating

    p = resolve_skating_point(point, extrapolate=extrapolate, robot=robot)
    floor = _floor(surface)
    if negative_power not in NEGATIVE_POWER_CHOICES:
        raise ConfigError(
            f"negative_power={negative_power!r} must be one of {NEGATIVE_POWER_CHOICES}."
        )
    if duration_s is None:
        duration_s = default_duration_s(p["omega_radps"])
    result = simulate_skating(
        p["d0_m"],
        p["theta0_rad"],
        p["omega_radps"],
        p["phi_rad"],
        duration_s=float(duration_s),
        negative_power=negative_power,
        warm_start="search" if warm_start else False,
        params=params,
        robot=robot,
        **floor,
    )
    out: dict[str, float | bool | str] = {k: result.metrics[k] for k in METRIC_KEYS}
    _copy_extras(out, result.metrics)
    out.update(p)
    out["seed"] = int(seed)
    return out


def _floor(surface: Surface | str | None) -> dict[str, float]:
    """``mu_n`` and ``mu_t`` of a surface (keywords of the simulate functions)."""
    from locopower.sim.surfaces import resolve_surface

    s = resolve_surface(surface)
    return {"mu_n": s.lateral_friction, "mu_t": s.rolling_resistance}


def _copy_extras(out: dict, metrics: Mapping) -> None:
    """Copy the scalar extras (numbers, flags; the robot's name and hash) into ``out``."""
    for k, v in metrics.items():
        if k not in out and (isinstance(v, bool | int | float) or k in ROBOT_KEYS):
            out[k] = v


#: The robot's identity in every run's metrics (text columns of result tables).
ROBOT_KEYS: tuple[str, ...] = ("robot_name", "robot_hash")


#: Validity range of the crawl's commanded speed [m/s] (spec study 5), from the gait table.
CRAWL_BOUNDS: dict[str, tuple[float, float]] = gait_table.bounds("crawl")
#: Default commanded crawl speed [m/s], from the gait table.
CRAWL_DEFAULTS: dict[str, float] = gait_table.defaults("crawl")
#: Keys a crawl run returns beyond :data:`METRIC_KEYS`.
CRAWL_EXTRA_KEYS: tuple[str, ...] = ("stability_margin_min_m", "fell")


def run_crawl_point(
    point: Mapping[str, float],
    *,
    duration_s: float | None = None,
    seed: int = 0,
    negative_power: NegativePower = "count",
    extrapolate: bool = False,
    params: SimParams | None = None,
    lateral_reach_m: float | None = None,
    ride_height_m: float | None = None,
    surface: Surface | str | None = None,
    robot: Robot | None = None,
) -> dict[str, float | bool | str]:
    """Simulate the statically stable crawl (wheels as soles) once and return its metrics.

    Parameters
    ----------
    point
        ``{"speed_mps": v}``: commanded speed [m/s] within :data:`CRAWL_BOUNDS`.
    duration_s
        Simulated time [s] (default 4 gait periods, the first one excluded from averaging).
    seed
        Recorded only (the simulation is deterministic).
    negative_power, extrapolate, params
        As in :func:`run_skating_point`.
    lateral_reach_m
        Crawl posture: neutral sideways distance from the hip yaw axis to the foot [m]
        (default :class:`locopower.sim.crawl.CrawlGait`'s 0.30 m).
    ride_height_m
        Crawl posture: height of the hip pitch axes above the floor [m] (default the
        robot's 0.2025 m).
    surface
        Floor (:class:`locopower.sim.surfaces.Surface` or a built-in name; default vinyl): the
        locked wheels are soles, so only its friction ``mu_n`` plays a part.
    robot
        The robot (default: the built-in Roller-Walker).

    Returns
    -------
    dict
        :data:`METRIC_KEYS`, ``stability_margin_min_m`` (measured, [m]) and ``fell``, plus
        extras (``commanded_speed_mps``, ``margin_lost``, ``planned_margin_min_m``,
        ``period_s``, ...). A gait that fell or lost its margin has NaN speed/powers/epsilons.
    """
    from locopower.sim.crawl_sim import simulate_crawl

    v, base, cfg, gait = _crawl_setup(point, extrapolate, lateral_reach_m, ride_height_m, robot)
    if negative_power not in NEGATIVE_POWER_CHOICES:
        raise ConfigError(
            f"negative_power={negative_power!r} must be one of {NEGATIVE_POWER_CHOICES}."
        )
    res = simulate_crawl(
        v,
        duration_s=duration_s,
        negative_power=negative_power,
        robot=cfg,
        params=params,
        gait=gait,
        mu_n=_floor(surface)["mu_n"],
    )
    out: dict[str, float | bool | str] = {k: res.metrics[k] for k in METRIC_KEYS + CRAWL_EXTRA_KEYS}
    _copy_extras(out, res.metrics)
    out.update(robot_name=base.name, robot_hash=base.hash)
    out["seed"] = int(seed)
    return out


def _crawl_setup(point, extrapolate, lateral_reach_m, ride_height_m, robot):
    """The checked commanded speed, the robot (as given, and in the gait's posture) and the
    gait of a crawl point."""
    from locopower.sim.crawl import CrawlGait
    from locopower.sim.robot import builtin_robot

    unknown = set(point) - {"speed_mps"}
    if unknown or "speed_mps" not in point:
        raise ConfigError(
            f"crawl point {dict(point)!r} must be exactly {{'speed_mps': v}} with v in m/s."
        )
    v = gait_table.parameter("speed_mps").check(point["speed_mps"], extrapolate=extrapolate)
    base = robot or builtin_robot()
    cfg = base
    if ride_height_m is not None:  # a posture of the gait: the rows still record ``base``
        cfg = cfg.with_(ride_height_m=float(ride_height_m))
    gait = (
        CrawlGait(v) if lateral_reach_m is None else CrawlGait(v, lateral_reach_m=lateral_reach_m)
    )
    return v, base, cfg, gait


def check_point(
    gait: str,
    point: Mapping[str, float],
    *,
    duration_s: float | None = None,
    extrapolate: bool = False,
    lateral_reach_m: float | None = None,
    ride_height_m: float | None = None,
    robot: Robot | None = None,
) -> None:
    """Refuse a point as its run would, without simulating (a sweep checks its whole grid
    before the first run, so a value ``simulate`` refuses is refused, not a failed row).

    Checks the validity ranges (unless ``extrapolate``), the skating workspace and window
    (:func:`locopower.sim.validity.check_gait_workspace`, always; ``duration_s`` default: the
    run's) and the crawl posture (``lateral_reach_m``, ``ride_height_m``), for ``robot``
    (default: the built-in Roller-Walker).

    Raises
    ------
    LocopowerError
        :class:`ConfigError` or :class:`~locopower.errors.OutOfValidityRangeError`, the
        message of the run's own check.
    """
    if gait == "crawl":
        _crawl_setup(point, extrapolate, lateral_reach_m, ride_height_m, robot)
        return
    from locopower.sim.robot import builtin_robot
    from locopower.sim.validity import check_gait_workspace

    p = resolve_skating_point(point, extrapolate=extrapolate, robot=robot)
    if duration_s is None:
        duration_s = default_duration_s(p["omega_radps"])
    check_gait_workspace(
        p["d0_m"], p["theta0_rad"], p["omega_radps"], p["phi_rad"], float(duration_s),
        robot or builtin_robot(),
    )  # fmt: skip
