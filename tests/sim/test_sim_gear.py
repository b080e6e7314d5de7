"""Gear models of the joint drives (``constant`` and ``coulomb``) against hand-worked values,
and the per-joint-type breakdown of the electrical power."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from locopower.errors import ConfigError
from locopower.sim.motor import (
    electrical_power_and_copper_loss_w,
    electrical_power_w,
    gear_motor_torque_nm,
)
from locopower.sim.robot import builtin_robot

SPEC = P_SPEC = builtin_robot().motor()  # the spec's table
CONST = replace(SPEC, gear_model="constant")
LOCK = replace(SPEC, gear_model="coulomb")  # eta_f 0.5: eta_b = 0, the self-locking limit
EFF = replace(SPEC, gear_model="coulomb", eta_g=0.8)  # eta_b = 2 - 1/0.8 = 0.75


def test_back_drive_efficiency_of_coulomb_friction():
    assert LOCK.eta_back_effective == 0.0
    assert EFF.eta_back_effective == pytest.approx(0.75)
    assert replace(P_SPEC, gear_model="coulomb", eta_g=0.4).eta_back_effective == 0.0
    assert replace(P_SPEC, gear_model="coulomb", eta_back=0.3).eta_back_effective == 0.3


def test_driving_joint_is_the_same_in_both_models():
    # tau_j = 10 N m, omega_j = 0.5 rad/s, yaw gear 693, eta 0.5: the spec's hand-worked point
    # (test_sim_motor): V_a = 9.80692 V, i_a = 2.51904 A
    for p in (CONST, LOCK):
        assert electrical_power_w(10.0, 0.5, 693.0, p) == pytest.approx(9.80692 * 2.51904, rel=1e-5)


def test_back_driven_joint_by_hand():
    # eta_f 0.8 (eta_b 0.75), tau_j = -2 N m against omega_j = +1 rad/s on gear 693:
    # tau_m = -2 * 0.75 / 693 = -2.16450e-3 N m, omega_m = 693 rad/s, E = 8.1774 V,
    # i_a = tau_m / K + E / R_h = -0.183432 + 0.146548 = -0.0368840 A,
    # V_a = E + R_a i_a = 8.09367 V, P = V_a i_a = -0.298527 W
    assert gear_motor_torque_nm(-2.0, 1.0, 693.0, EFF) == pytest.approx(-2.16450e-3, rel=1e-5)
    assert electrical_power_w(-2.0, 1.0, 693.0, EFF) == pytest.approx(-0.298527, rel=1e-5)
    # the constant model charges the full torque over eta instead: tau_m = -2 / (0.8 * 693)
    assert gear_motor_torque_nm(-2.0, 1.0, 693.0, replace(P_SPEC, eta_g=0.8)) == pytest.approx(
        -2.0 / (0.8 * 693.0)
    )


def test_standing_joint_rule():
    """A standing joint needs only the back-drive torque: none when self-locking; with
    eta_b = 0.75 a 20 N m hip load needs i = 20 * 0.75 / (863 K) = 1.47299 A, P = R_a i^2."""
    assert electrical_power_w(20.0, 0.0, 863.0, LOCK) == 0.0
    assert electrical_power_w(20.0, 0.0, 863.0, EFF) == pytest.approx(4.925188, rel=1e-6)
    # the constant model charges the full lifting current i = 20 / (0.5 * 863 K)
    i = 20.0 / (0.5 * 863.0 * 0.0118)
    assert electrical_power_w(20.0, 0.0, 863.0, CONST) == pytest.approx(2.27 * i**2, rel=1e-12)


def test_copper_loss_is_r_a_i_squared_and_below_the_power_when_driving():
    tau = np.array([10.0, 20.0, -3.0])
    om = np.array([0.5, 0.0, 0.2])
    p, cu = electrical_power_and_copper_loss_w(tau, om, 863.0, CONST)
    i = tau / (0.5 * 863.0 * 0.0118) + 0.0118 * 863.0 * om / 55.8
    np.testing.assert_allclose(cu, 2.27 * i**2, rtol=1e-12)
    assert cu[1] == pytest.approx(p[1])  # standing: all of it is Joule heat
    assert cu[0] < p[0]


def test_gear_parameters_validated():
    with pytest.raises(ConfigError, match="gear_model"):
        replace(P_SPEC, gear_model="harmonic")
    with pytest.raises(ConfigError, match="eta_back"):
        replace(P_SPEC, gear_model="coulomb", eta_back=1.5)
