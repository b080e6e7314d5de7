"""One typed check for every number that enters (locopower.numbers, issue 27)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from locopower.errors import ConfigError, DataError
from locopower.numbers import check_column, check_number


@pytest.mark.parametrize(
    ("value", "kw", "expected"),
    [
        (0.5, {}, 0.5),
        ("0.5", {}, 0.5),
        (3, {"integer": True}, 3),
        ("7", {"integer": True}, 7),
        (4.0, {"integer": True}, 4),
        ("inf", {"allow_inf": True}, math.inf),
        (30.0, {"low": 0, "high": 30}, 30.0),  # bounds are inclusive unless open
    ],
)
def test_accepted(value, kw, expected):
    got = check_number(value, "x", **kw)
    assert got == expected and type(got) is type(expected)


@pytest.mark.parametrize(
    ("value", "kw", "needle"),
    [
        (True, {}, "x=true is true/false, not a number"),  # JSON true is not 1
        (np.bool_(False), {}, "x=false is true/false"),
        ("heavy", {}, "x='heavy' is not a number"),
        (10**400, {}, "x=a 401-digit integer is far too large"),
        ("9" * 400, {"integer": True}, "x=a 400-digit integer"),
        (math.nan, {}, "is not a number (nan)"),
        ("nan", {}, "is not a number (nan)"),
        (math.inf, {}, "x=inf is infinite"),
        ("1e400", {}, "is infinite"),
        (1e-300, {"low": 1e-4, "high": 30, "unit": "m/s"}, "x=1e-300 m/s is outside the range"),
        (0.0, {"low": 0, "low_open": True}, "expected a number > 0"),
        (2.5, {"integer": True}, "x=2.5 is not an integer"),
        ([1], {}, "x=[1] is a list, not a number"),
        ("0.5", {"parse_text": False}, "is text, not a number"),
        (2**64, {"integer": True, "low": -(2**63), "high": 2**63 - 1}, "a 64-bit integer"),
    ],
)
def test_refused_with_the_value_and_the_range(value, kw, needle):
    with pytest.raises(ConfigError) as exc:
        check_number(value, "x", **kw)
    assert needle in str(exc.value)
    assert "expected" in str(exc.value)


def test_message_has_where_and_fix_and_error_class():
    with pytest.raises(DataError, match=r"^f.csv row 3: mass_kg=-1 kg .* Weigh it\.$"):
        check_number(
            -1, "mass_kg", low=0, unit="kg", where="f.csv row 3: ", fix="Weigh it.",
            error=DataError,
        )  # fmt: skip


def test_column_names_the_first_bad_row():
    cells = ["1", "2.5", "fast", "inf"]
    with pytest.raises(ConfigError, match=r"row 4: speed_mps='fast' is not a number"):
        check_column(cells, "speed_mps", low=0, high=30, first_row=2)
    with pytest.raises(ConfigError, match=r"row 3: speed_mps=9e\+09 m/s is outside"):
        check_column([1.0, 2.0, 9e9], "speed_mps", low=0, high=30, unit="m/s")
    with pytest.raises(ConfigError, match=r"row 1: v=true is true/false"):
        check_column(pd.Series([True, False]), "v")
    with pytest.raises(ConfigError, match=r"row 2: v=a 400-digit integer"):
        check_column(pd.Series([1, int("9" * 400)], dtype=object), "v")
    got = check_column(["1", "", None], "v", allow_missing=True)
    assert got[0] == 1 and np.isnan(got[1:]).all()
    with pytest.raises(ConfigError, match="row 2"):
        check_column(["1", ""], "v")


def test_column_agrees_with_the_scalar_check():
    rng = np.random.default_rng(0)
    values = rng.uniform(0.01, 29.0, 200)
    text = [repr(float(v)) for v in values]
    got = check_column(text, "v", low=0, high=30)
    assert np.array_equal(got, [check_number(t, "v", low=0, high=30) for t in text])
