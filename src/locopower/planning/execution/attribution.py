"""Which edges carry the difference: residuals grouped by turn radius and by speed."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd


def turn_class(turn_radius_m: float, radii: np.ndarray | None = None) -> str:
    """The turn-radius group of an edge: ``straight``; with at most 6 distinct radii in the
    plan (a lattice planner's controls) one group per radius, ``turn 5.12 m``; else
    ``tight turn (< 2 m)``, ``turn 2-5 m``, ``gentle turn (> 5 m)``."""
    if not np.isfinite(turn_radius_m):
        return "straight"
    if radii is not None:
        distinct = np.unique(np.round(radii[np.isfinite(radii)], 3))
        if distinct.size <= 6:
            return f"turn {turn_radius_m:.3g} m"
    if turn_radius_m < 2.0:
        return "tight turn (< 2 m)"
    if turn_radius_m <= 5.0:
        return "turn 2-5 m"
    return "gentle turn (> 5 m)"


#: Columns of :func:`residual_groups`' table, in order.
GROUP_COLUMNS: tuple[str, ...] = (
    "by",
    "group",
    "edges",
    "predicted_energy_j",
    "measured_energy_j",
    "residual_pct",
    "excess_share_pct",
)


def residual_groups(c: pd.DataFrame) -> pd.DataFrame:
    """Residuals of the complete edges by turn class and by speed, with their share of the
    total energy difference."""
    if c["predicted_energy_j"].isna().all():
        return pd.DataFrame(columns=list(GROUP_COLUMNS))
    total = float(c["residual_j"].sum())
    rows = []
    keys = {
        "turn radius": c["turn_radius_m"].map(
            lambda r: turn_class(r, c["turn_radius_m"].to_numpy(float))
        ),
        "speed": c["speed_mps"].map(lambda v: f"{v:.3g} m/s"),
    }
    for by, key in keys.items():
        for g, sub in c.groupby(key, sort=True):
            pe, me = float(sub["predicted_energy_j"].sum()), float(sub["measured_energy_j"].sum())
            rows.append(
                {
                    "by": by,
                    "group": g,
                    "edges": len(sub),
                    "predicted_energy_j": pe,
                    "measured_energy_j": me,
                    "residual_pct": 100.0 * (me - pe) / pe if pe else math.nan,
                    "excess_share_pct": 100.0 * (me - pe) / total if total else math.nan,
                }
            )
    return pd.DataFrame(rows)
