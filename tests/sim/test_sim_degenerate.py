"""Degenerate runs are failed runs with their reason (issue 27).

Before: a crawl at ride height 0.05 m was reported steady and ok at 0.00011 m/s against 0.06
m/s commanded (eps_e 352), and a skating run with no steering amplitude (theta0 = 0, no
propulsion) exited 0 with NaN specific resistances. Oracle: the ratio of measured to
commanded speed and the stall floor, applied to numbers chosen on both sides of each limit
(the end-to-end runs are in ``tests/hostile``).
"""

from __future__ import annotations

import pytest

from locopower.sim import validity
from locopower.sim.validity import COMMANDED_SPEED_FRACTION, STALL_SPEED_MPS, _speed_problems


@pytest.mark.parametrize(
    ("speed", "commanded", "reason"),
    [
        (0.00011417970565645114, 0.06, "moved 0.19 % of the commanded speed"),  # the issue's
        (0.029, 0.06, "moved 48.3 % of the commanded speed"),
        (0.0901, 0.06, "moved 150 % of the commanded speed"),
        (-0.03, 0.06, "moved -50 % of the commanded speed"),
        (0.0015, None, "stalled: mean speed 0.0015 m/s"),
        (-0.0019, None, "stalled"),
    ],
)
def test_degenerate_speeds_are_named(speed, commanded, reason):
    problems = _speed_problems(speed, commanded)
    assert len(problems) == 1 and reason in problems[0], problems


@pytest.mark.parametrize(
    ("speed", "commanded"),
    [
        (0.0597, 0.06),
        (0.031, 0.06),
        (0.089, 0.06),
        (0.0021, None),
        (2.27, None),
        (-0.5, None),
        (float("nan"), 0.06),
    ],
)
def test_ordinary_speeds_pass(speed, commanded):
    assert _speed_problems(speed, commanded) == []


def test_limits_are_what_the_docstring_says():
    assert COMMANDED_SPEED_FRACTION == (0.5, 1.5) and STALL_SPEED_MPS == 0.002
    assert "stalled" in validity.__doc__ and "off the commanded speed" in validity.__doc__
