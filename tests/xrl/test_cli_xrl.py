"""CLI commands power, fit and synth-logs: outputs, --json shapes and error exits."""

from __future__ import annotations

import json
import math

import pytest

from locopower.cli.main import main
from locopower.xrl.synthetic import shipped_logs

KEYS = {"speed_mps", "turn_radius_m", "power_inner_w", "power_outer_w", "power_total_w"}


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_power_json_grid_with_straight(capsys):
    rows = _json(
        capsys,
        [
            "power",
            "--speed-mps",
            "0.08",
            "--speed-mps",
            "0.1,0.12",
            "--turn-radius-m",
            "2,inf",
            "--json",
        ],
    )
    assert len(rows) == 6 and all(KEYS <= set(r) for r in rows)
    straight = [r for r in rows if r["turn_radius_m"] == "inf"]
    assert len(straight) == 3 and straight[0]["straight_mode"] == "limit"
    r = next(r for r in straight if r["speed_mps"] == 0.1)
    assert r["power_inner_w"] == pytest.approx(88.82 * 0.1 - 4.35)
    assert r["power_total_w"] == pytest.approx(r["power_inner_w"] + r["power_outer_w"])


def test_power_straight_mode_pairs_and_notes(capsys):
    rows = _json(
        capsys,
        [
            "power",
            "--speed-mps",
            "0.08",
            "--turn-radius-m",
            "inf",
            "--straight",
            "gentlest-arc",
            "--json",
        ],
    )
    a_i = 240.6 * math.exp(-1.26 * 14.684) + 88.82
    b_i = -1.4 * math.exp(-0.07 * 14.684) - 4.35
    assert rows[0]["power_inner_w"] == pytest.approx(a_i * 0.08 + b_i)
    rows = _json(
        capsys, ["power", "--speed-mps", "0.08,0.1", "--turn-radius-m", "2,3", "--pairs", "--json"]
    )
    assert [(r["speed_mps"], r["turn_radius_m"]) for r in rows] == [(0.08, 2.0), (0.1, 3.0)]
    assert main(["power", "--speed-mps", "0.08", "--turn-radius-m", "inf"]) == 0
    out = capsys.readouterr().out
    assert "64.85 J/m" in out and "59.3" in out and "weave" in out


def test_power_errors_exit_2(capsys):
    assert main(["power", "--speed-mps", "0.3", "--turn-radius-m", "2"]) == 2
    assert "--extrapolate" in capsys.readouterr().err
    assert main(["power", "--speed-mps", "0.3", "--turn-radius-m", "2", "--extrapolate"]) == 0
    capsys.readouterr()
    assert main(["power", "--speed-mps", "x", "--turn-radius-m", "2"]) == 2
    assert main(["power", "--speed-mps", "0.1,0.12", "--turn-radius-m", "2", "--pairs"]) == 2
    assert (
        main(["power", "--model", "nope.json", "--speed-mps", "0.1", "--turn-radius-m", "2"]) == 2
    )
    assert "does not exist" in capsys.readouterr().err


def test_fit_summary_json_out_and_power_model(capsys, tmp_path):
    out = tmp_path / "m.json"
    d = _json(
        capsys,
        [
            "fit",
            "--summary",
            str(shipped_logs()["summary"]),
            "--seed",
            "1",
            "--out",
            str(out),
            "--torque-inner-min-radius-m",
            "2.14",
            "--json",
        ],
    )
    assert d["synthetic"] is True and d["split"]["seed"] == 1 and d["split"]["n_test"] == 10
    assert set(d["validation_error_pct"]) == {"kinematics", "power", "torque"}
    assert set(d["validation_error_pct"]["power"]) == {"inner", "outer", "total"}
    assert set(d["coefficients"]["power"]["inner"]) == {"a", "b"}
    assert d["written"]["model"] == str(out)
    rows = _json(
        capsys,
        ["power", "--model", str(out), "--speed-mps", "0.1", "--turn-radius-m", "3", "--json"],
    )
    assert rows[0]["power_total_w"] > 0


def test_fit_raw_with_plots(capsys, tmp_path):
    p = shipped_logs()
    assert (
        main(
            [
                "fit",
                "--trials",
                str(p["trials"]),
                "--samples",
                str(p["samples"]),
                "--resistance-ohm",
                "0.3",
                "--plots",
                str(tmp_path / "figs"),
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "held-out average relative error" in out and "SYNTHETIC" in out
    assert (tmp_path / "figs" / "fit_power_parity.csv").is_file()


def test_fit_errors_exit_2(capsys, tmp_path):
    assert main(["fit"]) == 2
    assert main(["fit", "--trials", "t.csv"]) == 2
    assert "--samples is missing" in capsys.readouterr().err
    bad = tmp_path / "bad.csv"
    bad.write_text("f_hz,turn_gain,turn_radius_m\n0.5,0,1\n")
    assert main(["fit", "--summary", str(bad)]) == 2
    assert "missing column 'speed_mps'" in capsys.readouterr().err


def test_synth_logs_json_and_round_trip(capsys, tmp_path):
    d = _json(
        capsys,
        [
            "synth-logs",
            "--out",
            str(tmp_path),
            "--kind",
            "raw",
            "--cycles",
            "1",
            "--sample-rate-hz",
            "40",
            "--both-directions",
            "--json",
        ],
    )
    assert d["synthetic"] is True and d["resistance_ohm"] == 0.3
    assert set(d["files"]) == {"trials", "samples", "truth"}
    first = open(d["files"]["trials"]).readline()
    assert first.startswith("# SYNTHETIC")
    d2 = _json(
        capsys,
        [
            "synth-logs",
            "--out",
            str(tmp_path),
            "--noise-free",
            "--straight-as-inf",
            "--format",
            "parquet",
            "--json",
        ],
    )
    fit = _json(capsys, ["fit", "--summary", d2["files"]["summary"], "--json"])
    assert fit["validation_error_pct"]["power"]["total"] < 1e-6


def test_power_plots_write_png_and_csv(capsys, tmp_path):
    truth = shipped_logs()["truth"]  # synthetic truth: has a torque model
    assert (
        main(
            [
                "power",
                "--model",
                str(truth),
                "--speed-mps",
                "0.1",
                "--turn-radius-m",
                "3",
                "--plots",
                str(tmp_path),
            ]
        )
        == 0
    )
    names = {p.name for p in tmp_path.iterdir()}
    for stem in (
        "power_surface",
        "power_vs_speed",
        "energy_per_metre",
        "kinematics",
        "torque_vs_radius",
        "buehler_clock",
    ):
        assert {f"{stem}.png", f"{stem}.csv"} <= names
    assert "SYNTHETIC" in capsys.readouterr().out
