"""Torque model: evaluation, per-side valid ranges, straight motion, file round trip."""

from __future__ import annotations

import math

import numpy as np
import pytest

from locopower.errors import ConfigError, OutOfValidityRangeError
from locopower.xrl.curves import ExpCurve
from locopower.xrl.model import XrlModel
from locopower.xrl.synthetic import SyntheticTruth
from locopower.xrl.torque import SYNTHETIC_XRL_TORQUE, TorqueModel


def test_values_and_ranges():
    tm = SYNTHETIC_XRL_TORQUE
    ti, to = tm.side_torques_nm(3.0)
    assert ti == pytest.approx(4.0 * math.exp(-2.4) + 1.3)
    assert to == pytest.approx(2.5 * math.exp(-1.8) + 1.45)
    with pytest.raises(OutOfValidityRangeError, match=r"inner turn_radius_m=1.5 m"):
        tm.side_torques_nm(1.5)  # the inner model does not hold below 2.14 m
    assert tm.side_torques_nm(1.5, extrapolate=True)[1] == pytest.approx(
        2.5 * math.exp(-0.9) + 1.45
    )
    assert tm.side_torques_nm(np.inf)[0] == pytest.approx(1.3)
    arc = tm.with_straight("gentlest-arc").side_torques_nm(np.inf)[0]
    assert arc == pytest.approx(tm.side_torques_nm(tm.inner_radius_range_m[1])[0])


def test_bad_construction():
    c = ExpCurve(1.0, 1.0, 1.0)
    with pytest.raises(ConfigError, match="inner_radius_range_m"):
        TorqueModel(c, c, (3.0, 2.0), (1.0, 2.0))
    with pytest.raises(ConfigError, match="straight="):
        TorqueModel(c, c, (1.0, 2.0), (1.0, 2.0), straight="weave")


def test_round_trip_through_model_file(tmp_path):
    m = SyntheticTruth().model()
    back = XrlModel.load(m.save(tmp_path / "t.json"))
    assert back.synthetic and back.torque_model == SYNTHETIC_XRL_TORQUE
