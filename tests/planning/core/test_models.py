"""Models against independent integrators (scipy's adaptive RK45, a naive RK4 loop)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from locopower.planning.models import AckermannCar, DoubleIntegrator, Unicycle


@pytest.mark.parametrize("control", [(1.0, 0.0), (0.7, 0.9), (-0.5, -2.0), (1.0, 1e-12)])
def test_unicycle_arcs_match_numerical_integration(control):
    model = Unicycle(check_spacing_m=0.05)
    x0 = np.array([0.3, -1.2, 2.9])
    edge = model.propagate(x0, np.array(control), 1.5)
    v, w = control
    sol = solve_ivp(
        lambda t, s: [v * np.cos(s[2]), v * np.sin(s[2]), w],
        (0, 1.5),
        x0,
        rtol=1e-11,
        atol=1e-12,
        t_eval=np.linspace(0, 1.5, edge.shape[0]),
    )
    ref = sol.y.T
    assert np.allclose(edge[:, :2], ref[:, :2], atol=1e-8)
    assert np.allclose(np.angle(np.exp(1j * (edge[:, 2] - ref[:, 2]))), 0, atol=1e-8)
    assert (np.abs(edge[:, 2]) <= np.pi).all()
    # Consecutive states no further apart than the check spacing.
    assert np.hypot(*np.diff(edge[:, :2], axis=0).T).max() <= 0.05 + 1e-12


def test_double_integrator_exact():
    model = DoubleIntegrator()
    edge = model.propagate(np.array([1.0, -2.0]), np.array([0.5]), 2.0)
    t = np.linspace(0, 2.0, edge.shape[0])
    assert np.allclose(edge[:, 0], 1.0 - 2.0 * t + 0.25 * t**2)
    assert np.allclose(edge[:, 1], -2.0 + 0.5 * t)


def _naive_rk4(model, x, u, dt, k):
    def f(s):
        return np.array(
            [
                s[3] * np.cos(s[2]),
                s[3] * np.sin(s[2]),
                s[3] * np.tan(s[4]) / model.wheelbase_m,
                u[0],
                u[1],
            ]
        )

    out = [x]
    for _ in range(k):
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x)
    return np.array(out)


def test_ackermann_vectorised_rk4_equals_stepwise_rk4_and_converges():
    model = AckermannCar()
    x0 = np.array([1.0, 2.0, 0.4, 2.0, 0.1])
    u = np.array([1.5, -0.4])
    edge = model.propagate(x0, u, 0.5)
    k = edge.shape[0] - 1
    ref = _naive_rk4(model, x0, u, 0.5 / k, k)
    assert np.allclose(edge[:, [0, 1, 3, 4]], ref[:, [0, 1, 3, 4]], atol=1e-12)
    assert np.allclose(np.angle(np.exp(1j * (edge[:, 2] - ref[:, 2]))), 0, atol=1e-12)
    sol = solve_ivp(
        lambda t, s: [
            s[3] * np.cos(s[2]),
            s[3] * np.sin(s[2]),
            s[3] * np.tan(s[4]),
            u[0],
            u[1],
        ],
        (0, 0.5),
        x0,
        rtol=1e-11,
        atol=1e-12,
    )
    assert np.allclose(edge[-1, :2], sol.y[:2, -1], atol=1e-6)


def test_ackermann_limits_and_batch_consistency():
    model = AckermannCar()
    states = np.array(
        [
            [0, 0, 0, 5.0, 0.0],  # valid
            [0, 0, 0, 5.1, 0.0],  # too fast
            [0, 0, 0, -0.1, 0.0],  # reversing
            [0, 0, 0, 1.0, 0.6],  # steer > pi/6
            [0, 0, 0, 4.0, 0.5],  # 16 tan(0.5) = 8.7 <= 10 valid
            [0, 0, 0, 5.0, 0.5],  # 25 tan(0.5) = 13.7 > 10
        ]
    )
    assert model.states_valid(states).tolist() == [True, False, False, False, True, False]
    x0 = np.array([0.0, 0.0, 0.2, 1.0, 0.0])
    controls = np.array([[2.5, 0.523], [0.0, 0.0], [-1.25, -0.523]])
    batch = model.propagate_batch(x0, controls, np.full(3, 0.5))
    for i in range(3):
        single = model.propagate(x0, controls[i], 0.5)
        # The sub-step count does not depend on the other controls of the batch: the planner's
        # edges are exactly what propagate gives for one control.
        assert batch[i].shape == single.shape
        assert np.allclose(batch[i], single, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("v0", "accel", "limits"),
    [(2.0, 1.5, (0.0, 5.0)), (3.0, -2.0, (0.0, 5.0)), (1.0, -4.0, (-5.0, 5.0)), (0.0, 0.0, (0, 5))],
)
def test_ackermann_exact_edge_length_is_the_limit_of_the_polyline(v0, accel, limits):
    """int |v| dt against the polyline through ever finer RK4 nodes (incl. a reversal)."""
    x0 = np.array([0.3, -0.2, 0.7, v0, 0.2])
    u = np.array([[accel, -0.3]])
    d = np.array([1.0])
    exact = AckermannCar(speed_limits_mps=limits).edge_lengths_m(
        AckermannCar(speed_limits_mps=limits).propagate_batch(x0, u, d), u, d
    )[0]
    fine = AckermannCar(speed_limits_mps=limits, check_spacing_m=1e-4, max_substep_s=1e-4)
    edge = fine.propagate_batch(x0, u, d)[0]
    poly = np.sum(np.hypot(*np.diff(edge[:, :2], axis=0).T))
    assert exact == pytest.approx(poly, rel=1e-6, abs=1e-9)
    v1 = v0 + accel
    closed = abs(v0 + v1) / 2 if v0 * v1 >= 0 else (v0**2 + v1**2) / (2 * abs(accel))
    assert exact == pytest.approx(closed, rel=1e-14)
