"""Design studies: one run of a robot whose design parameters are part of the point.

A sweep or an optimisation over robot parameters (``--robot-param wheel_radius_m=0.03:0.06:4``)
runs :func:`run_design_point`: the point holds gait parameters and design parameters
(:func:`locopower.sim.robot.design_parameters`: the robot's scalar fields plus
``gear_ratio_scale`` and ``mass_scale``); the design ones change the base robot
(:func:`locopower.sim.robot.with_design`, validated like a robot file), the gait ones go to the
gait's point function. A design the checks refuse (a wheel that does not fit the leg, a
workspace the legs cannot reach) raises, so a sweep records it as a failed row with the reason.

Every row records the simulated design's ``robot_name``, ``robot_hash`` and the base robot's
``robot_base_hash``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from locopower.sim.robot import Robot, builtin_robot, design_parameters, with_design


def split_point(point: Mapping[str, float]) -> tuple[dict[str, float], dict[str, float]]:
    """``(gait parameters, design parameters)`` of a point."""
    names = set(design_parameters())
    gait = {k: v for k, v in point.items() if k not in names}
    design = {k: float(v) for k, v in point.items() if k in names}
    return gait, design


def run_design_point(
    point: Mapping[str, float],
    *,
    robot: Robot | None = None,
    gait: str = "skating",
    **kwargs: Any,
) -> dict[str, Any]:
    """Simulate ``point`` (gait and design parameters) on ``robot`` with its design changed.

    Parameters
    ----------
    point
        Gait parameters of ``gait`` and design parameters (see the module docstring).
    robot
        The base robot (default: the built-in Roller-Walker).
    gait
        ``"skating"`` (:func:`locopower.sim.api.run_skating_point`) or ``"crawl"``
        (:func:`locopower.sim.api.run_crawl_point`).
    kwargs
        Passed on to the point function (``duration_s``, ``seed``, ``params``, ...).

    Returns
    -------
    dict
        The point function's metrics plus the design parameters and ``robot_base_hash``.
    """
    from locopower.sim import api

    base = robot or builtin_robot()
    gait_point, design = split_point(point)
    designed = with_design(base, design)
    fn = api.run_skating_point if gait == "skating" else api.run_crawl_point
    out = dict(fn(gait_point, robot=designed, **kwargs))
    out.update(design)
    out["robot_base_hash"] = base.hash
    return out
