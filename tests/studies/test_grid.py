"""Value specs, parameter grids and point ids."""

from __future__ import annotations

import hashlib
import itertools

import numpy as np
import pytest

from locopower.errors import ConfigError
from locopower.studies.grid import (
    ParameterGrid,
    check_bounds,
    parse_bounds,
    parse_values,
    point_id,
)


def test_parse_number_list_and_range():
    assert parse_values("0.05", "d0-m") == [0.05]
    assert parse_values("0.03, 0.05,0.08", "d0-m") == [0.03, 0.05, 0.08]
    got = parse_values("0.03:0.08:6", "d0-m")
    np.testing.assert_allclose(got, [0.03, 0.04, 0.05, 0.06, 0.07, 0.08], rtol=0, atol=1e-15)
    assert parse_values("0.01,1:2:3", "x") == [0.01, 1.0, 1.5, 2.0]
    assert parse_values(["1", "2,3"], "x") == [1.0, 2.0, 3.0]  # repeated options
    assert parse_values("inf", "x") == [float("inf")]
    assert parse_values("2:2:1", "x") == [2.0]


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("abc", "'abc'"),
        ("0.1:0.2", "2 ':'-separated fields"),
        ("0.1:0.2:3:4", "4 ':'-separated fields"),
        ("0.1:0.2:0", "integer >= 1"),
        ("0.1:0.2:2.5", "integer >= 1"),
        ("0.1:x:3", "'x'"),
        ("nan", "NaN"),
        (" , ", "no value"),
        ("0:inf:3", "finite"),
        ("1:2:1", "1 value between two different ends"),
    ],
)
def test_parse_errors_name_option_and_text(text, needle):
    with pytest.raises(ConfigError) as err:
        parse_values(text, "theta0-rad")
    msg = str(err.value)
    assert msg.startswith("--theta0-rad:")
    assert needle in msg


def test_parse_bounds():
    assert parse_bounds("0.03:0.08", "d0-m") == (0.03, 0.08)
    for bad in ("0.08:0.03", "1", "1:2:3", "a:1", "0:inf"):
        with pytest.raises(ConfigError, match="--d0-m"):
            parse_bounds(bad, "d0-m")


def test_grid_is_the_cartesian_product_last_axis_fastest():
    a, b = (0.03, 0.05), (0.1, 0.2, 0.3)
    g = ParameterGrid({"d0_m": a, "theta0_rad": b, "phi_rad": (1.5,)})
    assert g.shape == (2, 3, 1) and len(g) == 6
    assert g.varying == ("d0_m", "theta0_rad")
    expected = [{"d0_m": x, "theta0_rad": y, "phi_rad": 1.5} for x, y in itertools.product(a, b)]
    assert g.points() == expected
    assert len(set(g.point_ids())) == 6


def test_grid_from_specs_and_validation():
    g = ParameterGrid.from_specs({"d0_m": "0.03:0.08:6", "omega_radps": 3.14})
    assert g.shape == (6, 1)
    with pytest.raises(ConfigError, match="more than once"):
        ParameterGrid({"x": (1.0, 1.0)})
    with pytest.raises(ConfigError, match="no values"):
        ParameterGrid({"x": ()})
    with pytest.raises(ConfigError, match="identifier"):
        ParameterGrid({"bad name": (1.0,)})
    with pytest.raises(ConfigError, match="non-finite"):
        ParameterGrid({"x": (1.0, float("inf"))})
    with pytest.raises(ConfigError, match="--d0-m"):
        ParameterGrid.from_specs({"d0_m": "0.1:0.2"})


def test_point_id_is_stable_under_float_noise_and_key_order():
    noisy = 0.1 + 0.2  # 0.30000000000000004
    assert noisy != 0.3
    assert point_id({"d0_m": 0.3, "theta0_rad": 0.1}) == point_id(
        {"theta0_rad": 0.1, "d0_m": noisy}
    )
    assert point_id({"d0_m": 0.06}) != point_id({"d0_m": 0.0600001})
    assert point_id({"d0_m": 0.06}) != point_id({"theta0_rad": 0.06})
    assert point_id({"x": -0.0}) == point_id({"x": 0.0})
    # the documented format (ids must not change between releases, or old files stop resuming):
    # sha256 of the compact, key-sorted JSON of repr(value rounded to 12 digits), first 12 hex
    text = '{"d0_m":"0.05","theta0_rad":"0.15"}'
    assert (
        point_id({"theta0_rad": 0.15, "d0_m": 0.05})
        == hashlib.sha256(text.encode()).hexdigest()[:12]
    )


def test_check_bounds_names_value_and_range():
    g = ParameterGrid({"d0_m": (0.03, 0.09), "other": (5.0,)})
    with pytest.raises(ConfigError, match=r"--d0-m: value 0.09 m is outside .*\[0, 0.08\] m"):
        check_bounds(g, {"d0_m": (0.0, 0.08)}, units={"d0_m": "m"})
    check_bounds(g, {"d0_m": (0.0, 0.1)}, units={})
