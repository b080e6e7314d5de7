"""The gait table is the one source of the gait parameters' units, defaults and ranges.

Oracles: the published ranges of the spec (d0 <= 0.08 m, |theta0| <= 0.4 rad, crawl 0.01-0.12
m/s), written out here by hand, and the commands' own help and errors, which must say what the
table says.
"""

from __future__ import annotations

import math

import pytest

from locopower.errors import ConfigError, OutOfValidityRangeError
from locopower.sim import api, gait_table
from locopower.studies import presets


def test_the_table_holds_the_published_ranges_and_defaults():
    assert gait_table.bounds("skating") == {
        "d0_m": (0.0, 0.08),
        "theta0_rad": (0.0, 0.4),
        "omega_radps": (0.5, 4 * math.pi),
        "phi_rad": (-math.pi, math.pi),
    }
    assert gait_table.defaults("skating") == {
        "d0_m": 0.05,
        "theta0_rad": 0.15,
        "omega_radps": math.pi,
        "phi_rad": math.pi / 2,
    }
    assert gait_table.bounds("crawl") == {"speed_mps": (0.01, 0.12)}
    assert gait_table.defaults("crawl") == {"speed_mps": 0.06}


def test_the_simulation_and_the_presets_read_the_table():
    assert api.SKATING_DEFAULTS == gait_table.defaults("skating")
    assert api.SKATING_BOUNDS == gait_table.bounds("skating")
    assert api.CRAWL_BOUNDS == gait_table.bounds("crawl")
    assert presets.SKATING_PARAMS == ("d0_m", "theta0_rad", "omega_radps", "phi_rad")
    assert presets.CRAWL_PARAMS == ("speed_mps",)
    assert presets.UNITS == {p.name: p.unit for p in gait_table.GAIT_PARAMETERS}
    for gait in gait_table.GAITS:  # a crawl gait exists: its defaults are not empty
        assert presets.parameter_defaults(gait) == gait_table.defaults(gait) != {}
        assert presets.parameter_bounds(gait) == gait_table.bounds(gait)
    fn = presets.point_function("crawl", lateral_reach_m=0.3)
    assert fn.func is api.run_crawl_point and fn.keywords["lateral_reach_m"] == 0.3


@pytest.mark.parametrize("p", gait_table.GAIT_PARAMETERS, ids=lambda p: p.name)
def test_check_is_inclusive_and_extrapolate_lifts_the_range_only(p):
    assert p.check(p.low) == p.low and p.check(p.high) == p.high
    assert p.check(str(p.default)) == p.default
    span = p.high - p.low
    for outside in (p.low - 0.01 * span, p.high + 0.01 * span):
        with pytest.raises(OutOfValidityRangeError, match=rf"{p.name}=.* {p.unit} is outside"):
            p.check(outside)
        if not (p.positive and outside <= 0):
            assert p.check(outside, extrapolate=True) == outside
    for bad in (math.nan, math.inf, "abc", None):
        with pytest.raises(ConfigError):
            p.check(bad, extrapolate=True)
    if p.positive:  # a frequency or a speed stays > 0 even extrapolated
        for bad in (0.0, -1.0):
            with pytest.raises(ConfigError, match="must be > 0"):
                p.check(bad, extrapolate=True)


def test_bad_table_entries_are_refused():
    with pytest.raises(ConfigError, match="default"):
        gait_table.GaitParameter("x_m", "skating", "m", 2.0, 0.0, 1.0, "x")
    with pytest.raises(ConfigError, match="gait"):
        gait_table.GaitParameter("x_m", "hopping", "m", 0.5, 0.0, 1.0, "x")
    with pytest.raises(ConfigError, match="positive"):
        gait_table.GaitParameter("x_mps", "crawl", "m/s", 0.5, 0.0, 1.0, "x", positive=True)
    with pytest.raises(ConfigError, match="unknown gait parameter"):
        gait_table.parameter("speed")


def test_a_preset_outside_the_table_is_refused_when_defined():
    with pytest.raises(OutOfValidityRangeError, match=r"preset 'wide': d0_m=0.1 m .*\[0, 0.08\]"):
        presets.StudyPreset("wide", "skating", {"d0_m": "0.02:0.1:5"}, "too wide")
    for p in presets.STUDIES.values():  # the shipped ones are inside
        assert set(p.specs) <= {q.name for q in gait_table.parameters(p.gait)}


@pytest.mark.parametrize("command", ["simulate", "sweep", "optimize"])
def test_every_option_says_the_tables_default_and_range(command):
    import importlib

    from locopower.cli.main import COMMANDS

    cmd = importlib.import_module(COMMANDS[command][0]).command
    opts = {o.name: o for o in cmd.params}
    gaits = ("skating",) if command == "optimize" else gait_table.GAITS
    for gait in gaits:
        for p in gait_table.parameters(gait):
            text = opts[p.name].help
            assert p.option in opts[p.name].opts
            assert f"[{p.unit}]" in text, text
            assert f"default {p.default:.4g}, range [{p.low:.4g}, {p.high:.4g}]" in text, text


def test_cli_errors_name_the_tables_range(user_error, tmp_path):
    user_error(["simulate", "--d0-m", "0.1"], "d0_m=0.1 m", "[0, 0.08] m", "--extrapolate")
    user_error(["simulate", "--omega-radps", "-1", "--extrapolate"], "must be > 0")
    user_error(["simulate", "--theta0-rad", "nan"], "--theta0-rad='nan'", "finite")
    user_error(
        ["simulate", "--gait", "crawl", "--speed-mps", "0.3"],
        "--speed-mps=0.3 m/s",
        "[0.01, 0.12] m/s",
        "--extrapolate",
    )
    user_error(["simulate", "--gait", "crawl", "--d0-m", "0.05"], "--d0-m", "skating gait only")
    user_error(["simulate", "--speed-mps", "0.05"], "--speed-mps", "crawl gait only")
    user_error(
        ["sweep", "--gait", "crawl", "--speed-mps", "0.01:0.2:3", "--out", tmp_path / "x"],
        "--speed-mps",
        "[0.01, 0.12] m/s",
    )
    user_error(["sweep", "--gait", "crawl", "--phi-rad", "1", "--out", tmp_path / "x"], "--phi-rad")
    user_error(["optimize", "--d0-m", "0.01:0.09"], "--d0-m 0.01:0.09", "[0, 0.08] m")
