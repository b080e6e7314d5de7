"""The result of a sweep: its rows as a tidy table, the optimum of a metric, figures, files.

Row columns: ``point_id, settings_hash, status``, the parameters, the metrics, then ``seed,
duration_s, wall_time_s, locopower_version, function, error``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from locopower.errors import ConfigError, LocopowerError
from locopower.studies.grid import canonical_value
from locopower.studies.store import ResultStore, is_finite_number

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

#: Columns before the parameters and after the metrics.
HEAD_COLUMNS = ("point_id", "settings_hash", "status")
TAIL_COLUMNS = ("seed", "duration_s", "wall_time_s", "locopower_version", "function", "error")
RESERVED = frozenset(HEAD_COLUMNS + TAIL_COLUMNS)
#: The three specific resistances of the Roller-Walker (dimensionless).
EPS_METRICS = ("eps_wh", "eps_j", "eps_e")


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

    def to_dataframe(self) -> pd.DataFrame:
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
        return [{c: r.get(c) for c in df.columns} for r in self.rows]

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
