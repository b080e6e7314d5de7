"""Shared small XRL scenarios for the planning tests."""

from __future__ import annotations

import copy

import pytest

SMALL = {
    "name": "small",
    "description": "small XRL field for tests",
    "world": {
        "bounds": [-2, 14, -5, 7],
        "body_radius_m": 0.3,
        "circles": [[4.0, 0.2, 1.2], [8.5, 1.5, 1.0]],
    },
    "robot": {"model": "xrl", "straight": "limit", "check_spacing_m": 0.15},
    "start": [0.0, 0.0, 0.0],
    "goal": {"center": [12.0, 1.0], "radius": 0.75},
    "cost": "energy",
    "samples": {
        "frequencies_hz": [0.5, 0.8, 1.1],
        "turn_gains": [0.0, 0.04, 0.2, 0.6],
        "step_length_m": 1.0,
    },
    "planner": {"resolution": [0.5, 0.5, "pi/16"], "max_expansions": 20000},
}


@pytest.fixture
def small_dict():
    return copy.deepcopy(SMALL)
