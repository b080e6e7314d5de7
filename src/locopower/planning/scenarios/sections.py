"""Builders for the sections of a scenario file (see :mod:`locopower.planning.scenarios.loading`).

Each takes a :class:`~locopower.planning.scenarios.schema.Node` for its section, validates every
key and returns the library object (system model, world, goal region, sampler, settings).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from locopower.errors import ConfigError
from locopower.planning.core.interfaces import GoalRegion
from locopower.planning.energy.objectives import PowerLimits
from locopower.planning.energy.recharge import Station
from locopower.planning.models import get_robot
from locopower.planning.scenarios.schema import Node, check_numbers


@dataclass(frozen=True)
class PlannerSettings:
    """Planner settings of a scenario.

    Parameters
    ----------
    resolution
        Grid resolution per state dimension (0 = not gridded).
    max_expansions, max_generations
        Search limits (``None`` = planner default).
    max_time_s
        Wall-time limit [s] (``None`` = none).
    cost_quantum
        ``(cost name, quantum)`` pairs: for plans with that cost every edge cost is a whole
        multiple of the quantum (:attr:`PlannerConfig.cost_quantum`); other costs use none.
    heuristic
        ``"straight"`` (straight-line distance x the least cost per metre: proven admissible,
        the default) or ``"field"`` (a grid distance field around the obstacles, an estimate:
        :mod:`locopower.planning.core.field_objective`).
    """

    resolution: tuple[float, ...]
    max_expansions: int | None = None
    max_generations: int | None = None
    max_time_s: float | None = None
    cost_quantum: tuple[tuple[str, float], ...] = ()
    heuristic: str = "straight"

    def quantum_for(self, cost: str) -> float:
        """The cost quantum of plans with ``cost`` (0: none)."""
        return dict(self.cost_quantum).get(cost, 0.0)


def build_model(rnode: Node, model_name: str, base_dir: Path, robot_override):
    """``(model, power robot or None)`` from the ``robot:`` section, by the registered robot."""
    return get_robot(model_name).from_scenario(rnode, base_dir, robot_override)


def build_world(w: Node, base_dir: Path, model_name: str):
    from locopower.planning.core.world import FreeSpace, OccupancyGrid, PlanarWorld, Polygon

    if not w.data:
        w.finish()
        return FreeSpace()
    if not get_robot(model_name).planar:
        raise w.error(
            f"'world' has obstacles but the {model_name} model is 1-D",
            "remove the world section (free space) or use a planar model",
        )
    bounds = w.numbers("bounds", None, length=4, unit="m")
    if bounds is not None and not (bounds[0] < bounds[1] and bounds[2] < bounds[3]):
        raise w.error(
            f"'world.bounds'={bounds} must be [x_min, x_max, y_min, y_max] with min < max",
            "fix the order of the values",
        )
    body = w.number("body_radius_m", 0.0, low=0, unit="m")
    circles = []
    for i, c in enumerate(_as_list(w, "circles")):
        x, y, r = check_numbers(c, f"world.circles[{i}]", w.source, length=3)
        if not r >= 0:
            raise w.error(f"'world.circles[{i}]' radius={r:g} m must be >= 0")
        circles.append((x, y, r))
    polygons = []
    for i, poly in enumerate(_as_list(w, "polygons")):
        if not isinstance(poly, list) or len(poly) < 3:
            raise w.error(
                f"'world.polygons[{i}]' must be a list of >= 3 [x, y] vertices",
                "write e.g. [[0, 0], [1, 0], [0, 1]]",
            )
        vertices = tuple(
            tuple(check_numbers(v, f"world.polygons[{i}][{j}]", w.source, length=2))
            for j, v in enumerate(poly)
        )
        try:
            polygons.append(Polygon(vertices))
        except ConfigError as exc:
            raise w.error(f"'world.polygons[{i}]': {str(exc).rstrip('.')}") from None
    occupancy = None
    if w.has("occupancy"):
        o = w.node("occupancy")
        image = Path(o.string("image"))
        image = image if image.is_absolute() else base_dir / image
        if not image.is_file():
            raise o.error(
                f"'world.occupancy.image'={str(image)!r} does not exist",
                "give a PNG path relative to the scenario file",
            )
        occupancy = OccupancyGrid.from_png(
            image,
            o.number("metres_per_pixel", low=0, low_open=True, unit="m/px"),
            tuple(o.numbers("origin_m", [0.0, 0.0], length=2, unit="m")),
            o.number("threshold", 0.5, low=0, high=1, low_open=True),
        )
        o.finish()
    w.finish()
    return PlanarWorld(
        bounds_m=tuple(bounds) if bounds is not None else None,
        circles=tuple(circles),
        polygons=tuple(polygons),
        occupancy=occupancy,
        body_radius_m=body,
    )


def _as_list(node: Node, key: str) -> list:
    v = node.raw(key, [])
    if not isinstance(v, list):
        raise node.error(f"{node.where(key)} must be a list", f"write {key}: [[...], ...]")
    return v


def build_goal(g: Node, n: int, model) -> GoalRegion:
    center = g.numbers("center")
    if len(center) not in (n, len(model.position_dims)):
        raise g.error(
            f"'goal.center' has {len(center)} values; expected {n} (a full state) or "
            f"{len(model.position_dims)} (a position)",
            "give the goal position or state",
        )
    center = center + [0.0] * (n - len(center))
    radius = g.number("radius", None, low=0, unit="m")
    tol = g.raw("tolerance", None)
    box = None
    if tol is not None:
        box = tuple(
            math.inf if t is None else t
            for t in _tolerance_list(tol, n, g.key_path("tolerance"), g.source)
        )
    if radius is None and box is None:
        raise g.error(
            "'goal' needs a 'radius' (position ball) and/or a 'tolerance' (per state dimension)",
            "add e.g. radius: 0.5",
        )
    g.finish()
    return GoalRegion(
        center=tuple(center),
        radius=radius,
        box_tolerance=box,
        angle_dims=tuple(model.angle_dims),
    )


def _tolerance_list(v, n: int, path: str, source: str) -> list:
    if not isinstance(v, list) or len(v) != n:
        raise ConfigError(
            f"scenario {source}: '{path}'={v!r} must list {n} tolerances (null or inf = free)."
        )
    return [
        None if t is None else check_numbers([t], f"{path}[{i}]", source, low=0)[0]
        for i, t in enumerate(v)
    ]


def build_sampler(s: Node, model_name: str, model, limits: PowerLimits | None):
    from locopower.planning.core.samplers import ExplicitSampler, GridSampler, step_length_durations

    has_dur, has_step = s.has("duration_s"), s.has("step_length_m")
    if has_dur and has_step:
        raise s.error(
            "'samples' gives both duration_s and step_length_m", "keep only one of the two"
        )
    spec = get_robot(model_name)
    if spec.sampler is not None:
        return spec.sampler(s, model, limits)

    m = spec.n_controls
    if s.has("grid") == s.has("controls"):
        raise s.error(
            "'samples' needs exactly one of 'grid' (values per control) or 'controls' (a list)",
            f"e.g. grid: [[values of {model.control_names[0]}], ...]",
        )
    if s.has("grid"):
        axes = s.raw("grid")
        if not isinstance(axes, list) or len(axes) != m:
            raise s.error(
                f"'samples.grid' must list {m} value lists, one per control "
                f"({', '.join(model.control_names)})",
                "give one list per control",
            )
        axes = [check_numbers(a, f"samples.grid[{i}]", s.source) for i, a in enumerate(axes)]
        controls = None
    else:
        rows = s.raw("controls")
        if not isinstance(rows, list) or not rows:
            raise s.error("'samples.controls' must be a non-empty list of controls")
        controls = [
            check_numbers(r, f"samples.controls[{i}]", s.source, length=m)
            for i, r in enumerate(rows)
        ]
        axes = None
    if has_step:
        if not spec.step_length_samples:
            raise s.error(
                "'samples.step_length_m' needs a speed control (unicycle)", "use duration_s"
            )
        durations: Any = step_length_durations(
            s.number("step_length_m", low=0, low_open=True, unit="m"), 0
        )
    else:
        durations = s.number("duration_s", low=0, low_open=True, unit="s")
    s.finish()
    sampler = (
        GridSampler(axes, durations) if axes is not None else ExplicitSampler(controls, durations)
    )
    return sampler, 0


def build_planner(p: Node, n: int, model_name: str) -> PlannerSettings:
    res = p.numbers("resolution", length=n, low=0)
    out = PlannerSettings(
        resolution=tuple(res),
        max_expansions=_opt_int(p, "max_expansions"),
        max_generations=_opt_int(p, "max_generations"),
        max_time_s=p.number("max_time_s", None, low=0, low_open=True, unit="s"),
        cost_quantum=_cost_quanta(p),
        heuristic=p.string("heuristic", "straight", choices=("straight", "field")),
    )
    p.finish()
    return out


def _cost_quanta(p: Node) -> tuple[tuple[str, float], ...]:
    """``planner.cost_quantum: {distance: 0.25, time: 0.5}`` as sorted pairs."""
    from locopower.planning.energy.objectives import COST_NAMES

    q = p.node("cost_quantum", None)
    if q is None:
        return ()
    units = {"energy": "J", "distance": "m", "time": "s"}
    out = []
    for name in COST_NAMES:
        v = q.number(name, None, low=0, unit=units[name])
        if v is not None:
            out.append((name, float(v)))
    q.finish()
    return tuple(out)


#: Cap on max_expansions / max_generations (memory grows with every expansion).
MAX_SEARCH_COUNT = 10_000_000


def _opt_int(p: Node, key: str) -> int | None:
    v = p.number(key, None, low=1, high=MAX_SEARCH_COUNT, integer=True)
    return None if v is None else int(v)


def build_stations(root: Node, world, battery) -> tuple[Station, ...]:
    rows = _as_list(root, "stations")
    if rows and battery is None:
        raise root.error("'stations' need a 'battery' section", "add battery: {capacity_wh: ...}")
    out = []
    for i, row in enumerate(rows):
        st = Node(row, f"stations[{i}]", root.source)
        xy = st.numbers("xy_m", length=2, unit="m")
        out.append(
            Station(
                name=st.string("name", f"S{i + 1}"),
                xy_m=(xy[0], xy[1]),
                charge_power_w=st.number("charge_power_w", None, low=0, low_open=True, unit="W"),
            )
        )
        st.finish()
        check_free(world, np.array([xy[0], xy[1], 0.0]), f"stations[{i}].xy_m", root.source)
    names = [s.name for s in out]
    if len(set(names)) != len(names):
        raise root.error(f"'stations' names {names} are not unique", "give each a unique name")
    return tuple(out)


def check_free(world, state: np.ndarray, what: str, source: str, model=None) -> None:
    dims = list(model.position_dims) if model is not None else [0, 1]
    pos = np.asarray(state, dtype=float)[dims][None, :]
    if not bool(world.positions_free(pos)[0]):
        raise ConfigError(
            f"scenario {source}: '{what}'={pos[0].tolist()} is inside an obstacle, outside the "
            "bounds, or closer to one than the body radius. Fix: move it into free space or "
            "shrink the obstacle / body_radius_m."
        )
