"""A plan as a command schedule a robot can execute, and its files.

A :class:`CommandSchedule` holds, per edge of a plan, the start time, duration and controls
(XRL: gait frequency ``f_hz``, ``turn_gain``, ``turn_dir``; other robots: their own control
names), the predicted pose at the start and end of the edge, speed, power and cumulative
energy; plus the dense predicted path (every state the planner propagated, with its time) for
cross-track errors, and a metadata mapping (scenario, robot, cost, the power model with its
held-out error).

Files in a plan folder (``locopower plan ... --out DIR``):

``schedule.csv``
    one row per edge: ``edge, start_time_s, duration_s, end_time_s, <controls>, x_m, y_m,
    yaw_rad`` (start pose), ``end_x_m, end_y_m, end_yaw_rad, speed_mps, yaw_rate_rps,
    turn_radius_m, distance_m, power_w, energy_j, energy_to_end_j`` (XRL: also
    ``left_power_w, right_power_w``). Robots without a power model leave the power and energy
    columns empty.
``schedule_path.csv``
    the dense predicted path: ``time_s, x_m, y_m, yaw_rad, edge``.
``schedule.json``
    the metadata (``format: locopower.command-schedule``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from locopower.errors import ConfigError, DataError

FORMAT = "locopower.command-schedule"
FORMAT_VERSION = 1
SCHEDULE_CSV = "schedule.csv"
PATH_CSV = "schedule_path.csv"
META_JSON = "schedule.json"
#: Columns every schedule has (controls come from the robot's control names).
POSE_COLUMNS = ("x_m", "y_m", "yaw_rad")
EDGE_COLUMNS = (
    "edge",
    "start_time_s",
    "duration_s",
    "end_time_s",
    "x_m",
    "y_m",
    "yaw_rad",
    "end_x_m",
    "end_y_m",
    "end_yaw_rad",
    "speed_mps",
    "yaw_rate_rps",
    "turn_radius_m",
    "distance_m",
    "power_w",
    "energy_j",
    "energy_to_end_j",
)


@dataclass(frozen=True, eq=False)
class CommandSchedule:
    """A plan as per-edge commands with predictions.

    Attributes
    ----------
    edges
        One row per edge (columns in the module docstring), shape (N, ...).
    path
        Dense predicted path ``time_s, x_m, y_m, yaw_rad, edge``, shape (K, 5).
    meta
        ``scenario``, ``scenario_source``, ``robot``, ``cost``, ``status``, ``control_names``,
        ``goal`` (``center``, ``radius``), ``model`` (the XRL model file content or ``None``),
        ``straight``.
    """

    edges: pd.DataFrame
    path: pd.DataFrame
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        missing = [c for c in EDGE_COLUMNS if c not in self.edges.columns]
        if missing:
            raise DataError(f"schedule lacks column(s) {', '.join(missing)}.")
        if len(self.edges) == 0:
            raise DataError(
                "schedule has no edges (the plan found no path); plan again with a reachable "
                "goal before checking a run against it."
            )

    @property
    def control_names(self) -> tuple[str, ...]:
        return tuple(self.meta.get("control_names", ()))

    @property
    def n_edges(self) -> int:
        return len(self.edges)

    @property
    def duration_s(self) -> float:
        return float(self.edges["end_time_s"].iloc[-1])

    @property
    def has_energy(self) -> bool:
        """Whether the plan predicts power and energy (a robot with a power model)."""
        return bool(np.isfinite(self.edges["power_w"].to_numpy(float)).all())

    @property
    def energy_j(self) -> float | None:
        return float(self.edges["energy_j"].sum()) if self.has_energy else None

    @property
    def distance_m(self) -> float:
        return float(self.edges["distance_m"].sum())

    @property
    def controls(self) -> np.ndarray:
        """(N, m) controls in :attr:`control_names` order."""
        return self.edges[list(self.control_names)].to_numpy(float)

    @property
    def model(self):
        """The XRL power model the plan was made with (``None`` for other robots)."""
        from locopower.xrl.model import XrlModel

        d = self.meta.get("model")
        return None if d is None else XrlModel.from_dict(d)

    def vertex_times_s(self) -> np.ndarray:
        """(N + 1,) predicted time [s] at each vertex."""
        t = self.edges["start_time_s"].to_numpy(float)
        return np.append(t, self.duration_s)

    def vertex_poses(self) -> np.ndarray:
        """(N + 1, 3) predicted pose ``(x_m, y_m, yaw_rad)`` at each vertex."""
        start = self.edges[list(POSE_COLUMNS)].to_numpy(float)
        end = self.edges[["end_x_m", "end_y_m", "end_yaw_rad"]].to_numpy(float)[-1:]
        return np.vstack([start, end])

    def to_dataframe(self) -> pd.DataFrame:
        return self.edges.copy()

    def write(self, out_dir: str | Path) -> list[str]:
        """Write ``schedule.csv``, ``schedule_path.csv`` and ``schedule.json``; return paths."""
        from locopower.jsonio import to_json
        from locopower.outdir import ensure_out_dir

        out = ensure_out_dir(out_dir, option="--out")
        files = [out / SCHEDULE_CSV, out / PATH_CSV, out / META_JSON]
        self.edges.to_csv(files[0], index=False, float_format="%.12g")
        self.path.to_csv(files[1], index=False, float_format="%.12g")
        files[2].write_text(
            to_json({"format": FORMAT, "format_version": FORMAT_VERSION, **self.meta}) + "\n"
        )
        return [str(f) for f in files]

    def plot(self, ax=None, **line_kw):
        """The predicted path on the map's axes (no world drawn)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 5))
        ax.plot(self.path["x_m"], self.path["y_m"], **{"color": "k", "lw": 1.2, **line_kw})
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        return ax


def schedule_of(outcome, scenario_source: str | None = None) -> CommandSchedule:
    """The command schedule of a :class:`~locopower.planning.scenarios.running.PlanOutcome`.

    Parameters
    ----------
    outcome
        A plan of a scenario (``plan_scenario``); its result must have at least one edge.
    scenario_source
        How to load the scenario again (a built-in name or a YAML path) for re-planning;
        default the scenario's own source.
    """
    scen, r = outcome.scenario, outcome.result
    if r.n_edges == 0:
        raise ConfigError(
            f"scenario {scen.name!r}: the plan ({r.status.value}) has no edges, so there is no "
            "command schedule to write."
        )
    model = scen.model
    pos = list(model.position_dims)[:2]
    yaw_dim = (getattr(model, "angle_dims", ()) or (None,))[0]
    states = np.asarray(r.states, float)
    times = r.times_s
    n = r.n_edges

    def pose(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x = rows[:, pos[0]]
        y = rows[:, pos[1]] if len(pos) > 1 else np.zeros(len(rows))
        yaw = rows[:, yaw_dim] if yaw_dim is not None else np.full(len(rows), np.nan)
        return x, y, yaw

    x0, y0, th0 = pose(states[:-1])
    x1, y1, th1 = pose(states[1 : n + 1])
    dur = np.asarray(r.durations_s, float)
    df = pd.DataFrame(
        {
            "edge": np.arange(n),
            "start_time_s": times[:n],
            "duration_s": dur,
            "end_time_s": times[1 : n + 1],
        }
    )
    names = r.control_names or tuple(f"u{i}" for i in range(r.controls.shape[1]))
    for i, name in enumerate(names):
        df[name] = r.controls[:, i]
    df["x_m"], df["y_m"], df["yaw_rad"] = x0, y0, th0
    df["end_x_m"], df["end_y_m"], df["end_yaw_rad"] = x1, y1, th1
    lengths = outcome.to_dataframe()["edge_distance_m"].to_numpy(float)[:n]
    if scen.is_xrl:
        df["speed_mps"] = model.speed_mps(r.controls)
        df["yaw_rate_rps"] = model.yaw_rate_rps(r.controls)
        df["turn_radius_m"] = model.turn_radius_m(r.controls)
    else:
        df["speed_mps"] = lengths / dur
        df["yaw_rate_rps"] = np.nan if yaw_dim is None else _wrap(th1 - th0) / dur
        df["turn_radius_m"] = np.nan
    df["distance_m"] = lengths
    nan = np.full(n, np.nan)
    power = outcome.edge_power_w if outcome.edge_power_w is not None else nan
    df["power_w"] = power
    if outcome.edge_left_w is not None:
        df["left_power_w"] = outcome.edge_left_w
        df["right_power_w"] = outcome.edge_right_w
    df["energy_j"] = power * dur
    df["energy_to_end_j"] = np.cumsum(power * dur)
    rows = []
    for k, e in enumerate(r.edges):
        e = np.asarray(e, float)
        t = np.linspace(times[k], times[k + 1], len(e))
        ex, ey, eth = pose(e)
        sl = slice(0 if k == 0 else 1, None)  # the first state repeats the previous edge's last
        rows.append(np.column_stack([t, ex, ey, eth, np.full(len(e), k)])[sl])
    path = pd.DataFrame(np.vstack(rows), columns=["time_s", "x_m", "y_m", "yaw_rad", "edge"])
    path["edge"] = path["edge"].astype(int)
    g = scen.goal
    meta = {
        "scenario": scen.name,
        "scenario_source": scenario_source or scen.source,
        "robot": scen.model_name,
        "objective": r.objective_name,
        "status": r.status.value,
        "control_names": list(names),
        "goal": {
            "center": [float(c) for c in g.center],
            "radius": None if g.radius is None else float(g.radius),
        },
        "straight": scen.robot.power.straight if scen.is_xrl else None,
        "model": scen.robot.to_dict() if scen.is_xrl else None,
        "totals": {
            "energy_j": outcome.energy_j,
            "distance_m": float(lengths.sum()),
            "duration_s": float(times[n]),
            "edges": n,
        },
    }
    return CommandSchedule(df, path, meta)


def _wrap(a: np.ndarray) -> np.ndarray:
    return (np.asarray(a, float) + math.pi) % (2 * math.pi) - math.pi


def read_schedule(plan_dir: str | Path) -> CommandSchedule:
    """Read the schedule files of a plan folder (``locopower plan ... --out DIR``).

    Raises
    ------
    DataError
        When the folder, a file or a column is missing, or a value is not a finite number.
    """
    d = Path(plan_dir)
    if not d.is_dir():
        what = "is a file, not a folder" if d.exists() else "does not exist"
        raise DataError(
            f"plan folder {str(d)!r} {what}; give the folder written by `locopower plan "
            "SCENARIO --out DIR`."
        )
    missing = [f for f in (SCHEDULE_CSV, PATH_CSV, META_JSON) if not (d / f).is_file()]
    if missing:
        raise DataError(
            f"plan folder {str(d)!r} lacks {', '.join(missing)}; it was not written by "
            "`locopower plan SCENARIO --out DIR` (a single plan, not --compare)."
        )
    from locopower.fileio import read_json

    meta = read_json(d / META_JSON, "plan file", fix=_REWRITE, expect=None)
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise DataError(
            f"{str(d / META_JSON)!r} is not a locopower command schedule (format "
            f"{meta.get('format') if isinstance(meta, dict) else None!r}, expected {FORMAT!r})."
        )
    edges = _read_csv(d / SCHEDULE_CSV)
    path = _read_csv(d / PATH_CSV)
    names = meta.get("control_names") or []
    need = [*EDGE_COLUMNS, *names]
    for what, df, cols in (
        ("schedule.csv", edges, need),
        ("schedule_path.csv", path, ("time_s", "x_m", "y_m", "edge")),
    ):
        lack = [c for c in cols if c not in df.columns]
        if lack:
            raise DataError(f"{str(d / what)!r} lacks column(s) {', '.join(lack)}.")
    for col in ("start_time_s", "duration_s", "x_m", "y_m", *names):
        v = pd.to_numeric(edges[col], errors="coerce").to_numpy(float)
        if not np.isfinite(v).all():
            i = int(np.flatnonzero(~np.isfinite(v))[0])
            raise DataError(
                f"{str(d / SCHEDULE_CSV)!r}: column {col!r} row {i} holds {edges[col].iloc[i]!s}, "
                "not a finite number; write the plan again."
            )
    for col in ("time_s", "x_m", "y_m"):
        v = pd.to_numeric(path[col], errors="coerce").to_numpy(float)
        if v.size < 2 or not np.isfinite(v).all():
            raise DataError(
                f"{str(d / PATH_CSV)!r}: column {col!r} needs >= 2 finite values (has "
                f"{int(np.isfinite(v).sum())} of {v.size}); write the plan again."
            )
    if (edges["duration_s"] <= 0).any():
        raise DataError(f"{str(d / SCHEDULE_CSV)!r}: every duration_s must be > 0 s.")
    _check_power_columns(edges, d / SCHEDULE_CSV)
    meta = {k: v for k, v in meta.items() if k not in ("format", "format_version")}
    return CommandSchedule(edges, path, meta)


def _check_power_columns(edges: pd.DataFrame, p: Path) -> None:
    """A plan predicts power on every edge or on none (a robot without a power model), and
    each edge's energy is its power times its duration (what `plan --out` writes)."""
    power = pd.to_numeric(edges["power_w"], errors="coerce").to_numpy(float)
    energy = pd.to_numeric(edges["energy_j"], errors="coerce").to_numpy(float)
    have = np.isfinite(power)
    if not have.any() and not np.isfinite(energy).any():
        return
    bad = np.flatnonzero(~(have & np.isfinite(energy)))
    if bad.size:
        i = int(bad[0])
        raise DataError(
            f"{str(p)!r}: row {i} has power_w={edges['power_w'].iloc[i]!s}, energy_j="
            f"{edges['energy_j'].iloc[i]!s}; a plan predicts a finite power and energy on every "
            "edge or on none. Write the plan again."
        )
    dur = edges["duration_s"].to_numpy(float)
    off = np.abs(energy - power * dur) > 1e-6 * np.maximum(np.abs(energy), 1e-9) + 1e-9
    if off.any():
        i = int(np.flatnonzero(off)[0])
        raise DataError(
            f"{str(p)!r}: row {i}: energy_j={energy[i]:.6g} J is not power_w * duration_s = "
            f"{power[i] * dur[i]:.6g} J; the schedule was edited. Write the plan again."
        )


_REWRITE = "write the plan again with `locopower plan SCENARIO --out DIR`"


def _read_csv(p: Path) -> pd.DataFrame:
    from locopower.fileio import read_table

    return read_table(p, "plan file", fix=_REWRITE, suffixes=(".csv",))
