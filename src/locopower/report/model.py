"""Plain data the report sections return: figures, tables and section results."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

from locopower.errors import ConfigError

Mode = Literal["fast", "default", "full"]
MODES: tuple[str, ...] = ("fast", "default", "full")


@dataclass(frozen=True)
class ReportSettings:
    """How much work the report does.

    Parameters
    ----------
    mode
        ``"default"`` (coarse grids, under 10 minutes on 2 cores), ``"full"`` (the original
        resolution) or ``"fast"`` (tiny grids and short runs, for tests).
    seed
        Seed for everything random (synthetic logs, splits).
    workers
        Worker processes for the simulation studies (``None``: one per core).
    progress
        Show progress bars of long sweeps on stderr (no effect on results or caching).
    sim_params
        Simulation parameters of every Roller-Walker run
        (:class:`locopower.sim.params.SimParams`; ``None``: the built-in calibrated defaults).
    robot
        The simulated robot (:class:`locopower.sim.robot.Robot`; ``None``: the built-in
        Roller-Walker); part of every section's cache key.
    """

    mode: Mode = "default"
    seed: int = 0
    workers: int | None = None
    progress: bool = False
    sim_params: Any = None
    robot: Any = None

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ConfigError(f"report mode={self.mode!r} is not one of {', '.join(MODES)}.")
        if self.workers is not None and self.workers < 1:
            raise ConfigError(f"workers={self.workers} must be >= 1 (or None for one per core).")
        if self.workers is not None:
            from locopower.studies.executors import check_executor_options

            check_executor_options(workers=self.workers, scheduler=None)  # capped, up front


@dataclass(frozen=True)
class FigureOut:
    """A figure written by a section: the image and the CSV files of its data (relative paths)."""

    image: str
    caption: str
    data: tuple[str, ...]


@dataclass(frozen=True)
class TableOut:
    """A table written by a section as CSV (relative path), shown inline in the report."""

    csv: str
    caption: str


@dataclass
class SectionResult:
    """What one section produced; serialised in the cache so unchanged sections are reused."""

    key: str
    title: str
    summary: list[str] = field(default_factory=list)  # paragraphs (plain text, escaped on output)
    figures: list[FigureOut] = field(default_factory=list)
    tables: list[TableOut] = field(default_factory=list)
    data_files: list[str] = field(default_factory=list)  # other CSVs (e.g. raw sweep rows)
    settings: dict[str, Any] = field(default_factory=dict)  # the settings that produced it
    elapsed_s: float = 0.0
    cached: bool = False
    headline: str = ""  # one line for the summary table at the top of the report
    mode: str = ""  # the report mode it was computed in (fast, default, full)
    recreates: str = ""  # the paper's figure or table the section re-creates (module RECREATES)

    def files(self) -> list[str]:
        out = [f.image for f in self.figures] + [t.csv for t in self.tables] + self.data_files
        for f in self.figures:
            out.extend(f.data)
        return out

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SectionResult:
        d = dict(d)
        d["figures"] = [
            FigureOut(d2["image"], d2["caption"], tuple(d2["data"])) for d2 in d["figures"]
        ]
        d["tables"] = [TableOut(**t) for t in d["tables"]]
        return cls(**d)

    def all_exist(self, root: Path) -> bool:
        return all((root / f).is_file() for f in self.files())
