"""The leg-wheel robot's mode table, read as data (schema: :data:`COLUMNS` and the sidecar below).

The table is built from the MuJoCo simulation by ``locopower mode-table`` (``studies/``); the
planner only reads it: a tidy CSV (one row per surface, mode and speed point) and a JSON
sidecar (mass, basal power, surfaces, how it was built). This module uses the standard library's
``csv`` and ``json`` only (no pandas: ``locopower plan`` stays light) and never imports
:mod:`locopower.sim` or :mod:`locopower.studies`.

Power of a mode on a surface = ``power_w`` (locomotion, from the table) + ``basal_power_w`` (the
sidecar: drivers and computers, drawn whatever the robot does); energy is its integral over time.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from locopower.energetics import STANDARD_GRAVITY_MPS2
from locopower.errors import ConfigError, DataError
from locopower.plausibility import MAX_POWER_W, MAX_SPEED_MPS

MODES: tuple[str, ...] = ("walk", "skate")
#: Range of each number of a row: (low, high, unit). A speed below 0.1 mm/s or above any
#: robot's (:data:`locopower.plausibility.MAX_SPEED_MPS`) is a unit slip or junk, and would make
#: the planner's step counts explode (1e-300 m/s, 1e9 m/s).
_RANGES: dict[str, tuple[float, float, str]] = {
    "speed_mps": (1e-4, MAX_SPEED_MPS, "m/s"),
    "power_w": (0.0, MAX_POWER_W, "W"),
    "cost_of_transport": (0.0, 1e4, ""),
}
#: Columns every table has (the contract's schema).
COLUMNS: tuple[str, ...] = (
    "surface", "mode", "feasible", "speed_mps", "power_w", "cost_of_transport", "d0_m",
    "theta0_rad", "omega_radps", "phi_rad", "crawl_period_s", "reason",
)  # fmt: skip
#: How a walking operating point is chosen among a surface's feasible walk rows.
WALK_CHOICES: tuple[str, ...] = ("min-energy", "fastest", "slowest")


@dataclass(frozen=True)
class ModeRow:
    """One row of the table: a mode at one operating point on one surface.

    ``speed_mps`` [m/s] and ``power_w`` [W] (locomotion only, basal excluded) are NaN when
    ``feasible`` is false; ``reason`` then says why.
    """

    surface: str
    mode: str
    feasible: bool
    speed_mps: float
    power_w: float
    cost_of_transport: float
    reason: str = ""

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise DataError(f"mode table row mode={self.mode!r} must be one of {MODES}.")
        finite = math.isfinite(self.speed_mps) and math.isfinite(self.power_w)
        if self.feasible and not (finite and self.speed_mps > 0 and self.power_w >= 0):
            raise DataError(
                f"mode table row ({self.surface}, {self.mode}) is feasible but has speed_mps="
                f"{self.speed_mps!r} (must be a finite speed > 0 m/s) and power_w="
                f"{self.power_w!r} (a finite power >= 0 W); a mode the robot cannot use is a "
                "row with feasible=false and its reason."
            )


@dataclass(frozen=True)
class OperatingPoint:
    """The speed [m/s] and total power [W] (table power + basal) the planner uses for a mode
    on a surface."""

    surface: str
    mode: str
    speed_mps: float
    power_w: float  # locomotion, from the table
    basal_power_w: float

    @property
    def total_power_w(self) -> float:
        """``power_w + basal_power_w`` [W]."""
        return self.power_w + self.basal_power_w

    @property
    def energy_per_metre_j(self) -> float:
        """``(power_w + basal_power_w) / speed_mps`` [J/m]."""
        return self.total_power_w / self.speed_mps


@dataclass(frozen=True)
class ModeTable:
    """The rows of a mode table and its sidecar.

    Parameters
    ----------
    rows
        All rows (feasible or not).
    mass_kg, basal_power_w, g_mps2
        Robot mass [kg], basal power [W], gravity [m/s^2] from the sidecar.
    surfaces
        Surface names -> their sidecar entry (rolling resistance, lateral friction, description).
    provisional
        True for a hand-written stand-in table, not built from the simulation.
    source
        The CSV file it was read from.
    note
        The sidecar's ``source`` note (how the numbers were made).
    """

    rows: tuple[ModeRow, ...]
    mass_kg: float
    basal_power_w: float
    g_mps2: float = STANDARD_GRAVITY_MPS2
    surfaces: dict = field(default_factory=dict)
    provisional: bool = False
    source: str = ""
    note: str = ""

    def __post_init__(self) -> None:
        if not (self.basal_power_w >= 0 and math.isfinite(self.basal_power_w)):
            raise DataError(f"mode table basal_power_w={self.basal_power_w!r} must be >= 0 W.")
        if not (self.mass_kg > 0):
            raise DataError(f"mode table mass_kg={self.mass_kg!r} must be > 0 kg.")
        names = self.surface_names
        if not names:
            raise DataError(f"mode table {self.source}: no rows.")
        for s in names:
            for mode in MODES:
                if not any(r.surface == s and r.mode == mode for r in self.rows):
                    raise DataError(
                        f"mode table {self.source}: surface {s!r} has no {mode!r} row; every "
                        "surface needs a skate row and walk rows (infeasible rows allowed)."
                    )

    @property
    def surface_names(self) -> tuple[str, ...]:
        """Surfaces in table order."""
        return tuple(dict.fromkeys(r.surface for r in self.rows))

    def check_surface(self, name: str, what: str = "surface") -> str:
        """``name`` if the table has it, else a :class:`ConfigError` listing the table's."""
        if name not in self.surface_names:
            raise ConfigError(
                f"{what} {name!r} is not in the mode table ({self.source}); its surfaces are "
                f"{', '.join(self.surface_names)}. Use one of them (or a table that has it)."
            )
        return name

    def operating_point(
        self, surface: str, mode: str, walk: str = "min-energy"
    ) -> OperatingPoint | None:
        """The point the planner uses for ``mode`` on ``surface``; ``None`` where infeasible.

        skate: the table's one skate row (the best gait found). walk: among the feasible walk
        rows, the one with the least energy per metre including basal power (``"min-energy"``,
        the default: with a large basal power that is usually the fastest crawl), the fastest
        or the slowest.
        """
        self.check_surface(surface)
        if walk not in WALK_CHOICES:
            raise ConfigError(f"walk={walk!r} must be one of {WALK_CHOICES}.")
        rows = [r for r in self.rows if r.surface == surface and r.mode == mode and r.feasible]
        if not rows:
            return None
        b = self.basal_power_w
        if mode == "skate" or walk == "min-energy":
            best = min(rows, key=lambda r: ((r.power_w + b) / r.speed_mps, -r.speed_mps))
        elif walk == "fastest":
            best = max(rows, key=lambda r: r.speed_mps)
        else:
            best = min(rows, key=lambda r: r.speed_mps)
        return OperatingPoint(surface, mode, best.speed_mps, best.power_w, b)

    def reason(self, surface: str, mode: str) -> str:
        """Why ``mode`` is impossible on ``surface`` ('' when some row is feasible)."""
        rows = [r for r in self.rows if r.surface == surface and r.mode == mode]
        if any(r.feasible for r in rows):
            return ""
        return "; ".join(dict.fromkeys(r.reason for r in rows if r.reason)) or "infeasible"

    @classmethod
    def load(cls, csv_path: str | Path | None = None) -> ModeTable:
        """Read ``csv_path`` and its sidecar (same name, ``.json``); default: the shipped table
        ``locopower/data/mode_table.csv``."""
        if csv_path is None:
            base = resources.files("locopower") / "data"
            path = Path(str(base / "mode_table.csv"))
        else:
            path = Path(csv_path)
        if not path.is_file():
            raise ConfigError(
                f"mode table {str(path)!r} does not exist; give the CSV written by "
                "`locopower mode-table --out DIR` (its .json sidecar beside it)."
            )
        side = path.with_suffix(".json")
        if not side.is_file():
            raise ConfigError(
                f"mode table {str(path)!r} has no sidecar {side.name} beside it (mass_kg, "
                "basal_power_w, surfaces); write both with `locopower mode-table --out DIR`."
            )
        from locopower.fileio import MAX_TABLE_BYTES, read_json, read_text
        from locopower.numbers import check_number

        fix = "write both files with `locopower mode-table --out DIR`"
        meta = read_json(side, "mode table sidecar", fix=fix)
        text = read_text(path, "mode table", fix=fix, max_bytes=MAX_TABLE_BYTES)
        try:
            raw = list(csv.DictReader(io.StringIO(text, newline="")))
        except csv.Error as exc:
            raise DataError(
                f"mode table {str(path)!r} is not a readable CSV ({exc}); {fix}."
            ) from None
        rows = tuple(_row(r, path, i) for i, r in enumerate(raw))
        where = f"mode table sidecar {side}: "
        for key in ("mass_kg", "basal_power_w"):
            if key not in meta:
                raise DataError(f"mode table sidecar {side} lacks the key {key!r}; {fix}.")
        provisional = meta.get("provisional", False)
        if not isinstance(provisional, bool):
            raise DataError(f"{where}provisional={provisional!r} must be true or false.")
        surfaces = meta.get("surfaces", {})
        if not isinstance(surfaces, dict):
            raise DataError(f"{where}surfaces must be an object of surface entries.")
        return cls(
            rows=rows,
            mass_kg=check_number(
                meta["mass_kg"], "mass_kg", low=0.01, high=1e4, unit="kg", where=where,
                error=DataError,
            ),
            basal_power_w=check_number(
                meta["basal_power_w"], "basal_power_w", low=0, high=MAX_POWER_W, unit="W",
                where=where, error=DataError,
            ),
            g_mps2=check_number(
                meta.get("g_mps2", STANDARD_GRAVITY_MPS2), "g_mps2", low=0.1, high=100,
                unit="m/s^2", where=where, error=DataError,
            ),
            surfaces=dict(surfaces),
            provisional=provisional,
            source=str(path),
            note=str(meta.get("source", "")),
        )  # fmt: skip


def _row(r: dict, path: Path, i: int) -> ModeRow:
    missing = [c for c in ("surface", "mode", "feasible", "speed_mps", "power_w") if c not in r]
    if missing:
        raise DataError(f"mode table {path} lacks the columns {missing} (schema: {COLUMNS}).")
    feas = str(r["feasible"]).strip().lower()
    if feas not in ("true", "false", "1", "0"):
        raise DataError(f"mode table {path} row {i + 2}: feasible={r['feasible']!r} (true/false).")

    def num(key: str) -> float:
        v = (r.get(key) or "").strip()
        if v.lower() in ("", "nan", "none"):
            return math.nan
        from locopower.numbers import check_number

        low, high, unit = _RANGES[key]
        return check_number(
            v, key, low=low, high=high, unit=unit, where=f"mode table {path} row {i + 2}: ",
            fix="Rebuild it with `locopower mode-table`.", error=DataError,
        )  # fmt: skip

    return ModeRow(
        surface=str(r["surface"]).strip(),
        mode=str(r["mode"]).strip(),
        feasible=feas in ("true", "1"),
        speed_mps=num("speed_mps"),
        power_w=num("power_w"),
        cost_of_transport=num("cost_of_transport"),
        reason=str(r.get("reason") or "").strip(),
    )
