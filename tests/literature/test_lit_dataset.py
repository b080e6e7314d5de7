"""The shipped literature table and user robot tables: typing, validation, power-basis classes."""

from __future__ import annotations

import csv

import numpy as np
import pandas as pd
import pytest

from locopower.errors import DataError
from locopower.literature import (
    BASIS_CATEGORIES,
    COLUMNS,
    classify_power_basis,
    literature_csv_path,
    load_literature,
    load_robot_csv,
)


def _raw_rows():
    """Independent reader: the csv module, no pandas."""
    with literature_csv_path().open(newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_literature_table_is_typed_and_complete():
    df = load_literature()
    raw = _raw_rows()
    assert len(df) == len(raw) == 33
    assert list(df.columns[: len(COLUMNS)]) == list(COLUMNS)
    assert str(df["year"].dtype) == "Int64"
    for c in ("mass_kg", "speed_m_s", "specific_resistance"):
        assert df[c].dtype == np.float64
    # every value survives, sources column intact
    for r, (_, row) in zip(raw, df.iterrows(), strict=True):
        assert row["name"] == r["name"]
        assert row["source"] == r["source"].strip()
        for c in ("speed_m_s", "specific_resistance", "mass_kg"):
            if r[c] == "":
                assert np.isnan(row[c])
            else:
                assert row[c] == pytest.approx(float(r[c]))
    assert set(df["basis_category"]) <= set(BASIS_CATEGORIES)
    assert set(df["status_category"]) == {"stated", "estimated", "bound"}


@pytest.mark.parametrize(
    ("text", "category"),
    [
        ("mechanical (average mechanical power 125 W)", "mechanical"),
        ("mechanical, positive actuator work (c_mt)", "mechanical"),
        ("electrical total", "electrical total"),
        ("electrical total from battery (973 W)", "electrical total"),
        ("electrical total (c_et, authors' estimate)", "electrical total"),
        ("electrical power of the joint actuators", "electrical actuators"),
        ("electrical net of 82 W basal power", "electrical actuators"),
        ("not stated in abstract (electrical)", "other"),
        ("not stated in abstract (probably electrical total)", "other"),
        ("metabolic", "other"),
        ("total (engine/fuel, as plotted)", "other"),
        ("unknown", "other"),
        ("Electrical Actuators", "electrical actuators"),
    ],
)
def test_classify_power_basis(text, category):
    assert classify_power_basis(text) == category


def test_literature_mechanical_and_electrical_rows_of_one_robot_differ(tmp_path):
    df = load_literature().set_index("name")
    # Scout II: electrical total 1.0 vs mechanical 0.32 (a 3x factor, as the spec warns)
    assert df.loc["Scout II (bounding, Talebi et al.)", "basis_category"] == "electrical total"
    assert df.loc["Scout II (bounding, Talebi et al.) mechanical", "basis_category"] == "mechanical"


def _write(tmp_path, text, name="robots.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_user_csv_with_aliases_and_defaults(tmp_path):
    p = _write(
        tmp_path,
        "# my robots\nname,speed_mps,specific_resistance,power_basis\n"
        "Bot A,0.5,0.8,electrical total (battery)\nBot B,,0.4,mechanical\n",
    )
    df = load_robot_csv(p)
    assert list(df["name"]) == ["Bot A", "Bot B"]
    assert df["speed_m_s"].iloc[0] == 0.5 and np.isnan(df["speed_m_s"].iloc[1])
    assert list(df["status"]) == ["stated", "stated"]
    assert list(df["basis_category"]) == ["electrical total", "mechanical"]
    assert list(df["source"]) == ["robots.csv"] * 2


def test_user_csv_missing_column_is_named(tmp_path):
    p = _write(tmp_path, "name,speed_m_s,power_basis\nBot,0.5,mechanical\n")
    with pytest.raises(DataError, match=r"missing column.*specific_resistance"):
        load_robot_csv(p)


def test_user_csv_bad_values_are_named(tmp_path):
    p = _write(
        tmp_path,
        "name,speed_m_s,specific_resistance,power_basis\nA,0.5,0.8,mechanical\nB,fast,0.3,x\n",
    )
    with pytest.raises(DataError, match=r"speed_m_s.*'fast'.*data row\(s\) 2"):
        load_robot_csv(p)
    p = _write(tmp_path, "name,speed_m_s,specific_resistance,power_basis\nA,-0.5,0.8,mechanical\n")
    with pytest.raises(DataError, match=r"speed_m_s must be > 0.*-0.5.*row\(s\) 1"):
        load_robot_csv(p)
    p = _write(
        tmp_path,
        "name,speed_m_s,specific_resistance,power_basis,status\nA,0.5,0.8,mechanical,guessed\n",
    )
    with pytest.raises(DataError, match=r"unknown status 'guessed'.*expected one of"):
        load_robot_csv(p)
    with pytest.raises(DataError, match="does not exist"):
        load_robot_csv(tmp_path / "nope.csv")


def test_validate_keeps_extra_columns():
    from locopower.literature import validate_robot_table

    df = validate_robot_table(
        pd.DataFrame(
            {
                "name": ["x"],
                "speed_m_s": [1.0],
                "specific_resistance": [0.2],
                "power_basis": ["mechanical"],
                "group": ["mine"],
            }
        )
    )
    assert df["group"].iloc[0] == "mine"
