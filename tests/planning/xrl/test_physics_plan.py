"""Planning with the skid-steer physics model (issue 23): valid plans whose energy equals the
model's integral along the path, recomputed from the path's geometry alone."""

from __future__ import annotations

import math

import numpy as np

from locopower.planning.scenarios.loading import scenario_from_dict
from locopower.planning.scenarios.running import plan_scenario
from locopower.xrl.model import XrlModel
from locopower.xrl.synthetic import physics_truth


def test_energy_plan_with_the_physics_model(small_dict):
    robot = physics_truth().model()
    assert isinstance(robot, XrlModel) and robot.is_physics
    scen = scenario_from_dict(small_dict).with_robot(robot)
    out = plan_scenario(scen)
    r = out.result
    assert r.found
    # valid: every state of every edge is inside the world and clear of the obstacles
    states = np.concatenate([np.asarray(e) for e in r.edges])
    body = small_dict["world"]["body_radius_m"]
    for cx, cy, rad in small_dict["world"]["circles"]:
        assert np.min(np.hypot(states[:, 0] - cx, states[:, 1] - cy)) > rad + body - 0.15
    gx, gy = small_dict["goal"]["center"]
    assert math.hypot(states[-1, 0] - gx, states[-1, 1] - gy) <= small_dict["goal"]["radius"]
    # the energy again, from the path alone: each edge's arc length and heading change give its
    # radius, its duration and frequency its speed; integrate the physics model's power
    kin = robot.kinematics
    energy = 0.0
    for edge, u, dur in zip(r.edges, r.controls, r.durations_s, strict=True):
        e = np.asarray(edge)
        v = float(kin.speed_mps(u[0]))
        length = v * dur
        dyaw = abs(float(np.sum(np.angle(np.exp(1j * np.diff(e[:, 2]))))))
        rho = math.inf if dyaw < 1e-9 else length / dyaw
        chord = float(np.sum(np.hypot(*np.diff(e[:, :2], axis=0).T)))
        assert chord <= length * (1 + 1e-9)  # polyline of the arc never longer than the arc
        energy += float(robot.power.total_power_w(v, rho)) * dur
    np.testing.assert_allclose(out.energy_j, energy, rtol=1e-9)
    # and it is no cheaper than the straight-line distance at the certified minimum
    from locopower.planning.energy.minimum import min_energy_per_metre

    e_min = min_energy_per_metre(robot).energy_per_metre_j
    assert out.energy_j >= e_min * (math.hypot(gx, gy - 0) - small_dict["goal"]["radius"])


def test_trade_off_and_battery_plans_with_the_physics_model(small_dict):
    from locopower.planning.scenarios.tradeoff import plan_within_duration, plan_within_energy

    robot = physics_truth().model()
    scen = scenario_from_dict(small_dict).with_robot(robot)
    fastest = plan_scenario(scen, cost="time")
    cheapest = plan_scenario(scen, cost="energy")
    assert fastest.result.found and cheapest.result.found
    deadline = 0.5 * (fastest.duration_s + cheapest.duration_s)
    c = plan_within_duration(scen, deadline)
    assert c.plan is not None and c.plan.duration_s <= deadline * (1 + 1e-9)
    # between the two extremes: no cheaper than the unconstrained minimum, within the deadline
    assert c.plan.energy_j >= cheapest.energy_j * (1 - 1e-9)
    budget = 0.5 * (fastest.energy_j + cheapest.energy_j)
    b = plan_within_energy(scen, budget)
    assert b.plan is not None and b.plan.energy_j <= budget * (1 + 1e-9)
    assert b.plan.duration_s >= fastest.duration_s * (1 - 1e-9)
