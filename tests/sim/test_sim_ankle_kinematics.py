"""The explicit laws' ankles, levelled by kinematics instead of belt equalities, against the
belt model itself (the ``rigid`` law's model keeps the ankle joints and the belts
``hip + knee + ankle = 0``): the same wheel kinematics for any posture and motion, and the same
generalised forces on every joint for a force at the tyre's floor point (MuJoCo's Jacobians of
both models, the belt's reaction read from the ankle's generalised force)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from locopower.sim.model import LEG_JOINTS, LEGS, load_indexed_model
from locopower.sim.robot import builtin_robot

CFG = builtin_robot()
R = CFG.wheel_radius_m


@pytest.fixture(scope="module")
def models():
    """(belt model, its index), (kinematic model, its index), each with its own data, in the
    same random posture and motion: free joint, yaw, hip, knee (ankle = -(hip + knee) and its
    rate in the belt model, wheel spin 0)."""
    belt = load_indexed_model(CFG, explicit_lateral=False)
    kin = load_indexed_model(CFG, explicit_lateral=True)
    rng = np.random.default_rng(7)
    quat = np.array([1.0, 0.05, -0.04, 0.3])
    quat /= np.linalg.norm(quat)
    root_q = np.array([0.3, -0.1, CFG.ride_height_m + 0.01, *quat])
    root_v = rng.normal(0.0, 0.5, 6)
    q = rng.uniform(-0.3, 0.3, 12) + np.tile([0.0, 0.6, -1.2], 4)
    qd = rng.normal(0.0, 1.5, 12)
    out = []
    for m, ix in (belt, kin):
        d = mujoco.MjData(m)
        d.qpos[ix.root_qpos : ix.root_qpos + 7] = root_q
        d.qvel[ix.root_dof : ix.root_dof + 6] = root_v
        d.qpos[ix.joint_qpos] = q
        d.qvel[ix.joint_dof] = qd
        if ix.ankle_belts:
            d.qpos[ix.ankle_qpos] = -(q[1::3] + q[2::3])
            d.qvel[ix.ankle_dof] = -(qd[1::3] + qd[2::3])
        mujoco.mj_forward(m, d)
        out.append((m, d, ix))
    return out


def test_the_kinematic_model_has_no_ankle_joint_or_belt(models):
    (mb, _, ixb), (mk, _, ixk) = models
    assert ixb.ankle_belts and not ixk.ankle_belts
    assert mb.neq == 8 and mk.neq == 0  # 4 belts + 4 wheel locks / none
    assert mk.nv == mb.nv - 8  # 4 ankle and 4 wheel hinges fewer
    assert mk.body_mass.sum() == pytest.approx(mb.body_mass.sum(), rel=1e-12)


def test_same_wheel_kinematics_as_the_belt(models):
    """Hub position and velocity, the level axle and the level wheel's angular velocity (the
    contact law's inputs) equal the belt model's for a tilted, moving body and random joints."""
    (_, db, ixb), (_, dk, ixk) = models
    for name in ("hub_position_adr", "hub_velocity_adr", "axle_adr", "hub_angvel_adr"):
        for w in range(4):
            a, b = getattr(ixb, name)[w], getattr(ixk, name)[w]
            np.testing.assert_allclose(
                dk.sensordata[b : b + 3], db.sensordata[a : a + 3], atol=1e-12, err_msg=name
            )
    # and the belt model's axle is its wheel hinge's axis (what the belt levels)
    for w in range(4):
        a = ixb.axle_adr[w]
        np.testing.assert_allclose(
            db.sensordata[a : a + 3], db.xaxis[ixb.wheel_joint[w]], atol=1e-12
        )


def _routed(m, d, ix, w, f3):
    """The compiled loop's wrench of force ``f3`` at wheel ``w``'s floor point: on the wheel,
    the force and its moment about the centre of mass less the ankle-axis part; that part on
    the coxa (lateral.py)."""
    hub = d.sensordata[ix.hub_position_adr[w] : ix.hub_position_adr[w] + 3]
    p = hub - np.array([0.0, 0.0, R])
    body, coxa = ix.wheel_body[w], ix.coxa_body[w]
    e = d.xmat[coxa].reshape(3, 3)[:, 1]
    m_e = float(np.cross(p - hub, f3) @ e) * e
    qfrc = np.zeros(m.nv)
    mujoco.mj_applyFT(
        m, d, f3, np.cross(p - d.xipos[body], f3) - m_e, d.xipos[body].copy(), body, qfrc
    )
    mujoco.mj_applyFT(m, d, np.zeros(3), m_e, d.xipos[coxa].copy(), coxa, qfrc)
    return qfrc


@pytest.mark.parametrize("w", range(4))
def test_belt_moment_goes_to_the_coxa_as_the_belt_carries_it(models, w):
    """A horizontal force at the floor point under a hub (the loop's lateral + rolling force)
    gives every joint of the kinematic model the generalised force it has in the belt model
    once the belt's reaction is added: the belt's tendon row (1, 1, 1) on hip, knee and ankle
    with the force that cancels the ankle's (a massless, ideal belt); the free joint and yaw
    get theirs directly."""
    (mb, db, ixb), (mk, dk, ixk) = models
    f3 = np.array([35.0, -20.0, 0.0])
    hub = db.sensordata[ixb.hub_position_adr[w] : ixb.hub_position_adr[w] + 3]
    q_belt = np.zeros(mb.nv)
    mujoco.mj_applyFT(
        mb, db, f3, np.zeros(3), hub - np.array([0.0, 0.0, R]), ixb.wheel_body[w], q_belt
    )
    lam = -q_belt[ixb.ankle_dof[w]]
    assert abs(lam) > 0.5  # [N m]: the force has a moment about the ankle axis to carry
    for leg_i in range(4):
        for k in (1, 2):  # hip, knee
            q_belt[ixb.joint_dof[3 * leg_i + k]] += lam if leg_i == w else 0.0
    q_kin = _routed(mk, dk, ixk, w, f3)
    np.testing.assert_allclose(q_kin[ixk.root_dof : ixk.root_dof + 6], q_belt[:6], atol=1e-9)
    for j in range(12):
        name = f"{LEG_JOINTS[j % 3]}_{LEGS[j // 3]}"
        assert q_kin[ixk.joint_dof[j]] == pytest.approx(q_belt[ixb.joint_dof[j]], abs=1e-9), name
    # without the routing the hip and knee would carry the ankle-axis moment (the wrong model)
    q_welded = np.zeros(mk.nv)
    p = hub - np.array([0.0, 0.0, R])
    mujoco.mj_applyFT(mk, dk, f3, np.zeros(3), p, ixk.wheel_body[w], q_welded)
    hip = ixk.joint_dof[3 * w + 1]
    assert abs(q_welded[hip] - q_kin[hip]) == pytest.approx(abs(lam), rel=1e-9)


def test_routed_wrench_does_the_work_of_the_force_at_the_level_floor_point(models):
    """Power of the routed wrench = f . (velocity of the level wheel's floor point), the slip
    and rolling power the loop books (v_hub - r omega_level x z), though the welded wheel turns
    with the shank."""
    _, (mk, dk, ixk) = models
    f3 = np.array([-12.0, 40.0, 0.0])
    for w in range(4):
        q = _routed(mk, dk, ixk, w, f3)
        s = dk.sensordata
        hv = s[ixk.hub_velocity_adr[w] : ixk.hub_velocity_adr[w] + 3]
        om = s[ixk.hub_angvel_adr[w] : ixk.hub_angvel_adr[w] + 3]
        v_level = hv + np.cross(om, np.array([0.0, 0.0, -R]))
        assert float(q @ dk.qvel) == pytest.approx(float(f3 @ v_level), rel=1e-9, abs=1e-9)
        assert not math.isclose(float(f3 @ v_level), 0.0, abs_tol=1e-3)
