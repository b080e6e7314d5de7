"""Leg kinematics, skating trajectory and the MuJoCo model's geometry/mass configuration."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from locopower.errors import ConfigError
from locopower.sim.kinematics import leg_fk, leg_ik
from locopower.sim.model import LEGS, ModelIndex, default_mjcf, load_model
from locopower.sim.robot import builtin_robot
from locopower.sim.trajectory import PHI_FR_RAD, SkatingTrajectory

CFG = builtin_robot()
LEN = {"coxa_m": CFG.coxa_length_m, "thigh_m": CFG.thigh_length_m, "shank_m": CFG.shank_length_m}


@settings(max_examples=60, deadline=None)
@given(
    d=st.floats(CFG.d_offset_m, CFG.d_offset_m + 0.16),
    drop=st.floats(CFG.foot_drop_m - 0.06, CFG.foot_drop_m),
    theta=st.floats(-0.4, 0.4),
    side=st.sampled_from([-1, 1]),
)
def test_ik_inverts_fk(d, drop, theta, side):
    q = leg_ik(d, drop, theta, side=side, **LEN)
    d2, drop2, theta2 = leg_fk(*q, side=side, **LEN)
    assert d2 == pytest.approx(d, abs=1e-12)
    assert drop2 == pytest.approx(drop, abs=1e-12)
    assert theta2 == pytest.approx(theta, abs=1e-15)
    # knee-up configuration: the knee lies above the hip-to-foot line
    assert q.hip > math.atan2(-drop, d - CFG.coxa_length_m)


def test_ik_in_mujoco_places_the_wheel():
    """Independent check: MuJoCo's forward kinematics puts the wheel where the IK says."""
    m = load_model()
    d = mujoco.MjData(m)
    ix = ModelIndex.from_model(m)
    theta, reach = 0.3, 0.33
    for i, leg in enumerate(LEGS):
        side = 1 if leg.endswith("L") else -1
        q = leg_ik(reach, CFG.foot_drop_m, theta, side=side, **LEN)
        d.qpos[ix.joint_qpos[3 * i : 3 * i + 3]] = [float(q.yaw), float(q.hip), float(q.knee)]
        d.qpos[ix.ankle_qpos[i]] = -float(q.hip + q.knee)
    d.qpos[2] = CFG.ride_height_m
    mujoco.mj_forward(m, d)
    for leg in LEGS:
        hip = d.xpos[m.body(f"coxa_{leg}").id]
        wheel = d.xpos[m.body(f"wheel_{leg}").id]
        rel = wheel - hip
        assert math.hypot(rel[0], rel[1]) == pytest.approx(reach, abs=1e-9)
        assert wheel[2] == pytest.approx(CFG.wheel_radius_m, abs=1e-9)
        # positive theta turns the outer end of the leg towards the front (+x)
        assert rel[0] == pytest.approx(reach * math.sin(theta), abs=1e-9)
        # the ankle belt keeps the axle horizontal and along the leg
        axle = d.xaxis[m.joint(f"wheel_{leg}").id]
        assert axle[2] == pytest.approx(0.0, abs=1e-9)
        assert abs(np.dot(axle[:2], rel[:2]) / reach) == pytest.approx(1.0, abs=1e-9)


def test_workspace_error_names_the_problem():
    with pytest.raises(ConfigError, match="workspace"):
        leg_ik(0.9, 0.16, 0.0, side=1, **LEN)


def test_trajectory_matches_spec_formulas():
    tr = SkatingTrajectory(0.05, 0.15, math.pi, math.pi / 2, d_offset_m=0.22)
    t = np.linspace(0, 4, 101)
    d, dd = tr.reach(t, front=True)
    th, _ = tr.steering(t, front=True)
    assert np.allclose(d, 0.22 + 0.05 * (np.sin(math.pi * t + 1.5 * math.pi) + 1))
    assert np.allclose(th, -0.15 * np.sin(math.pi * t + 2 * math.pi))
    assert d.min() >= 0.22 - 1e-12 and d.max() <= 0.32 + 1e-12
    # phi = pi/2: theta = -theta0 sin(wt), d' = d0 w sin(wt): no axle slip at V = d0 w / theta0
    v = tr.quasi_static_speed_mps
    assert np.allclose(v * th + dd, 0.0, atol=1e-12)
    # hind legs lag by phi_fr = 3 pi / 2
    dh, _ = tr.reach(t, front=False)
    assert np.allclose(dh, 0.22 + 0.05 * (np.sin(math.pi * t + 1.5 * math.pi + PHI_FR_RAD) + 1))
    with pytest.raises(ConfigError, match="omega"):
        SkatingTrajectory(0.05, 0.15, 0.0)


def test_model_mass_armature_and_names():
    m = load_model()
    assert float(np.sum(m.body_mass)) == pytest.approx(37.6, abs=1e-9)
    assert m.nu == 24  # 12 servoed joints x (angle + rate actuator)
    j_rotor = CFG.rotor_inertia_kgm2
    for leg in LEGS:
        for name, gear in zip(("yaw", "hip", "knee"), (693, 863, 551), strict=True):
            assert m.dof_armature[m.joint(f"{name}_{leg}").dofadr[0]] == pytest.approx(
                j_rotor * gear**2
            )
        assert m.geom(f"tyre_{leg}").size[0] == pytest.approx(0.0425)
        assert m.geom(f"tyre_{leg}").friction[0] == pytest.approx(0.417)
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC


def test_xml_file_holds_the_config_defaults():
    """The MJCF file alone and the config-patched model are the same model."""
    raw = mujoco.MjModel.from_xml_string(default_mjcf())
    patched = load_model(builtin_robot())
    for attr in (
        "body_pos",
        "body_mass",
        "body_inertia",
        "dof_armature",
        "geom_size",
        "actuator_gainprm",
        "actuator_biasprm",
        "geom_friction",
        "geom_solref",
    ):
        assert np.allclose(getattr(raw, attr), getattr(patched, attr)), attr


def test_config_patches_geometry_and_validates():
    cfg = CFG.with_(thigh_length_m=0.25, rotor_inertia_kgm2=2e-6)
    m = load_model(cfg)
    assert m.body("shank_FL").pos[0] == pytest.approx(0.25)
    assert m.dof_armature[m.joint("hip_FR").dofadr[0]] == pytest.approx(2e-6 * 863**2)
    assert float(np.sum(m.body_mass)) == pytest.approx(37.6)
    with pytest.raises(ConfigError, match="reach"):
        CFG.with_(thigh_length_m=0.1, shank_length_m=0.1)
    with pytest.raises(ConfigError, match="body"):
        CFG.with_(total_mass_kg=10.0)
