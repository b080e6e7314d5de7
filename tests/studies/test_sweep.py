"""run_sweep: tidy rows, failures recorded, resumable output, optimum (serial executor)."""

from __future__ import annotations

import math

import pandas as pd
import pytest
import studies_toy as toy

from locopower import __version__
from locopower.errors import ConfigError, LocopowerError
from locopower.studies import ParameterGrid, ResultStore, RunSettings, SweepResult, run_sweep
from locopower.studies.sweep import settings_hash

GRID = ParameterGrid(
    {"d0_m": (0.03, 0.05, 0.07), "theta0_rad": (0.1, 0.2, 0.3, 0.39), "omega_radps": (math.pi,)}
)


def _calls():
    return toy.CALLS["n"]


def test_rows_are_tidy_and_follow_point_order():
    res = run_sweep(GRID, toy.toy_point, RunSettings(workers=1, duration_s=2.5, seed=7))
    df = res.to_dataframe()
    assert len(df) == 12 and res.n_run == 12 and res.n_reused == 0
    assert list(df.columns[:3]) == ["point_id", "settings_hash", "status"]
    assert list(df.columns[3:6]) == ["d0_m", "theta0_rad", "omega_radps"]
    for col in ("speed_mps", "eps_wh", "eps_j", "eps_e", "power_e_w", "steady_state"):
        assert col in df.columns
    assert list(df.columns[-6:]) == [
        "seed",
        "duration_s",
        "wall_time_s",
        "locopower_version",
        "function",
        "error",
    ]
    pts = pd.DataFrame(GRID.points())
    pd.testing.assert_frame_equal(df[list(pts.columns)], pts)
    assert (df["status"] == "ok").all()
    assert (df["seed"] == 7).all() and (df["seed_echo"] == 7.0).all()  # seed reached fn
    assert (df["duration_echo_s"] == 2.5).all() and (df["duration_s"] == 2.5).all()
    assert (df["locopower_version"] == __version__).all()
    assert df["function"].iloc[0] == "studies_toy.toy_point"
    assert df["steady_state"].dtype == "boolean"
    # metrics equal the closed form
    for r in res.rows:
        assert r["eps_e"] == toy.eps("eps_e", r["d0_m"], r["theta0_rad"], r["omega_radps"])


def test_failing_points_are_recorded_not_fatal(tmp_path):
    pts = [{"d0_m": 0.05, "theta0_rad": t} for t in (0.1, 0.45, 0.2)]
    out = tmp_path / "r.csv"
    res = run_sweep(pts, toy.toy_point, RunSettings(out_path=out, workers=1))
    assert [r["status"] for r in res.rows] == ["ok", "failed", "ok"]
    bad = res.rows[1]
    assert bad["error"].startswith("ConfigError: theta0_rad=0.45")
    assert "eps_e" not in bad or bad["eps_e"] is None
    assert res.n_failed == 1
    recs = res.records()  # failed rows have every column, metrics None
    assert recs[1]["eps_e"] is None and recs[1]["status"] == "failed" and recs[0]["eps_e"] > 0
    # failed rows are kept on re-run unless asked to retry
    n = _calls()
    assert run_sweep(pts, toy.toy_point, RunSettings(out_path=out, workers=1)).n_run == 0
    assert _calls() == n
    again = run_sweep(pts, toy.toy_point, RunSettings(out_path=out, workers=1), retry_failed=True)
    assert again.n_run == 1 and _calls() == n + 1
    assert len(ResultStore(out)) == 3  # the retried row replaced the old one


def test_interrupted_sweep_resumes_with_only_missing_points(tmp_path):
    out = tmp_path / "sweep" / "results.csv"
    stopper = toy.Interrupt(at=6)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(GRID, stopper, RunSettings(out_path=out, workers=1, settings={"gait": "skating"}))
    # 5 rows finished before the interrupt and are on disk
    assert len(ResultStore(out)) == 5
    resumed = toy.Interrupt(at=10**9)
    res = run_sweep(
        GRID, resumed, RunSettings(out_path=out, workers=1, settings={"gait": "skating"})
    )
    assert resumed.calls == 7  # only the 12 - 5 missing points ran
    assert res.n_run == 7 and res.n_reused == 5
    assert len(res.rows) == 12 and res.n_failed == 0
    # a third run executes nothing, and reloaded rows equal freshly computed ones exactly
    third = toy.Interrupt(at=10**9)
    res3 = run_sweep(
        GRID, third, RunSettings(out_path=out, workers=1, settings={"gait": "skating"})
    )
    assert third.calls == 0
    fresh = run_sweep(GRID, toy.toy_point, RunSettings(workers=1))
    for a, b in zip(res3.rows, fresh.rows, strict=True):
        for k in ("d0_m", "theta0_rad", "eps_wh", "eps_j", "eps_e", "speed_mps", "steady_state"):
            assert a[k] == b[k], k


def test_partial_last_line_is_dropped_and_rerun(tmp_path):
    out = tmp_path / "r.csv"
    run_sweep(GRID, toy.toy_point, RunSettings(out_path=out, workers=1))
    lines = out.read_text().splitlines(keepends=True)
    # simulate a kill in the middle of writing the last row
    out.write_text("".join(lines[:-1]) + lines[-1][: len(lines[-1]) // 2])
    n = _calls()
    res = run_sweep(GRID, toy.toy_point, RunSettings(out_path=out, workers=1))
    assert res.n_run == 1 and _calls() == n + 1 and len(res.rows) == 12
    assert out.read_text().endswith("\n")
    assert len(out.read_text().splitlines()) == 13


def test_lost_rows_always_rerun_and_changed_settings_rerun(tmp_path):
    out = tmp_path / "r.csv"
    res = run_sweep(GRID, toy.toy_point, RunSettings(out_path=out, workers=1))
    store = ResultStore(out)
    row = dict(res.rows[0], status="lost", error="BrokenProcessPool: worker died")
    store.append(row)
    store.close()
    assert run_sweep(GRID, toy.toy_point, RunSettings(out_path=out, workers=1)).n_run == 1
    # another seed or duration is another run of every point; the file keeps both only when
    # asked (mixed_settings), otherwise it is refused (tests/studies/test_sweep_kill.py)
    res2 = run_sweep(
        GRID, toy.toy_point, RunSettings(out_path=out, workers=1, seed=1, mixed_settings=True)
    )
    assert res2.n_run == 12 and len(ResultStore(out)) == 24
    assert res2.settings_hash != res.settings_hash
    assert settings_hash(toy.toy_point, duration_s=None, seed=0) == res.settings_hash
    assert settings_hash(toy.toy_point, duration_s=1.0, seed=0) != res.settings_hash


def test_duplicate_points_run_once_and_validation():
    pts = [{"d0_m": 0.05, "theta0_rad": 0.2}, {"theta0_rad": 0.2, "d0_m": 0.05}]
    res = run_sweep(pts, toy.toy_point, RunSettings(workers=1))
    assert res.n_run == 1 and len(res.rows) == 1
    with pytest.raises(ConfigError, match="same parameters"):
        run_sweep([{"d0_m": 0.05}, {"theta0_rad": 0.2}], toy.toy_point, RunSettings(workers=1))
    with pytest.raises(ConfigError, match="no points"):
        run_sweep([], toy.toy_point, RunSettings(workers=1))
    with pytest.raises(ConfigError, match="duration_s"):
        run_sweep(pts, toy.toy_point, RunSettings(workers=1, duration_s=-1.0))
    with pytest.raises(ConfigError, match="--workers"):
        run_sweep(pts, toy.toy_point, RunSettings(workers=0))


def test_optimum_matches_brute_force_and_respects_steady_state():
    grid = ParameterGrid({"d0_m": (0.03, 0.05, 0.065, 0.08), "theta0_rad": (0.15, 0.2, 0.39)})
    res = run_sweep(grid, toy.toy_point, RunSettings(workers=1))
    for metric in toy.MINIMA:
        best = res.optimum(metric)
        brute = min(
            (p for p in grid.points() if p["theta0_rad"] < 0.38),
            key=lambda p: toy.eps(metric, p["d0_m"], p["theta0_rad"]),
        )
        assert (best["d0_m"], best["theta0_rad"]) == (brute["d0_m"], brute["theta0_rad"])
    # eps_j's bowl is centred at theta0 = 0.3: the unsteady 0.39 row wins only if allowed
    assert res.optimum("eps_j")["theta0_rad"] == 0.2
    assert res.optimum("eps_j", require_steady=False)["theta0_rad"] == 0.39
    with pytest.raises(ConfigError, match="not in this sweep"):
        res.optimum("eps_x")


def test_optimum_error_when_nothing_qualifies():
    res = run_sweep([{"d0_m": 0.05, "theta0_rad": 0.5}], toy.toy_point, RunSettings(workers=1))
    with pytest.raises(LocopowerError, match="no row"):
        res.optimum("eps_e")


def test_result_files_roundtrip(tmp_path):
    out = tmp_path / "r.csv"
    res = run_sweep(GRID, toy.toy_point, RunSettings(out_path=out, workers=1))
    back = SweepResult.from_csv(out, param_names=res.param_names, settings_hash=res.settings_hash)
    pd.testing.assert_frame_equal(back.to_dataframe(), res.to_dataframe())
    assert back.varying == ("d0_m", "theta0_rad")
    pq = res.to_parquet(tmp_path / "r.parquet")
    pd.testing.assert_frame_equal(pd.read_parquet(pq), res.to_dataframe(), check_dtype=False)
    recs = res.records()
    assert recs[0]["d0_m"] == 0.03 and "eps_e" in recs[0]


def test_metric_named_like_a_parameter_is_prefixed():
    def crawl_like(point, *, duration_s=None, seed=0):
        return {"speed_mps": 0.9 * point["speed_mps"], "eps_e": 1.0}

    res = run_sweep([{"speed_mps": 0.1}], crawl_like, RunSettings(workers=1))
    row = res.rows[0]
    assert row["speed_mps"] == 0.1 and row["measured_speed_mps"] == pytest.approx(0.09)
    assert "measured_speed_mps" in res.metrics


def test_echoes_of_parameters_and_bookkeeping_are_merged():
    def echoing(point, *, duration_s=None, seed=0):
        return {
            **point,  # echo of the parameters: dropped
            "seed": seed,  # echo: dropped
            "duration_s": 20.0,  # the function's own default duration: fills the row
            "wall_time_s": 123.0,  # the sweep measures its own
            "status": "weird",  # bookkeeping name: kept aside
            "eps_e": 0.5,
        }

    res = run_sweep([{"d0_m": 0.05}], echoing, RunSettings(workers=1, seed=4))
    row = res.rows[0]
    assert row["d0_m"] == 0.05 and "measured_d0_m" not in row
    assert row["seed"] == 4 and "measured_seed" not in row
    assert row["duration_s"] == 20.0 and row["wall_time_s"] < 123.0
    assert row["status"] == "ok" and row["measured_status"] == "weird"
    assert list(row)[-6:] == list(res.to_dataframe().columns[-6:])
    assert res.metrics == ("measured_status", "eps_e")


def test_second_writer_on_the_same_file_is_refused(tmp_path):
    out = tmp_path / "r.csv"
    holder = ResultStore(out, exclusive=True)
    with pytest.raises(ConfigError, match="being written by another sweep"):
        run_sweep(GRID, toy.toy_point, RunSettings(out_path=out, workers=1))
    holder.close()
    assert run_sweep(GRID, toy.toy_point, RunSettings(out_path=out, workers=1)).n_run == 12
    ResultStore(out, exclusive=True).close()  # released after the sweep


def test_a_refused_results_file_releases_its_lock(tmp_path):
    # A results file that is not a sweep's is refused; the lock taken before reading it must
    # be released with it (it was left held, its file open, until the process ended).
    out = tmp_path / "r.csv"
    out.write_text("a,b\n1,2\n", encoding="utf-8")
    with pytest.raises(LocopowerError, match="not a locopower sweep file") as refused:
        ResultStore(out, exclusive=True)
    out.unlink()
    # `refused` keeps the failed store alive (its traceback), as a caller's handler would
    ResultStore(out, exclusive=True).close()  # would say "being written by another sweep"
    assert refused.value is not None


def test_run_settings_are_checked_when_made_and_shared_by_sweep_and_optimize():
    import dataclasses
    import inspect

    from locopower.studies import optimize

    for bad, needle in (
        ({"duration_s": 0.0}, "duration_s=0.0"),
        ({"duration_s": float("nan")}, "duration_s=nan"),
        ({"duration_s": "5"}, "duration_s='5'"),
        ({"seed": True}, "seed=True"),
        ({"seed": 1.5}, "seed=1.5"),
        ({"workers": 0}, "0"),
    ):
        with pytest.raises(ConfigError, match=needle):
            RunSettings(**bad)
    run = RunSettings(workers=1, seed=2)
    with pytest.raises(dataclasses.FrozenInstanceError):
        run.seed = 3  # type: ignore[misc]
    # one record, not nine keywords, in both signatures
    for fn in (run_sweep, optimize):
        params = inspect.signature(fn).parameters
        assert "run" in params and not {"workers", "seed", "out_path"} & set(params)
