"""`locopower sweep` and `locopower optimize` with the real simulation at very short durations."""

from __future__ import annotations

import json
import math

import pytest

from locopower.cli.main import main
from locopower.sim.api import METRIC_KEYS, run_skating_point

PARAMS = ("d0_m", "theta0_rad", "omega_radps", "phi_rad")


def _json(capsys):
    out = capsys.readouterr().out
    return json.loads(out)


def test_sweep_json_rows_resume_and_figures(tmp_path, capsys):
    args = ["sweep", "--d0-m", "0.04,0.06", "--theta0-rad", "0.15", "--duration-s", "3.4"]
    args += ["--workers", "1", "--out", str(tmp_path), "--json"]
    assert main(args) == 0
    rows = _json(capsys)
    assert isinstance(rows, list) and len(rows) == 2
    for r in rows:
        assert set(PARAMS) <= set(r) and set(METRIC_KEYS) <= set(r)
        assert r["status"] == "ok" and r["seed"] == 0 and r["duration_s"] == 3.4
        assert r["omega_radps"] == math.pi and r["phi_rad"] == math.pi / 2  # simulate defaults
    assert [r["d0_m"] for r in rows] == [0.04, 0.06]
    # the rows are the simulation's own results (deterministic)
    direct = run_skating_point(
        {"d0_m": 0.06, "theta0_rad": 0.15, "omega_radps": math.pi, "phi_rad": math.pi / 2},
        duration_s=3.4,
    )
    assert rows[1]["power_e_w"] == direct["power_e_w"]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["n_run"] == 2 and summary["n_reused"] == 0
    assert (tmp_path / "sweep_lines.png").exists() and (tmp_path / "sweep_lines.csv").exists()
    # re-running skips the finished points; adding one runs only that one
    assert main([*args[:2], "0.04,0.05,0.06", *args[3:]]) == 0
    rows2 = _json(capsys)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert len(rows2) == 3 and summary["n_run"] == 1 and summary["n_reused"] == 2
    assert rows2[2]["power_e_w"] == rows[1]["power_e_w"]


def test_sweep_human_output_and_presets(tmp_path, capsys):
    args = ["sweep", "--study", "d0", "--d0-m", "0.05", "--theta0-rad", "0.1,0.2"]
    args += ["--duration-s", "3.4", "--workers", "1", "--out", str(tmp_path), "--no-plots"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "2 points: 2 run now" in out and "optimum eps_e" in out
    summary = json.loads((tmp_path / "summary.json").read_text())
    # the d0 preset fixes omega = 3.14 rad/s (spec study 4); explicit options override it
    assert summary["grid"]["omega_radps"] == [3.14]
    assert summary["grid"]["theta0_rad"] == [0.1, 0.2] and summary["grid"]["d0_m"] == [0.05]
    assert summary["figures"] == []


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--d0-m", "0.03:0.08"], "--d0-m"),
        (["--theta0-rad", "0.5"], "outside the simulation's range"),
        (["--gait", "skating", "--speed-mps", "0.1"], "does not apply"),
        (["--study", "map", "--gait", "crawl"], "skating study"),
        (["--workers", "0"], "--workers"),
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:9"], "exclude each other"),
    ],
)
def test_sweep_user_errors_exit_2(tmp_path, capsys, args, needle):
    assert main(["sweep", *args, "--out", str(tmp_path), "--duration-s", "4"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("Error:") and needle in err and "Traceback" not in err


def test_sweep_crawl_json(tmp_path, capsys):
    from locopower.sim import api

    if not hasattr(api, "run_crawl_point"):
        code = main(["sweep", "--study", "crawl", "--out", str(tmp_path), "--duration-s", "1"])
        assert code == 2 and "no crawl gait" in capsys.readouterr().err
        return
    args = ["sweep", "--gait", "crawl", "--speed-mps", "0.1,0.12", "--duration-s", "4"]
    assert main([*args, "--workers", "1", "--out", str(tmp_path), "--json"]) == 0
    rows = _json(capsys)
    assert [r["speed_mps"] for r in rows] == [0.1, 0.12]  # the commanded speed is the parameter
    direct = api.run_crawl_point({"speed_mps": 0.12}, duration_s=4.0)
    for k in METRIC_KEYS:  # measured speed kept apart from the commanded one
        col = "measured_speed_mps" if k == "speed_mps" else k
        assert k == "steady_state" or rows[1][col] == direct[k] or math.isnan(direct[k])
    assert "d0_m" not in rows[0]
    assert main([*args, "--d0-m", "0.05", "--out", str(tmp_path)]) == 2
    assert "does not apply to the crawl gait" in capsys.readouterr().err


def test_optimize_json(tmp_path, capsys):
    args = ["optimize", "--metric", "eps_e", "--d0-m", "0.04:0.06", "--theta0-rad", "0.15"]
    args += ["--duration-s", "4", "--allow-unsteady", "--grid-points", "3", "--max-evals", "5"]
    args += ["--workers", "1", "--out", str(tmp_path), "--json"]
    assert main(args) == 0
    doc = _json(capsys)
    assert doc["metric"] == "eps_e" and doc["method"] == "grid"
    assert doc["bounds"] == {"d0_m": [0.04, 0.06]}
    assert doc["fixed"]["theta0_rad"] == 0.15 and doc["fixed"]["omega_radps"] == math.pi
    assert 3 <= doc["n_evals"] <= 5
    best = doc["best_point"]
    assert 0.04 <= best["d0_m"] <= 0.06
    # the reported optimum is the simulation's value at that point, and the best of the history
    direct = run_skating_point(best, duration_s=4.0)
    assert doc["best_value"] == direct["eps_e"] == doc["best_metrics"]["eps_e"]
    hist = (tmp_path / "history.csv").read_text().splitlines()
    assert len(hist) == doc["n_evals"] + 1
    for name in ("evaluations.csv", "optimum.json", "history.png"):
        assert (tmp_path / name).exists()


def test_optimize_user_errors(capsys):
    assert main(["optimize", "--d0-m", "0.08:0.03"]) == 2
    assert "low < high" in capsys.readouterr().err
    assert main(["optimize", "--d0-m", "0.0:0.2"]) == 2
    assert "within the simulation's range" in capsys.readouterr().err
    assert main(["optimize", "--theta0-rad", "0.1,0.2"]) == 2
    assert "not a list" in capsys.readouterr().err


def test_sweep_on_a_dask_scheduler_matches_local(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    args = ["sweep", "--d0-m", "0.05", "--theta0-rad", "0.1,0.2", "--duration-s", "3.4", "--json"]
    assert main([*args, "--workers", "1", "--out", str(tmp_path / "local")]) == 0
    local = _json(capsys)
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0"
    ) as cluster:
        addr = cluster.scheduler_address
        assert main([*args, "--scheduler", addr, "--out", str(tmp_path / "dask")]) == 0
    remote = _json(capsys)
    drop = {"wall_time_s", "real_time_factor"}
    assert [{k: v for k, v in r.items() if k not in drop} for r in remote] == [
        {k: v for k, v in r.items() if k not in drop} for r in local
    ]
