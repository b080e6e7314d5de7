"""Contact physics with the project's vinyl contact parameters: sliding block, free wheel."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from locopower.energetics import specific_resistance
from locopower.sim.contact import (
    CONTACT_SOLIMP,
    CONTACT_SOLREF,
    MU_N_VINYL,
    MU_T_VINYL,
    contact_power_w,
    rolling_resistance_torque_nm,
    wheel_loads_n,
)
from locopower.sim.robot import builtin_robot

CFG = builtin_robot()
G = 9.80665


def _contact_attrs() -> str:
    sr = " ".join(map(str, CONTACT_SOLREF))
    si = " ".join(map(str, CONTACT_SOLIMP))
    return f'condim="3" friction="{MU_N_VINYL} 0 0" solref="{sr}" solimp="{si}"'


def _world(body: str, sensor: str = "", kv: float = 2e4) -> mujoco.MjModel:
    xml = f"""
    <mujoco>
      <option timestep="{0.001}" integrator="implicitfast" cone="elliptic"
              gravity="0 0 -{G}"/>
      <worldbody>
        <geom name="floor" type="plane" size="0 0 1" {_contact_attrs()}/>
        {body}
      </worldbody>
      <actuator><velocity name="push" joint="x" kv="{kv}"/></actuator>
      <sensor>{sensor}</sensor>
    </mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def test_sliding_block_has_specific_resistance_mu():
    """A block pushed at constant speed: epsilon = F V / (m g V) = mu_n.

    The drive is very stiff: sliding contacts chatter in MuJoCo, and a compliant drive lets the
    speed dip exactly when the friction impulses land, which lowers the mean power by a few %.
    """
    mass, v = 10.0, 0.5
    m = _world(
        f"""<body name="block" pos="0 0 0.05">
              <joint name="x" type="slide" axis="1 0 0"/><joint name="z" type="slide" axis="0 0 1"/>
              <geom type="box" size="0.1 0.1 0.05" mass="{mass}" {_contact_attrs()}/>
            </body>""",
        kv=2e6,
    )
    d = mujoco.MjData(m)
    d.ctrl[0] = v
    powers, slip = [], []
    d.qvel[0] = v
    for i in range(3000):
        mujoco.mj_step(m, d)
        if i >= 500:
            powers.append(d.actuator_force[0] * d.actuator_velocity[0])
            slip.append(contact_power_w(d)[0])
    speed = float(np.mean(d.qvel[0]))
    assert speed == pytest.approx(v, rel=1e-3)
    eps = specific_resistance(np.mean(powers), mass, v)
    assert eps == pytest.approx(MU_N_VINYL, rel=0.01)
    # the contact-power diagnostic sees the same dissipation from the constraint side
    assert np.mean(slip) == pytest.approx(np.mean(powers), rel=0.01)


def test_free_wheel_under_load_has_epsilon_mu_t():
    """A loaded passive wheel pushed along: epsilon_wh (rolling power) and the pushing
    power over m g V both equal mu_t, with the rolling resistance applied as in the robot."""
    carrier, v = 9.7, 0.6
    r, mw = CFG.wheel_radius_m, CFG.wheel_mass_kg
    m = _world(
        f"""<body name="cart" pos="0 0 {r}">
              <joint name="x" type="slide" axis="1 0 0"/><joint name="z" type="slide" axis="0 0 1"/>
              <geom type="box" size="0.05 0.05 0.01" pos="0 0 0.1" mass="{carrier}"
                    contype="0" conaffinity="0"/>
              <body name="wheel">
                <joint name="spin" type="hinge" axis="0 1 0"/>
                <geom name="tyre" type="sphere" size="{r}" mass="{mw}" {_contact_attrs()}/>
              </body>
            </body>""",
        sensor='<contact name="load" geom1="floor" geom2="tyre" data="force" reduce="netforce"/>',
    )
    d = mujoco.MjData(m)
    spin = m.joint("spin").dofadr[0]
    adr = np.array([m.sensor_adr[m.sensor("load").id]])
    d.qvel[0] = v
    d.qvel[spin] = v / r
    d.ctrl[0] = v
    push, roll, loads = [], [], []
    for i in range(4000):
        tau = rolling_resistance_torque_nm(
            d.qvel[spin : spin + 1], wheel_loads_n(d, adr), radius_m=r
        )
        d.qfrc_applied[spin] = tau[0]
        mujoco.mj_step(m, d)
        if i >= 1000:
            push.append(d.actuator_force[0] * d.actuator_velocity[0])
            roll.append(-tau[0] * d.qvel[spin])
            loads.append(wheel_loads_n(d, adr)[0])
    total = carrier + mw
    assert np.mean(loads) == pytest.approx(total * G, rel=1e-3)
    assert specific_resistance(np.mean(roll), total, v) == pytest.approx(MU_T_VINYL, rel=0.01)
    assert specific_resistance(np.mean(push), total, v) == pytest.approx(MU_T_VINYL, rel=0.02)


def test_rolling_resistance_torque_formula():
    tau = rolling_resistance_torque_nm([10.0, -10.0, 0.0], [100.0, 100.0, 100.0], radius_m=0.0425)
    expected = MU_T_VINYL * 100.0 * 0.0425
    assert tau[0] == pytest.approx(-expected, rel=1e-6)
    assert tau[1] == pytest.approx(expected, rel=1e-6)
    assert tau[2] == 0.0
    # a wheel off the floor (negative/zero load) gets no torque
    assert rolling_resistance_torque_nm([5.0], [-3.0])[0] == 0.0
