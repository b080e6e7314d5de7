"""A section's output folder: saves figures (PNG) with their data (CSV) and tables (CSV)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pandas as pd

from locopower.outdir import ensure_out_dir
from locopower.report.model import FigureOut, SectionResult, TableOut


class SectionWriter:
    """Collects one section's files under ``root/key/`` and builds its :class:`SectionResult`.

    Parameters
    ----------
    root
        The report folder (``index.html`` lives here).
    key, title
        Section identifier (folder name) and heading.
    """

    def __init__(self, root: Path, key: str, title: str) -> None:
        self.root = Path(root)
        self.key = key
        self.dir = self.root / key
        ensure_out_dir(self.dir, option="--out")
        self.result = SectionResult(key=key, title=title)
        self._t0 = time.perf_counter()

    def _rel(self, path: Path) -> str:
        return path.relative_to(self.root).as_posix()

    def text(self, paragraph: str) -> None:
        """Add a paragraph of plain text to the section summary."""
        self.result.summary.append(paragraph)

    def headline(self, text: str) -> None:
        """Set the section's one-line headline figure (shown in the report's summary table)."""
        self.result.headline = text

    def figure(
        self, fig: Any, name: str, caption: str, data: dict[str, pd.DataFrame] | pd.DataFrame
    ) -> FigureOut:
        """Save a Matplotlib figure as ``name.png`` and its data as ``name[_part].csv``."""
        import matplotlib.pyplot as plt

        image = self.dir / f"{name}.png"
        fig.savefig(image, dpi=110, bbox_inches="tight")
        plt.close(fig)
        frames = {"": data} if isinstance(data, pd.DataFrame) else data
        csvs = []
        for part, df in frames.items():
            if df is None or len(df) == 0:
                raise ValueError(f"figure {name!r}: data part {part!r} is empty")
            p = self.dir / (f"{name}_{part}.csv" if part else f"{name}.csv")
            df.to_csv(p, index=False)
            csvs.append(self._rel(p))
        out = FigureOut(image=self._rel(image), caption=caption, data=tuple(csvs))
        self.result.figures.append(out)
        return out

    def existing(self, image: Path, caption: str, data: tuple[Path, ...] = ()) -> FigureOut:
        """Register a PNG already written under this section's folder; its data defaults to the
        CSV of the same name beside it (the convention of the library's ``save_*`` helpers)."""
        image = Path(image)
        csvs = data or (image.with_suffix(".csv"),)
        for c in (image, *csvs):
            if not Path(c).is_file():
                raise FileNotFoundError(f"figure file {c} was not written")
        out = FigureOut(
            image=self._rel(image), caption=caption, data=tuple(self._rel(Path(c)) for c in csvs)
        )
        self.result.figures.append(out)
        return out

    def register_csv(self, path: Path) -> None:
        """Record a data file written by the section itself (kept by the cache check)."""
        self.result.data_files.append(self._rel(Path(path)))

    def table(self, df: pd.DataFrame, name: str, caption: str) -> TableOut:
        """Save a table as ``name.csv``; it is shown inline in the report."""
        if len(df) == 0:
            raise ValueError(f"table {name!r} is empty")
        p = self.dir / f"{name}.csv"
        df.to_csv(p, index=False)
        out = TableOut(csv=self._rel(p), caption=caption)
        self.result.tables.append(out)
        return out

    def finish(self, settings: dict[str, Any], mode: str = "") -> SectionResult:
        self.result.settings = settings
        self.result.mode = mode
        self.result.elapsed_s = time.perf_counter() - self._t0
        return self.result
