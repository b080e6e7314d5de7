"""The Gabrielli-von Karman chart: specific resistance against speed, log-log.

:func:`chart_data` gathers every row (literature, this project's own simulated points, user
robots) and says how each is drawn; :func:`plot_chart` draws that table. Rows without a speed
become horizontal marks on the right-hand spine (``no_speed="edge"``) or are left out
(``no_speed="omit"``); rows without a specific resistance are always left out. The figure lists
both in a note under the axes, so nothing disappears silently.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from locopower.errors import ConfigError
from locopower.literature.dataset import (
    BASIS_CATEGORIES,
    load_literature,
    load_robot_csv,
    validate_robot_table,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

#: Gabrielli and von Karman's limiting line slope, per mile/hour (1950).
GVK_A_PER_MPH = 1.75e-4
#: One mile per hour in m/s (exact).
MPS_PER_MPH = 0.44704
#: The same slope per m/s: ``epsilon_limit = GVK_A_S_PER_M * V`` [s/m] (= 3.915e-4 s/m).
GVK_A_S_PER_M = GVK_A_PER_MPH / MPS_PER_MPH

LITERATURE_GROUP = "literature"
#: Group of this project's own simulated points (skating optimum, crawl gait).
OWN_GROUP = "locopower (simulated)"
USER_GROUP = "user"

Rows = pd.DataFrame | Iterable[Mapping[str, Any]]
NoSpeed = Literal["edge", "omit"]

#: Chart-data columns, in order.
CHART_COLUMNS: tuple[str, ...] = (
    "group",
    "name",
    "year",
    "mass_kg",
    "speed_m_s",
    "specific_resistance",
    "power_basis",
    "basis_category",
    "status",
    "status_category",
    "has_speed",
    "placement",
    "limit_specific_resistance",
    "source",
)

_MARKERS = {
    "mechanical": "^",
    "electrical total": "o",
    "electrical actuators": "s",
    "other": "D",
}
_GROUP_COLORS = ["tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown"]


def limiting_line(speed_mps: ArrayLike) -> NDArray[np.float64]:
    """Gabrielli-von Karman limiting specific resistance ``A V`` (dimensionless).

    Parameters
    ----------
    speed_mps
        Speed(s) [m/s], > 0, any shape.

    Returns
    -------
    numpy.ndarray
        ``GVK_A_S_PER_M * speed_mps`` with ``A = 1.75e-4`` per mph converted to s/m.
    """
    v = np.asarray(speed_mps, dtype=float)
    if np.any(~(v > 0)):
        raise ConfigError(f"speed_mps={v!r} must be > 0 m/s for the limiting line (log axes).")
    return GVK_A_S_PER_M * v


def chart_data(
    own: Rows | None = None,
    user: Rows | str | Path | Sequence[str | Path] | None = None,
    *,
    literature: bool | pd.DataFrame = True,
    no_speed: NoSpeed = "edge",
) -> pd.DataFrame:
    """Every row of the chart and how it is drawn.

    Parameters
    ----------
    own
        This project's own points: rows with ``name``, ``speed_m_s``, ``specific_resistance``,
        ``power_basis`` and optionally ``status`` (default ``"simulated"``) and ``group``
        (default :data:`OWN_GROUP`).
    user
        Robots the user adds: rows as for ``own`` (default group ``"user"``, status
        ``"stated"``), or the path(s) of CSV files with those columns.
    literature
        ``True`` for the table shipped with locopower, ``False`` for none, or a robot table.
    no_speed
        ``"edge"``: rows without a speed become horizontal marks on the right-hand spine;
        ``"omit"``: they are left out (and listed in the figure's note).

    Returns
    -------
    pandas.DataFrame
        One row per input row, columns :data:`CHART_COLUMNS`. ``placement`` is ``"point"``,
        ``"edge"`` or ``"omitted"``; ``limit_specific_resistance`` is the limiting line at the
        row's speed (NaN without a speed).
    """
    if no_speed not in ("edge", "omit"):
        raise ConfigError(f"no_speed={no_speed!r}; expected 'edge' or 'omit'.")
    parts: list[pd.DataFrame] = []
    if literature is True:
        parts.append(_with_group(load_literature(), LITERATURE_GROUP))
    elif isinstance(literature, pd.DataFrame):
        parts.append(_with_group(validate_robot_table(literature), LITERATURE_GROUP))
    elif literature is not False:
        raise ConfigError("literature must be True, False or a DataFrame of robot rows.")
    if own is not None:
        table = validate_robot_table(own, default_status="simulated", what="own points")
        parts.append(_with_group(table, OWN_GROUP))
    for table in _user_tables(user):
        parts.append(_with_group(table, USER_GROUP))
    if not parts:
        return pd.DataFrame(columns=list(CHART_COLUMNS))
    df = pd.concat(parts, ignore_index=True)
    df["has_speed"] = df["speed_m_s"].notna()
    has_eps = df["specific_resistance"].notna()
    df["placement"] = np.where(
        ~has_eps, "omitted", np.where(df["has_speed"], "point", no_speed.replace("omit", "omitted"))
    )
    speed = df["speed_m_s"].to_numpy(dtype=float)
    limit = np.full(len(df), np.nan)
    ok = np.isfinite(speed)
    limit[ok] = limiting_line(speed[ok])
    df["limit_specific_resistance"] = limit
    return df[list(CHART_COLUMNS)].reset_index(drop=True)


def plot_chart(
    data: pd.DataFrame,
    ax: Axes | None = None,
    *,
    label_points: bool = True,
    title: str | None = "Specific resistance of walking robots (Gabrielli-von Karman chart)",
) -> Axes:
    """Draw :func:`chart_data` rows on log-log axes with the limiting line.

    Marker shape is the power basis category, fill the status (filled: stated/measured/
    simulated; open: estimated/unverified; dotted edge: a bound), colour the group. Points of the
    same name and group are joined by a line (a speed range) and labelled once.

    Parameters
    ----------
    data
        Output of :func:`chart_data`.
    ax
        Axes to draw on; a new 11 x 7.5 in figure when ``None``.
    label_points
        Write each robot's name next to it (placed greedily to avoid overlaps).

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    missing = [c for c in CHART_COLUMNS if c not in data.columns]
    if missing:
        raise ConfigError(f"plot_chart needs chart_data() output; missing {', '.join(missing)}.")
    if ax is None:
        _, ax = plt.subplots(figsize=(11, 7.5), layout="constrained")
    groups = list(dict.fromkeys(data["group"]))
    fixed = {LITERATURE_GROUP: "tab:blue", OWN_GROUP: "tab:red", USER_GROUP: "tab:green"}
    spare = iter([c for c in _GROUP_COLORS if c not in fixed.values()] * len(groups))
    colors = {g: fixed.get(g) or next(spare) for g in groups}
    pts = data[data["placement"] == "point"]
    edge = data[data["placement"] == "edge"]
    ax.set_xscale("log")
    ax.set_yscale("log")
    xs, ys = pts["speed_m_s"].to_numpy(float), pts["specific_resistance"].to_numpy(float)
    all_y = np.concatenate([ys, edge["specific_resistance"].to_numpy(float)])
    xlo, xhi = (xs.min() / 2, xs.max() * 2) if xs.size else (1e-2, 10.0)
    ylo, yhi = (all_y.min() / 2, all_y.max() * 2) if all_y.size else (1e-2, 10.0)
    ax.set_xlim(xlo, xhi)
    # Let the limiting line enter at the lower right instead of stretching the axis down to it.
    ax.set_ylim(min(ylo, GVK_A_S_PER_M * xhi / 1.5), yhi)

    vline = np.geomspace(xlo, xhi, 50)
    ax.plot(vline, limiting_line(vline), "k--", lw=1, zorder=1)
    for _, same in pts.groupby(["group", "name"], sort=False):
        if len(same) > 1:
            same = same.sort_values("speed_m_s")
            ax.plot(same["speed_m_s"], same["specific_resistance"], "-", lw=0.8, zorder=2,
                    color=colors[same["group"].iloc[0]])  # fmt: skip
    for _, r in pts.iterrows():
        _marker(ax, r["speed_m_s"], r["specific_resistance"], r, colors, clip=True)
    trans = ax.get_yaxis_transform()  # x in axes fraction, y in data
    for _, r in edge.iterrows():
        ax.plot([0.985, 1.015], [r["specific_resistance"]] * 2, transform=trans, clip_on=False,
                color=colors[r["group"]], lw=2.5, zorder=5)  # fmt: skip
    if label_points:
        _label_points(ax, pts)
    _label_edge(ax, edge)
    ax.set_xlabel("speed V [m/s]")
    ax.set_ylabel("specific resistance ε = P / (m g V) [-]")
    if title:
        ax.set_title(title, fontsize=10)
    ax.grid(True, which="major", lw=0.4, alpha=0.5)

    handles = [
        Line2D([], [], color="k", ls="--", lw=1,
               label=f"limiting line ε = {GVK_A_S_PER_M:.3g} s/m · V (1.75e-4 per mph)"),
    ]  # fmt: skip
    present = [c for c in BASIS_CATEGORIES if c in set(data["basis_category"])]
    handles += [
        Line2D([], [], ls="", marker=_MARKERS[c], color="0.3", label=f"power: {c}") for c in present
    ]
    handles += [
        Line2D([], [], ls="", marker="o", color="0.3", label="stated / measured / simulated"),
        Line2D([], [], ls="", marker="o", mfc="none", color="0.3", label="estimated / unverified"),
    ]
    if (data["status_category"] == "bound").any():
        handles.append(Line2D([], [], ls="", marker="o", mfc="none", color="0.3", mew=0.6,
                              label="bound (not a data point)"))  # fmt: skip
    handles += [Line2D([], [], ls="", marker="s", color=colors[g], label=g) for g in groups]
    # Below the limiting line and left of the data is empty on a GvK chart: legend goes there.
    ax.legend(handles=handles, loc="lower left", fontsize=6.5, framealpha=0.9, ncol=2)
    note = chart_note(data)
    if note:
        ax.text(0.0, -0.1, note, transform=ax.transAxes, fontsize=6.5, va="top", ha="left")
    return ax


def chart_note(data: pd.DataFrame) -> str:
    """The figure's note naming rows drawn as edge marks and rows left out (empty if none)."""
    lines = []
    edge = data[data["placement"] == "edge"]
    if len(edge):
        lines.append("Marks on the right spine (no speed given): " + ", ".join(edge["name"]) + ".")
    gone = data[data["placement"] == "omitted"]
    no_eps = gone[gone["specific_resistance"].isna()]
    no_v = gone[gone["specific_resistance"].notna()]
    if len(no_v):
        lines.append("Left out (no speed given): " + ", ".join(no_v["name"]) + ".")
    if len(no_eps):
        lines.append("Left out (no specific resistance): " + ", ".join(no_eps["name"]) + ".")
    return "\n".join(_wrap(line, 170) for line in lines)


# -- helpers -------------------------------------------------------------------------------------


def _with_group(table: pd.DataFrame, default: str) -> pd.DataFrame:
    out = table.copy()
    if "group" in out.columns:
        g = out["group"].astype(object).where(out["group"].notna(), "").astype(str).str.strip()
        out["group"] = g.where(g != "", default)
    else:
        out["group"] = default
    return out


def _user_tables(user: Any) -> list[pd.DataFrame]:
    if user is None:
        return []
    if isinstance(user, str | Path):
        return [load_robot_csv(user)]
    if isinstance(user, pd.DataFrame):
        return [validate_robot_table(user, what="user rows")]
    items = list(user)
    if not items:
        return []
    if all(isinstance(u, str | Path) for u in items):
        return [load_robot_csv(u) for u in items]
    return [validate_robot_table(items, what="user rows")]


def _marker(ax: Axes, x: float, y: float, r: pd.Series, colors: dict, *, clip: bool) -> None:
    color = colors[r["group"]]
    own = r["group"] != LITERATURE_GROUP
    filled = r["status_category"] == "stated"
    ax.plot(
        [x], [y], ls="", marker=_MARKERS[r["basis_category"]], ms=8 if own else 6,
        mfc=color if filled else "none", mec="k" if own and filled else color,
        mew=0.6 if r["status_category"] == "bound" else 1.2, zorder=4 if own else 3, clip_on=clip,
    )  # fmt: skip


def _label_points(ax: Axes, pts: pd.DataFrame) -> None:
    """Greedy label placement: the first offset whose text overlaps nothing placed so far.

    Near offsets are tried first, then farther ones drawn with a leader line; when every
    candidate overlaps something, the one with the least overlap wins.
    """
    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    taken: list[Any] = []
    for _, r in pts.iterrows():
        xy = ax.transData.transform((r["speed_m_s"], r["specific_resistance"]))
        taken.append(_box(xy[0] - 5, xy[1] - 5, xy[0] + 5, xy[1] + 5))
    axbox = ax.get_window_extent(renderer)
    labelled = pts.sort_values("speed_m_s", ascending=False).drop_duplicates(["group", "name"])
    near = [(6, 3), (6, -9), (-6, 3), (-6, -9), (0, 8), (0, -14), (7, -3), (-7, -3)]
    far = [(a * 2, b * 2) for a, b in ((8, 6), (8, -10), (-8, 6), (-8, -10))]
    offsets = near + far
    # This project's and the user's points first (they matter most), then from the top down.
    order = labelled.assign(_lit=labelled["group"] == LITERATURE_GROUP).sort_values(
        ["_lit", "specific_resistance"], ascending=[True, False]
    )
    for _, r in order.iterrows():
        text = r["name"] + (" (bound)" if r["status_category"] == "bound" else "")
        t = ax.annotate(
            text,
            (r["speed_m_s"], r["specific_resistance"]),
            xytext=offsets[0],
            textcoords="offset points",
            fontsize=6,
            color="0.15",
            zorder=6,
        )
        best, best_cost = offsets[0], np.inf
        for off in offsets:
            t.set_position(off)
            t.set_horizontalalignment("right" if off[0] < 0 else "left")
            bb = t.get_window_extent(renderer)
            cost = sum(_overlap(bb, o) for o in taken) + 10 * _outside(bb, axbox)
            if cost < best_cost:
                best, best_cost = off, cost
            if cost == 0:
                break
        t.set_position(best)
        t.set_horizontalalignment("right" if best[0] < 0 else "left")
        if best in far:  # a leader line back to its point
            t.remove()
            t = ax.annotate(
                text,
                (r["speed_m_s"], r["specific_resistance"]),
                xytext=best,
                textcoords="offset points",
                fontsize=6,
                color="0.15",
                zorder=6,
                ha="right" if best[0] < 0 else "left",
                arrowprops={"arrowstyle": "-", "lw": 0.4, "color": "0.5", "shrinkB": 3},
            )
        taken.append(t.get_window_extent(renderer))


def _label_edge(ax: Axes, edge: pd.DataFrame) -> None:
    """Labels of the right-spine marks, spread vertically so they do not overlap."""
    if edge.empty:
        return
    fig = ax.figure
    edge = edge.sort_values("specific_resistance")
    y_disp = ax.transData.transform(
        np.column_stack([np.ones(len(edge)), edge["specific_resistance"].to_numpy(float)])
    )[:, 1]
    gap = 9 * fig.dpi / 72  # one 6-pt line plus spacing, in pixels
    placed = y_disp.copy()
    for i in range(1, len(placed)):
        placed[i] = max(placed[i], placed[i - 1] + gap)
    to_axes = ax.transAxes.inverted()
    for (_, r), y0, y1 in zip(edge.iterrows(), y_disp, placed, strict=True):
        ya = to_axes.transform((0, y1))[1]
        y0a = to_axes.transform((0, y0))[1]
        ax.annotate(
            f"{r['name']}: {r['specific_resistance']:g}",
            xy=(1.015, y0a),
            xycoords="axes fraction",
            xytext=(1.03, ya),
            textcoords="axes fraction",
            fontsize=6,
            va="center",
            annotation_clip=False,
            arrowprops={"arrowstyle": "-", "lw": 0.4, "color": "0.5"},
        )


def _box(x0: float, y0: float, x1: float, y1: float) -> Any:
    from matplotlib.transforms import Bbox

    return Bbox([[x0, y0], [x1, y1]])


def _overlap(a: Any, b: Any) -> float:
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return max(w, 0.0) * max(h, 0.0)


def _outside(bb: Any, ax_bb: Any) -> float:
    return bb.width * bb.height - _overlap(bb, ax_bb)


def _wrap(text: str, width: int) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width))
