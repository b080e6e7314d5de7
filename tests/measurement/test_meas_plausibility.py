"""Implausible results (usually unit mistakes) come with a warning naming the likely cause."""

from __future__ import annotations

import json

from locopower.cli.main import main
from locopower.measurement.specific_resistance import plausibility_warnings
from locopower.measurement.synthetic import synthetic_log


def test_plausible_roller_walker_numbers_give_no_warning():
    assert plausibility_warnings(1.24, 137.0, 0.3, 37.6) == []


def test_each_implausible_quantity_is_named():
    (w,) = plausibility_warnings(1241.0, 137.0, 0.3, 37.6)
    assert "1241" in w and "mA" in w
    (w,) = plausibility_warnings(0.5, 137.0, 80.0, 37.6)
    assert "80 m/s" in w
    assert any("W per kg" in x for x in plausibility_warnings(1.0, 5.0e5, 1.0, 37.6))


def test_current_logged_in_milliamps_warns_on_the_cli(tmp_path, capsys):
    log = synthetic_log()
    log["current_a"] = log["current_a"] * 1000.0  # the user logged mA
    path = tmp_path / "run.csv"
    log.to_csv(path, index=False)
    assert main(["measure", str(path), "--mass-kg", "37.6"]) == 0
    err = capsys.readouterr().err
    assert "warning:" in err and "mA" in err
    assert main(["measure", str(path), "--mass-kg", "37.6", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["warnings"] and "mA" in doc["warnings"][0]
