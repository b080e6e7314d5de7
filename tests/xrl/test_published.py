"""The published XRL model against values computed by hand from xrl-hexapod.md sections 4 and 7."""

from __future__ import annotations

import math

import numpy as np
import pytest

from locopower.errors import ConfigError, OutOfValidityRangeError
from locopower.xrl.model import XrlModel, published_model


def a_i(r):
    return 240.6 * math.exp(-1.26 * r) + 88.82


def b_i(r):
    return -1.40 * math.exp(-0.07 * r) - 4.35


def b_o(r):
    return 9.21 * math.exp(-0.34 * r) - 6.12


def test_kinematics_hand_values():
    kin = published_model().kinematics
    assert kin.speed_mps(0.5) == pytest.approx(0.08, rel=1e-12)
    assert kin.speed_mps(1.1) == pytest.approx(0.176, rel=1e-12)
    assert kin.turn_radius_m(0.0) == pytest.approx(14.684, rel=1e-12)  # 13.92 + 0.764
    assert kin.turn_radius_m(0.6) == pytest.approx(1.198, abs=5e-4)  # spec: 1.198 m
    assert kin.turn_gain(kin.turn_radius_m(0.3)) == pytest.approx(0.3, rel=1e-12)
    assert kin.frequency_hz(0.128) == pytest.approx(0.8, rel=1e-12)


def test_power_hand_values_at_chosen_points():
    pm = published_model().power
    # rho = 2 m, v = 0.12 m/s
    p_i, p_o = pm.side_powers_w(0.12, 2.0)
    assert p_i == pytest.approx(a_i(2.0) * 0.12 + b_i(2.0), rel=1e-12)
    assert p_i == pytest.approx(7.4144, abs=1e-3)  # by hand: 108.179*0.12 - 5.5671
    assert p_o == pytest.approx(106.9 * 0.12 + b_o(2.0), rel=1e-12)
    # straight limit: a -> C, b -> C
    p_i, p_o = pm.side_powers_w(0.1, np.inf)
    assert p_i == pytest.approx(88.82 * 0.1 - 4.35, rel=1e-12)  # 4.532 W
    assert p_o == pytest.approx(106.9 * 0.1 - 6.12, rel=1e-12)  # 4.57 W
    assert pm.total_power_w(0.1, np.inf) == pytest.approx(9.102, rel=1e-12)


def test_straight_versus_gentlest_arc_energy_facts():
    """Spec facts: 59.4 J/m on the gentlest arc versus 64.9 J/m straight at f = 0.5 Hz."""
    limit = published_model("limit").power
    arc = published_model("gentlest-arc").power
    e_inf = limit.energy_per_metre_j(0.08, np.inf)
    assert e_inf == pytest.approx(195.72 - 10.47 / 0.08, rel=1e-12)  # 64.845 J/m
    r = 14.684
    e_arc_hand = (a_i(r) + 106.9) + (b_i(r) + b_o(r)) / 0.08
    assert arc.energy_per_metre_j(0.08, np.inf) == pytest.approx(e_arc_hand, rel=1e-12)
    assert round(float(e_arc_hand), 1) == 59.4
    assert round(float(e_inf), 2) == 64.85  # the spec's 64.9


def test_slowest_gait_is_cheapest_per_metre():
    pm = published_model().power
    v = np.linspace(*pm.speed_range_mps, 20)
    for rho in (1.2, 3.0, 10.0, np.inf):
        e = pm.energy_per_metre_j(v, rho)
        assert np.all(np.diff(e) > 0)


def test_validity_ranges_refuse_unless_extrapolating():
    m = published_model()
    with pytest.raises(OutOfValidityRangeError, match=r"speed_mps=0.2"):
        m.power.side_powers_w(0.2, 3.0)
    with pytest.raises(OutOfValidityRangeError, match="turn_radius_m=1"):
        m.power.side_powers_w(0.1, 1.0)
    with pytest.raises(OutOfValidityRangeError, match=r"turn_gain=0.7"):
        m.kinematics.turn_radius_m(0.7)
    with pytest.raises(OutOfValidityRangeError, match=r"frequency_hz=0.4"):
        m.kinematics.speed_mps(0.4)
    assert m.power.side_powers_w(0.2, 1.0, extrapolate=True)[0] == pytest.approx(
        a_i(1.0) * 0.2 + b_i(1.0)
    )
    with pytest.raises(ConfigError, match="straight"):
        m.kinematics.turn_gain(np.inf)


def test_model_file_round_trip(tmp_path):
    m = published_model("gentlest-arc")
    back = XrlModel.load(m.save(tmp_path / "m.json"))
    assert back.power.straight == "gentlest-arc"
    assert back.power.total_power_w(0.1, 5.0) == pytest.approx(m.power.total_power_w(0.1, 5.0))
    assert back.torque_model is None
