"""Planning scenarios: YAML files describing world, robot, start, goal, cost, planner, battery.

Built-in scenarios (``locopower/planning/scenarios/*.yaml``) are addressable by name
(:func:`builtin_scenarios`, :func:`load_scenario`). Schema (units SI, angles rad; numbers may be
expressions such as ``"pi/32"``; value lists may be ``{linspace: [a, b, n]}``)::

    name: E                       # optional, default: file stem
    description: one line         # optional
    world:                        # optional; empty = free space (any dimension)
      bounds: [x_min, x_max, y_min, y_max]
      body_radius_m: 0.3
      circles: [[x, y, r], ...]
      polygons: [[[x, y], [x, y], [x, y], ...], ...]
      occupancy: {image: map.png, metres_per_pixel: 0.05, origin_m: [0, 0], threshold: 0.5}
    robot:
      model: xrl | unicycle | ackermann | double-integrator
      # xrl:        model_file (from `locopower fit`, relative to this file), straight
      #             (limit | gentlest-arc), extrapolate, check_spacing_m
      # unicycle / double-integrator: check_spacing_m
      # ackermann:  wheelbase_m, speed_limits_mps, max_steer_rad, max_lateral_accel_mps2,
      #             check_spacing_m
    start: [x, y, yaw, ...]       # one value per state dimension
    goal: {center: [...], radius: 0.5, tolerance: [...]}   # radius and/or per-dim tolerance
    cost: energy | distance | time     # energy needs the xrl model
    tie_break: time | energy | distance | none   # optional, see locopower.planning.energy
    samples:
      # xrl:   frequencies_hz, turn_gains, straight (true), both_directions (true),
      #        step_length_m (default 1.0) or duration_s
      # other: grid: [[values of control 1], [values of control 2], ...]
      #        or controls: [[u1, u2], ...]; duration_s or step_length_m
    planner: {resolution: [...], max_expansions, max_generations, max_time_s}
    power_limits: {max_side_power_w, max_left_power_w, max_right_power_w, max_total_power_w}
    battery: {capacity_wh, usable_fraction, charge_fraction, efficiency}
    stations: [{name, xy_m: [x, y], charge_power_w}, ...]     # needs battery
    recharge: {minimise: energy | time}

Validation is strict: a missing key, a wrong type, an out-of-range value, an unknown model or an
obstacle covering the start or goal raises :class:`~locopower.errors.ConfigError` naming the
key, the value and the fix.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from locopower.errors import ConfigError
from locopower.planning.battery import Battery
from locopower.planning.energy import COST_NAMES, PowerLimits
from locopower.planning.interfaces import GoalRegion
from locopower.planning.models.xrl import XrlControlSampler, XrlSystemModel, control_grid
from locopower.planning.recharge import Station
from locopower.planning.scenario_schema import Node, check_numbers
from locopower.xrl.model import XrlModel, published_model
from locopower.xrl.power_model import STRAIGHT_MODES

MODEL_NAMES: tuple[str, ...] = ("xrl", "unicycle", "ackermann", "double-integrator")
TIE_BREAKS: tuple[str, ...] = ("time", "energy", "distance", "none")

_STATE_DIMS = {"xrl": 3, "unicycle": 3, "ackermann": 5, "double-integrator": 2}
_CONTROL_DIMS = {"unicycle": 2, "ackermann": 2, "double-integrator": 1}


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
    """

    resolution: tuple[float, ...]
    max_expansions: int | None = None
    max_generations: int | None = None
    max_time_s: float | None = None


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated planning scenario (see the module docstring for the file format).

    Attributes
    ----------
    name, description, source
        Identity and where it was read from.
    model_name
        ``"xrl"``, ``"unicycle"``, ``"ackermann"`` or ``"double-integrator"``.
    model
        The system model object.
    robot
        The XRL kinematic/power model (``None`` for other models).
    world
        ``PlanarWorld`` or ``FreeSpace``.
    start
        Start state (n,).
    goal
        Goal region.
    cost, tie_break
        Default cost and tie-break rule (``None``: the objective's default).
    sampler
        Control sampler (``samples(state) -> (controls (b, m), durations (b,))``).
    planner
        Planner settings.
    power_limits, battery, stations, recharge_minimise
        Optional XRL energy settings.
    raw
        The mapping as read from the file.
    """

    name: str
    description: str
    source: str
    model_name: str
    model: Any
    robot: XrlModel | None
    world: Any
    start: np.ndarray
    goal: GoalRegion
    cost: str
    tie_break: str | None
    sampler: Any
    planner: PlannerSettings
    power_limits: PowerLimits | None = None
    battery: Battery | None = None
    stations: tuple[Station, ...] = ()
    recharge_minimise: str = "energy"
    excluded_controls: int = 0
    raw: dict = field(default_factory=dict)

    @property
    def is_xrl(self) -> bool:
        return self.model_name == "xrl"

    def with_robot(self, robot: XrlModel | None = None, *, straight: str | None = None) -> Scenario:
        """The same scenario with another XRL model (e.g. a fitted one from ``locopower fit``)
        and/or another straight-motion mode (``"limit"`` or ``"gentlest-arc"``)."""
        if not self.is_xrl:
            raise ConfigError(
                f"scenario {self.name!r} uses robot model {self.model_name!r}; a fitted XRL "
                "model file or straight mode only applies to robot model 'xrl'."
            )
        raw = dict(self.raw)
        if straight is not None:
            raw["robot"] = {**raw["robot"], "straight": straight}
        return _build(raw, self.source, self._base_dir(), robot_override=robot)

    def _base_dir(self) -> Path:
        p = Path(self.source)
        return p.parent if p.is_file() else Path(".")


# --- loading -----------------------------------------------------------------------------------
def _scenario_dir():
    return resources.files("locopower.planning") / "scenarios"


def builtin_scenario_info() -> list[dict[str, str]]:
    """Built-in scenarios: ``name``, ``description`` (one line), ``model``, ``cost``, ``file``."""
    out = []
    for entry in sorted(_scenario_dir().iterdir(), key=lambda e: e.name):
        if entry.name.endswith((".yaml", ".yml")):
            data = yaml.safe_load(entry.read_text()) or {}
            lines = str(data.get("description", "")).strip().splitlines()
            robot = data.get("robot") or {}
            model = str(robot.get("model", "")) if isinstance(robot, dict) else ""
            out.append(
                {
                    "name": str(data.get("name", entry.name.rsplit(".", 1)[0])),
                    "description": lines[0] if lines else "",
                    "model": model,
                    "cost": str(data.get("cost", "energy" if model == "xrl" else "distance")),
                    "stations": len(data.get("stations") or []),
                    "file": str(entry),
                }
            )
    return out


def builtin_scenarios() -> dict[str, str]:
    """Built-in scenario names -> one-line descriptions."""
    return {d["name"]: d["description"] for d in builtin_scenario_info()}


def _builtin_path(name: str):
    for entry in _scenario_dir().iterdir():
        if entry.name.endswith((".yaml", ".yml")):
            stem = entry.name.rsplit(".", 1)[0]
            data = yaml.safe_load(entry.read_text()) or {}
            if name in (stem, str(data.get("name", stem))):
                return entry
    return None


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Read a built-in scenario by name or a scenario YAML file by path, and validate it."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.is_file():
        if not p.is_file():
            raise ConfigError(
                f"scenario file {str(p)!r} does not exist; give a path to a YAML file or one of "
                f"the built-in names: {', '.join(builtin_scenarios())}."
            )
        text, source, base = p.read_text(), str(p), p.parent
    else:
        entry = _builtin_path(str(name_or_path))
        if entry is None:
            raise ConfigError(
                f"{str(name_or_path)!r} is neither a scenario file nor a built-in scenario; "
                f"built-in names: {', '.join(builtin_scenarios())} (`locopower scenarios`)."
            )
        text, source, base = entry.read_text(), str(entry), Path(str(entry)).parent
    return scenario_from_yaml(text, source=source, base_dir=base)


def scenario_from_yaml(text: str, *, source: str = "<text>", base_dir: Path | None = None):
    """Parse and validate scenario YAML ``text`` (relative paths resolve against ``base_dir``)."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"scenario {source}: not valid YAML: {exc}") from None
    if data is None:
        raise ConfigError(f"scenario {source}: the file is empty; see `locopower plan --help`.")
    return _build(data, source, base_dir or Path("."))


def scenario_from_dict(data: dict, *, source: str = "<dict>", base_dir: Path | None = None):
    """Validate a scenario given as a mapping (same schema as the YAML file)."""
    return _build(data, source, base_dir or Path("."))


# --- building ----------------------------------------------------------------------------------
def _build(
    data: Any, source: str, base_dir: Path, robot_override: XrlModel | None = None
) -> Scenario:
    root = Node(data, "", source)
    name = root.string("name", Path(source).stem)
    description = root.string("description", "")
    rnode = root.node("robot")
    model_name = rnode.string("model", choices=MODEL_NAMES)
    model, robot = _build_model(rnode, model_name, base_dir, robot_override)
    rnode.finish()
    n = _STATE_DIMS[model_name]

    world = _build_world(root.node("world", {}), base_dir, model_name)
    start = np.asarray(root.numbers("start", length=n))
    goal = _build_goal(root.node("goal"), n, model)
    cost = root.string("cost", "energy" if model_name == "xrl" else "distance", choices=COST_NAMES)
    if cost == "energy" and model_name != "xrl":
        raise root.error(
            f"'cost'='energy' needs a power model, but robot model is {model_name!r}",
            "use cost distance or time, or robot model xrl",
        )
    tie_break = root.string("tie_break", None, choices=TIE_BREAKS)
    if tie_break == "energy" and model_name != "xrl":
        raise root.error("'tie_break'='energy' needs robot model xrl", "use time or distance")

    limits = None
    if root.has("power_limits"):
        if model_name != "xrl":
            raise root.error("'power_limits' needs robot model xrl", "remove the section")
        pl = root.node("power_limits")
        limits = PowerLimits(
            **{
                k: pl.number(k, None, low=0, low_open=True, unit="W")
                for k in (
                    "max_side_power_w",
                    "max_left_power_w",
                    "max_right_power_w",
                    "max_total_power_w",
                )
            }
        )
        pl.finish()
    sampler, excluded = _build_sampler(root.node("samples", {}), model_name, model, limits)
    planner = _build_planner(root.node("planner"), n, model_name)

    battery = None
    if root.has("battery"):
        b = root.node("battery")
        battery = Battery(
            capacity_wh=b.number("capacity_wh", low=0, low_open=True, unit="Wh"),
            usable_fraction=b.number("usable_fraction", 1.0, low=0, high=1, low_open=True),
            charge_fraction=b.number("charge_fraction", 1.0, low=0, high=1),
            efficiency=b.number("efficiency", 1.0, low=0, high=1, low_open=True),
        )
        b.finish()
        if model_name != "xrl":
            raise root.error("'battery' needs robot model xrl (energy)", "remove the section")
    stations = _build_stations(root, world, battery)
    minimise = "energy"
    if root.has("recharge"):
        rc = root.node("recharge")
        minimise = rc.string("minimise", "energy", choices=("energy", "time"))
        rc.finish()
    root.finish()

    _check_free(world, start, "start", source, model)
    if goal.radius is not None or goal.box_tolerance is not None:
        _check_free(world, np.asarray(goal.center), "goal.center", source, model)
    return Scenario(
        name=name,
        description=description,
        source=source,
        model_name=model_name,
        model=model,
        robot=robot,
        world=world,
        start=start,
        goal=goal,
        cost=cost,
        tie_break=tie_break,
        sampler=sampler,
        planner=planner,
        power_limits=limits,
        battery=battery,
        stations=stations,
        recharge_minimise=minimise,
        excluded_controls=excluded,
        raw=data,
    )


def _build_model(rnode: Node, model_name: str, base_dir: Path, robot_override):
    from locopower.planning.models import AckermannCar, DoubleIntegrator, Unicycle

    if model_name == "xrl":
        model_file = rnode.string("model_file", None)
        straight = rnode.string("straight", "limit", choices=STRAIGHT_MODES)
        extrapolate = rnode.boolean("extrapolate", False)
        spacing = rnode.number("check_spacing_m", 0.1, low=0, low_open=True, unit="m")
        if robot_override is not None:
            robot = robot_override
        elif model_file is not None:
            path = Path(model_file)
            robot = XrlModel.load(path if path.is_absolute() else base_dir / path)
        else:
            robot = published_model()
        robot = robot.with_straight(straight)
        return XrlSystemModel(robot, sample_spacing_m=spacing, extrapolate=extrapolate), robot
    if model_name == "unicycle":
        spacing = rnode.number("check_spacing_m", 0.05, low=0, low_open=True, unit="m")
        return Unicycle(check_spacing_m=spacing), None
    if model_name == "ackermann":
        kw: dict[str, Any] = {
            "wheelbase_m": rnode.number("wheelbase_m", 1.0, low=0, low_open=True, unit="m"),
            "max_steer_rad": rnode.number(
                "max_steer_rad", math.pi / 6, low=0, high=math.pi / 2, low_open=True, unit="rad"
            ),
            "max_lateral_accel_mps2": rnode.number(
                "max_lateral_accel_mps2", 10.0, low=0, low_open=True, unit="m/s^2"
            ),
            "check_spacing_m": rnode.number("check_spacing_m", 0.25, low=0, low_open=True),
        }
        lim = rnode.numbers("speed_limits_mps", [0.0, 5.0], length=2, unit="m/s")
        if lim[0] > lim[1]:
            raise rnode.error(
                f"{rnode.where('speed_limits_mps')}={lim} needs low <= high", "swap the values"
            )
        kw["speed_limits_mps"] = (lim[0], lim[1])
        return AckermannCar(**kw), None
    spacing = rnode.number("check_spacing_m", 0.05, low=0, low_open=True, unit="m")
    return DoubleIntegrator(check_spacing_m=spacing), None


def _build_world(w: Node, base_dir: Path, model_name: str):
    from locopower.planning.world import FreeSpace, OccupancyGrid, PlanarWorld

    if not w.data:
        w.finish()
        return FreeSpace()
    if model_name == "double-integrator":
        raise w.error(
            "'world' has obstacles but the double-integrator model is 1-D",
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
        polygons.append(
            tuple(
                tuple(check_numbers(v, f"world.polygons[{i}][{j}]", w.source, length=2))
                for j, v in enumerate(poly)
            )
        )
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


def _build_goal(g: Node, n: int, model) -> GoalRegion:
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
        angle_dims=tuple(getattr(model, "angle_dims", ())),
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


def _build_sampler(s: Node, model_name: str, model, limits: PowerLimits | None):
    from locopower.planning.samplers import ExplicitSampler, GridSampler, step_length_durations

    has_dur, has_step = s.has("duration_s"), s.has("step_length_m")
    if has_dur and has_step:
        raise s.error(
            "'samples' gives both duration_s and step_length_m", "keep only one of the two"
        )
    if model_name == "xrl":
        kin = model.robot.kinematics
        f0, f1 = kin.frequency_range_hz
        g0, g1 = kin.turn_gain_range
        ext = model.extrapolate
        fr = s.numbers(
            "frequencies_hz", [f0, 0.5 * (f0 + f1), f1], low=-math.inf if ext else f0,
            high=math.inf if ext else f1, unit="Hz",
        )  # fmt: skip
        tg = s.numbers(
            "turn_gains", [g0, 0.04, 0.2, g1], min_length=0, low=-math.inf if ext else g0,
            high=math.inf if ext else g1,
        )  # fmt: skip
        straight = s.boolean("straight", True)
        both = s.boolean("both_directions", True)
        step = s.number("step_length_m", None, low=0, low_open=True, unit="m")
        dur = s.number("duration_s", None, low=0, low_open=True, unit="s")
        s.finish()
        if not fr or (not tg and not straight):
            raise s.error("'samples' gives no XRL controls", "add frequencies and turn gains")
        u = control_grid(
            model.robot, fr, tg, include_straight=straight, both_directions=both, extrapolate=ext
        )
        excluded = 0
        if limits is not None:
            kept = limits.filter(model, u)
            excluded = len(u) - len(kept)
            if len(kept) == 0:
                raise s.error(
                    "'power_limits' exclude every sampled control",
                    "raise the limits or add slower gaits / gentler turns",
                )
            u = kept
        if dur is not None:
            return XrlControlSampler.fixed_period(model, u, dur), excluded
        return XrlControlSampler.fixed_step(model, u, step or 1.0), excluded

    m = _CONTROL_DIMS[model_name]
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
        if model_name != "unicycle":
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


def _build_planner(p: Node, n: int, model_name: str) -> PlannerSettings:
    res = p.numbers("resolution", length=n, low=0)
    out = PlannerSettings(
        resolution=tuple(res),
        max_expansions=_opt_int(p, "max_expansions"),
        max_generations=_opt_int(p, "max_generations"),
        max_time_s=p.number("max_time_s", None, low=0, low_open=True, unit="s"),
    )
    p.finish()
    return out


def _opt_int(p: Node, key: str) -> int | None:
    v = p.number(key, None, low=1, integer=True)
    return None if v is None else int(v)


def _build_stations(root: Node, world, battery) -> tuple[Station, ...]:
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
        _check_free(world, np.array([xy[0], xy[1], 0.0]), f"stations[{i}].xy_m", root.source)
    names = [s.name for s in out]
    if len(set(names)) != len(names):
        raise root.error(f"'stations' names {names} are not unique", "give each a unique name")
    return tuple(out)


def _check_free(world, state: np.ndarray, what: str, source: str, model=None) -> None:
    dims = list(model.position_dims) if model is not None else [0, 1]
    pos = np.asarray(state, dtype=float)[dims][None, :]
    if not bool(world.positions_free(pos)[0]):
        raise ConfigError(
            f"scenario {source}: '{what}'={pos[0].tolist()} is inside an obstacle, outside the "
            "bounds, or closer to one than the body radius. Fix: move it into free space or "
            "shrink the obstacle / body_radius_m."
        )
