"""The skating gait search of the mode table (one surface): a coarse grid, then a compass
(pattern) search from its best point (the method: :mod:`locopower.studies.mode_table`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["GAIT_NAMES", "SkateSearch"]

#: The skating gait parameters, in the order of a search key.
GAIT_NAMES = ("d0_m", "theta0_rad", "omega_radps", "phi_rad")


def _key(point: Mapping[str, float]) -> tuple[float, ...]:
    return tuple(round(float(point[k]), 12) for k in GAIT_NAMES)


class SkateSearch:
    """Coarse grid then compass search of one surface; advanced one batch at a time.

    ``cfg`` is the :class:`~locopower.studies.mode_table.ModeTableConfig` (its coarse axes,
    refine steps and halvings, budget, minimum speed and basal power); ``bounds`` the gait
    parameters' ``(low, high)`` by name. The caller runs :meth:`coarse`, then alternates
    :meth:`next_batch` / :meth:`record` / :meth:`after_batch` until ``done``.
    """

    def __init__(self, surface: str, cfg: Any, bounds: Mapping[str, tuple[float, float]]) -> None:
        self.surface, self.cfg, self.bounds = surface, cfg, bounds
        self.seen: dict[tuple[float, ...], dict[str, Any]] = {}
        self.best: dict[str, Any] | None = None
        self.steps = dict(cfg.refine_steps)
        self.halvings = 0
        self.iteration = 0
        self.done = False
        self.converged = False
        self.message = ""
        self._pending: list[dict[str, float]] | None = None
        self._centre_value = math.inf

    def coarse(self) -> list[dict[str, float]]:
        import itertools

        c = self.cfg
        axes = (c.coarse_d0_m, c.coarse_theta0_rad, c.coarse_omega_radps, c.coarse_phi_rad)
        pts = [dict(zip(GAIT_NAMES, p, strict=True)) for p in itertools.product(*axes)]
        return [p for p in pts if self._inside(p)]

    def _inside(self, p: Mapping[str, float]) -> bool:
        return all(lo - 1e-12 <= p[k] <= hi + 1e-12 for k, (lo, hi) in self.bounds.items())

    def objective(self, row: Mapping[str, Any]) -> float:
        """Energy per metre including the basal power [J/m]; ``inf`` when not feasible."""
        m = row.get("metrics", {})
        v = float(m.get("speed_mps", math.nan))
        p = float(m.get("power_e_w", math.nan))
        ok = row["status"] == "ok" and bool(m.get("steady_state")) and v >= self.cfg.min_speed_mps
        if not (ok and math.isfinite(p)):
            return math.inf
        return (p + self.cfg.basal_power_w) / v

    def record(self, point: dict[str, float], row: dict[str, Any], phase: str) -> None:
        row = {**row, "point": point, "phase": phase, "objective_j_per_m": self.objective(row)}
        self.seen[_key(point)] = row
        if self.best is None or row["objective_j_per_m"] < self.best["objective_j_per_m"]:
            self.best = row

    def next_batch(self) -> list[dict[str, float]]:
        """Compass neighbours still to run, or [] when the search has ended (sets ``done``)."""
        if self.done:
            return []
        if self.best is None or not math.isfinite(self.best["objective_j_per_m"]):
            self.done, self.message = True, "no feasible point in the coarse grid"
            return []
        while True:
            if all(s <= 0 for s in self.steps.values()):
                self.done, self.converged = True, True
                self.message = "no parameter left to refine (all steps 0)"
                return []
            centre = self.best["point"]
            cands = []
            for k, s in self.steps.items():
                for sign in (1.0, -1.0):
                    if s > 0:
                        p = dict(centre)
                        p[k] = centre[k] + sign * s
                        if self._inside(p):
                            cands.append(p)
            todo = [p for p in cands if _key(p) not in self.seen]
            self._centre_value = self.best["objective_j_per_m"]
            if todo:
                if len(self.seen) + len(todo) > self.cfg.max_skate_evals:
                    self.done = True
                    self.message = (
                        f"stopped: max_skate_evals={self.cfg.max_skate_evals} reached after "
                        f"{self.iteration} compass iterations ({self.halvings} halvings)"
                    )
                    return []
                self.iteration += 1
                self._pending = cands
                return todo
            self._pending = None
            # every neighbour already known: judge this iteration at once
            if not self._judge(cands):
                return []

    def _judge(self, cands: Sequence[dict[str, float]]) -> bool:
        """After the neighbours ran: move (True), or halve / finish (False when finished)."""
        better = [self.seen[_key(p)] for p in cands if _key(p) in self.seen]
        better = [r for r in better if r["objective_j_per_m"] < self._centre_value]
        if better:
            return True  # self.best already moved in record()
        if self.halvings >= self.cfg.refine_halvings:
            self.done, self.converged = True, True
            self.message = (
                "converged: no neighbour better at steps "
                + ", ".join(f"{k} {v:.4g}" for k, v in self.steps.items() if v > 0)
                + f" after {self.iteration} compass iterations ({self.halvings} halvings)"
            )
            return False
        self.halvings += 1
        self.steps = {k: v / 2 for k, v in self.steps.items()}
        return True

    def after_batch(self) -> None:
        """Judge the iteration whose neighbours just ran (if one did)."""
        if self._pending is not None and not self.done:
            self._judge(self._pending)
        self._pending = None
