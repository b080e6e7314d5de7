"""Buehler clock properties: continuity, duty factor, sweep, tripod phase, turning signs."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from locopower.errors import ConfigError
from locopower.xrl.clock import (
    LEFT_TRIPOD,
    LEGS,
    RIGHT_TRIPOD,
    BuehlerGait,
    TurnPerturbation,
    inner_legs,
    wrap_angle_rad,
)

gaits = st.builds(
    BuehlerGait,
    frequency_hz=st.floats(0.3, 2.0),
    turn_gain=st.floats(0.0, 0.6),
    turn_direction=st.sampled_from(["left", "right"]),
    perturbation=st.builds(
        TurnPerturbation, st.floats(-0.1, 0.1), st.floats(0.0, 0.7), st.floats(-0.3, 0.3)
    ),
)


@settings(max_examples=25, deadline=None)
@given(gaits)
def test_angle_continuous_monotonic_and_integrates_velocity(gait):
    n = 20001
    t = np.linspace(-0.3, 3.0 / gait.frequency_hz, n)
    dt = t[1] - t[0]
    phi = gait.angles_rad(t)
    w = gait.angular_velocities_radps(t)
    steps = np.diff(phi, axis=0)
    assert np.all(steps > 0)  # monotonic
    assert np.all(steps <= w.max(axis=0) * dt * (1 + 1e-9))  # no jumps: continuous
    # the angle is the integral of the velocity (trapezoid error: < w_max dt per kink, <= 8 kinks)
    integral = np.cumsum(0.5 * (w[1:] + w[:-1]) * dt, axis=0)
    np.testing.assert_allclose(phi[1:] - phi[0], integral, atol=w.max() * dt * 8)
    # one cycle later every leg has turned exactly 2 pi
    t1 = t[:100] + 1.0 / gait.frequency_hz
    np.testing.assert_allclose(gait.angles_rad(t1) - phi[:100], 2 * np.pi, atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(gaits)
def test_stance_fraction_equals_duty_factor_and_covers_sweep(gait):
    n = 100000
    t = (np.arange(n) + 0.5) / n / gait.frequency_hz  # one cycle, uniform
    stance = gait.stance_mask(t)
    for j, leg in enumerate(LEGS):
        clock = gait.leg_clock(leg)
        assert stance[:, j].mean() == pytest.approx(clock.duty_factor, abs=2.0 / n)
        start = clock.phase_shift / gait.frequency_hz
        t_s = clock.duty_factor / gait.frequency_hz
        lo, hi = clock.angle_rad([start, start + t_s - 1e-12])
        assert lo == pytest.approx(clock.offset_rad - clock.sweep_rad / 2, abs=1e-9)
        assert hi - lo == pytest.approx(clock.sweep_rad, abs=1e-9)
        inside = clock.angle_rad(np.linspace(start, start + t_s, 50, endpoint=False))
        assert np.all((inside >= lo - 1e-12) & (inside <= hi + 1e-9))


def test_tripods_half_a_cycle_apart():
    g = BuehlerGait(0.8)
    t = np.linspace(0, 5, 1001)
    half = 0.5 / 0.8
    for a, b in zip(LEFT_TRIPOD, RIGHT_TRIPOD, strict=True):
        ca, cb = g.leg_clock(a), g.leg_clock(b)
        np.testing.assert_allclose(
            wrap_angle_rad(cb.angle_rad(t + half)), wrap_angle_rad(ca.angle_rad(t)), atol=1e-9
        )
    # legs of one tripod move together (straight gait: identical parameters)
    phi = g.angles_rad(t)
    np.testing.assert_allclose(phi[:, 0], phi[:, 2])
    np.testing.assert_allclose(phi[:, 0], phi[:, 4])
    # with d_f = 0.65 both tripods are on the ground 30 % of the time (double support)
    s = g.stance_mask(np.linspace(0, 1 / 0.8, 40000, endpoint=False))
    assert (s[:, 0] & s[:, 1]).mean() == pytest.approx(0.30, abs=1e-3)
    assert (s[:, 0] | s[:, 1]).all()


@pytest.mark.parametrize("direction", ["left", "right"])
def test_turn_perturbation_signs(direction):
    tg, p = 0.4, TurnPerturbation(0.05, 0.7, 0.1)
    g = BuehlerGait(0.7, tg, perturbation=p, turn_direction=direction)
    inner = inner_legs(direction)
    assert inner == ((1, 2, 3) if direction == "left" else (4, 5, 6))
    for leg in LEGS:
        c = g.leg_clock(leg)
        sign = -1 if leg in inner else 1
        assert g.side_of(leg) == ("inner" if leg in inner else "outer")
        assert c.offset_rad == pytest.approx(-0.314 + sign * tg * 0.05)
        assert c.sweep_rad == pytest.approx(0.785 + sign * tg * 0.7)
        assert c.duty_factor == pytest.approx(0.65 + sign * tg * 0.1)
    # the inner legs sweep less ground per cycle than the outer legs
    sweep = {leg: g.leg_clock(leg).sweep_rad for leg in LEGS}
    assert max(sweep[j] for j in inner) < min(sweep[j] for j in LEGS if j not in inner)


def test_mean_angular_velocity_is_two_pi_f():
    g = BuehlerGait(1.1, 0.6, turn_direction="right")
    t = (np.arange(200000) + 0.5) / 200000 / 1.1
    np.testing.assert_allclose(
        g.angular_velocities_radps(t).mean(axis=0), 2 * np.pi * 1.1, rtol=1e-4
    )


def test_bad_gaits_raise():
    with pytest.raises(ConfigError, match=r"turn_gain=-0.1"):
        BuehlerGait(1.0, -0.1)
    with pytest.raises(ConfigError, match="duty factor"):
        BuehlerGait(1.0, 0.6, perturbation=TurnPerturbation(gamma=1.2))
    with pytest.raises(ConfigError, match="sweep angle"):
        BuehlerGait(1.0, 0.6, perturbation=TurnPerturbation(beta_rad=2.0))
    with pytest.raises(ConfigError, match="frequency_hz"):
        BuehlerGait(0.0)
    with pytest.raises(ConfigError, match="turn_direction"):
        BuehlerGait(1.0, turn_direction="up")
    with pytest.raises(ConfigError, match="leg=7"):
        BuehlerGait(1.0).side_of(7)


def test_dataframe_and_plot():
    g = BuehlerGait(0.5, 0.6)
    df = g.to_dataframe(np.linspace(0, 2, 11))
    assert len(df) == 66 and set(df["side"]) == {"inner", "outer"}
    assert g.plot() is not None
