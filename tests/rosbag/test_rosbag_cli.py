"""CLI: synth-logs --format rosbag2 -> fit --bag equals the CSV route; --list-topics; lazy
import of rosbags."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from locopower.cli.main import main


def _json(capsys, argv):
    assert main([*argv, "--json"]) == 0, capsys.readouterr().err
    return json.loads(capsys.readouterr().out)


def test_synth_bag_fits_like_synth_csv(tmp_path, capsys):
    small = ["--sample-rate-hz", "20", "--cycles", "2", "--seed", "5"]
    bag = _json(
        capsys,
        ["synth-logs", "--kind", "raw", "--format", "rosbag2", "--out", str(tmp_path), *small],
    )
    csv = _json(capsys, ["synth-logs", "--kind", "raw", "--out", str(tmp_path / "c"), *small])
    assert bag["synthetic"] and bag["resistance_ohm"] == csv["resistance_ohm"] == 0.3
    f = bag["files"]
    a = _json(
        capsys,
        ["fit", "--bag", f["bag"], "--topics", f["topics"], "--resistance-ohm", "0.3"],
    )
    b = _json(
        capsys,
        ["fit", "--trials", csv["files"]["trials"], "--samples", csv["files"]["samples"],
         "--resistance-ohm", "0.3"],
    )  # fmt: skip
    assert a["synthetic"] is True
    assert [str(t) for t in b["split"]["test_trials"]] == a["split"]["test_trials"]
    # the CSV tables hold 10 significant digits (write_table), the bag full float64
    for key in ("coefficients", "validation_error_pct"):
        _close_rel(a[key], b[key], 1e-6)


def _close_rel(a, b, rel):
    if isinstance(a, dict):
        assert set(a) == set(b)
        for k in a:
            _close_rel(a[k], b[k], rel)
    elif isinstance(a, list):
        for x, y in zip(a, b, strict=True):
            _close_rel(x, y, rel)
    elif isinstance(a, float):
        assert b == pytest.approx(a, rel=rel, abs=1e-9)
    else:
        assert a == b


def test_list_topics_json_and_text(tmp_path, capsys):
    out = _json(capsys, ["synth-logs", "--kind", "measurement", "--format", "rosbag1",
                         "--out", str(tmp_path)])  # fmt: skip
    bag = out["files"]["bag"]
    tables = _json(capsys, ["measure", "--bag", bag, "--list-topics"])
    rows = {r["topic"]: r for r in tables[bag]}
    assert rows["/battery"]["type"] == "sensor_msgs/msg/BatteryState"
    assert rows["/battery"]["count"] == 2401
    assert rows["/odom"]["duration_s"] == pytest.approx(240.0, abs=1e-9)
    assert main(["measure", "--bag", bag, "--list-topics"]) == 0
    text = capsys.readouterr().out
    assert "/battery  sensor_msgs/msg/BatteryState   2401" in text
    res = _json(capsys, ["measure", "--bag", bag, "--mass-kg", "37.6"])
    # the synthetic run's true net specific resistance is 0.5 (SyntheticLogConfig default)
    assert res["net_specific_resistance"] == pytest.approx(0.5, abs=4 * res["net_std"])


def test_summary_bag_refused(tmp_path):
    assert main(["synth-logs", "--format", "rosbag2", "--out", str(tmp_path)]) == 2


def test_rosbags_is_imported_only_for_bags():
    code = (
        "import sys\n"
        "import locopower, locopower.cli.main, locopower.cli.fit, locopower.cli.measure\n"
        "import locopower.cli.synth_logs, locopower.xrl.fitting, locopower.measurement\n"
        "print('rosbags' in sys.modules, 'locopower.rosbag' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]
