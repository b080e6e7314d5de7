"""``locopower measure`` and the shipped demo log."""

from __future__ import annotations

import json

import pandas as pd

from locopower.cli.main import main
from locopower.measurement import demo_log_path, read_log, write_synthetic_log


def test_demo_log_is_small_labelled_and_reproducible(tmp_path):
    p = demo_log_path()
    assert p.stat().st_size < 200_000
    assert read_log(p).synthetic
    assert "NOT measured data" in p.read_text().splitlines()[0]
    regenerated = write_synthetic_log(tmp_path / "demo.csv")  # default config, seed 0
    assert regenerated.read_bytes() == p.read_bytes()


def test_measure_demo_json_and_files(tmp_path, capsys):
    out = tmp_path / "m"
    assert main(["measure", "--demo", "--json", "--out", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    for key in ("gross_specific_resistance", "net_specific_resistance", "gross_std", "net_std",
                "mean_power_w", "mean_speed_mps", "window", "files"):  # fmt: skip
        assert key in doc
    assert doc["synthetic"] is True and doc["mass_kg"] == 37.6 and doc["basal_power_w"] == 82.0
    truth = doc["true_net_specific_resistance"]
    assert abs(doc["net_specific_resistance"] - truth) < 3 * doc["net_std"]
    for name in ("measure.png", "measure_timeseries.csv", "measure.json", "chart_rows.csv"):
        assert (out / name).stat().st_size > 0
    rows = pd.read_csv(out / "chart_rows.csv")
    assert len(rows) == 2
    # the rows feed straight into `locopower chart --add`
    assert main(["chart", "--add", str(out / "chart_rows.csv"), "--out", str(out), "--json"]) == 0
    chart = json.loads(capsys.readouterr().out)
    assert sum(r["group"] == "user" for r in chart["rows"]) == 2


def test_measure_log_file_with_window_and_errors(tmp_path, capsys):
    log = demo_log_path()
    code = main(["measure", str(log), "--mass-kg", "37.6", "--window", "60:240",
                 "--basal-power-w", "80", "--speed-source", "velocity"])  # fmt: skip
    assert code == 0
    out = capsys.readouterr().out
    assert "window: 60.00-240.00 s" in out and "net (basal 80 W)" in out
    assert main(["measure", str(log)]) == 2
    assert "--mass-kg is required" in capsys.readouterr().err
    assert main(["measure", str(log), "--mass-kg", "37.6", "--window", "a:b"]) == 2
    bad = tmp_path / "bad.csv"
    pd.read_csv(log, comment="#").drop(columns="voltage_v").to_csv(bad, index=False)
    assert main(["measure", str(bad), "--mass-kg", "37.6"]) == 2
    assert "missing column(s) voltage_v" in capsys.readouterr().err
    assert main(["measure"]) == 2
