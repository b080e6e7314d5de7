"""Rows of different robots are never mixed in one resumable results file.

Every simulated row records the robot it ran (``robot_name``, ``robot_hash``; a design study's
rows also ``robot_base_hash``, the robot the designs start from). :func:`check_robot_rows`
refuses a results file holding rows of another robot before a sweep or an optimisation appends
to it, whatever ``--mixed-settings`` says (rows of two robots in one table would be compared as
if one robot made them).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from locopower.errors import ConfigError

if TYPE_CHECKING:
    from locopower.sim.robot import Robot


def stored_robots(path: str | Path) -> set[str]:
    """Hashes of the robots (the design base where recorded) of the rows stored in ``path``."""
    import pandas as pd

    p = Path(path)
    if not p.is_file() or p.stat().st_size == 0:
        return set()
    cols = pd.read_csv(p, nrows=0).columns
    use = [c for c in ("robot_hash", "robot_base_hash") if c in cols]
    if not use:
        return set()
    df = pd.read_csv(p, usecols=use, dtype=str)
    base = df["robot_base_hash"] if "robot_base_hash" in df else None
    hashes = df.get("robot_hash")
    out: set[str] = set()
    for i in range(len(df)):
        b = None if base is None else base.iloc[i]
        h = b if isinstance(b, str) and b else (None if hashes is None else hashes.iloc[i])
        if isinstance(h, str) and h:
            out.add(h)
    return out


def check_robot_rows(path: str | Path, robot: Robot) -> None:
    """Raise :class:`ConfigError` if ``path`` holds rows of a robot other than ``robot``."""
    others = sorted(stored_robots(path) - {robot.hash})
    if others:
        raise ConfigError(
            f"{path} holds rows of another robot (hash {', '.join(others[:3])}); this run's "
            f"robot is {robot.name} ({robot.hash}). Rows of different robots are never mixed "
            "in one results folder: use another --out, or the robot file those rows came from."
        )
