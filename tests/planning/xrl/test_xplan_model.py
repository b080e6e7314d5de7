"""XRL system model: exact arcs (vs fine numerical integration), batching, side mapping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from locopower.errors import ConfigError, OutOfValidityRangeError
from locopower.planning.models.xrl import (
    XrlControlSampler,
    XrlSystemModel,
    arc_states,
    control_grid,
)
from locopower.xrl.model import published_model


def _unicycle_rhs(v, omega):
    return lambda t, s: [v * math.cos(s[2]), v * math.sin(s[2]), omega]


@settings(max_examples=25, deadline=None)
@given(
    f=st.floats(0.5, 1.1),
    g=st.floats(0.0, 0.6),
    d=st.sampled_from([-1, 0, 1]),
    yaw0=st.floats(-math.pi, math.pi),
    T=st.floats(0.5, 20.0),
)
def test_arc_matches_fine_numerical_integration(f, g, d, yaw0, T):
    model = XrlSystemModel(sample_spacing_m=0.05)
    u = np.array([f, g, d])
    s0 = np.array([1.0, -2.0, yaw0])
    states = model.propagate(s0, u, T)
    v = 0.16 * f
    rho = 13.92 * math.exp(-5.78 * g) + 0.764
    omega = d * v / rho
    sol = solve_ivp(
        _unicycle_rhs(v, omega),
        (0, T),
        s0,
        t_eval=np.linspace(0, T, states.shape[0]),
        rtol=1e-11,
        atol=1e-12,
    )
    ref = sol.y.T.copy()
    ref[:, 2] = (ref[:, 2] + np.pi) % (2 * np.pi) - np.pi
    np.testing.assert_allclose(states[:, :2], ref[:, :2], atol=1e-8)
    dyaw = (states[:, 2] - ref[:, 2] + np.pi) % (2 * np.pi) - np.pi
    np.testing.assert_allclose(dyaw, 0.0, atol=1e-8)
    # samples evenly spaced and no further apart than the spacing
    steps = np.hypot(*np.diff(states[:, :2], axis=0).T)
    assert steps.max() <= 0.05 + 1e-12
    turned = (states[-1, 2] - yaw0 - omega * T + np.pi) % (2 * np.pi) - np.pi
    assert abs(turned) < 1e-9


def test_left_turn_is_counter_clockwise_right_mirrors():
    model = XrlSystemModel()
    left = model.propagate(np.zeros(3), np.array([1.0, 0.6, 1]), 10.0)[-1]
    right = model.propagate(np.zeros(3), np.array([1.0, 0.6, -1]), 10.0)[-1]
    assert left[1] > 0 and left[2] > 0
    np.testing.assert_allclose(right, left * [1, -1, -1], atol=1e-12)
    # chord of a circle of radius rho through angle phi: 2 rho sin(phi / 2)
    rho = float(published_model().kinematics.turn_radius_m(0.6))
    phi = 0.16 * 10.0 / rho
    assert math.hypot(left[0], left[1]) == pytest.approx(2 * rho * math.sin(phi / 2), rel=1e-12)


def test_batch_equals_single_propagation():
    model = XrlSystemModel(sample_spacing_m=0.2)
    u = control_grid(model.robot, [0.5, 0.8, 1.1], [0.0, 0.3, 0.6])
    sampler = XrlControlSampler.fixed_step(model, u, 1.0)
    s0 = np.array([0.3, 0.4, 2.0])
    batch = model.propagate_batch(s0, *sampler.samples(s0))
    for j in range(u.shape[0]):
        single = model.propagate(s0, u[j], sampler.durations_s[j])
        np.testing.assert_allclose(batch[j, -1], single[-1], atol=1e-12)
        # every step of the fixed-step sampler is 1 m of arc
        assert 0.16 * u[j, 0] * sampler.durations_s[j] == pytest.approx(1.0)


def test_straight_ignores_turn_gain_and_closed_form_straight():
    s = arc_states([0, 0, math.pi / 2], 0.1, 0.0, [0.0, 10.0])
    np.testing.assert_allclose(s[-1], [0, 1, math.pi / 2], atol=1e-12)
    model = XrlSystemModel()
    assert np.isinf(model.turn_radius_m(np.array([[0.5, 0.3, 0]])))[0]


def test_side_mapping_follows_turn_direction():
    model = XrlSystemModel()
    u = np.array([[0.8, 0.4, 1], [0.8, 0.4, -1], [0.8, 0.0, 0]])
    p_i, p_o = model.inner_outer_power_w(u)
    left, right = model.side_powers_w(u)
    assert left[0] == p_i[0] and right[0] == p_o[0]  # left turn: left side inner
    assert left[1] == p_o[1] and right[1] == p_i[1]  # right turn: right side inner
    assert left[2] == right[2] == max(p_i[2], p_o[2])
    np.testing.assert_allclose(model.total_power_w(u), p_i + p_o)


def test_bad_controls_raise():
    model = XrlSystemModel()
    with pytest.raises(ConfigError, match="turn_dir"):
        model.check_controls([0.8, 0.1, 2])
    with pytest.raises(OutOfValidityRangeError, match="frequency_hz"):
        model.check_controls([1.3, 0.1, 1])
    with pytest.raises(OutOfValidityRangeError, match="turn_gain"):
        model.check_controls([0.8, 0.7, 1])
    model.check_controls([0.8, 0.7, 0])  # straight ignores turn gain
    XrlSystemModel(extrapolate=True).check_controls([1.3, 0.7, 1])
    with pytest.raises(ConfigError, match="sample_spacing_m"):
        XrlSystemModel(sample_spacing_m=0)
    with pytest.raises(ConfigError, match="empty"):
        XrlControlSampler(np.zeros((0, 3)), np.zeros(0))
