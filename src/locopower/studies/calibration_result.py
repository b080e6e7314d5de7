"""The result object of the calibration (:mod:`.calibration`): fitted parameters, their
uncertainty, the per-run residuals, its JSON parameter file and its plot."""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower.sim.params import SimParams

__all__ = ["CalibrationResult"]


@dataclass(frozen=True)
class CalibrationResult:
    """Fitted parameters, their uncertainty, and the per-run residuals.

    Attributes
    ----------
    params
        The calibrated :class:`~locopower.sim.params.SimParams` (start values for the rest).
    fitted
        Fitted value of each parameter, by name.
    rel_std
        Relative standard deviation of each fitted value (linearised; NaN if not identifiable).
    identifiable
        Whether the data determine each parameter.
    runs
        One row per measured run: measured and simulated speed [m/s] and net power [W], their
        residuals (simulated - measured) absolute and in sigmas.
    dof
        Residuals minus fitted parameters (0: exactly determined).
    n_evals, converged, message
        Simulations of the whole data set, solver verdict and its message.
    notes
        Plain-language statements about the fit (assumed sigmas, determinacy, identifiability).
    settings
        What produced the fit (file, sigmas, duration, start parameters).
    """

    params: SimParams
    fitted: dict[str, float]
    rel_std: dict[str, float]
    identifiable: dict[str, bool]
    runs: pd.DataFrame
    dof: int
    n_evals: int
    converged: bool
    message: str
    notes: tuple[str, ...] = ()
    settings: dict[str, Any] = field(default_factory=dict)

    def to_dataframe(self) -> pd.DataFrame:
        """The per-run table (measured, simulated, residuals)."""
        return self.runs.copy()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (the parameter-file format of :meth:`write_params_file`)."""
        return {
            "params": self.params.to_dict(),
            "fit": {
                "fitted": self.fitted,
                "rel_std": self.rel_std,
                "identifiable": self.identifiable,
                "dof": self.dof,
                "n_evals": self.n_evals,
                "converged": self.converged,
                "message": self.message,
                "notes": list(self.notes),
                "runs": self.runs.to_dict(orient="records"),
            },
            "provenance": {
                **self.settings,
                "created_utc": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
            },
        }

    def write_params_file(self, path: str | Path) -> Path:
        """Write the parameter file that ``--params FILE`` reads (with the fit's provenance)."""
        from locopower.jsonio import to_json

        p = Path(path)
        p.write_text(to_json(self.to_dict()) + "\n", encoding="utf-8")
        return p

    def plot(self, ax=None):
        """Measured versus simulated speed and net power of every run (relative to measured)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 3.5))
        n = len(self.runs)
        x = np.arange(n)
        speed_ratio = self.runs["speed_sim_mps"] / self.runs["speed_meas_mps"]
        ax.bar(x - 0.2, speed_ratio, 0.4, label="speed")
        ax.bar(
            x + 0.2, self.runs["power_sim_w"] / self.runs["power_meas_w"], 0.4, label="net power"
        )
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_xticks(x, [f"run {i}" for i in range(n)])
        ax.set_ylabel("simulated / measured")
        ax.set_title("calibration: " + ", ".join(f"{k}={v:.3g}" for k, v in self.fitted.items()))
        ax.legend(fontsize=8)
        return ax
