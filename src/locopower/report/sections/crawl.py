"""Roller-Walker study 5: the crawl gait (wheels as soles) and its ratio to skating."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from locopower.report.model import ReportSettings
from locopower.report.sections._sweeps import sweep
from locopower.report.writer import SectionWriter

KEY = "crawl"
TITLE = "Roller-Walker: crawl gait versus skating (study 5)"
CODE = ("locopower.sim", "locopower.studies")
DEPENDS = ("skating_map",)

_SPEEDS = {
    "fast": np.array([0.06]),
    "default": np.linspace(0.01, 0.12, 12),
    "full": np.linspace(0.01, 0.12, 23),
}
_DURATION_S = {"fast": None, "default": None, "full": None}


def params(settings: ReportSettings) -> dict[str, Any]:
    return {
        "speed_mps": [round(float(v), 6) for v in _SPEEDS[settings.mode]],
        "duration_s": _DURATION_S[settings.mode] or "simulation default",
        "gait": "duty factor 0.75, step 0.18 m, height 0.05 m",
    }


def _skating_optima(w: SectionWriter) -> dict[str, float]:
    """Skating optima of eps_e and eps_j from the map section (metrics without one are absent)."""
    optima = pd.read_csv(w.root / "skating_map" / "optima.csv")
    if "value" not in optima:
        return {}
    found = optima.dropna(subset=["value"]).set_index("metric")["value"]
    return {m: float(found[m]) for m in ("eps_e", "eps_j") if m in found.index}


def run(w: SectionWriter, settings: ReportSettings) -> None:
    import matplotlib.pyplot as plt

    result = sweep(
        w,
        settings,
        "crawl",
        {"speed_mps": _SPEEDS[settings.mode]},
        gait="crawl",
        duration_s=_DURATION_S[settings.mode],
    )
    # The sweep's parameter column speed_mps is the commanded speed; the run's achieved speed
    # comes back as measured_speed_mps.
    df = result.to_dataframe()
    df["commanded_speed_mps"] = df["speed_mps"]
    df["speed_mps"] = df["measured_speed_mps"]
    df["valid"] = (df["status"] == "ok") & ~df["fell"].fillna(True).astype(bool)
    df["valid"] &= ~df["margin_lost"].fillna(True).astype(bool)
    skating = _skating_optima(w)
    for m, value in skating.items():
        df[f"{m}_over_skating_optimum"] = df[m] / value
    drives = [f"{q}_{j}" for j in ("yaw", "hip", "knee")
              for q in ("power_e", "i2r_share")]  # fmt: skip
    drives = [d + "_w" if d.startswith("power") else d for d in drives]
    cols = [c for c in ("commanded_speed_mps", "speed_mps", "period_s", "eps_j", "eps_e",
                        "eps_e_over_skating_optimum", "eps_j_over_skating_optimum",
                        "power_e_w", *drives, "i2r_share", "gear_model",
                        "stability_margin_min_m", "fell", "valid", "steady_state", "status")
            if c in df]  # fmt: skip
    table = df[cols]
    w.table(table, "crawl", "Crawl gait at each commanded speed")
    valid = table[table["valid"]]
    fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
    ax.plot(valid["speed_mps"], valid["eps_e"], "o-", label="epsilon_e (electrical)")
    ax.plot(valid["speed_mps"], valid["eps_j"], "s--", label="epsilon_j (joint mechanical)")
    if "eps_e" in skating:
        ax.axhline(skating["eps_e"], color="k", lw=0.8, ls=":", label="skating optimum epsilon_e")
    ax.set_xlabel("achieved speed [m/s]")
    ax.set_ylabel("specific resistance [-]")
    ax.set_yscale("log")
    ax.set_title("Crawl gait: specific resistance versus speed")
    ax.legend()
    w.figure(fig, "crawl_eps_vs_speed", "Crawl gait specific resistance versus speed (valid "
             "runs only: no fall, positive static stability margin).", table)  # fmt: skip
    bad = table[~table["valid"]]
    w.text(
        f"{len(valid)} of {len(table)} crawl runs were statically stable throughout"
        + (
            f"; not valid (fell or lost the margin, never averaged): "
            f"{', '.join(f'{v:.3g} m/s' for v in bad['commanded_speed_mps'])}"
            if len(bad)
            else ""
        )
        + "."
    )
    if "power_e_hip_w" in valid and len(valid):
        mid = valid.iloc[len(valid) // 2]
        parts = ", ".join(
            f"{j} {mid[f'power_e_{j}_w']:.0f} W (I^2 R {100 * mid[f'i2r_share_{j}']:.0f} %)"
            for j in ("yaw", "hip", "knee")
        )
        w.text(
            f"Electrical power by joint type at {mid['speed_mps']:.3g} m/s "
            f"({mid.get('gear_model', '')} gear model): {parts}; total "
            f"{mid['power_e_w']:.0f} W."
        )
    if "eps_e_over_skating_optimum" in valid and len(valid):
        r = valid["eps_e_over_skating_optimum"]
        w.text(f"The crawl's epsilon_e is {r.min():.1f}-{r.max():.1f} times the skating optimum.")
