"""`fit` option values outside their domain are refused up front, naming value and fix."""

from __future__ import annotations

from importlib import resources

import pytest

SUMMARY = resources.files("locopower") / "data" / "xrl_synthetic_summary.csv"


@pytest.mark.parametrize("radius", ["-3", "0", "nan", "inf"])
def test_torque_inner_min_radius_must_be_positive_finite(user_error, radius):
    user_error(
        ["fit", "--summary", SUMMARY, "--torque-inner-min-radius-m", radius, "--json"],
        f"inner_torque_min_radius_m={radius}",
        "> 0 m",
    )
