"""DC motor model (spec section 5) against hand-worked circuit values."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from locopower.errors import ConfigError
from locopower.sim.motor import (
    MotorParameters,
    armature_current_a,
    armature_voltage_v,
    electrical_power_w,
    loss_resistance_ohm,
    max_efficiency,
)
from locopower.sim.robot import builtin_robot

P_SPEC = builtin_robot().motor()
P = builtin_robot().motor()


def _circuit(tau_j, omega_j, gear):
    """The equivalent circuit solved by hand: motor branch in parallel with R_h, then R_a."""
    tau_m = tau_j / (0.5 * gear)
    omega_m = gear * omega_j
    emf = 0.0118 * omega_m  # E_m = K omega_m
    i_m = tau_m / 0.0118  # motor branch current
    i_h = emf / 55.8  # loss branch current
    i_a = i_m + i_h
    v_a = emf + 2.27 * i_a  # Kirchhoff's voltage law around R_a and the parallel pair
    return v_a, i_a


def test_hand_worked_operating_point():
    # tau_j = 10 N m, omega_j = 0.5 rad/s on the yaw joint (gear 693):
    # tau_m = 10 / 346.5 = 0.0288600 N m, omega_m = 346.5 rad/s, E = 4.08870 V,
    # i_m = 2.44576 A, i_h = 0.0732742 A, i_a = 2.51904 A, V_a = 4.08870 + 5.71822 = 9.80692 V
    v = armature_voltage_v(10 / 346.5, 346.5, P)
    i = armature_current_a(10 / 346.5, 346.5, P)
    assert i == pytest.approx(2.51904, rel=1e-5)
    assert v == pytest.approx(9.80692, rel=1e-5)
    assert electrical_power_w(10.0, 0.5, 693.0, P) == pytest.approx(9.80692 * 2.51904, rel=1e-5)


@pytest.mark.parametrize(
    ("tau", "omega", "gear"), [(3.0, -0.2, 863.0), (-7.0, 0.4, 551.0), (0.0, 1.0, 693.0)]
)
def test_spec_formulas_equal_the_circuit(tau, omega, gear):
    v_ref, i_ref = _circuit(tau, omega, gear)
    assert electrical_power_w(tau, omega, gear, P) == pytest.approx(v_ref * i_ref, rel=1e-12)


def test_standstill_holding_costs_joule_heat_only():
    # omega = 0: P = R_a i^2 with i = tau / (eta_g xi_g K)
    i = 20.0 / (0.5 * 863.0 * 0.0118)
    assert electrical_power_w(20.0, 0.0, 863.0, P) == pytest.approx(2.27 * i**2, rel=1e-12)


def test_negative_power_count_or_clip():
    # strongly back-driven joint (torque opposing a fast motion) regenerates
    p_count = electrical_power_w(-2.0, 1.0, 693.0, P, negative="count")
    p_clip = electrical_power_w(-2.0, 1.0, 693.0, P, negative="clip")
    assert p_count < 0
    assert p_clip == 0.0
    both = electrical_power_w(
        np.array([10.0, -2.0]), np.array([0.5, 1.0]), 693.0, P, negative="clip"
    )
    assert both[0] > 0 and both[1] == 0.0
    with pytest.raises(ConfigError, match="negative"):
        electrical_power_w(1.0, 1.0, 693.0, P, negative="ignore")  # type: ignore[arg-type]


def test_loss_resistance_from_eta_max_roundtrip():
    eta = max_efficiency(55.8, 2.27)
    assert 0.66 < eta < 0.68
    assert loss_resistance_ohm(eta, 2.27) == pytest.approx(55.8, rel=1e-12)
    assert MotorParameters.from_eta_max(
        eta, r_a_ohm=2.27, k_nm_per_a=0.0118, gear_ratios=(693.0, 863.0, 551.0), eta_g=0.5
    ).r_h_ohm == pytest.approx(55.8, rel=1e-12)
    with pytest.raises(ConfigError):
        loss_resistance_ohm(1.2, 2.27)


def test_eta_max_is_the_circuits_peak_efficiency():
    """Brute-force oracle: maximise mechanical output / electrical input over the load."""
    k, ra, rh, va = 0.0118, 2.27, 55.8, 12.0

    def neg_eff(omega_m):
        emf = k * omega_m
        i_a = (va - emf) / ra
        i_m = i_a - emf / rh
        return -(k * i_m * omega_m) / (va * i_a)

    res = minimize_scalar(neg_eff, bounds=(1.0, va / k * 0.999), method="bounded")
    assert -res.fun == pytest.approx(max_efficiency(rh, ra), rel=1e-6)


def test_parameters_validated():
    with pytest.raises(ConfigError, match="r_a_ohm"):
        replace(P_SPEC, r_a_ohm=-1.0)
    with pytest.raises(ConfigError, match="eta_g"):
        replace(P_SPEC, eta_g=0.0)
    assert math.isclose(P.joint_gears()[4], 863.0)
