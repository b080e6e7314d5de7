"""`locopower chart --from-report` adds the report's skating optima and valid crawl points."""

from __future__ import annotations

import json

import pandas as pd

from locopower.cli.main import main


def _fake_report(root):
    (root / "skating_map").mkdir(parents=True)
    (root / "crawl").mkdir()
    pd.DataFrame(
        [
            {"metric": "eps_wh", "speed_mps": 1.4, "value": 0.027},
            {"metric": "eps_j", "speed_mps": 0.9, "value": 0.032},
            {"metric": "eps_e", "speed_mps": 1.7, "value": 0.32},
        ]
    ).to_csv(root / "skating_map" / "optima.csv", index=False)
    pd.DataFrame(
        [
            {"commanded_speed_mps": 0.02, "speed_mps": 0.0199, "eps_e": 33.0, "valid": True},
            {"commanded_speed_mps": 0.12, "speed_mps": 0.118, "eps_e": 5.7, "valid": False},
        ]
    ).to_csv(root / "crawl" / "crawl.csv", index=False)


def test_from_report_adds_optima_and_valid_crawl_only(tmp_path, capsys):
    _fake_report(tmp_path / "rep")
    rc = main(["chart", "--from-report", str(tmp_path / "rep"), "--out", str(tmp_path / "c"),
               "--json"])  # fmt: skip
    assert rc == 0
    rows = [r for r in json.loads(capsys.readouterr().out)["rows"]
            if r["group"] == "locopower (simulated)"]  # fmt: skip
    values = sorted(float(r["specific_resistance"]) for r in rows)
    # eps_e and eps_j optima (eps_wh is not an actuator-power basis) and the one valid crawl run
    assert values == [0.032, 0.32, 33.0]


def test_from_report_without_studies_is_a_clear_error(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    rc = main(["chart", "--from-report", str(tmp_path / "empty"), "--out", str(tmp_path / "c")])
    assert rc == 2
    assert "locopower reproduce" in capsys.readouterr().err
