"""Serial, process-pool, thread-pool and Dask sweeps give identical rows."""

from __future__ import annotations

import concurrent.futures as cf
import math

import pandas as pd
import pytest
import studies_toy as toy

from locopower.errors import ConfigError
from locopower.studies import (
    ParameterGrid,
    RunSettings,
    SerialExecutor,
    open_executor,
    run_sweep,
)
from locopower.studies.executors import dask_executor

GRID = ParameterGrid(
    {"d0_m": (0.03, 0.05, 0.08), "theta0_rad": (0.1, 0.2, 0.45), "omega_radps": (math.pi, 5.0)}
)  # 18 points, 6 of them failing (theta0 = 0.45 is out of range)


def _table(res):
    df = res.to_dataframe().drop(columns=["wall_time_s"])
    return df.sort_values("point_id").reset_index(drop=True)


@pytest.fixture(scope="module")
def serial_table():
    res = run_sweep(GRID, toy.toy_point, RunSettings(workers=1, seed=3))
    assert res.n_failed == 6
    return _table(res)


def test_process_pool_matches_serial(serial_table, tmp_path):
    out = tmp_path / "r.csv"
    res = run_sweep(GRID, toy.toy_point, RunSettings(out_path=out, workers=2, seed=3))
    pd.testing.assert_frame_equal(_table(res), serial_table)
    # the file's rows arrive in completion order but hold the same values
    back = pd.read_csv(out).sort_values("point_id").reset_index(drop=True)
    assert list(back["point_id"]) == list(serial_table["point_id"])


def test_any_executor_object_matches_serial(serial_table):
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        res = run_sweep(GRID, toy.toy_point, RunSettings(executor=pool, seed=3))
    pd.testing.assert_frame_equal(_table(res), serial_table)


def test_dask_cluster_matches_serial(serial_table, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster:
        out = tmp_path / "r.csv"
        res = run_sweep(
            GRID,
            toy.toy_point,
            RunSettings(out_path=out, scheduler=cluster.scheduler_address, seed=3),
        )
        pd.testing.assert_frame_equal(_table(res), serial_table)
        # resuming through Dask runs nothing
        again = run_sweep(
            GRID,
            toy.toy_point,
            RunSettings(out_path=out, scheduler=cluster.scheduler_address, seed=3),
        )
        assert again.n_run == 0


def test_unreachable_scheduler_is_a_clear_error():
    with (
        pytest.raises(ConfigError, match="cannot reach a Dask scheduler"),
        dask_executor("tcp://127.0.0.1:9", timeout_s=0.5),
    ):
        pass


def test_executor_option_conflicts():
    with (
        pytest.raises(ConfigError, match="exclude each other"),
        open_executor(workers=2, scheduler="tcp://x:1"),
    ):
        pass
    with (
        pytest.raises(ConfigError, match="not both"),
        open_executor(executor=SerialExecutor(), workers=2),
    ):
        pass
    with pytest.raises(ConfigError, match="submit"), open_executor(executor=object()):
        pass


def test_serial_executor_stores_exceptions():
    ex = SerialExecutor()
    fut = ex.submit(math.sqrt, -1.0)
    assert fut.done() and isinstance(fut.exception(), ValueError)
    assert ex.submit(math.sqrt, 4.0).result() == 2.0
    ex.shutdown()
    with pytest.raises(RuntimeError):
        ex.submit(math.sqrt, 4.0)


def test_crashed_worker_marks_points_lost_and_they_rerun(tmp_path):
    out = tmp_path / "r.csv"
    pts = [{"d0_m": 0.05, "theta0_rad": t} for t in (0.1, 0.2, 0.45, 0.3)]
    res = run_sweep(pts, toy.crash_point, RunSettings(out_path=out, workers=2))
    status = [r["status"] for r in res.rows]
    assert status[2] == "lost" and "BrokenProcessPool" in res.rows[2]["error"]
    assert set(status) <= {"ok", "lost"}
    n_lost = status.count("lost")
    again = run_sweep(pts, toy.crash_point, RunSettings(out_path=out, workers=2))
    assert again.n_run == n_lost  # lost points are re-run, finished ones are not
