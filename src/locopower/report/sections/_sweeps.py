"""Shared helper of the simulation sections: run a resumable sweep inside a section folder."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from locopower.report.model import ReportSettings
from locopower.report.writer import SectionWriter


def sweep(
    w: SectionWriter,
    settings: ReportSettings,
    name: str,
    axes: Mapping[str, Sequence[float]],
    *,
    gait: str = "skating",
    duration_s: float | None = None,
) -> Any:
    """Run (or resume) the sweep ``name`` over the Cartesian product of ``axes``.

    Rows go to ``<section>/<name>_runs.csv`` as they finish, so an interrupted report resumes
    where it stopped; rows of an older simulation code (different source hash) are not reused.
    Returns the :class:`~locopower.studies.results.SweepResult`.
    """
    from locopower.report.builder import code_hash
    from locopower.studies.grid import ParameterGrid
    from locopower.studies.presets import point_function
    from locopower.studies.run_settings import RunSettings
    from locopower.studies.sweep import run_sweep

    grid = ParameterGrid({k: tuple(float(v) for v in vs) for k, vs in axes.items()})
    result = run_sweep(
        grid,
        point_function(gait, params=settings.sim_params, robot=settings.robot),
        RunSettings(
            out_path=w.dir / f"{name}_runs.csv",
            workers=settings.workers,
            duration_s=duration_s,
            seed=settings.seed,
            settings={"gait": gait, "sim_code": code_hash(("locopower.sim",))},
            progress=settings.progress,
        ),
    )
    w.register_csv(w.dir / f"{name}_runs.csv")
    return result


def save_sweep_figures(w: SectionWriter, result: Any, prefix: str, caption: str) -> None:
    """The sweep's own figures (heat maps for 2-D, lines for 1-D), registered with their CSV."""
    paths = result.save_figures(w.dir, prefix=prefix)
    for png in (p for p in paths if p.suffix == ".png"):
        w.existing(png, caption)
