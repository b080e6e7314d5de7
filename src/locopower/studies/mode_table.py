"""The energy model of each locomotion mode on each surface, built from the MuJoCo simulation.

:func:`build_mode_table` runs, for every surface (:mod:`locopower.sim.surfaces`):

* **skate**: a search for the gait ``(d0, theta0, omega, phi)`` with the least energy per metre
  *including* the basal power, ``(P_e + P_basal) / v`` [J/m]: a coarse grid (phi at pi/2, the
  no-axle-slip phase of spec section 3), then a parallel compass (pattern) search over all four
  parameters from the grid's best point: each iteration runs the ``2 k`` neighbours at +- one
  step per parameter, moves to the best if it is better, and halves the steps when none is;
  it ends after ``refine_halvings`` halvings (converged) or when the budget is spent. So the
  chosen gait is no worse than any of its neighbours at the final steps. A point counts only
  if the run reached steady state at ``speed >= min_speed_mps``; a surface where no point does
  is reported infeasible with the reason (the simulation decides: no propulsion, no steady
  state, or every run failed).
* **walk**: the crawl (wheels locked as soles) at ``walk_speeds_mps``; a run that fell, lost its
  static margin or failed is an infeasible row with the reason.

Runs go through :func:`locopower.studies.executors.open_executor` (a local process pool by
default), in parallel across surfaces and modes. The result is a
:class:`locopower.studies.mode_table_result.ModeTable` (tidy rows in the schema of
:mod:`locopower.studies.mode_table_result`, the sidecar, the evaluation history).
"""

from __future__ import annotations

import concurrent.futures as cf
import functools
import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from locopower.errors import ConfigError
from locopower.studies.executors import SubmitExecutor, check_executor_options, open_executor
from locopower.studies.mode_table_result import ModeTable, sidecar
from locopower.studies.mode_table_search import GAIT_NAMES, SkateSearch

__all__ = [
    "BASAL_POWER_W",
    "ModeTableConfig",
    "build_mode_table",
]

#: Basal power of the hardware [W]: body on a stand, legs off the ground (spec section 6.6).
BASAL_POWER_W = 82.0
_PI = math.pi
#: Skating parameters searched, in order.


def _tuple(name: str, values: Sequence[float], *, positive: bool = True) -> tuple[float, ...]:
    try:
        out = tuple(float(v) for v in values)
    except (TypeError, ValueError):
        raise ConfigError(f"{name}={values!r} must be a list of numbers.") from None
    if not out or not all(math.isfinite(v) and (v > 0 or not positive) for v in out):
        raise ConfigError(f"{name}={values!r} must be a non-empty list of finite numbers > 0.")
    return out


@dataclass(frozen=True)
class ModeTableConfig:
    """What the mode table covers and how hard it searches.

    Parameters
    ----------
    surfaces
        Built-in surface names (:data:`locopower.sim.surfaces.SURFACES`).
    basal_power_w
        Basal power [W] added to the locomotion power in the skating objective (and recorded
        in the sidecar; the table's ``power_w`` excludes it).
    coarse_d0_m, coarse_theta0_rad, coarse_omega_radps, coarse_phi_rad
        Axes of the coarse skating grid [m, rad, rad/s, rad] (Cartesian product).
    refine_steps
        Initial compass step per gait parameter (same units); a parameter with step 0 is held.
    refine_halvings
        How many times the steps halve before the search counts as converged (0: stop at the
        first iteration without improvement).
    max_skate_evals
        Budget of skating runs per surface, coarse grid included (>= the grid's size).
    walk_speeds_mps
        Commanded crawl speeds [m/s], within the crawl's validity range 0.01-0.12 m/s.
    min_speed_mps
        Slower runs count as no propulsion [m/s].
    negative_power
        Regenerated electrical power: ``"count"`` or ``"clip"`` (as everywhere in the sim).
    duration_s
        Simulated time per run [s] (``None``: each gait's default).
    """

    surfaces: tuple[str, ...] = ("vinyl", "low_carpet", "rough")
    basal_power_w: float = BASAL_POWER_W
    coarse_d0_m: tuple[float, ...] = (0.06, 0.08)
    coarse_theta0_rad: tuple[float, ...] = (0.1, 0.2, 0.3)
    coarse_omega_radps: tuple[float, ...] = (_PI, 2 * _PI, 3 * _PI)
    coarse_phi_rad: tuple[float, ...] = (_PI / 2,)
    refine_steps: Mapping[str, float] = field(
        default_factory=lambda: {
            "d0_m": 0.01,
            "theta0_rad": 0.05,
            "omega_radps": _PI / 2,
            "phi_rad": _PI / 8,
        }
    )
    refine_halvings: int = 1
    max_skate_evals: int = 36
    walk_speeds_mps: tuple[float, ...] = (0.04, 0.08, 0.12)
    min_speed_mps: float = 0.01
    negative_power: str = "count"
    duration_s: float | None = None

    def __post_init__(self) -> None:
        from locopower.sim.api import CRAWL_BOUNDS
        from locopower.sim.surfaces import get_surface

        names = tuple(self.surfaces) if not isinstance(self.surfaces, str) else (self.surfaces,)
        if not names:
            raise ConfigError("surfaces is empty; give at least one surface name.")
        for n in names:
            get_surface(n)  # raises with the choices
        if len(set(names)) != len(names):
            raise ConfigError(f"surfaces={list(names)} repeats a surface; give each once.")
        object.__setattr__(self, "surfaces", names)
        b = self.basal_power_w
        if not (isinstance(b, int | float) and math.isfinite(b) and b >= 0):
            raise ConfigError(f"basal_power_w={b!r} W must be a finite number >= 0.")
        for n in ("coarse_d0_m", "coarse_theta0_rad", "coarse_omega_radps"):
            object.__setattr__(self, n, _tuple(n, getattr(self, n)))
        object.__setattr__(
            self, "coarse_phi_rad", _tuple("coarse_phi_rad", self.coarse_phi_rad, positive=False)
        )
        steps = dict(self.refine_steps)
        bad = sorted(set(steps) - set(GAIT_NAMES))
        if bad:
            raise ConfigError(f"refine_steps has unknown parameters {bad}; use {GAIT_NAMES}.")
        for k in GAIT_NAMES:
            v = float(steps.get(k, 0.0))
            if not (math.isfinite(v) and v >= 0):
                raise ConfigError(f"refine_steps[{k!r}]={v!r} must be a finite step >= 0.")
            steps[k] = v
        object.__setattr__(self, "refine_steps", steps)
        h = self.refine_halvings
        if not (isinstance(h, int) and not isinstance(h, bool) and 0 <= h <= 10):
            raise ConfigError(f"refine_halvings={h!r} must be an integer in [0, 10].")
        need = self.coarse_size
        if not (isinstance(self.max_skate_evals, int) and need <= self.max_skate_evals <= 2000):
            raise ConfigError(
                f"max_skate_evals={self.max_skate_evals!r} must be an integer in [{need}, 2000] "
                f"(the coarse grid alone has {need} runs); raise it or shrink the grid."
            )
        speeds = _tuple("walk_speeds_mps", self.walk_speeds_mps)
        lo, hi = CRAWL_BOUNDS["speed_mps"]
        out = [v for v in speeds if not lo <= v <= hi]
        if out:
            raise ConfigError(
                f"walk speeds {out} m/s are outside the crawl's validity range [{lo:g}, {hi:g}] "
                "m/s; choose speeds inside it."
            )
        object.__setattr__(self, "walk_speeds_mps", tuple(sorted(set(speeds))))
        if not (math.isfinite(self.min_speed_mps) and self.min_speed_mps > 0):
            raise ConfigError(f"min_speed_mps={self.min_speed_mps!r} must be > 0 m/s.")
        if self.negative_power not in ("count", "clip"):
            raise ConfigError(f"negative_power={self.negative_power!r} must be count or clip.")
        d = self.duration_s
        if d is not None and not (isinstance(d, int | float) and math.isfinite(d) and d > 0):
            raise ConfigError(f"duration_s={d!r} s must be a positive number (or None).")

    @classmethod
    def quick(cls, **changes: Any) -> ModeTableConfig:
        """A small budget (about a fifth of the default's runs) for smoke tests and trials: a
        2 x 2 coarse grid, one halving, 12 skating runs per surface, two walking speeds."""
        base: dict[str, Any] = {
            "coarse_d0_m": (0.08,),
            "coarse_theta0_rad": (0.15, 0.25),
            "coarse_omega_radps": (_PI, 2 * _PI),
            "refine_halvings": 0,
            "max_skate_evals": 12,
            "walk_speeds_mps": (0.06, 0.12),
        }
        base.update(changes)
        return cls(**base)

    @property
    def coarse_size(self) -> int:
        """Runs in the coarse skating grid."""
        return (
            len(self.coarse_d0_m)
            * len(self.coarse_theta0_rad)
            * len(self.coarse_omega_radps)
            * len(self.coarse_phi_rad)
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON-ready) of every field."""
        d = asdict(self)
        d["refine_steps"] = dict(self.refine_steps)
        return d


# -- worker side ---------------------------------------------------------------------------


def _run(fn: Callable[..., Mapping[str, Any]], point: dict[str, float]) -> dict[str, Any]:
    """Run one point; errors come back as data (never raise in a worker)."""
    t0 = time.perf_counter()
    try:
        out = {"status": "ok", "metrics": dict(fn(dict(point))), "error": ""}
    except Exception as exc:
        out = {"status": "failed", "metrics": {}, "error": f"{type(exc).__name__}: {exc}"}
    out["wall_time_s"] = time.perf_counter() - t0
    return out


def skate_function(
    surface: str, *, params=None, negative_power="count", duration_s=None, robot=None
):
    """Picklable skating point function on ``surface`` (``fn(point) -> metrics``)."""
    from locopower.sim.api import run_skating_point
    from locopower.sim.surfaces import get_surface

    return functools.partial(
        run_skating_point,
        surface=get_surface(surface),
        params=params,
        negative_power=negative_power,
        duration_s=duration_s,
        robot=robot,
    )


def walk_function(
    surface: str, *, params=None, negative_power="count", duration_s=None, robot=None
):
    """Picklable crawl point function on ``surface`` (``fn({"speed_mps": v}) -> metrics``)."""
    from locopower.sim.api import run_crawl_point
    from locopower.sim.surfaces import get_surface

    return functools.partial(
        run_crawl_point,
        surface=get_surface(surface),
        params=params,
        negative_power=negative_power,
        duration_s=duration_s,
        robot=robot,
    )


def _row(fut: cf.Future) -> dict[str, Any]:
    """The row of a finished run (a task the executor lost is a ``lost`` row)."""
    try:
        return fut.result()
    except Exception as exc:  # the executor lost the task
        return {"status": "lost", "metrics": {}, "error": f"{type(exc).__name__}: {exc}"}


def build_mode_table(
    config: ModeTableConfig | None = None,
    *,
    params=None,
    executor: SubmitExecutor | None = None,
    workers: int | None = None,
    progress: bool = False,
    robot=None,
) -> ModeTable:
    """Build the mode table from the simulation.

    Parameters
    ----------
    config
        Surfaces, search budget and walking speeds (default :class:`ModeTableConfig()`).
    params
        :class:`locopower.sim.params.SimParams` of every run (``None``: the calibrated defaults).
    executor, workers
        Where runs go (:func:`locopower.studies.executors.open_executor`): an executor, or a
        number of local processes (default one per CPU; 1 runs in this process).
    progress
        Show a progress bar (tqdm, stderr).
    robot
        The robot (:class:`locopower.sim.robot.Robot`; default the built-in Roller-Walker): its
        runs, and its mass (of its compiled model) in the table; the basal power is
        ``config``'s (the CLI takes the robot file's unless ``--basal-power-w`` is given).

    Returns
    -------
    ModeTable
        One skate row per surface (its best gait, or infeasible with the reason) and one walk
        row per surface and speed.
    """
    from tqdm.auto import tqdm

    from locopower.sim import gait_table
    from locopower.sim.params import SimParams
    from locopower.sim.robot import builtin_robot

    cfg = config or ModeTableConfig()
    params = params if params is not None else SimParams()
    robot = robot or builtin_robot()
    check_executor_options(workers=workers, scheduler=None)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    kw = {"params": params, "negative_power": cfg.negative_power, "duration_s": cfg.duration_s,
          "robot": robot}  # fmt: skip
    bounds = gait_table.bounds("skating", robot)
    searches = {s: SkateSearch(s, cfg, bounds) for s in cfg.surfaces}
    skate_fns = {s: skate_function(s, **kw) for s in cfg.surfaces}
    walk_fns = {s: walk_function(s, **kw) for s in cfg.surfaces}
    walk_rows: dict[str, list[tuple[dict[str, float], dict[str, Any]]]] = {
        s: [] for s in cfg.surfaces
    }
    n_coarse = sum(len(search.coarse()) for search in searches.values())
    bar = tqdm(total=n_coarse + len(cfg.surfaces) * len(cfg.walk_speeds_mps), desc="mode table",
               unit="run", file=sys.stderr, disable=not progress)  # fmt: skip
    try:
        with open_executor(executor=executor, workers=workers) as ex:

            def submit(fn: Callable, p: dict[str, float]) -> cf.Future:
                return ex.submit(_run, fn, dict(p))

            # Each surface's search advances on its own: its next compass batch is submitted
            # as soon as its own batch is back (the searches are independent, so the rows are
            # those of a lockstep search, with no surface waiting for the others).
            batches = {
                s: [(p, "coarse grid", submit(skate_fns[s], p)) for p in search.coarse()]
                for s, search in searches.items()
            }
            walks = [(s, {"speed_mps": v}) for s in cfg.surfaces for v in cfg.walk_speeds_mps]
            walk_futs = [(s, p, submit(walk_fns[s], p)) for s, p in walks]
            waiting = {f for b in batches.values() for *_, f in b} | {f for *_, f in walk_futs}
            while batches or waiting:
                done, waiting = cf.wait(waiting, return_when=cf.FIRST_COMPLETED)
                bar.update(len(done))
                for s in [s for s, b in batches.items() if all(f.done() for *_, f in b)]:
                    search = searches[s]
                    for p, phase, f in batches.pop(s):  # in submission order
                        search.record(p, _row(f), phase)
                    search.after_batch()
                    phase = f"compass {search.iteration + 1}"
                    todo = search.next_batch()
                    if todo:
                        batches[s] = [(p, phase, submit(skate_fns[s], p)) for p in todo]
                        waiting |= {f for *_, f in batches[s]}
                        bar.total += len(todo)
                        bar.refresh()
            for s, p, f in walk_futs:
                walk_rows[s].append((p, _row(f)))
    finally:
        bar.close()
    from locopower.sim.model import model_mass_kg
    from locopower.studies.mode_table_result import skate_row, walk_row

    mass_kg = model_mass_kg(robot)
    rows, history, search_info = [], [], {}
    for s in cfg.surfaces:
        search = searches[s]
        rows.append(skate_row(s, search, mass_kg=mass_kg, cfg=cfg))
        search_info[s] = {
            "runs": len(search.seen),
            "converged": search.converged,
            "message": search.message,
            "energy_per_metre_j": (
                search.best["objective_j_per_m"]
                if search.best is not None and math.isfinite(search.best["objective_j_per_m"])
                else None
            ),
        }
        history += [
            {"surface": s, "mode": "skate", "phase": r["phase"], **r["point"],
             "status": r["status"], "objective_j_per_m": r["objective_j_per_m"],
             "speed_mps": r["metrics"].get("speed_mps", math.nan),
             "power_w": r["metrics"].get("power_e_w", math.nan),
             "steady_state": r["metrics"].get("steady_state", False), "error": r["error"]}
            for r in search.seen.values()
        ]  # fmt: skip
        for p, row in sorted(walk_rows[s], key=lambda pr: pr[0]["speed_mps"]):
            rows.append(walk_row(s, p["speed_mps"], row, mass_kg=mass_kg))
            m = row["metrics"]
            history.append({"surface": s, "mode": "walk", "phase": "",
                            "commanded_speed_mps": p["speed_mps"], "status": row["status"],
                            "speed_mps": m.get("speed_mps", math.nan),
                            "power_w": m.get("power_e_w", math.nan),
                            "steady_state": m.get("steady_state", False),
                            "error": row["error"]})  # fmt: skip
    settings = {
        **cfg.to_dict(),
        "robot_name": robot.name,
        "robot_hash": robot.hash,
        "skate_search": search_info,
        "workers": workers,
        "wall_time_s": time.perf_counter() - wall0,
        "cpu_time_s_main_process": time.process_time() - cpu0,
        "runs": sum(len(x.seen) for x in searches.values()) + sum(map(len, walk_rows.values())),
    }
    meta = sidecar(cfg, params=params.for_robot(robot), mass_kg=mass_kg, settings=settings)
    return ModeTable(rows=tuple(rows), meta=meta, history=tuple(history))
