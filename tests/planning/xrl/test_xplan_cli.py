"""`locopower plan` and `locopower scenarios`: output shapes, files, errors."""

from __future__ import annotations

import json

import pytest
import yaml

from locopower.cli.main import main

SUMMARY = {
    "status",
    "energy_j",
    "distance_m",
    "duration_s",
    "expansions",
    "vertices",
    "plan_time_s",
}


def _json(capsys, argv):
    assert main(argv) == 0
    out = capsys.readouterr().out
    return json.loads(out)


def test_scenarios_lists_builtins(capsys):
    doc = _json(capsys, ["scenarios", "--json"])
    names = {d["name"] for d in doc}
    assert {"A", "B", "C", "D", "E", "E-recharge"} <= names
    assert all(d["description"] for d in doc)
    assert main(["scenarios"]) == 0
    assert "E-recharge" in capsys.readouterr().out


def test_plan_json_and_out(capsys, tmp_path):
    doc = _json(capsys, ["plan", "E", "--json", "--out", str(tmp_path)])
    assert SUMMARY <= set(doc)
    assert doc["status"] == "found" and doc["objective"] == "energy"
    assert doc["energy_j"] > 0 and doc["battery"]["feasible"] is True
    for f in ("path.csv", "plan.png", "summary.json"):
        assert (tmp_path / f).is_file()
    import pandas as pd

    df = pd.read_csv(tmp_path / "path.csv")
    assert {"x_m", "y_m", "yaw_rad", "f_hz", "total_power_w", "energy_to_here_j"} <= set(df)
    assert df["energy_to_here_j"].iloc[-1] == pytest.approx(doc["energy_j"])


def test_plan_compare_json(capsys, tmp_path):
    doc = _json(capsys, ["plan", "E", "--compare", "--json", "--out", str(tmp_path)])
    assert SUMMARY <= set(doc["energy"]) and SUMMARY <= set(doc["distance"])
    e, d = doc["energy"], doc["distance"]
    assert doc["energy_saving_pct"] == pytest.approx(
        100 * (d["energy_j"] - e["energy_j"]) / d["energy_j"]
    )
    assert doc["extra_distance_pct"] == pytest.approx(
        100 * (e["distance_m"] - d["distance_m"]) / d["distance_m"]
    )
    assert d["tie_break"] == "time"
    for f in ("path_energy.csv", "path_distance.csv", "compare.png"):
        assert (tmp_path / f).is_file()
    assert main(["plan", "E", "--compare"]) == 0
    assert "energy saved" in capsys.readouterr().out


def test_plan_non_xrl_has_null_energy(capsys):
    doc = _json(capsys, ["plan", "B", "--json"])
    assert doc["energy_j"] is None and doc["distance_m"] > 0
    assert main(["plan", "B", "--cost", "energy"]) == 2
    assert "needs a power model" in capsys.readouterr().err


def test_plan_recharging_legs(capsys, tmp_path):
    doc = _json(capsys, ["plan", "E-recharge", "--json", "--out", str(tmp_path)])
    rc = doc["recharge"]
    assert rc["status"] == "via stations" and rc["stations_visited"]
    assert doc["battery"]["feasible"] is False
    assert len(rc["legs"]) == len(rc["stations_visited"]) + 1
    assert (tmp_path / "recharge_legs.csv").is_file()
    assert (tmp_path / "recharge.png").is_file()


def test_plan_errors_exit_2(capsys, tmp_path, small_dict):
    assert main(["plan", "nope"]) == 2
    assert "built-in" in capsys.readouterr().err
    small_dict["samples"]["frequencies_hz"] = [2.0]
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(small_dict))
    assert main(["plan", str(p)]) == 2
    err = capsys.readouterr().err
    assert "samples.frequencies_hz[0]" in err and "Traceback" not in err
    assert main(["plan", "A", "--straight", "limit"]) == 2


def test_plan_model_file_and_straight(capsys, tmp_path, small_dict):
    from locopower.xrl.model import published_model

    published_model().save(tmp_path / "m.json")
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(small_dict))
    a = _json(capsys, ["plan", str(p), "--json", "--model", str(tmp_path / "m.json")])
    b = _json(capsys, ["plan", str(p), "--json", "--straight", "gentlest-arc"])
    assert a["straight"] == "limit" and b["straight"] == "gentlest-arc"
    assert b["energy_j"] <= a["energy_j"] + 1e-9  # straight is cheaper as a gentle arc
