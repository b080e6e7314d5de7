"""The robot file drives the physics (issue 26): same file, same results; masses, gears, designs.

Runs are short (5 s at omega = 2 pi: 5 gait periods) so the suite stays fast; the checks compare
two runs of the same length, or a run with a closed form evaluated on its own samples.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from locopower.energetics import STANDARD_GRAVITY_MPS2
from locopower.errors import ConfigError, OutOfValidityRangeError
from locopower.sim.api import run_skating_point
from locopower.sim.design import run_design_point
from locopower.sim.params import SimParams
from locopower.sim.robot import builtin_robot
from locopower.sim.robot_file import load_robot, robot_yaml
from locopower.sim.skating import simulate_skating

BUILTIN = builtin_robot()
GAIT = {"d0_m": 0.05, "theta0_rad": 0.2, "omega_radps": 2 * math.pi}
DURATION_S = 5.0


def _run(robot, params=None):
    return simulate_skating(
        GAIT["d0_m"], GAIT["theta0_rad"], GAIT["omega_radps"], duration_s=DURATION_S,
        robot=robot, params=params,
    )  # fmt: skip


def _window(res):
    return (res.t_s > res.window.start_s) & (res.t_s <= res.window.end_s)


def test_a_file_equal_to_the_built_in_robot_gives_identical_results(tmp_path):
    p = tmp_path / "copy.yaml"
    p.write_text(robot_yaml(BUILTIN))
    a = run_skating_point(GAIT, duration_s=DURATION_S)  # no robot: the built-in one
    b = run_skating_point(GAIT, duration_s=DURATION_S, robot=load_robot(p))
    skip = {"wall_time_s", "real_time_factor"}
    assert {k for k in a if k not in skip} == {k for k in b if k not in skip}
    for k, v in a.items():
        if k not in skip:  # deterministic: the same model, bit for bit
            assert v == b[k] or (isinstance(v, float) and math.isnan(v) and math.isnan(b[k])), k


def test_doubling_every_mass_doubles_the_wheel_loads_and_keeps_eps_wh():
    """All contact forces of the model are proportional to the wheel load (rolling resistance
    mu_t F_z, the slip-angle law c_a F_z v_axle / v_roll capped at mu_n F_z) and the loads to
    the weight, so with every mass doubled the body's accelerations, speed and epsilon_wh =
    P_wh / (m g v) stay the same; what does not scale is the drives (reflected rotor inertia,
    servo gains), which only move the joint tracking: measured +0.4 % in eps_wh, +0.7 % in
    speed, hence 3 %. The joint-level epsilons do change (gravity torques double, the
    armature's do not): that is what the test must not require."""
    light, heavy = _run(BUILTIN), _run(BUILTIN.scaled_masses(2.0))
    assert heavy.metrics["mass_kg"] == pytest.approx(2 * 37.6, rel=1e-12)
    loads = [r.series["wheel_load_n"][_window(r)] for r in (light, heavy)]
    # quasi-static: the four loads carry the weight (vertical body motion averages out)
    assert loads[0].sum(axis=1).mean() == pytest.approx(37.6 * STANDARD_GRAVITY_MPS2, rel=0.005)
    assert loads[1].mean(axis=0) == pytest.approx(2 * loads[0].mean(axis=0), rel=0.01)
    assert heavy.metrics["eps_wh"] == pytest.approx(light.metrics["eps_wh"], rel=0.03)
    assert heavy.metrics["speed_mps"] == pytest.approx(light.metrics["speed_mps"], rel=0.03)
    assert heavy.metrics["power_wh_w"] == pytest.approx(2 * light.metrics["power_wh_w"], rel=0.04)


def _closed_form_power_w(tau, omega, gears, robot):
    """Spec section 5 by hand (constant gear efficiency): tau_m = tau / (eta xi), omega_m =
    xi omega, i = tau_m / K + K omega_m / R_h, V = R_a i + K omega_m; P = V i summed."""
    eta, k = robot.gear_eta_forward, robot.motor_k_nm_per_a
    tau_m = tau / (eta * gears)
    w_m = omega * gears
    i = tau_m / k + k * w_m / robot.motor_r_h_ohm
    v = robot.motor_r_a_ohm * i + k * w_m
    return (v * i).sum(axis=1)


def test_twice_the_gear_ratio_changes_the_electrical_power_as_the_motor_model_says():
    robot = BUILTIN.with_(gear_ratios=tuple(2 * g for g in BUILTIN.gear_ratios))
    res = _run(robot, SimParams(gear_model="constant"))
    tau = res.series["joint_torque_nm"]
    omega = res.series["joint_speed_radps"]
    g2 = np.tile(np.asarray(robot.gear_ratios), 4)
    p2 = _closed_form_power_w(tau, omega, g2, robot)
    # the simulation's electrical power is the motor model at its own joint torques and speeds
    assert res.series["power_e_w"] == pytest.approx(p2, rel=1e-9, abs=1e-9)
    # ... and at the same torques and speeds the original gears draw another power, by the
    # closed form's ratio: i^2 R_a falls 4x, the speed terms grow 4x
    p1 = _closed_form_power_w(tau, omega, g2 / 2, robot)
    sel = _window(res)
    assert abs(p2[sel].mean() / p1[sel].mean() - 1) > 0.05  # the gear ratio matters
    tau_m1 = tau / (robot.gear_eta_forward * g2 / 2)
    joule_1 = robot.motor_r_a_ohm * (tau_m1 / robot.motor_k_nm_per_a) ** 2
    joule_2 = robot.motor_r_a_ohm * (tau_m1 / 2 / robot.motor_k_nm_per_a) ** 2
    assert joule_2.sum() == pytest.approx(joule_1.sum() / 4, rel=1e-12)
    # the armature follows the gear: J_rotor (2 xi)^2
    assert robot.armature_kgm2 == pytest.approx([4 * a for a in BUILTIN.armature_kgm2])


def test_design_point_changes_the_robot_and_records_it():
    out = run_design_point({**GAIT, "wheel_radius_m": 0.05}, robot=BUILTIN, duration_s=DURATION_S)
    assert out["wheel_radius_m"] == 0.05
    assert out["robot_base_hash"] == BUILTIN.hash
    assert out["robot_hash"] == BUILTIN.with_(wheel_radius_m=0.05).hash != BUILTIN.hash
    with pytest.raises(ConfigError, match=r"wheel\.radius_m=0\.3"):
        run_design_point({**GAIT, "wheel_radius_m": 0.3}, robot=BUILTIN, duration_s=DURATION_S)


def test_the_workspace_of_the_robot_bounds_d0():
    wide = BUILTIN.with_(reach_span_m=0.2, thigh_length_m=0.25)
    assert run_skating_point({"d0_m": 0.09}, duration_s=4.0, robot=wide)["d0_m"] == 0.09
    with pytest.raises(OutOfValidityRangeError, match=r"d0_m=0.09 .*\[0, 0.08\]"):
        run_skating_point({"d0_m": 0.09}, duration_s=4.0)


def test_a_crawl_posture_keeps_the_robot_of_the_rows():
    """--ride-height-m is a posture of the gait, not another robot: a resumed crawl sweep
    with it must find its own rows (robot_hash of the robot given)."""
    from locopower.sim.api import run_crawl_point

    out = run_crawl_point({"speed_mps": 0.12}, ride_height_m=0.19)
    assert out["robot_hash"] == BUILTIN.hash and out["ride_height_m"] == 0.19
