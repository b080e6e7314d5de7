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
    point: Mapping[str, float], *, extrapolate: bool = False
) -> dict[str, float]:
    """Fill missing parameters from :data:`SKATING_DEFAULTS` and check them against the bounds.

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
    out = dict(SKATING_DEFAULTS)
    for k, v in point.items():
        out[k] = gait_table.parameter(k).check(v, extrapolate=extrapolate)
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
) -> dict[str, float | bool]:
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

    p = resolve_skating_point(point, extrapolate=extrapolate)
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
        **floor,
    )
    out: dict[str, float | bool] = {k: result.metrics[k] for k in METRIC_KEYS}
    for k, v in result.metrics.items():
        if k not in out and isinstance(v, bool | int | float):
            out[k] = v
    out.update(p)
    out["seed"] = int(seed)
    return out


def _floor(surface: Surface | str | None) -> dict:
    """``config`` (the robot with the surface's ``mu_n``) and ``mu_t`` of a surface."""
    from dataclasses import replace

    from locopower.sim.model import RollerWalkerConfig
    from locopower.sim.surfaces import resolve_surface

    s = resolve_surface(surface)
    cfg = RollerWalkerConfig()
    if s.lateral_friction != cfg.mu_n:
        cfg = replace(cfg, mu_n=s.lateral_friction)
    return {"config": cfg, "mu_t": s.rolling_resistance}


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
) -> dict[str, float | bool]:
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

    Returns
    -------
    dict
        :data:`METRIC_KEYS`, ``stability_margin_min_m`` (measured, [m]) and ``fell``, plus
        extras (``commanded_speed_mps``, ``margin_lost``, ``planned_margin_min_m``,
        ``period_s``, ...). A gait that fell or lost its margin has NaN speed/powers/epsilons.
    """
    from locopower.sim.crawl_sim import simulate_crawl

    v, cfg, gait = _crawl_setup(point, extrapolate, lateral_reach_m, ride_height_m, surface)
    if negative_power not in NEGATIVE_POWER_CHOICES:
        raise ConfigError(
            f"negative_power={negative_power!r} must be one of {NEGATIVE_POWER_CHOICES}."
        )
    res = simulate_crawl(
        v,
        duration_s=duration_s,
        negative_power=negative_power,
        config=cfg,
        params=params,
        gait=gait,
    )
    out: dict[str, float | bool] = {k: res.metrics[k] for k in METRIC_KEYS + CRAWL_EXTRA_KEYS}
    for k, val in res.metrics.items():
        if k not in out and isinstance(val, bool | int | float):
            out[k] = val
    out["seed"] = int(seed)
    return out


def _crawl_setup(point, extrapolate, lateral_reach_m, ride_height_m, surface):
    """The checked commanded speed, robot configuration and gait of a crawl point."""
    from dataclasses import replace

    from locopower.sim.crawl import CrawlGait

    unknown = set(point) - {"speed_mps"}
    if unknown or "speed_mps" not in point:
        raise ConfigError(
            f"crawl point {dict(point)!r} must be exactly {{'speed_mps': v}} with v in m/s."
        )
    v = gait_table.parameter("speed_mps").check(point["speed_mps"], extrapolate=extrapolate)
    cfg = _floor(surface)["config"]
    if ride_height_m is not None:
        cfg = replace(cfg, ride_height_m=float(ride_height_m))
    gait = (
        CrawlGait(v) if lateral_reach_m is None else CrawlGait(v, lateral_reach_m=lateral_reach_m)
    )
    return v, cfg, gait


def check_point(
    gait: str,
    point: Mapping[str, float],
    *,
    duration_s: float | None = None,
    extrapolate: bool = False,
    lateral_reach_m: float | None = None,
    ride_height_m: float | None = None,
) -> None:
    """Refuse a point as its run would, without simulating (a sweep checks its whole grid
    before the first run, so a value ``simulate`` refuses is refused, not a failed row).

    Checks the validity ranges (unless ``extrapolate``), the skating workspace and window
    (:func:`locopower.sim.validity.check_gait_workspace`, always; ``duration_s`` default: the
    run's) and the crawl posture (``lateral_reach_m``, ``ride_height_m``).

    Raises
    ------
    LocopowerError
        :class:`ConfigError` or :class:`~locopower.errors.OutOfValidityRangeError`, the
        message of the run's own check.
    """
    if gait == "crawl":
        _crawl_setup(point, extrapolate, lateral_reach_m, ride_height_m, None)
        return
    from locopower.sim.model import RollerWalkerConfig
    from locopower.sim.validity import check_gait_workspace

    p = resolve_skating_point(point, extrapolate=extrapolate)
    if duration_s is None:
        duration_s = default_duration_s(p["omega_radps"])
    check_gait_workspace(
        p["d0_m"], p["theta0_rad"], p["omega_radps"], p["phi_rad"], float(duration_s),
        RollerWalkerConfig(),
    )  # fmt: skip
