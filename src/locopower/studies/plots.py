"""Figures of sweeps: heat maps of the specific resistances over 2-D maps (optimum marked) and
speed / power / specific resistance versus the swept parameter for 1-D sweeps.

Functions take the tidy table (:meth:`SweepResult.to_dataframe`, or the results CSV read with
pandas), draw on ``ax``/``axes`` when given (a new figure otherwise) and return the axes. They
never call ``plt.show()``; matplotlib is imported inside the functions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from locopower.errors import ConfigError

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd


class SweepTable(Protocol):
    """What :func:`save_sweep_figures` reads of a sweep (e.g. a
    :class:`~locopower.studies.results.SweepResult`; this module does not import it, which keeps
    the results -> plots dependency one way)."""

    @property
    def varying(self) -> tuple[str, ...]: ...

    @property
    def metrics(self) -> tuple[str, ...]: ...

    def to_dataframe(self) -> pd.DataFrame: ...


#: Axis labels of the known columns.
LABELS: dict[str, str] = {
    "d0_m": "d0 [m]",
    "theta0_rad": "theta0 [rad]",
    "omega_radps": "omega [rad/s]",
    "phi_rad": "phi [rad]",
    "speed_mps": "speed [m/s]",
    "measured_speed_mps": "measured speed [m/s]",
    "power_wh_w": "P_wh (wheels) [W]",
    "power_j_w": "P_j (joints) [W]",
    "power_e_w": "P_e (electrical) [W]",
    "eps_wh": "epsilon_wh (wheels) [-]",
    "eps_j": "epsilon_j (joints) [-]",
    "eps_e": "epsilon_e (electrical) [-]",
}
#: Panels of the 1-D sweep figure: (y label, columns).
LINE_PANELS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("speed [m/s]", ("speed_mps", "measured_speed_mps")),
    ("power [W]", ("power_wh_w", "power_j_w", "power_e_w")),
    ("specific resistance [-]", ("eps_wh", "eps_j", "eps_e")),
)


def _label(name: str) -> str:
    return LABELS.get(name, name)


def _require(df: pd.DataFrame, cols: Sequence[str]) -> None:
    missing = [c for c in cols if c not in df.columns]
    if missing:
        raise ConfigError(f"the sweep table has no columns {missing}; it has {list(df.columns)}.")


def _eligible(df: pd.DataFrame, metric: str, require_steady: bool) -> pd.DataFrame:
    ok = df[df["status"] == "ok"] if "status" in df.columns else df
    vals = ok[metric].astype(float)
    mask = np.isfinite(vals.to_numpy())
    if require_steady and "steady_state" in ok.columns:
        mask &= ok["steady_state"].fillna(False).astype(bool).to_numpy()
    return ok[mask]


def heatmap_grid(
    df: pd.DataFrame, x: str, y: str, metric: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Arrange ``metric`` on the (``x``, ``y``) grid.

    Returns
    -------
    xs : ndarray, shape (nx,)
        Sorted distinct ``x`` values.
    ys : ndarray, shape (ny,)
        Sorted distinct ``y`` values.
    z : ndarray, shape (ny, nx)
        ``metric`` at ``(xs[j], ys[i])`` in ``z[i, j]``; NaN where a point is missing, failed or
        not finite.
    """
    _require(df, [x, y, metric])
    xs = np.unique(df[x].astype(float).to_numpy())
    ys = np.unique(df[y].astype(float).to_numpy())
    z = np.full((ys.size, xs.size), np.nan)
    ok = df[df["status"] == "ok"] if "status" in df.columns else df
    for xv, yv, mv in zip(ok[x], ok[y], ok[metric], strict=True):
        try:
            val = float(mv)
        except (TypeError, ValueError):
            continue
        if np.isfinite(val):
            z[np.searchsorted(ys, float(yv)), np.searchsorted(xs, float(xv))] = val
    return xs, ys, z


def _edges(c: np.ndarray) -> np.ndarray:
    if c.size == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5]) if c[0] == 0 else c[0] * np.array([0.9, 1.1])
    mid = (c[1:] + c[:-1]) / 2
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])


def optimum_row(
    df: pd.DataFrame, metric: str, *, require_steady: bool = True
) -> Mapping[str, Any] | None:
    """Row of ``df`` (as a dict) with the smallest finite ``metric`` among ``ok`` (and, if
    required and present, steady-state) rows, or ``None`` if there is none."""
    cand = _eligible(df, metric, require_steady)
    if cand.empty:
        return None
    return cand.loc[cand[metric].astype(float).idxmin()].to_dict()


def plot_heatmap(
    df: pd.DataFrame,
    x: str,
    y: str,
    metric: str,
    *,
    ax=None,
    mark_optimum: bool = True,
    require_steady: bool = True,
    cmap: str = "viridis",
    colorbar: bool = True,
    log: bool | None = None,
    clip_factor: float | None = 5.0,
    mark_unsteady: bool = True,
):
    """Heat map of ``metric`` over the (``x``, ``y``) parameter grid; returns the axes.

    Cells are centred on the grid values (uneven spacing allowed); missing, failed or non-finite
    points are left blank. With ``mark_optimum`` the minimum (as :func:`optimum_row`) is marked
    by a white star whose ``gid`` is ``"optimum"`` and its value and position are added to the
    title. ``log`` selects a logarithmic colour scale; ``None`` (default) chooses it when the
    finite values are all positive and span more than a factor of 10.

    ``clip_factor`` keeps the optimum's neighbourhood readable: the colour scale ends at
    ``clip_factor`` times the smallest value, cells above it are drawn in the top colour and
    marked by a small white triangle (``gid="clipped"``), and the colour bar gets an arrow.
    ``None`` shows the full range. With ``mark_unsteady`` runs that never reached steady state
    are marked by a black cross (``gid="unsteady"``).
    """
    import matplotlib.pyplot as plt

    xs, ys, z = heatmap_grid(df, x, y, metric)
    if ax is None:
        _, ax = plt.subplots(figsize=(5.0, 4.0), layout="constrained")
    finite = z[np.isfinite(z)]
    if log is None:
        log = bool(finite.size) and finite.min() > 0 and finite.max() > 10 * finite.min()
    vmin = float(finite.min()) if finite.size else None
    vmax = float(finite.max()) if finite.size else None
    clipped = np.zeros(z.shape, dtype=bool)
    if clip_factor is not None and finite.size and vmin > 0 and vmax > clip_factor * vmin:
        vmax = clip_factor * vmin
        clipped = np.isfinite(z) & (z > vmax)
        log = bool(log) and vmax > 10 * vmin  # a log scale over less than a decade adds nothing
    norm = None
    if log:
        from matplotlib.colors import LogNorm

        norm = LogNorm(vmin=vmin, vmax=vmax)
        vmin = vmax = None
    mesh = ax.pcolormesh(
        _edges(xs), _edges(ys), np.ma.masked_invalid(z), cmap=cmap, norm=norm, vmin=vmin,
        vmax=vmax,
    )  # fmt: skip
    if colorbar:
        ax.figure.colorbar(
            mesh, ax=ax, label=_label(metric), extend="max" if clipped.any() else "neither"
        )
    if clipped.any():
        jj, ii = np.nonzero(clipped)
        ax.plot(xs[ii], ys[jj], "^", ms=4, color="white", mec="0.3", mew=0.5,
                linestyle="none", gid="clipped",
                label=f"> {clip_factor:g} x min (colour clipped)")  # fmt: skip
    if mark_unsteady and "steady_state" in df.columns:
        ok = df[df["status"] == "ok"] if "status" in df.columns else df
        uns = ok[~ok["steady_state"].fillna(False).astype(bool)]
        if len(uns):
            ax.plot(uns[x].astype(float), uns[y].astype(float), "x", ms=6, color="black",
                    linestyle="none", gid="unsteady", label="not steady")  # fmt: skip
    ax.set_xlabel(_label(x))
    ax.set_ylabel(_label(y))
    title = _label(metric).split(" [")[0]
    ax.set_title(title)
    if mark_optimum:
        best = optimum_row(df, metric, require_steady=require_steady)
        if best is not None:
            ax.plot(
                [float(best[x])],
                [float(best[y])],
                marker="*",
                markersize=14,
                color="white",
                markeredgecolor="black",
                linestyle="none",
                gid="optimum",
                label="optimum (steady runs)" if require_steady else "optimum",
            )
            ax.set_title(
                f"{title}\nmin {float(best[metric]):.4g} at {x.split('_')[0]}="
                f"{float(best[x]):.4g}, {y.split('_')[0]}={float(best[y]):.4g}",
                fontsize="medium",
            )
    if any(not ln.get_label().startswith("_") for ln in ax.get_lines()):
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, fontsize="x-small",
                  frameon=False, handletextpad=0.3, columnspacing=0.8)  # fmt: skip
    return ax


def plot_heatmaps(
    df: pd.DataFrame,
    x: str,
    y: str,
    metrics: Sequence[str] = ("eps_wh", "eps_j", "eps_e"),
    *,
    axes=None,
    **kwargs: Any,
):
    """One :func:`plot_heatmap` per metric, side by side; returns the array of axes."""
    import matplotlib.pyplot as plt

    metrics = [m for m in metrics]
    _require(df, [x, y, *metrics])
    if axes is None:
        _, axes = plt.subplots(
            1, len(metrics), figsize=(4.6 * len(metrics), 4.0), layout="constrained", squeeze=False
        )
    axes = np.asarray(axes).ravel()
    if axes.size != len(metrics):
        raise ConfigError(f"got {axes.size} axes for {len(metrics)} metrics; pass one per metric.")
    for ax, m in zip(axes, metrics, strict=True):
        plot_heatmap(df, x, y, m, ax=ax, **kwargs)
    return axes


def plot_metric_line(df: pd.DataFrame, x: str, metric: str, *, ax=None, **plot_kwargs: Any):
    """``metric`` versus parameter ``x`` (ok rows, sorted by ``x``); returns the axes.

    Runs that did not reach steady state (``steady_state`` false) get open markers.
    """
    import matplotlib.pyplot as plt

    _require(df, [x, metric])
    if ax is None:
        _, ax = plt.subplots(figsize=(5.0, 3.5), layout="constrained")
    ok = df[df["status"] == "ok"] if "status" in df.columns else df
    ok = ok.sort_values(x)
    plot_kwargs = {"marker": "o", "label": metric, **plot_kwargs}
    (line,) = ax.plot(ok[x].astype(float), ok[metric].astype(float), **plot_kwargs)
    if "steady_state" in ok.columns:  # open markers: runs that did not reach steady state
        unsteady = ok[~ok["steady_state"].fillna(False).astype(bool)]
        if len(unsteady):
            ax.plot(
                unsteady[x].astype(float),
                unsteady[metric].astype(float),
                linestyle="none",
                marker=line.get_marker(),
                color=line.get_color(),
                markerfacecolor="white",
                markeredgecolor=line.get_color(),
                gid="unsteady",
            )
    ax.set_xlabel(_label(x))
    ax.set_ylabel(_label(metric))
    return ax


def plot_sweep_lines(df: pd.DataFrame, x: str, *, axes=None):
    """Speed, powers and specific resistances versus the swept parameter ``x``.

    One panel per group of :data:`LINE_PANELS` present in the table (groups with no column are
    skipped); the specific-resistance panel is logarithmic when its values span more than a
    factor of 10. Returns the array of axes.
    """
    import matplotlib.pyplot as plt

    panels = [(lab, [c for c in cols if c in df.columns and c != x]) for lab, cols in LINE_PANELS]
    panels = [(lab, cols) for lab, cols in panels if cols]
    if not panels:
        raise ConfigError(
            "the table has none of the speed, power or specific-resistance columns "
            f"{[c for _, cols in LINE_PANELS for c in cols]}; use plot_metric_line for others."
        )
    if axes is None:
        _, axes = plt.subplots(
            len(panels),
            1,
            figsize=(5.5, 2.6 * len(panels)),
            sharex=True,
            layout="constrained",
            squeeze=False,
        )
    axes = np.asarray(axes).ravel()
    if axes.size != len(panels):
        raise ConfigError(f"got {axes.size} axes for {len(panels)} panels; pass one per panel.")
    for ax, (lab, cols) in zip(axes, panels, strict=True):
        for c in cols:
            plot_metric_line(df, x, c, ax=ax, label=_label(c).split(" [")[0])
        ax.set_ylabel(lab)
        ax.set_xlabel("")
        vals = df.loc[df["status"] == "ok", cols].astype(float).to_numpy() if cols else None
        vals = vals[np.isfinite(vals)] if vals is not None else np.array([])
        if lab.startswith("specific") and vals.size and vals.min() > 0:
            if vals.max() > 10 * vals.min():
                ax.set_yscale("log")
        has_open = any(ln.get_gid() == "unsteady" for ln in ax.get_lines())
        if has_open:
            from matplotlib.lines import Line2D

            ax.add_line(Line2D([], [], ls="none", marker="o", color="0.4", mfc="white",
                               label="open marker: not steady"))  # fmt: skip
        if len(cols) > 1 or has_open:
            ax.legend(fontsize="small")
    axes[-1].set_xlabel(_label(x))
    return axes


def save_sweep_figures(
    result: SweepTable, out_dir: Path, *, prefix: str = "sweep", require_steady: bool = True
) -> list[Path]:
    """Write the figures a sweep supports, each as PNG with its data as CSV beside it.

    2-D sweeps: ``{prefix}_heatmaps.png`` (the specific resistances present) and
    ``{prefix}_heatmaps.csv`` (the grid in tidy form). 1-D sweeps: ``{prefix}_lines.png`` and
    ``{prefix}_lines.csv``. Other sweeps: nothing. Returns the paths written.
    """
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    df = result.to_dataframe()
    dims = result.varying
    written: list[Path] = []
    if len(dims) == 2:
        metrics = [m for m in ("eps_wh", "eps_j", "eps_e") if m in df.columns] or [
            m for m in result.metrics if _is_numeric(df[m])
        ][:3]
        if not metrics:
            return written
        axes = plot_heatmaps(df, dims[0], dims[1], metrics, require_steady=require_steady)
        name = f"{prefix}_heatmaps"
        cols = [*dims, *metrics, *(c for c in ("steady_state", "status") if c in df.columns)]
    elif len(dims) == 1:
        try:
            axes = plot_sweep_lines(df, dims[0])
        except ConfigError:
            return written
        name = f"{prefix}_lines"
        panel_cols = (c for _, cs in LINE_PANELS for c in cs if c in df.columns and c != dims[0])
        cols = [dims[0], *panel_cols, *(c for c in ("steady_state", "status") if c in df.columns)]
    else:
        return written
    fig = axes[0].figure
    png, csv = out_dir / f"{name}.png", out_dir / f"{name}.csv"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    df[cols].sort_values(list(dims)).to_csv(csv, index=False)
    return [png, csv]


def _is_numeric(s) -> bool:
    import pandas as pd

    return pd.api.types.is_numeric_dtype(s) and not pd.api.types.is_bool_dtype(s)
