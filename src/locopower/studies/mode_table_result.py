"""The mode table's result object, its rows, its sidecar and its files (CSV, JSON, Parquet).

Schema (read by :mod:`locopower.planning.models.mode_table`): one row per (surface, mode, speed
point), columns :data:`COLUMNS`. ``power_w`` is the electrical power of locomotion EXCLUDING the
basal power; ``cost_of_transport = power_w / (mass_kg g speed_mps)`` with ``mass_kg`` and
``g_mps2`` from the sidecar. Infeasible rows have NaN numbers and a reason. The planner's power
for a mode on a surface is ``power_w + basal_power_w``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from locopower.energetics import STANDARD_GRAVITY_MPS2
from locopower.errors import ConfigError

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

__all__ = [
    "COLUMNS",
    "SCHEMA_VERSION",
    "ModeTable",
    "read_mode_table",
    "shipped_mode_table",
]

SCHEMA_VERSION = 1
#: Columns of the table, in order.
COLUMNS: tuple[str, ...] = (
    "surface",
    "mode",
    "feasible",
    "speed_mps",
    "power_w",
    "cost_of_transport",
    "d0_m",
    "theta0_rad",
    "omega_radps",
    "phi_rad",
    "crawl_period_s",
    "reason",
)
_NAN = math.nan
#: File name stem of the table (``mode_table.csv``, ``.json``, ``.parquet``).
STEM = "mode_table"


def _cot(power_w: float, mass_kg: float, speed_mps: float) -> float:
    return power_w / (mass_kg * STANDARD_GRAVITY_MPS2 * speed_mps)


def _blank(surface: str, mode: str) -> dict[str, Any]:
    row = {c: _NAN for c in COLUMNS}
    row.update(surface=surface, mode=mode, feasible=False, reason="")
    return row


def skate_row(surface: str, search: Any, *, mass_kg: float, cfg: Any) -> dict[str, Any]:
    """The table row of one surface's skating search (its best feasible gait, or the reason
    none was feasible)."""
    row = _blank(surface, "skate")
    best = search.best
    if best is not None and math.isfinite(best["objective_j_per_m"]):
        m = best["metrics"]
        row.update(best["point"])
        row.update(
            feasible=True,
            speed_mps=float(m["speed_mps"]),
            power_w=float(m["power_e_w"]),
            cost_of_transport=_cot(float(m["power_e_w"]), mass_kg, float(m["speed_mps"])),
        )
        return row
    row["reason"] = skate_reason(search.seen.values(), cfg.min_speed_mps)
    return row


def _short_error(error: str) -> str:
    """The reason part of a run's error (``... did not skate: REASON. Its numbers ...``)."""
    text = str(error)
    if "did not skate: " in text:
        text = text.split("did not skate: ", 1)[1].split(". Its numbers", 1)[0]
    return text[:200]


def skate_reason(rows: Sequence[Mapping[str, Any]] | Any, min_speed_mps: float) -> str:
    """Why no skating run was feasible (always starts ``no steady state:``): how many of the
    gaits tried had no propulsion (speed below ``min_speed_mps``), were unsteady or failed
    (diverged, tipped over, beyond the actuators: an example), and the fastest mean speed."""
    rows = list(rows)
    ok = [r for r in rows if r["status"] == "ok"]
    failed = [r for r in rows if r["status"] != "ok"]
    speeds = [float(r["metrics"].get("speed_mps", _NAN)) for r in ok]
    top = max((v for v in speeds if math.isfinite(v)), default=_NAN)
    slow = sum(1 for v in speeds if not (v >= min_speed_mps))
    unsteady = sum(1 for r in ok if not r["metrics"].get("steady_state"))
    # only the causes that occurred, largest first ("0 of 18" says nothing)
    causes = [
        (len(failed), f"{len(failed)} failed" + (
            f" (e.g. {_short_error(failed[0]['error'])})" if failed else "")),
        (slow, f"{slow} had no propulsion (speed < {min_speed_mps:g} m/s)"),
        (unsteady, f"{unsteady} did not settle"),
    ]  # fmt: skip
    shown = [t for n, t in sorted(causes, key=lambda c: -c[0]) if n]
    text = f"no steady state in any of the {len(rows)} gaits tried: " + (
        ", ".join(shown) or "none settled"
    )
    if math.isfinite(top):
        text += f"; fastest mean speed {top:.3g} m/s"
    return text


def walk_row(surface: str, speed_cmd_mps: float, out: Mapping[str, Any], *, mass_kg: float):
    """The table row of one crawl run at the commanded speed ``speed_cmd_mps``."""
    row = _blank(surface, "walk")
    m = out.get("metrics", {})
    row["crawl_period_s"] = float(m.get("period_s", _NAN))
    if out["status"] != "ok":
        row["reason"] = f"crawl at {speed_cmd_mps:g} m/s failed: {out['error']}"
        return row
    v, p = float(m.get("speed_mps", _NAN)), float(m.get("power_e_w", _NAN))
    if m.get("fell"):
        row["reason"] = f"crawl at {speed_cmd_mps:g} m/s fell"
    elif m.get("margin_lost"):
        row["reason"] = f"crawl at {speed_cmd_mps:g} m/s lost its static stability margin"
    elif not m.get("steady_state") or not (v > 0 and math.isfinite(p)):
        row["reason"] = f"no steady state: crawl at {speed_cmd_mps:g} m/s, speed {v:.3g} m/s"
    else:
        row.update(feasible=True, speed_mps=v, power_w=p, cost_of_transport=_cot(p, mass_kg, v))
    return row


def sidecar(cfg: Any, *, params: Any, mass_kg: float, settings: Mapping[str, Any]):
    """The sidecar document (schema, version, robot, surfaces, sim params, settings)."""
    from locopower import __version__
    from locopower.sim.surfaces import get_surface

    surfaces = {}
    for name in cfg.surfaces:
        s = get_surface(name)
        surfaces[name] = {
            "rolling_resistance": s.rolling_resistance,
            "lateral_friction": s.lateral_friction,
            "description": s.description,
        }
    return {
        "schema_version": SCHEMA_VERSION,
        "locopower_version": __version__,
        "created_utc": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "provisional": False,
        "mass_kg": float(mass_kg),
        "basal_power_w": float(cfg.basal_power_w),
        "g_mps2": STANDARD_GRAVITY_MPS2,
        "surfaces": surfaces,
        "sim_params": params.to_dict(),
        "settings": dict(settings),
    }


@dataclass(frozen=True)
class ModeTable:
    """Cost of transport of each locomotion mode on each surface.

    Attributes
    ----------
    rows
        Table rows (dicts with :data:`COLUMNS`): per surface one ``skate`` row, then its
        ``walk`` rows by speed.
    meta
        The sidecar: ``schema_version, locopower_version, created_utc, provisional, mass_kg,
        basal_power_w, g_mps2, surfaces, sim_params, settings``.
    history
        Every simulation run of the build (surface, mode, search phase, parameters, status,
        objective), empty for a table read from a file.
    """

    rows: tuple[dict[str, Any], ...]
    meta: dict[str, Any]
    history: tuple[dict[str, Any], ...] = ()

    @property
    def basal_power_w(self) -> float:
        """Basal power [W] (not included in ``power_w``)."""
        return float(self.meta["basal_power_w"])

    def to_dataframe(self) -> pd.DataFrame:
        """The table as a tidy DataFrame (columns :data:`COLUMNS`)."""
        import pandas as pd

        df = pd.DataFrame(list(self.rows), columns=list(COLUMNS))
        df["feasible"] = df["feasible"].astype(bool)
        df["reason"] = df["reason"].fillna("").astype(str)
        return df

    def history_dataframe(self) -> pd.DataFrame:
        """Every run of the build as a DataFrame."""
        import pandas as pd

        return pd.DataFrame(list(self.history))

    def row(self, surface: str, mode: str = "skate") -> dict[str, Any]:
        """The first row of ``surface`` and ``mode`` (the skate row, or the slowest walk row)."""
        for r in self.rows:
            if r["surface"] == surface and r["mode"] == mode:
                return dict(r)
        raise ConfigError(
            f"the mode table has no {mode!r} row for surface {surface!r}; surfaces: "
            f"{sorted({r['surface'] for r in self.rows})}."
        )

    def plot(self, ax=None):
        """Cost of transport versus speed per surface and mode, with and without the basal
        power (log-log)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
        df = self.to_dataframe()
        m, g = float(self.meta["mass_kg"]), float(self.meta["g_mps2"])
        df["cot_total"] = (df["power_w"] + self.basal_power_w) / (m * g * df["speed_mps"])
        infeasible = []
        for i, (surface, sub) in enumerate(df.groupby("surface", sort=False)):
            color = f"C{i}"
            walk = sub[(sub["mode"] == "walk") & sub["feasible"]]
            skate = sub[(sub["mode"] == "skate") & sub["feasible"]]
            if len(walk):
                ax.plot(walk["speed_mps"], walk["cot_total"], "o-", color=color,
                        label=f"{surface}: walk")  # fmt: skip
                ax.plot(walk["speed_mps"], walk["cost_of_transport"], "o:", color=color,
                        mfc="none", alpha=0.7)  # fmt: skip
            if len(skate):
                ax.plot(skate["speed_mps"], skate["cot_total"], "*", ms=13, color=color,
                        label=f"{surface}: skate (best gait)")  # fmt: skip
                ax.plot(skate["speed_mps"], skate["cost_of_transport"], "*", ms=13,
                        color=color, mfc="none", alpha=0.7)  # fmt: skip
            if not (sub[sub["mode"] == "skate"]["feasible"]).any():
                infeasible.append(str(surface))
        ax.plot([], [], "k-", label=f"filled: incl. basal {self.basal_power_w:g} W")
        ax.plot([], [], "k:", label="open: locomotion only")
        ax.set_xscale("log")
        ax.set_yscale("log")
        from locopower.plotstyle import plain_log_ticks

        for axis in (ax.xaxis, ax.yaxis):
            plain_log_ticks(axis)  # 0.2, 5, 10, not 2x10^-1
        ax.set_xlabel("speed [m/s]")
        ax.set_ylabel("cost of transport P / (m g v) [-]")
        title = "Cost of transport per mode and surface"
        if infeasible:
            title += f" (cannot skate: {', '.join(infeasible)})"
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=7, ncol=2)
        return ax

    def to_csv_frame(self) -> pd.DataFrame:
        """The DataFrame as written to CSV: ``feasible`` as ``true``/``false``."""
        df = self.to_dataframe()
        df["feasible"] = df["feasible"].map({True: "true", False: "false"})
        return df

    def write(self, out_dir: str | Path, *, parquet: bool = False) -> list[Path]:
        """Write ``mode_table.csv`` and its sidecar ``mode_table.json`` (and ``.parquet``) into
        ``out_dir`` (created); returns the paths written."""
        from locopower.jsonio import to_json
        from locopower.outdir import ensure_out_dir

        out = ensure_out_dir(out_dir, option="--out")
        paths = [out / f"{STEM}.csv", out / f"{STEM}.json"]
        self.to_csv_frame().to_csv(paths[0], index=False, float_format="%.10g")
        paths[1].write_text(to_json(self.meta) + "\n", encoding="utf-8")
        if parquet:
            paths.append(out / f"{STEM}.parquet")
            self.to_dataframe().to_parquet(paths[2], index=False)
        return paths


def _from_frame(df: pd.DataFrame, meta: dict[str, Any], source: str) -> ModeTable:
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        raise ConfigError(f"{source}: missing mode-table columns {missing}; expected {COLUMNS}.")
    feas = df["feasible"].map(
        lambda v: v if isinstance(v, bool) else str(v).strip().lower() == "true"
    )
    df = df.assign(feasible=feas.astype(bool), reason=df["reason"].fillna("").astype(str))
    rows = tuple(
        {c: (v.item() if hasattr(v, "item") else v) for c, v in zip(COLUMNS, rec, strict=True)}
        for rec in df[list(COLUMNS)].itertuples(index=False, name=None)
    )
    return ModeTable(rows=rows, meta=meta)


def read_mode_table(path: str | Path) -> ModeTable:
    """Read ``mode_table.csv`` (or ``.parquet``) and the sidecar ``mode_table.json`` beside it.

    Raises
    ------
    ConfigError
        When a file is missing or does not hold a mode table.
    """
    from locopower.fileio import read_json, read_table

    p = Path(path)
    side = p.with_suffix(".json")
    fix = "give a mode_table.csv written by `locopower mode-table` (with its mode_table.json)"
    df = read_table(p, "mode table", fix=fix, suffixes=(".csv", ".parquet"), error=ConfigError)
    meta = read_json(side, "mode table sidecar", fix=fix, error=ConfigError)
    if meta.get("schema_version") != SCHEMA_VERSION:
        raise ConfigError(
            f"mode table {side}: schema_version {meta.get('schema_version')!r}, expected "
            f"{SCHEMA_VERSION}; rebuild it with `locopower mode-table`."
        )
    return _from_frame(df, meta, str(p))


def shipped_mode_table() -> ModeTable:
    """The mode table shipped with the package (``locopower/data/mode_table.csv``)."""
    root = resources.files("locopower").joinpath("data")
    with resources.as_file(root.joinpath(f"{STEM}.csv")) as csv:
        return read_mode_table(csv)
