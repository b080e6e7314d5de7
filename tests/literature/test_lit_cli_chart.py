"""``locopower chart``: JSON shape, files written, user/own rows, errors."""

from __future__ import annotations

import json

import pandas as pd

from locopower.cli.main import main


def _robots(tmp_path, name, text):
    p = tmp_path / name
    p.write_text("name,speed_m_s,specific_resistance,power_basis\n" + text)
    return p


def test_chart_json_and_files(tmp_path, capsys):
    add = _robots(tmp_path, "add.csv", "MyBot,0.8,0.6,electrical total\n")
    own = _robots(tmp_path, "own.csv", "skating optimum,0.3,0.05,mechanical\nno speed,,0.2,x\n")
    out = tmp_path / "chart"
    code = main(["chart", "--add", str(add), "--own", str(own), "--out", str(out), "--json",
                 "--format", "png,svg"])  # fmt: skip
    assert code == 0
    doc = json.loads(capsys.readouterr().out)  # stdout holds exactly one JSON document
    assert set(doc) >= {"limiting_line", "counts", "note", "files", "rows"}
    rows = doc["rows"]
    assert len(rows) == 33 + 1 + 2
    mine = next(r for r in rows if r["name"] == "MyBot")
    assert mine["group"] == "user" and mine["power_basis"] == "electrical total"
    assert mine["placement"] == "point"
    sim = [r for r in rows if r["group"] == "locopower (simulated)"]
    assert [r["status"] for r in sim] == ["simulated", "simulated"]
    assert [r["placement"] for r in sim] == ["point", "edge"]
    assert doc["counts"] == {"point": 25, "edge": 8, "omitted": 3}
    for key in ("png", "svg", "data"):
        assert (out / ("chart_data.csv" if key == "data" else f"chart.{key}")).stat().st_size > 0
    table = pd.read_csv(out / "chart_data.csv")
    assert len(table) == len(rows) and list(table["placement"]) == [r["placement"] for r in rows]


def test_chart_human_output_and_omit(tmp_path, capsys):
    assert main(["chart", "--out", str(tmp_path), "--no-speed", "omit"]) == 0
    out = capsys.readouterr().out
    assert "Left out (no speed given)" in out and "wrote png" in out


def test_chart_bad_inputs_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("name,speed_m_s\nX,1\n")
    assert main(["chart", "--add", str(bad), "--out", str(tmp_path)]) == 2
    assert "missing column" in capsys.readouterr().err
    assert main(["chart", "--format", "gif", "--out", str(tmp_path)]) == 2
    assert main(["chart", "--no-literature", "--out", str(tmp_path)]) == 2
