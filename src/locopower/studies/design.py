"""Design studies with the gait re-optimised per design (``optimize --per-design``).

For each design (a combination of robot design parameters, :mod:`locopower.sim.design`) the
gait is optimised as by :func:`locopower.studies.optimize.optimize`, the design values held
fixed; every evaluation goes to one resumable results file. The result is one row per design:
the design values, the best gait, its metric and metrics, or the reason it has none.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import pandas as pd

from locopower.errors import LocopowerError
from locopower.studies.optimize import OptimizeConfig, optimize
from locopower.studies.run_settings import RunSettings
from locopower.studies.sweep import PointFunction


@dataclass(frozen=True)
class DesignStudyResult:
    """One row per design: its parameters, the optimum gait and metrics (or the error).

    Attributes
    ----------
    design_names
        The design parameters, in axis order.
    metric
        The minimised specific resistance.
    rows
        Per design: the design values, ``best_<gait parameter>``, ``metric_value``, the best
        run's ``speed_mps, eps_wh, eps_j, eps_e, robot_hash``, ``n_evals``, ``converged`` and
        ``error`` (empty when an optimum was found).
    """

    design_names: tuple[str, ...]
    metric: str
    rows: tuple[dict[str, Any], ...]

    def to_dataframe(self) -> pd.DataFrame:
        """The per-design table."""
        return pd.DataFrame(list(self.rows))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {"design": list(self.design_names), "metric": self.metric, "rows": list(self.rows)}

    def plot(self, ax=None):
        """The optimum metric versus the first design parameter (one line per value of a
        second one, if any)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(5.5, 3.5))
        df = self.to_dataframe()
        x = self.design_names[0]
        groups = [(None, df)] if len(self.design_names) < 2 else df.groupby(self.design_names[1])
        for key, g in groups:
            g = g.sort_values(x)
            label = None if key is None else f"{self.design_names[1]} = {key:.4g}"
            ax.plot(g[x], g["metric_value"], "o-", label=label)
        ax.set_xlabel(x)
        ax.set_ylabel(f"optimum {self.metric}")
        ax.set_title(f"{self.metric} with the gait optimised per design")
        if len(self.design_names) > 1:
            ax.legend(fontsize=8)
        return ax


def optimize_per_design(
    fn: PointFunction,
    config: OptimizeConfig,
    designs: Sequence[Mapping[str, float]],
    run: RunSettings | None = None,
) -> DesignStudyResult:
    """Optimise the gait of ``config`` once per design (its values added to ``fixed``).

    Parameters
    ----------
    fn
        A design point function (:func:`locopower.studies.presets.point_function` with
        ``design=True``).
    config
        Gait bounds, fixed gait parameters, metric, method and budget (per design).
    designs
        The designs, each ``{design parameter: value}``.
    run
        Run settings shared by every design (one results file: resumable).
    """
    run = RunSettings() if run is None else run
    names = tuple(designs[0]) if designs else ()
    rows: list[dict[str, Any]] = []
    for design in designs:
        cfg = replace(config, fixed={**dict(config.fixed or {}), **dict(design)})
        row: dict[str, Any] = dict(design)
        try:
            res = optimize(fn, cfg, run)
        except LocopowerError as exc:
            rows.append({**row, "metric_value": math.nan, "error": str(exc)})
            continue
        row.update({f"best_{k}": v for k, v in res.best_point.items() if k not in design})
        row["metric_value"] = res.best_value
        m = res.best_row
        for k in ("speed_mps", "eps_wh", "eps_j", "eps_e", "robot_hash"):
            row[k] = m.get(k)
        row.update(n_evals=res.n_evals, converged=res.converged, error="")
        rows.append(row)
    return DesignStudyResult(design_names=names, metric=config.metric, rows=tuple(rows))
