"""Run a parameter sweep: one row per point, resumable, on any executor.

A *point function* is any picklable top-level callable
``fn(point: dict[str, float], *, duration_s: float | None, seed: int) -> dict[str, float | bool]``
(for the Roller-Walker, :func:`locopower.sim.api.run_skating_point`). :func:`run_sweep` runs it at
every point not already in the results file, appends each row as it finishes, records a point
that raises as ``status="failed"`` (with the error) instead of stopping, and returns a
:class:`SweepResult` whose rows follow the order of the points.

Row columns: ``point_id, settings_hash, status``, the parameters, the metrics, then ``seed,
duration_s, wall_time_s, locopower_version, function, error``. Statuses: ``ok``; ``failed`` (the
point function raised; re-run with ``retry_failed=True``); ``lost`` (the executor lost the task,
e.g. a worker process crashed; always re-run next time).

Every point runs with the same ``seed`` (common random numbers), so a row does not depend on
which worker ran it or in what order: serial, process-pool and Dask sweeps give identical rows
(wall times aside).
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from locopower import __version__
from locopower.errors import ConfigError, LocopowerError
from locopower.studies.executors import SubmitExecutor, open_executor
from locopower.studies.grid import ParameterGrid, canonical_value, point_id, stable_hash
from locopower.studies.store import ResultStore, is_finite_number

PointFunction = Callable[..., Mapping[str, Any]]

#: Columns before the parameters and after the metrics.
HEAD_COLUMNS = ("point_id", "settings_hash", "status")
TAIL_COLUMNS = ("seed", "duration_s", "wall_time_s", "locopower_version", "function", "error")
RESERVED = frozenset(HEAD_COLUMNS + TAIL_COLUMNS)
#: The three specific resistances of the Roller-Walker (dimensionless).
EPS_METRICS = ("eps_wh", "eps_j", "eps_e")


def function_name(fn: Callable[..., Any]) -> str:
    """``module.qualname`` of a point function (recorded in rows and in the settings hash).

    For a callable object it is its class's name; for a :func:`functools.partial`, the wrapped
    function's name with the bound arguments.
    """
    inner = getattr(fn, "func", fn)  # functools.partial
    named = inner if hasattr(inner, "__qualname__") else type(inner)
    name = f"{named.__module__}.{named.__qualname__}"
    if inner is not fn:
        name += f"(*{getattr(fn, 'args', ())!r}, **{getattr(fn, 'keywords', {})!r})"
    return name


def settings_hash(
    fn: Callable[..., Any],
    *,
    duration_s: float | None,
    seed: int,
    settings: Mapping[str, Any] | None = None,
) -> str:
    """Hash of everything besides the point that determines a row: function, duration, seed,
    extra ``settings`` and the locopower version (a new version re-runs every point)."""
    return stable_hash(
        {
            "function": function_name(fn),
            "duration_s": None if duration_s is None else canonical_value(duration_s),
            "seed": int(seed),
            "settings": dict(settings or {}),
            "version": __version__,
        }
    )


def _run_point(
    fn: PointFunction, point: dict[str, float], duration_s: float | None, seed: int
) -> dict[str, Any]:
    """Worker side: run one point, never raise (errors come back as data)."""
    t0 = time.perf_counter()
    try:
        metrics = fn(dict(point), duration_s=duration_s, seed=seed)
        if not isinstance(metrics, Mapping):
            raise TypeError(f"the point function returned {type(metrics).__name__}, not a dict")
        out: dict[str, Any] = {"status": "ok", "metrics": dict(metrics), "error": None}
    except Exception as exc:
        out = {"status": "failed", "metrics": {}, "error": f"{type(exc).__name__}: {exc}"}
    out["wall_time_s"] = time.perf_counter() - t0
    return out


def _merge_metrics(
    row: dict[str, Any], metrics: Mapping[str, Any], param_names: Sequence[str]
) -> None:
    """Add the point function's outputs to ``row`` without overwriting what the sweep knows.

    - an echo of a parameter or of the seed (same value) is dropped; a different value is kept
      as ``measured_<key>`` (crawl: commanded ``speed_mps`` versus the measured one);
    - ``duration_s`` fills the row's duration when the sweep left it to the function;
    - ``wall_time_s`` is dropped: the sweep measures its own (model building included);
    - other bookkeeping names are kept as ``measured_<key>``.
    """
    for key, value in metrics.items():
        k = str(key)
        v = value.item() if isinstance(value, np.generic) else value
        if k in param_names or k == "seed":
            same = is_finite_number(v) and canonical_value(v) == canonical_value(row[k])
            if not same:
                row[f"measured_{k}"] = v
        elif k == "duration_s":
            if row["duration_s"] is None:
                row["duration_s"] = v
            elif not (is_finite_number(v) and math.isclose(v, row["duration_s"], rel_tol=1e-9)):
                row["measured_duration_s"] = v
        elif k == "wall_time_s":
            continue
        elif k in RESERVED:
            row[f"measured_{k}"] = v
        else:
            row[k] = v


@dataclass(frozen=True)
class _Plan:
    points: tuple[dict[str, float], ...]
    ids: tuple[str, ...]
    names: tuple[str, ...]
    axes: Mapping[str, tuple[float, ...]] | None


def _plan(points: ParameterGrid | Sequence[Mapping[str, float]]) -> _Plan:
    if isinstance(points, ParameterGrid):
        return _Plan(tuple(points.points()), points.point_ids(), points.names, points.axes)
    pts = tuple({str(k): float(v) for k, v in p.items()} for p in points)
    if not pts:
        raise ConfigError("the sweep has no points; give at least one parameter point.")
    names: list[str] = []
    for p in pts:
        names += [k for k in p if k not in names]
    for i, p in enumerate(pts):
        if set(p) != set(names):
            raise ConfigError(
                f"point {i} has parameters {sorted(p)} but others have {sorted(names)}; every "
                "point of a sweep must set the same parameters."
            )
    return _Plan(pts, tuple(point_id(p) for p in pts), tuple(names), None)


class PointRunner:
    """Runs points of one sweep configuration on an executor and stores their rows.

    Shared by :func:`run_sweep` and :func:`locopower.studies.optimize.optimize`.

    Parameters
    ----------
    fn, duration_s, seed, settings
        As for :func:`run_sweep`.
    store
        Where rows are kept (and read back from).
    param_names
        Parameter columns, in order.
    """

    def __init__(
        self,
        fn: PointFunction,
        *,
        duration_s: float | None,
        seed: int,
        settings: Mapping[str, Any] | None,
        store: ResultStore,
        param_names: Sequence[str],
    ) -> None:
        if duration_s is not None and not (math.isfinite(duration_s) and duration_s > 0):
            raise ConfigError(f"duration_s={duration_s!r} must be a positive number of seconds.")
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
            raise ConfigError(f"seed={seed!r} must be an integer.")
        self.fn = fn
        self.duration_s = None if duration_s is None else float(duration_s)
        self.seed = int(seed)
        self.store = store
        self.param_names = tuple(param_names)
        self.settings_hash = settings_hash(fn, duration_s=duration_s, seed=seed, settings=settings)
        self.function = function_name(fn)

    def stored(self, pid: str) -> dict[str, Any] | None:
        """The row of point ``pid`` under these settings, if already stored."""
        return self.store.get(pid, self.settings_hash)

    def discard_for_rerun(self, *, retry_failed: bool) -> int:
        """Drop stored ``lost`` rows (and ``failed`` ones if asked) so they run again."""

        def rerun(row: Mapping[str, Any]) -> bool:
            return row["settings_hash"] == self.settings_hash and (
                row["status"] == "lost" or (retry_failed and row["status"] == "failed")
            )

        return self.store.discard(rerun)

    def make_row(self, pid: str, p: Mapping[str, float], out: Mapping[str, Any]) -> dict[str, Any]:
        """Assemble the stored row of point ``p`` from the worker's output."""
        row: dict[str, Any] = {
            "point_id": pid,
            "settings_hash": self.settings_hash,
            "status": out["status"],
        }
        row.update(p)
        row.update(
            seed=self.seed,
            duration_s=self.duration_s,
            wall_time_s=out["wall_time_s"],
            locopower_version=__version__,
            function=self.function,
            error=out["error"],
        )
        _merge_metrics(row, out["metrics"], self.param_names)
        tail = {c: row.pop(c) for c in TAIL_COLUMNS}
        row.update(tail)  # metrics before the bookkeeping columns, as in to_dataframe()
        return row

    def run(
        self,
        ex: SubmitExecutor,
        todo: Mapping[str, Mapping[str, float]],
        *,
        progress: bool = False,
        desc: str = "sweep",
    ) -> None:
        """Run the points ``todo`` (point id -> point) on ``ex``, storing rows as they finish.

        On an exception (``KeyboardInterrupt`` included) the pending points are cancelled; rows
        already stored stay stored.
        """
        from tqdm.auto import tqdm

        if not todo:
            return
        bar = tqdm(total=len(todo), desc=desc, unit="pt", file=sys.stderr, disable=not progress)
        futures: dict[cf.Future, str] = {}
        n_bad = 0

        def collect(fut: cf.Future) -> None:
            nonlocal n_bad
            pid = futures[fut]
            try:
                out = fut.result()
            except Exception as exc:  # the executor lost the task (crashed worker, ...)
                out = {
                    "status": "lost",
                    "metrics": {},
                    "error": f"{type(exc).__name__}: {exc}",
                    "wall_time_s": math.nan,
                }
            n_bad += out["status"] != "ok"
            self.store.append(self.make_row(pid, todo[pid], out))
            bar.update(1)
            if n_bad:
                bar.set_postfix(failed=n_bad, refresh=False)

        try:
            pending: set[cf.Future] = set()
            for pid, p in todo.items():
                # Positional arguments only: Dask's executor reads keywords as its own options.
                fut = ex.submit(_run_point, self.fn, dict(p), self.duration_s, self.seed)
                futures[fut] = pid
                if fut.done():  # serial executors: store each row at once, in point order
                    collect(fut)
                else:
                    pending.add(fut)
            for fut in cf.as_completed(pending):
                collect(fut)
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise
        finally:
            bar.close()


def run_sweep(
    points: ParameterGrid | Sequence[Mapping[str, float]],
    fn: PointFunction,
    out_path: str | Path | None = None,
    *,
    executor: SubmitExecutor | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    duration_s: float | None = None,
    seed: int = 0,
    settings: Mapping[str, Any] | None = None,
    retry_failed: bool = False,
    progress: bool = False,
    metric_keys: Sequence[str] | None = None,
) -> SweepResult:
    """Run ``fn`` at every point not yet in ``out_path``; return all rows of this sweep.

    Parameters
    ----------
    points
        A :class:`ParameterGrid` (keeps the map's axes for heat maps) or a sequence of points
        (dicts name -> value, all with the same names). Repeated points run once.
    fn
        Picklable point function ``fn(point, *, duration_s, seed) -> dict`` of metrics.
    out_path
        Results CSV, appended to as rows finish and read on the next call to skip the points
        already run with the same settings (``None``: keep rows in memory only).
    executor, workers, scheduler
        Where points run (see :func:`locopower.studies.executors.open_executor`): an executor
        object, a local process count (default ``os.cpu_count()``, ``1`` = serial in this
        process) or a Dask scheduler address. No executor is started if nothing is left to run.
    duration_s
        Simulated duration passed to ``fn`` [s]; ``None`` lets ``fn`` choose.
    seed
        Seed passed to ``fn`` for every point.
    settings
        Extra JSON-able settings that, like ``duration_s`` and ``seed``, distinguish runs in the
        results file (e.g. the gait name).
    retry_failed
        Also re-run points stored as ``failed`` (``lost`` ones are always re-run).
    progress
        Show a tqdm progress bar on stderr.
    metric_keys
        Metric columns, in order (default: the keys the function returns, first seen first).

    Returns
    -------
    SweepResult
        One row per distinct point, in the order of ``points``.

    Raises
    ------
    ConfigError
        For an empty or inconsistent point list, a bad duration or seed, or bad executor options.
    """
    plan = _plan(points)
    store = ResultStore(out_path)
    runner = PointRunner(
        fn,
        duration_s=duration_s,
        seed=seed,
        settings=settings,
        store=store,
        param_names=plan.names,
    )
    runner.discard_for_rerun(retry_failed=retry_failed)
    todo: dict[str, dict[str, float]] = {}
    for pid, p in zip(plan.ids, plan.points, strict=True):
        if runner.stored(pid) is None and pid not in todo:
            todo[pid] = p
    distinct = list(dict.fromkeys(plan.ids))
    try:
        if todo:
            with open_executor(executor=executor, workers=workers, scheduler=scheduler) as ex:
                runner.run(ex, todo, progress=progress)
    finally:
        store.close()
    rows = [runner.stored(pid) for pid in distinct]
    return SweepResult(
        rows=tuple(r for r in rows if r is not None),
        param_names=plan.names,
        axes=plan.axes,
        metric_keys=None if metric_keys is None else tuple(metric_keys),
        path=None if out_path is None else Path(out_path),
        n_run=len(todo),
        n_reused=len(distinct) - len(todo),
        settings_hash=runner.settings_hash,
    )


@dataclass(frozen=True)
class SweepResult:
    """Rows of one sweep (one per distinct point, in point order) and how they were obtained.

    Attributes
    ----------
    rows
        Row dicts (see the module docstring for the columns).
    param_names
        Parameter columns, in axis order.
    axes
        The grid's axes when the sweep ran over a :class:`ParameterGrid`, else ``None``.
    metric_keys
        Metric columns (default: every non-bookkeeping column, first seen first).
    path
        The results file, if any.
    n_run, n_reused
        Points run by this call, and points found already finished in the file.
    settings_hash
        The settings hash shared by the rows.
    """

    rows: tuple[dict[str, Any], ...]
    param_names: tuple[str, ...]
    axes: Mapping[str, tuple[float, ...]] | None = None
    metric_keys: tuple[str, ...] | None = None
    path: Path | None = None
    n_run: int = 0
    n_reused: int = 0
    settings_hash: str = ""
    _metrics: tuple[str, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        keys = self.metric_keys
        if keys is None:
            seen: dict[str, None] = {}
            for r in self.rows:
                seen.update((k, None) for k in r if k not in RESERVED and k not in self.param_names)
            keys = tuple(seen)
        object.__setattr__(self, "_metrics", tuple(keys))

    # -- tables ------------------------------------------------------------------------------
    @property
    def metrics(self) -> tuple[str, ...]:
        """Metric column names."""
        return self._metrics

    @property
    def varying(self) -> tuple[str, ...]:
        """Parameters that take more than one value in this sweep (the map's dimensions)."""
        if self.axes is not None:
            return tuple(n for n, v in self.axes.items() if len(v) > 1)
        return tuple(
            n for n in self.param_names if len({canonical_value(r[n]) for r in self.rows}) > 1
        )

    def to_dataframe(self):
        """The tidy table (pandas ``DataFrame``), one row per point, columns in standard order."""
        import pandas as pd

        cols = [*HEAD_COLUMNS, *self.param_names, *self._metrics, *TAIL_COLUMNS]
        extra = [c for r in self.rows for c in r if c not in cols]
        df = pd.DataFrame(list(self.rows), columns=cols + list(dict.fromkeys(extra)))
        for c in df.columns:
            vals = df[c].dropna()
            if len(vals) and all(isinstance(v, bool) for v in vals):
                df[c] = df[c].astype("boolean")
        return df

    def records(self) -> list[dict[str, Any]]:
        """Rows as plain dicts in standard column order (what ``--json`` prints)."""
        df = self.to_dataframe()
        return [{c: r[c] for c in df.columns} for r in self.rows]

    @property
    def n_failed(self) -> int:
        """Rows whose status is not ``ok``."""
        return sum(r["status"] != "ok" for r in self.rows)

    # -- optimum -----------------------------------------------------------------------------
    def optimum(self, metric: str = "eps_e", *, require_steady: bool = True) -> dict[str, Any]:
        """The ``ok`` row with the smallest finite ``metric``.

        Parameters
        ----------
        metric
            Metric column to minimise (e.g. ``"eps_wh"``, ``"eps_j"``, ``"eps_e"``).
        require_steady
            Consider only rows whose ``steady_state`` is true, when that column exists.

        Raises
        ------
        ConfigError
            If ``metric`` is not a column; :class:`LocopowerError` if no row qualifies.
        """
        if metric not in self._metrics and any(r["status"] == "ok" for r in self.rows):
            raise ConfigError(
                f"metric {metric!r} is not in this sweep; choose from {self._metrics}."
            )
        cands = candidate_rows(self.rows, metric, require_steady=require_steady)
        if not cands:
            why = " and steady_state true" if require_steady else ""
            raise LocopowerError(
                f"no row of the sweep has status ok, a finite {metric}{why}; check the errors in "
                "the table, lengthen duration_s, or allow unsteady rows (require_steady=False, "
                "--allow-unsteady)."
            )
        return dict(min(cands, key=lambda r: r[metric]))

    # -- figures -----------------------------------------------------------------------------
    def plot(self, ax=None, metric: str = "eps_e"):
        """Heat map of ``metric`` for a 2-D sweep, line plot for a 1-D sweep; returns the axes."""
        from locopower.studies import plots

        dims = self.varying
        if len(dims) == 2:
            return plots.plot_heatmap(self.to_dataframe(), dims[0], dims[1], metric, ax=ax)
        if len(dims) == 1:
            return plots.plot_metric_line(self.to_dataframe(), dims[0], metric, ax=ax)
        raise ConfigError(
            f"plot() draws 1-D or 2-D sweeps; this one varies {len(dims)} parameters {dims}."
        )

    def plot_heatmaps(self, metrics: Sequence[str] = EPS_METRICS, axes=None, **kwargs):
        """Heat maps of ``metrics`` over a 2-D sweep, optimum marked; returns the axes array."""
        from locopower.studies import plots

        x, y = self._dims(2)
        return plots.plot_heatmaps(self.to_dataframe(), x, y, metrics, axes=axes, **kwargs)

    def plot_lines(self, axes=None):
        """Speed, power and specific resistance versus the swept parameter (1-D sweeps)."""
        from locopower.studies import plots

        (x,) = self._dims(1)
        return plots.plot_sweep_lines(self.to_dataframe(), x, axes=axes)

    def save_figures(
        self, out_dir: str | Path, *, prefix: str = "sweep", require_steady: bool = True
    ) -> list[Path]:
        """Write the sweep's figures (PNG) with their data (CSV) beside; return the paths."""
        from locopower.studies import plots

        return plots.save_sweep_figures(
            self, Path(out_dir), prefix=prefix, require_steady=require_steady
        )

    def _dims(self, n: int) -> tuple[str, ...]:
        dims = self.varying
        if len(dims) != n:
            raise ConfigError(
                f"this figure needs a {n}-D sweep; this one varies {len(dims)} parameters {dims}."
            )
        return dims

    # -- files -------------------------------------------------------------------------------
    def to_csv(self, path: str | Path) -> Path:
        """Write the tidy table as CSV (full float precision); return the path."""
        p = Path(path)
        self.to_dataframe().to_csv(p, index=False)
        return p

    def to_parquet(self, path: str | Path) -> Path:
        """Write the tidy table as Parquet (pyarrow); return the path."""
        p = Path(path)
        self.to_dataframe().to_parquet(p, index=False)
        return p

    @classmethod
    def from_csv(
        cls,
        path: str | Path,
        *,
        param_names: Sequence[str],
        settings_hash: str | None = None,
    ) -> SweepResult:
        """Read the rows of a results file (all of them, or those of one ``settings_hash``),
        sorted by the parameters (grid order for a grid with increasing axes)."""
        p = Path(path)
        if not p.exists():
            raise ConfigError(f"results file {p} does not exist; run the sweep first.")
        rows = ResultStore(p).rows()
        if settings_hash is not None:
            rows = [r for r in rows if r["settings_hash"] == settings_hash]
        missing = [n for n in param_names if rows and n not in rows[0]]
        if missing:
            raise ConfigError(f"{p} has no parameter columns {missing}.")
        rows.sort(key=lambda r: tuple(float(r[n]) for n in param_names))
        return cls(
            rows=tuple(rows),
            param_names=tuple(param_names),
            path=p,
            settings_hash=settings_hash or "",
        )


def candidate_rows(
    rows: Sequence[Mapping[str, Any]], metric: str, *, require_steady: bool = True
) -> list[Mapping[str, Any]]:
    """Rows eligible as an optimum: status ok, finite ``metric``, steady when required."""
    out = []
    for r in rows:
        if r.get("status") != "ok" or not is_finite_number(r.get(metric)):
            continue
        if require_steady and "steady_state" in r and not bool(r["steady_state"]):
            continue
        out.append(r)
    return out
